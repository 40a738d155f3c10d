//! Independent reference results for verification: closed forms and a fine RK4
//! integration of the normal contact ODE, written apart from the solver's contact
//! stages (they call nothing of it), for `tetherdem verify` and the tests.

/// A binary normal impact integrated by classical RK4 at 1/200,000 of the contact
/// duration: m* δ'' = −(Fn(δ) + γn(δ) δ'), Fn = 4/3 E* √R* δ^{3/2},
/// γn = −2√(5/6) β √(Sn m*), Sn = 2E*√(R*δ), β = ln e / √(ln² e + π²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalImpact {
    /// Coefficient of restitution, outgoing over incoming normal speed.
    pub restitution: f64,
    /// Largest overlap (m).
    pub peak_overlap_m: f64,
    /// Contact duration (s).
    pub duration_s: f64,
    /// Impulse of the elastic normal force alone, ∫ Fn dt (N·s): what a Coulomb
    /// cap on the elastic force lets friction take.
    pub elastic_impulse_n_s: f64,
}

/// The impact of bodies with effective modulus `e_star` (Pa), radius `r_eff` (m)
/// and mass `m_eff` (kg), restitution `restitution`, meeting at `v0` (m/s).
pub fn normal_impact(
    e_star: f64,
    r_eff: f64,
    m_eff: f64,
    restitution: f64,
    v0: f64,
) -> NormalImpact {
    let ln_e = restitution.ln();
    let beta = ln_e / (ln_e * ln_e + core::f64::consts::PI.powi(2)).sqrt();
    let elastic = |d: f64| 4.0 / 3.0 * e_star * r_eff.sqrt() * d.max(0.0).powf(1.5);
    let acc = |d: f64, v: f64| -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let sn = 2.0 * e_star * (r_eff * d).sqrt();
        let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (sn * m_eff).sqrt();
        -(elastic(d) + gamma * v) / m_eff
    };
    let tc = 2.87 * (m_eff * m_eff / (r_eff * e_star * e_star * v0)).powf(0.2);
    let h = tc / 200_000.0;
    let (mut d, mut v, mut t, mut peak, mut impulse) = (0.0f64, v0, 0.0f64, 0.0f64, 0.0f64);
    loop {
        let (k1d, k1v) = (v, acc(d, v));
        let (k2d, k2v) = (v + 0.5 * h * k1v, acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v));
        let (k3d, k3v) = (v + 0.5 * h * k2v, acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v));
        let (k4d, k4v) = (v + h * k3v, acc(d + h * k3d, v + h * k3v));
        let dn = d + h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        // Trapezoidal impulse of the elastic force over the step.
        impulse += 0.5 * h * (elastic(d) + elastic(dn));
        t += h;
        if dn <= 0.0 && t > 10.0 * h {
            // Interpolate the exit time linearly within the last step.
            t -= h * dn / (dn - d);
            return NormalImpact {
                restitution: -vn / v0,
                peak_overlap_m: peak,
                duration_s: t,
                elastic_impulse_n_s: impulse,
            };
        }
        d = dn;
        v = vn;
        peak = peak.max(d);
    }
}

/// Rebound of a homogeneous sphere (mass `m` kg, radius `r` m) striking a wall
/// obliquely and sliding throughout the contact (impulse theory, Chung & Ooi 2011
/// test 6 at large incidence): friction takes μ times the elastic normal impulse
/// `elastic_impulse` (N·s) from the tangential momentum, and 5/2 of it, over m r,
/// is the spin gained. Returns (tangential speed m/s, spin magnitude rad/s) after,
/// from tangential speed `vt0` and no spin before.
pub fn sliding_rebound(m: f64, r: f64, mu: f64, elastic_impulse: f64, vt0: f64) -> (f64, f64) {
    let j = mu * elastic_impulse;
    (vt0 - j / m, 2.5 * j / (m * r))
}

/// Whether a sphere striking a wall at tangential speed `vt0` and normal speed
/// `vn0` slides for the whole contact: the tangential speed of its contact point
/// does not reach zero, vt0 > (7/2) μ J / m.
pub fn slides_throughout(m: f64, mu: f64, elastic_impulse: f64, vt0: f64) -> bool {
    vt0 > 3.5 * mu * elastic_impulse / m
}

/// Deceleration of a homogeneous sphere rolling without slip on a level floor
/// against constant-torque rolling friction μr (m/s²): (5/7) μr g.
pub fn rolling_deceleration(mu_r: f64, g: f64) -> f64 {
    5.0 / 7.0 * mu_r * g
}

/// Acceleration of a homogeneous sphere rolling without slip down an incline of
/// angle `theta` (rad) against constant-torque rolling friction μr (m/s²):
/// (5/7) g (sin θ − μr cos θ), or zero where tan θ ≤ μr (static rolling
/// resistance holds it).
pub fn incline_acceleration(theta: f64, mu_r: f64, g: f64) -> f64 {
    (5.0 / 7.0 * g * (libm::sin(theta) - mu_r * libm::cos(theta))).max(0.0)
}
