//! Constant-torque rolling friction (EDEM's "type A"): Tr = −μr |Fn| ri ω̂i, capped so
//! that it cannot reverse ωi within one step (otherwise a resting grain jitters), and
//! **static** when the body does not spin (core/docs/model.md): it then cancels the spin the
//! other torques would start, up to the same magnitude, so a sphere on a slope
//! gentler than its rolling resistance stays at rest instead of creeping.
//!
//! The alternative `conventions.rolling_model = "relative"` ([`relative_torque`])
//! opposes the relative spin of the two bodies instead, as LIGGGHTS's `cdt` does.
//!
//! Contacts add μr |Fn| ri to a body's rolling limit (N·m); the integrator then
//! applies the limit: against the body's own angular velocity at the start of the
//! step when it spins ([`rolling_decrement`]), or against the spin the step's other
//! torques would give it when it starts from rest ([`static_rolling`]).

use crate::math::select;
use glam::DVec3;

/// Below this angular speed (rad/s) a body is taken as not rolling: the rolling torque
/// is static.
pub const OMEGA_EPS: f64 = 1e-12;

/// Static rolling resistance: a body at rest would spin up by `spin_up` (the angular
/// momentum or angular velocity change the other torques give it over the step); a
/// resistance able to remove up to `capacity` of it (same units) cancels it entirely
/// when it can, and otherwise removes `capacity` along its direction. Returns what is
/// left.
#[inline(always)]
pub fn static_rolling(spin_up: DVec3, capacity: f64) -> DVec3 {
    let s2 = spin_up.length_squared();
    if s2 <= capacity * capacity {
        DVec3::ZERO
    } else {
        spin_up * (1.0 - capacity / s2.sqrt())
    }
}

/// The rolling impulse (N·m·s) to remove along ω̂ (the unit angular velocity at the
/// start of the step) for a rolling limit `limit_nm` over `dt`, capped so that the new
/// angular velocity keeps a non-negative component along ω̂.
///
/// `along` is ω_pre·ω̂, the component along ω̂ after all other torques are applied
/// (rad/s); `inv_inertia_along` is ω̂·I⁻¹ω̂ (1/(kg·m²)).
#[inline(always)]
pub fn rolling_decrement(limit_nm: f64, dt: f64, along: f64, inv_inertia_along: f64) -> f64 {
    let wanted = limit_nm * dt;
    let cap = select::max(along, 0.0) / inv_inertia_along;
    select::min(wanted, cap)
}

/// Applies a rolling limit to a sphere (scalar inverse inertia): returns the new ω.
/// In angular-velocity units the decrement is min(Δt T I⁻¹, ω_pre·ω̂), so no division
/// by the inertia is needed.
#[inline(always)]
pub fn apply_to_sphere(
    omega_start: DVec3,
    omega_pre: DVec3,
    limit_nm: f64,
    inv_inertia: f64,
    dt: f64,
) -> DVec3 {
    let w2 = omega_start.length_squared();
    if limit_nm <= 0.0 {
        return omega_pre;
    }
    if w2 <= OMEGA_EPS * OMEGA_EPS {
        // At rest: the resistance is static, up to the same torque.
        return omega_start + static_rolling(omega_pre - omega_start, limit_nm * dt * inv_inertia);
    }
    let dir = omega_start * (1.0 / w2.sqrt());
    let dw = select::min(
        limit_nm * dt * inv_inertia,
        select::max(omega_pre.dot(dir), 0.0),
    );
    omega_pre - dw * dir
}

