//! The grain–grain contact stage: Hertz–Mindlin over the Verlet list, with each
//! pair's history walked in list order.

use crate::grains::Grains;
use crate::hertz_mindlin::{contact_force, hertz_energy, Contact};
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
    /// Records one contact with overlap `overlap` (m) between bodies whose smaller
    /// radius is `r_min` (m), involving grain `grain`.
    #[inline(always)]
    pub fn record(&mut self, overlap: f64, r_min: f64, grain: usize) {
        self.count += 1;
        // overlap / r_min > max, without a division in the common case.
        if overlap > self.max_overlap_ratio * r_min {
            self.max_overlap_ratio = overlap / r_min;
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
    // Slices of one length n let the compiler share the bounds checks.
    let (pos, radius, vel, omega, inv_mass) = (
        &g.pos[..n],
        &g.radius[..n],
        &g.vel[..n],
        &g.omega[..n],
        &g.inv_mass[..n],
    );
    let (force, torque, roll) = (&mut g.force[..n], &mut g.torque[..n], &mut g.roll[..n]);
    let start = &list.start[..n + 1];
    let partner = &list.partner[..];
    let history = &mut list.history[..partner.len()];
    for i in 0..n {
        let (s, e) = (start[i] as usize, start[i + 1] as usize);
        if s == e {
            continue;
        }
        let pi = pos[i];
        let ri = radius[i];
        let vi = vel[i];
        let wi = omega[i];
        let inv_mi = inv_mass[i];
        let (mut fi, mut ti, mut roll_i) = (DVec3::ZERO, DVec3::ZERO, 0.0);
        for (&j, xi) in partner[s..e].iter().zip(history[s..e].iter_mut()) {
            let j = j as usize;
            let d = pi - pos[j];
            let rj = radius[j];
            let rsum = ri + rj;
            let d2 = d.length_squared();
            if d2 >= rsum * rsum {
                *xi = DVec3::ZERO;
                continue;
            }
            let dist = d2.sqrt();
            let nrm = d * (1.0 / dist);
            let overlap = rsum - dist;
            let ci = ri - 0.5 * overlap;
            let cj = rj - 0.5 * overlap;
            let v_rel = vi - vel[j] - (ci * wi + cj * omega[j]).cross(nrm);
            // R* = ri rj / (ri + rj) and m* = 1 / (1/mi + 1/mj) with one division.
            let msum = inv_mi + inv_mass[j];
            let inv = 1.0 / (rsum * msum);
            let r_eff = ri * rj * msum * inv;
            let m_eff = rsum * inv;
            let k = Contact {
                overlap,
                normal: nrm,
                r_eff,
                m_eff,
                v_rel,
            };
            let f = contact_force(c, &k, xi, dt);
            let arm = nrm.cross(f.tangential);
            fi += f.force;
            ti -= ci * arm;
            roll_i += mu_r * f.normal_elastic * ci;
            force[j] -= f.force;
            torque[j] -= cj * arm;
            roll[j] += mu_r * f.normal_elastic * cj;
            stats.record(overlap, ri.min(rj), i);
        }
        force[i] += fi;
        torque[i] += ti;
        roll[i] += roll_i;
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
