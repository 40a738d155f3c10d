//! Contacts of the detectors: grain–detector (sphere–sphere Hertz–Mindlin with the
//! P–D pair properties), detector–wall and detector–detector. Forces and moments
//! about the centre of mass enter each detector's dual force. Rolling friction
//! follows `conventions.rolling_model` between bodies and the own-spin model at the
//! walls (see [`crate::rolling_friction`]).

use crate::contacts::ContactStats;
use crate::grains::Grains;
use crate::hertz_mindlin::{contact_force, Contact};
use crate::material::PairConstants;
use crate::neighbour_grid::CellGrid;
use crate::rigid_body::RigidBody;
use crate::rolling_friction::relative_torque;
use crate::sleep::Sleep;
use crate::walls::Plane;
use glam::{DMat3, DVec3};

/// Tangential histories of one detector's contacts.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DetectorHistory {
    /// (grain, ξ) of the grains touching the detector, ascending by grain (m).
    pub grains: Vec<(u32, DVec3)>,
    /// ξ against each wall (m).
    pub walls: Vec<DVec3>,
    /// Force of each wall on the detector in the last step (N; zero when apart).
    pub wall_force: Vec<DVec3>,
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
    sleep: &mut Sleep,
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
    let iw_d = d.inv_inertia_world();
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
        let (li, ld) = c.velocity_levers(ri, rd, ci, cd);
        let v_rel = g.vel[i] - v_d - (li * g.omega[i] + ld * w_d).cross(n);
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
        d.force -= f.force;
        d.torque -= cd * arm;
        if c.relative_rolling {
            let w_rel = g.omega[i] - w_d;
            let tr = relative_torque(
                w_rel,
                n,
                c.rolling_friction * f.normal_elastic * contact.r_eff,
                g.inv_inertia[i] + inv_inertia_about_rolling(w_rel, n, &iw_d),
                dt,
            );
            g.torque[i] += tr;
            d.torque -= tr;
        } else {
            g.roll[i] += c.rolling_friction * f.normal_elastic * ci;
            let lever = if c.effective_rolling_lever {
                contact.r_eff
            } else {
                cd
            };
            d.roll += c.rolling_friction * f.normal_elastic * lever;
        }
        stats.record(overlap, ri.min(rd), i);
        sleep.touch(i);
        hist.next.push((i as u32, xi));
    }
    std::mem::swap(&mut hist.grains, &mut hist.next);
}

/// û·I⁻¹û (1/(kg·m²)) for û the direction of the rolling part of `w_rel` (its
/// component across the normal `n`); zero when there is none.
fn inv_inertia_about_rolling(w_rel: DVec3, n: DVec3, inv_inertia_world: &DMat3) -> f64 {
    let r = w_rel - w_rel.dot(n) * n;
    let l2 = r.length_squared();
    if l2 > 0.0 {
        r.dot(*inv_inertia_world * r) / l2
    } else {
        0.0
    }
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
    hist.wall_force.resize(planes.len(), DVec3::ZERO);
    let p = d.position();
    let (v, w) = (d.velocity(), d.angular_velocity());
    for ((plane, xi), wf) in planes
        .iter()
        .zip(hist.walls.iter_mut())
        .zip(hist.wall_force.iter_mut())
    {
        let overlap = d.radius - plane.distance(p);
        *wf = DVec3::ZERO;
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
            v_rel: v - c.velocity_levers(d.radius, 0.0, cd, 0.0).0 * w.cross(n),
        };
        let f = contact_force(c, &contact, xi, dt);
        *wf = f.force;
        d.force += f.force;
        d.torque -= cd * n.cross(f.tangential);
        d.roll += c.rolling_friction * f.normal_elastic * cd;
    }
}

/// Substeps per detector–detector impact: one pair only, so they are cheap, and
/// this many put the rebound within 1 % of the restitution coefficient.
pub const SUBSTEPS_PER_IMPACT: f64 = 100.0;

