//! Time integration of the grains: semi-implicit (symplectic) Euler.
//!
//! The kick advances velocities with the forces of the current positions
//! (v ← v + Δt a, ω ← ω + Δt τ/I, then rolling friction against the step's initial
//! ω), the drift advances positions with the new velocities (x ← x + Δt v). It is
//! first-order, symplectic, and conserves linear and angular momentum of pair forces
//! exactly up to round-off.

use crate::grains::Grains;
use crate::rolling_friction;
use glam::DVec3;

/// Kick and drift of every grain in one pass; clears the force, torque and rolling
/// buffers for the next step. `damping_per_s` (1/s) is an artificial viscous damping
/// used only in bed preparation (0 in runs), applied implicitly: v ← v / (1 + c Δt).
/// Returns the first grain whose new position is not finite, if any (a non-finite
/// velocity makes the position non-finite in the same step, a non-finite spin in the
/// next).
pub fn integrate_grains(
    g: &mut Grains,
    gravity: DVec3,
    damping_per_s: f64,
    dt: f64,
) -> Option<usize> {
    let damp = 1.0 / (1.0 + damping_per_s * dt);
    let mut bad = None;
    for i in 0..g.len() {
        let mut v = g.vel[i] + dt * (g.force[i] * g.inv_mass[i] + gravity);
        let w0 = g.omega[i];
        let inv_i = g.inv_inertia[i];
        let w_pre = w0 + dt * inv_i * g.torque[i];
        let mut w = rolling_friction::apply_to_sphere(w0, w_pre, g.roll[i], inv_i, dt);
        if damping_per_s > 0.0 {
            v *= damp;
            w *= damp;
        }
        let p = g.pos[i] + dt * v;
        g.vel[i] = v;
        g.omega[i] = w;
        g.pos[i] = p;
        g.force[i] = DVec3::ZERO;
        g.torque[i] = DVec3::ZERO;
        g.roll[i] = 0.0;
        if bad.is_none() && !p.is_finite() {
            bad = Some(i);
        }
    }
    bad
}
