//! Contacts of the detectors: grain–detector (sphere–sphere Hertz–Mindlin with the
//! P–D pair properties), detector–wall and detector–detector. Forces and moments
//! about the centre of mass enter each detector's dual force.

use crate::contacts::ContactStats;
use crate::grains::Grains;
use crate::hertz_mindlin::{contact_force, Contact};
use crate::material::PairConstants;
use crate::neighbour_grid::CellGrid;
use crate::rigid_body::RigidBody;
use crate::walls::Plane;
use glam::DVec3;

/// Tangential histories of one detector's contacts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DetectorHistory {
    /// (grain, ξ) of the grains touching the detector, ascending by grain (m).
    pub grains: Vec<(u32, DVec3)>,
    /// ξ against each wall (m).
    pub walls: Vec<DVec3>,
    next: Vec<(u32, DVec3)>,
    touching: Vec<u32>,
}

/// Grain–detector contacts of detector `d`: candidates come from the cell grid
/// (binned at the last neighbour build, so the search box is widened by `slack`, m).
#[allow(clippy::too_many_arguments)]
pub fn grain_detector_contacts(
    g: &mut Grains,
    grid: &CellGrid,
    slack: f64,
    d: &mut RigidBody,
    hist: &mut DetectorHistory,
    c: &PairConstants,
    dt: f64,
    stats: &mut ContactStats,
) {
    let centre = d.position();
    let rd = d.radius;
    let reach = DVec3::splat(rd + g.max_radius() + slack);
    hist.touching.clear();
    let touching = &mut hist.touching;
    grid.for_each_in_box(centre - reach, centre + reach, |i| {
        let r = rd + g.radius[i];
        if (g.pos[i] - centre).length_squared() < r * r {
            touching.push(i as u32);
        }
    });
    touching.sort_unstable();
    let v_d = d.velocity();
    let w_d = d.angular_velocity();
    hist.next.clear();
    let mut k = 0;
    for &i in touching.iter() {
        while k < hist.grains.len() && hist.grains[k].0 < i {
            k += 1;
        }
        let mut xi = if k < hist.grains.len() && hist.grains[k].0 == i {
            hist.grains[k].1
        } else {
            DVec3::ZERO
        };
        let i = i as usize;
        let ri = g.radius[i];
        let delta = g.pos[i] - centre;
        let dist = delta.length();
        let n = delta * (1.0 / dist);
        let overlap = ri + rd - dist;
        let (ci, cd) = (ri - 0.5 * overlap, rd - 0.5 * overlap);
        let v_rel = g.vel[i] - v_d - (ci * g.omega[i] + cd * w_d).cross(n);
        let contact = Contact {
            overlap,
            normal: n,
            r_eff: ri * rd / (ri + rd),
            m_eff: 1.0 / (g.inv_mass[i] + 1.0 / d.mass),
            v_rel,
        };
        let f = contact_force(c, &contact, &mut xi, dt);
        let arm = n.cross(f.tangential);
        g.force[i] += f.force;
        g.torque[i] -= ci * arm;
        g.roll[i] += c.rolling_friction * f.normal_elastic * ci;
        d.force -= f.force;
        d.torque -= cd * arm;
        d.roll += c.rolling_friction * f.normal_elastic * cd;
        stats.record(overlap, ri.min(rd), i);
        hist.next.push((i as u32, xi));
    }
    std::mem::swap(&mut hist.grains, &mut hist.next);
}

/// A sphere body against the walls.
pub fn detector_wall_contacts(
    d: &mut RigidBody,
    planes: &[Plane],
    hist: &mut DetectorHistory,
    c: &PairConstants,
    dt: f64,
) {
    hist.walls.resize(planes.len(), DVec3::ZERO);
    let p = d.position();
    let (v, w) = (d.velocity(), d.angular_velocity());
    for (plane, xi) in planes.iter().zip(hist.walls.iter_mut()) {
        let overlap = d.radius - plane.distance(p);
        if overlap <= 0.0 {
            *xi = DVec3::ZERO;
            continue;
        }
        let n = plane.normal;
        let cd = d.radius - 0.5 * overlap;
        let contact = Contact {
            overlap,
            normal: n,
            r_eff: d.radius,
            m_eff: d.mass,
            v_rel: v - cd * w.cross(n),
        };
        let f = contact_force(c, &contact, xi, dt);
        d.force += f.force;
        d.torque -= cd * n.cross(f.tangential);
        d.roll += c.rolling_friction * f.normal_elastic * cd;
    }
}

/// Two sphere bodies against each other; `xi` is the pair's history.
pub fn detector_detector_contact(
    a: &mut RigidBody,
    b: &mut RigidBody,
    xi: &mut DVec3,
    c: &PairConstants,
    dt: f64,
) {
    let delta = a.position() - b.position();
    let dist = delta.length();
    let overlap = a.radius + b.radius - dist;
    if overlap <= 0.0 {
        *xi = DVec3::ZERO;
        return;
    }
    let n = delta * (1.0 / dist);
    let (ca, cb) = (a.radius - 0.5 * overlap, b.radius - 0.5 * overlap);
    let v_rel = a.velocity()
        - b.velocity()
        - (ca * a.angular_velocity() + cb * b.angular_velocity()).cross(n);
    let contact = Contact {
        overlap,
        normal: n,
        r_eff: a.radius * b.radius / (a.radius + b.radius),
        m_eff: a.mass * b.mass / (a.mass + b.mass),
        v_rel,
    };
    let f = contact_force(c, &contact, xi, dt);
    let arm = n.cross(f.tangential);
    a.force += f.force;
    a.torque -= ca * arm;
    a.roll += c.rolling_friction * f.normal_elastic * ca;
    b.force -= f.force;
    b.torque -= cb * arm;
    b.roll += c.rolling_friction * f.normal_elastic * cb;
}
