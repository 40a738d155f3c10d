//! The grain–grain contact stage: Hertz–Mindlin over the Verlet list, with each
//! pair's history walked in list order.

use crate::grains::Grains;
use crate::hertz_mindlin::{contact_force, hertz_energy};
use crate::material::PairConstants;
use crate::neighbour_grid::NeighbourList;
use glam::DVec3;

/// Counts and the worst overlap seen in one step's contact stages.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStats {
    /// Number of contacts of every kind.
    pub count: usize,
    /// Largest overlap divided by the smaller radius of its pair.
    pub max_overlap_ratio: f64,
    /// A grain in the contact with the largest overlap.
    pub worst_grain: usize,
}

impl ContactStats {
    /// Records one contact with overlap ratio `ratio` involving grain `grain`.
    #[inline(always)]
    pub fn record(&mut self, ratio: f64, grain: usize) {
        self.count += 1;
        if ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = ratio;
            self.worst_grain = grain;
        }
    }
}

/// Grain–grain contacts of one material pair: adds forces, torques and rolling
/// budgets to both grains of each touching pair, and clears the history of listed
/// pairs that do not touch.
pub fn grain_grain_contacts(
    g: &mut Grains,
    list: &mut NeighbourList,
    c: &PairConstants,
    dt: f64,
    stats: &mut ContactStats,
) {
    let n = g.len();
    let mu_r = c.rolling_friction;
    for i in 0..n {
        let (s, e) = (list.start[i] as usize, list.start[i + 1] as usize);
        if s == e {
            continue;
        }
        let pi = g.pos[i];
        let ri = g.radius[i];
        let vi = g.vel[i];
        let wi = g.omega[i];
        let inv_mi = g.inv_mass[i];
        let (mut fi, mut ti, mut roll_i) = (DVec3::ZERO, DVec3::ZERO, 0.0);
        for k in s..e {
            let j = list.partner[k] as usize;
            let d = pi - g.pos[j];
            let rj = g.radius[j];
            let rsum = ri + rj;
            let d2 = d.length_squared();
            if d2 >= rsum * rsum {
                list.history[k] = DVec3::ZERO;
                continue;
            }
            let dist = d2.sqrt();
            let nrm = d / dist;
            let overlap = rsum - dist;
            let ci = ri - 0.5 * overlap;
            let cj = rj - 0.5 * overlap;
            let v_rel = vi - g.vel[j] - (ci * wi + cj * g.omega[j]).cross(nrm);
            let r_eff = ri * rj / rsum;
            let m_eff = 1.0 / (inv_mi + g.inv_mass[j]);
            let f = contact_force(c, overlap, nrm, r_eff, m_eff, v_rel, &mut list.history[k], dt);
            let arm = nrm.cross(f.tangential);
            fi += f.force;
            ti -= ci * arm;
            roll_i += mu_r * f.normal_elastic * ci;
            g.force[j] -= f.force;
            g.torque[j] -= cj * arm;
            g.roll[j] += mu_r * f.normal_elastic * cj;
            stats.record(overlap / ri.min(rj), i);
        }
        g.force[i] += fi;
        g.torque[i] += ti;
        g.roll[i] += roll_i;
    }
}

/// Elastic energy stored in all grain–grain contacts (J).
pub fn grain_grain_energy(g: &Grains, list: &NeighbourList, c: &PairConstants) -> f64 {
    let mut u = 0.0;
    for i in 0..g.len() {
        for k in list.start[i] as usize..list.start[i + 1] as usize {
            let j = list.partner[k] as usize;
            let rsum = g.radius[i] + g.radius[j];
            let dist = (g.pos[i] - g.pos[j]).length();
            if dist < rsum {
                u += hertz_energy(c, rsum - dist, g.radius[i] * g.radius[j] / rsum);
            }
        }
    }
    u
}