/// Two sphere bodies against each other; `xi` is the pair's history.
///
/// Aluminium on aluminium is far stiffer than the soil: at the grains' step an impact
/// would span only a few steps (MODEL.md's detectors at 0.3 m/s: about 2 in the
/// reduced preset). So the pair's contact is sub-cycled: over the step `dt` (s) the
/// relative motion of the two spheres under their contact force alone is integrated
/// (symplectic Euler, as the grains) in [`SUBSTEPS_PER_IMPACT`] substeps per impact,
/// spins held fixed. The impulse and the angular impulses gathered over the
/// substeps enter both dual forces as step averages, so momentum is exchanged
/// exactly. The step's drift moves the pair by its final relative
/// velocity × `dt`; the bodies are shifted, mass-weighted so that their centre of
/// mass stays put, by the difference from the sub-cycled path, so the next step
/// starts where the sub-cycled impact left off and the rebound follows the
/// restitution coefficient.
pub fn detector_detector_contact(
    a: &mut RigidBody,
    b: &mut RigidBody,
    xi: &mut DVec3,
    c: &PairConstants,
    dt: f64,
) {
    let rsum = a.radius + b.radius;
    let start = a.position() - b.position();
    let mut delta = start;
    let mut v_lin = a.velocity() - b.velocity();
    // Skip when the spheres cannot meet within this step.
    if delta.length() - rsum > v_lin.length() * dt {
        *xi = DVec3::ZERO;
        return;
    }
    let r_eff = a.radius * b.radius / rsum;
    let m_eff = a.mass * b.mass / (a.mass + b.mass);
    let (wa, wb) = (a.angular_velocity(), b.angular_velocity());
    let speed = v_lin.length().max(1e-3);
    let t_c = c.hertz_contact_duration(r_eff, m_eff, speed);
    let substeps = libm::ceil(SUBSTEPS_PER_IMPACT * dt / t_c).clamp(1.0, 10_000.0) as usize;
    let h = dt / substeps as f64;
    let (mut impulse, mut ang_a, mut ang_b, mut roll_a, mut roll_b) =
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
    let mut touched = false;
    let mut n_last = DVec3::ZERO;
    for _ in 0..substeps {
        let dist = delta.length();
        let overlap = rsum - dist;
        if overlap > 0.0 {
            touched = true;
            let n = delta * (1.0 / dist);
            let (ca, cb) = (a.radius - 0.5 * overlap, b.radius - 0.5 * overlap);
            let contact = Contact {
                overlap,
                normal: n,
                r_eff,
                m_eff,
                v_rel: v_lin - {
                    let (la, lb) = c.velocity_levers(a.radius, b.radius, ca, cb);
                    la * wa + lb * wb
                }
                .cross(n),
            };
            let f = contact_force(c, &contact, xi, h);
            let arm = n.cross(f.tangential);
            // a feels +F and b −F: the relative velocity changes by F h / m*.
            v_lin += f.force * (h / m_eff);
            impulse += f.force * h;
            ang_a -= ca * arm * h;
            ang_b -= cb * arm * h;
            n_last = n;
            let (la, lb) = if c.effective_rolling_lever || c.relative_rolling {
                (r_eff, r_eff)
            } else {
                (ca, cb)
            };
            roll_a += c.rolling_friction * f.normal_elastic * la * h;
            roll_b += c.rolling_friction * f.normal_elastic * lb * h;
        } else {
            *xi = DVec3::ZERO;
        }
        delta += v_lin * h;
    }
    if !touched {
        return;
    }
    // The drift will move the pair by v_lin·dt; the sub-cycled path moved it by
    // delta − start. Shift both bodies by the difference, split by mass.
    let shift = (delta - start) - v_lin * dt;
    a.translate(shift * (m_eff / a.mass));
    b.translate(-shift * (m_eff / b.mass));
    let inv_dt = 1.0 / dt;
    a.force += impulse * inv_dt;
    b.force -= impulse * inv_dt;
    a.torque += ang_a * inv_dt;
    b.torque += ang_b * inv_dt;
    if c.relative_rolling {
        // The pair's rolling amount averaged over the step, against ωa − ωb.
        let w_rel = wa - wb;
        let inv_sum = inv_inertia_about_rolling(w_rel, n_last, &a.inv_inertia_world())
            + inv_inertia_about_rolling(w_rel, n_last, &b.inv_inertia_world());
        let tr = relative_torque(w_rel, n_last, roll_a * inv_dt, inv_sum, dt);
        a.torque += tr;
        b.torque -= tr;
    } else {
        a.roll += roll_a * inv_dt;
        b.roll += roll_b * inv_dt;
    }
}
