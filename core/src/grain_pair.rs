//! Hertz–Mindlin specialised for its commonest site, two grains: two round bodies of
//! one material pair, no flat side, no detector lever, no `Option`. It performs the
//! same IEEE operations in the same order as the general [`crate::contact_site`]
//! (a test holds the two equal bit for bit), so it changes no result, only the cost.

use crate::grains::GrainSlices;
use crate::hertz_mindlin::{contact_force, Contact};
use crate::material::PairConstants;
use crate::rolling_friction::relative_torque;
use glam::DVec3;

/// What the kernel reads of one grain.
#[derive(Clone, Copy, Debug)]
pub struct Ball {
    /// Radius (m).
    pub radius: f64,
    /// 1 / mass (1/kg); 0 for a fixed grain.
    pub inv_mass: f64,
    /// 1 / moment of inertia (1/(kg·m²)).
    pub inv_inertia: f64,
    /// Velocity (m/s).
    pub vel: DVec3,
    /// Angular velocity (rad/s).
    pub omega: DVec3,
}

/// Where two grains touch: the centres' offset d = xi − xj (m), its length (m) and
/// the overlap ri + rj − |d| > 0 (m).
#[derive(Clone, Copy, Debug)]
pub struct Touch {
    /// xi − xj (m).
    pub d: DVec3,
    /// |d| (m).
    pub dist: f64,
    /// ri + rj − |d| (m).
    pub overlap: f64,
}

/// What one grain–grain contact does to grains i and j.
#[derive(Clone, Copy, Debug)]
pub struct PairLoad {
    /// Force on i (N); j feels its opposite.
    pub force: DVec3,
    /// Torque on i (N·m).
    pub torque_i: DVec3,
    /// Torque on j (N·m).
    pub torque_j: DVec3,
    /// Rolling-friction amounts μr |Fn| × lever added to i's and j's budgets (N·m).
    pub roll: [f64; 2],
}

/// Hertz–Mindlin between grains `a` (i) and `b` (j) touching at `t`, with the pair's
/// tangential history `xi` (m), over `dt` (s).
#[inline(always)]
pub fn grain_pair_load(
    c: &PairConstants,
    a: &Ball,
    b: &Ball,
    t: Touch,
    xi: &mut DVec3,
    dt: f64,
) -> PairLoad {
    let Touch { d, dist, overlap } = t;
    let rsum = a.radius + b.radius;
    let n = d * (1.0 / dist);
    let ca = a.radius - 0.5 * overlap;
    let cb = b.radius - 0.5 * overlap;
    let (la, lb) = c.velocity_levers(a.radius, b.radius, ca, cb);
    // R* and m* with one division, as `contact_site::reduced`.
    let msum = a.inv_mass + b.inv_mass;
    let inv = 1.0 / (rsum * msum);
    let r_eff = a.radius * b.radius * msum * inv;
    let m_eff = rsum * inv;
    let k = Contact {
        overlap,
        normal: n,
        r_eff,
        m_eff,
        v_rel: a.vel - b.vel - (la * a.omega + lb * b.omega).cross(n),
    };
    let f = contact_force(c, &k, xi, dt);
    let arm = n.cross(f.tangential);
    let torque_i = -(ca * arm);
    let torque_j = -(cb * arm);
    let amount = c.rolling_friction * f.normal_elastic;
    if c.relative_rolling {
        let inv_i = a.inv_inertia + b.inv_inertia;
        let tr = relative_torque(a.omega - b.omega, n, amount * r_eff, |_| inv_i, dt);
        return PairLoad {
            force: f.force,
            torque_i: torque_i + tr,
            torque_j: torque_j - tr,
            roll: [0.0, 0.0],
        };
    }
    PairLoad {
        force: f.force,
        torque_i,
        torque_j,
        roll: [amount * ca, amount * cb],
    }
}