/// Relative rolling friction (LIGGGHTS's `cdt`, `conventions.rolling_model =
/// "relative"`): the torque (N·m) on body i of a contact with unit normal `n`, for
/// relative angular velocity `w_rel` = ωi − ωj (rad/s) and rolling limit
/// `limit_nm` = μr |Fn| R* (N·m); body j feels its opposite.
///
/// As in LIGGGHTS, the torque is −limit ŵrel with its component along the normal
/// (the twist) removed. Unlike LIGGGHTS, it is capped so that it alone cannot
/// reverse the rolling part of ωi − ωj within the step `dt` (s):
/// `inv_inertia_sum` gives the sum of the two bodies' inverse moments of inertia
/// (1/(kg·m²)) about the direction of that rolling part, which it is passed. Below
/// [`OMEGA_EPS`] the torque is zero: the relative model has no static part.
#[inline(always)]
pub fn relative_torque(
    w_rel: DVec3,
    n: DVec3,
    limit_nm: f64,
    inv_inertia_sum: impl FnOnce(DVec3) -> f64,
    dt: f64,
) -> DVec3 {
    let w2 = w_rel.length_squared();
    if limit_nm <= 0.0 || w2 <= OMEGA_EPS * OMEGA_EPS {
        return DVec3::ZERO;
    }
    let rolling = w_rel - w_rel.dot(n) * n;
    let len = rolling.length();
    if len <= OMEGA_EPS {
        return DVec3::ZERO;
    }
    let wanted = limit_nm * len / w2.sqrt();
    let cap = len / (dt * inv_inertia_sum(rolling));
    rolling * (-select::min(wanted, cap) / len)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative rolling (LIGGGHTS cdt): rolling about a tangent axis gets the full
    /// limit against the relative spin; a pure twist about the normal gets none; a
    /// mix gets limit × |rolling part| / |ω|.
    #[test]
    fn relative_torque_opposes_the_rolling_part_of_the_relative_spin() {
        let n = DVec3::Y;
        let t = relative_torque(DVec3::new(0.0, 0.0, 2.0), n, 3.0, |_| 1.0, 1e-3);
        assert!((t - DVec3::new(0.0, 0.0, -3.0)).length() < 1e-12, "τ = {t}");
        let t = relative_torque(DVec3::new(0.0, 2.0, 0.0), n, 3.0, |_| 1.0, 1e-3);
        assert_eq!(t, DVec3::ZERO, "a twist gets no rolling torque");
        let t = relative_torque(DVec3::new(3.0, 4.0, 0.0), n, 5.0, |_| 1.0, 1e-3);
        assert!((t - DVec3::new(-3.0, 0.0, 0.0)).length() < 1e-12, "τ = {t}");
    }

    /// The cap: over one step the torque removes at most the relative rolling spin.
    #[test]
    fn relative_torque_cannot_reverse_the_relative_spin() {
        let t = relative_torque(DVec3::new(0.0, 0.0, 1e-3), DVec3::Y, 100.0, |_| 4.0, 0.5);
        // Δ(ωi − ωj) = τ dt (1/Ii + 1/Ij) = −1e-3 exactly.
        assert!((t.z * 0.5 * 4.0 + 1e-3).abs() < 1e-15, "τ = {t}");
    }

    /// A constant torque slows ω linearly: Δω = T dt / I.
    #[test]
    fn constant_torque_slows_linearly() {
        let w = DVec3::new(0.0, 0.0, 10.0);
        let out = apply_to_sphere(w, w, 2.0, 0.5, 0.1);
        assert!(
            (out.z - (10.0 - 2.0 * 0.1 * 0.5)).abs() < 1e-12,
            "ω = {out}"
        );
    }

    /// The cap stops the spin at zero instead of reversing it.
    #[test]
    fn cap_prevents_reversal() {
        let w = DVec3::new(0.0, 0.01, 0.0);
        let out = apply_to_sphere(w, w, 100.0, 1.0, 1.0);
        assert!(out.length() < 1e-15, "ω = {out}");
    }

    /// Static rolling resistance: a torque below the rolling limit starts no spin.
    #[test]
    fn static_below_limit_holds() {
        let out = apply_to_sphere(DVec3::ZERO, DVec3::X * 0.5, 1.0, 1.0, 1.0);
        assert_eq!(out, DVec3::ZERO);
    }

    /// Above the rolling limit, the spin that starts is reduced by it.
    #[test]
    fn static_above_limit_reduces() {
        let out = apply_to_sphere(DVec3::ZERO, DVec3::X * 3.0, 1.0, 1.0, 1.0);
        assert!((out.x - 2.0).abs() < 1e-15, "ω = {out}");
    }
}