/// Grain `i` as the kernel reads it.
#[inline(always)]
pub fn ball(g: &GrainSlices, i: usize) -> Ball {
    Ball {
        radius: g.radius[i],
        inv_mass: g.inv_mass[i],
        inv_inertia: g.inv_inertia[i],
        vel: g.vel[i],
        omega: g.omega[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact_site::{contact_site, InvInertia, Side};
    use crate::material::{Material, PairProps, Partner};
    use crate::params::{Conventions, RollingModel, VelocityLever};

    fn side(b: &Ball) -> Side {
        Side {
            radius: b.radius,
            inv_mass: b.inv_mass,
            vel: b.vel,
            omega: b.omega,
            inv_inertia: InvInertia::Sphere(b.inv_inertia),
            effective_lever: false,
        }
    }

    /// The specialised kernel against the general contact site, pair by pair: the
    /// same force, torques, rolling amounts and history, bit for bit, over random
    /// pairs (polydisperse, fixed grains, sticking and sliding, all conventions).
    #[test]
    fn grain_pair_kernel_equals_the_general_contact_site_bit_for_bit() {
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let base = PairConstants::new(
            &Material::GRAIN,
            Partner::Body(Material::GRAIN),
            &PairProps::GRAIN_GRAIN,
        );
        let conventions = [
            Conventions::default(),
            Conventions {
                rolling_model: RollingModel::Relative,
                ..Conventions::default()
            },
            Conventions {
                contact_velocity_lever: VelocityLever::FullRadius,
                ..Conventions::default()
            },
        ];
        let mut checked = 0;
        for conv in &conventions {
            let c = base.with_conventions(conv);
            for k in 0..4000 {
                let mut ball = |fixed: bool| {
                    let radius = 0.01 * (1.0 + 0.8 * rnd());
                    let m = Material::GRAIN.sphere_mass(radius);
                    Ball {
                        radius,
                        inv_mass: if fixed { 0.0 } else { 1.0 / m },
                        inv_inertia: if fixed {
                            0.0
                        } else {
                            1.0 / (0.4 * m * radius * radius)
                        },
                        vel: DVec3::new(rnd(), rnd(), rnd()) * 0.2,
                        omega: DVec3::new(rnd(), rnd(), rnd()) * 20.0,
                    }
                };
                let a = ball(false);
                let b = ball(k % 7 == 0);
                let rsum = a.radius + b.radius;
                let dir = DVec3::new(rnd(), rnd(), rnd()).normalize();
                let dist = rsum * (1.0 - 0.02 * (rnd() + 0.5));
                let d = dir * dist;
                let dist = d.length();
                // Sticking (a small history) or sliding (a large one).
                let scale = if k % 2 == 0 { 1e-7 } else { 1e-3 };
                let xi0 = DVec3::new(rnd(), rnd(), rnd()) * scale;
                let (mut x1, mut x2) = (xi0, xi0);
                let t = Touch {
                    d,
                    dist,
                    overlap: rsum - dist,
                };
                let fast = grain_pair_load(&c, &a, &b, t, &mut x1, 1e-4);
                let slow = contact_site(
                    &c,
                    &side(&a),
                    &side(&b),
                    d * (1.0 / dist),
                    rsum - dist,
                    &mut x2,
                    1e-4,
                );
                let same = fast.force == slow.force
                    && fast.torque_i == slow.torque_a
                    && fast.torque_j == slow.torque_b
                    && fast.roll == [slow.roll_a, slow.roll_b]
                    && x1 == x2;
                assert!(
                    same,
                    "pair {k} ({conv:?}): kernel F {} τi {} τj {} roll {:?} ξ {x1}, \
                     contact site F {} τi {} τj {} roll {:?} ξ {x2}",
                    fast.force,
                    fast.torque_i,
                    fast.torque_j,
                    fast.roll,
                    slow.force,
                    slow.torque_a,
                    slow.torque_b,
                    [slow.roll_a, slow.roll_b]
                );
                checked += 1;
            }
        }
        println!("{checked} pairs equal bit for bit");
    }
}
