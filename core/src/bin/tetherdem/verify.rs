//! `tetherdem verify`: the particle-level benchmarks (after Chung & Ooi, Granular
//! Matter 13, 2011), each run in the solver and compared with an independent
//! reference (`tetherdem::reference`: RK4 of the contact ODE, impulse theory, closed
//! forms), printed as a table of measured, reference and error.

use crate::common::CliResult;
use clap::Args;
use tetherdem::reference::{
    incline_acceleration, normal_impact, rolling_deceleration, slides_throughout, sliding_rebound,
    NormalImpact,
};
use tetherdem::{DVec3, GrainRecord, Scale, Scenario, World};

/// Arguments of `tetherdem verify`.
#[derive(Args)]
pub struct VerifyArgs {}

/// One compared quantity.
struct Case {
    name: String,
    quantity: &'static str,
    measured: f64,
    reference: f64,
    /// Allowed relative error (or absolute, when the reference is zero).
    tolerance: f64,
}

impl Case {
    fn error(&self) -> f64 {
        if self.reference == 0.0 {
            self.measured.abs()
        } else {
            (self.measured - self.reference).abs() / self.reference.abs()
        }
    }
    fn ok(&self) -> bool {
        self.error() <= self.tolerance
    }
}

/// MODEL.md's grains (20 mm, E = 26 MPa, ν = 0.3) alone, without gravity, in a
/// 10 m box.
fn scenario() -> Scenario {
    let mut s = Scenario::preset(Scale::Full);
    s.name = "verify".into();
    s.detectors.enabled = false;
    s.tether.enabled = false;
    s.groove.length_x_m = 10.0;
    s.groove.width_z_m = 10.0;
    s.gravity_m_s2 = [0.0; 3];
    s.sleep.enabled = false;
    s
}

fn grain(pos: DVec3, vel: DVec3, omega: DVec3, r: f64) -> GrainRecord {
    GrainRecord {
        pos,
        radius: r,
        vel,
        omega,
    }
}

const R: f64 = 0.01;

/// Times a contact from the overlap after each step: entry and exit are found by
/// linear interpolation of the overlap between the steps around them.
#[derive(Default)]
struct ContactTimer {
    last: Option<(f64, f64)>,
    entry: Option<f64>,
    exit: Option<f64>,
    peak: f64,
}

impl ContactTimer {
    /// Records the overlap (m) at time `t` (s); true once the contact has ended.
    fn sample(&mut self, t: f64, overlap: f64) -> bool {
        if let Some((t0, o0)) = self.last {
            let cross = || t0 + (t - t0) * o0 / (o0 - overlap);
            if o0 <= 0.0 && overlap > 0.0 && self.entry.is_none() {
                self.entry = Some(cross());
            } else if o0 > 0.0 && overlap <= 0.0 && self.entry.is_some() {
                self.exit = Some(cross());
            }
        }
        self.peak = self.peak.max(overlap);
        self.last = Some((t, overlap));
        self.exit.is_some()
    }

    /// Contact duration (s).
    fn duration(&self) -> f64 {
        match (self.entry, self.exit) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// E* of two bodies of the grains' material (a wall carries it too), Pa.
fn e_star(s: &Scenario) -> f64 {
    let m = &s.grains.material;
    m.youngs_modulus_pa / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio))
}

/// Measured rebound of a grain hitting the floor at (vt, −vn): (normal e, contact
/// duration s, peak overlap m, tangential speed after m/s, spin after rad/s).
fn wall_impact(s: &Scenario, vn: f64, vt: f64, dt: f64) -> Result<[f64; 5], String> {
    let mut s = s.clone();
    s.time_step.dt_s = Some(dt);
    s.time_step.max_speed_m_s = Some((vn * vn + vt * vt).sqrt());
    let g = grain(
        DVec3::new(5.0, R + 1e-5, 5.0),
        DVec3::new(vt, -vn, 0.0),
        DVec3::ZERO,
        R,
    );
    let mut w = World::new(&s, &[g]).map_err(|e| e.to_string())?;
    let mut c = ContactTimer::default();
    for _ in 0..2_000_000 {
        w.step().map_err(|e| e.to_string())?;
        if c.sample(w.time_s, R - w.grains.pos[0].y) {
            break;
        }
    }
    let (v, om) = (w.grains.vel[0], w.grains.omega[0]);
    Ok([v.y / vn, c.duration(), c.peak, v.x, om.length()])
}

/// Measured head-on impact of two grains closing at `v0`: (e, duration s, peak m).
fn pair_impact(s: &Scenario, v0: f64, dt: f64) -> Result<[f64; 3], String> {
    let mut s = s.clone();
    s.groove.walls = false;
    s.time_step.dt_s = Some(dt);
    s.time_step.max_speed_m_s = Some(v0);
    let gap = 1e-5;
    let a = grain(
        DVec3::new(5.0 - R - gap, 1.0, 5.0),
        DVec3::X * (0.5 * v0),
        DVec3::ZERO,
        R,
    );
    let b = grain(
        DVec3::new(5.0 + R + gap, 1.0, 5.0),
        -DVec3::X * (0.5 * v0),
        DVec3::ZERO,
        R,
    );
    let mut w = World::new(&s, &[a, b]).map_err(|e| e.to_string())?;
    let mut c = ContactTimer::default();
    for _ in 0..2_000_000 {
        w.step().map_err(|e| e.to_string())?;
        let overlap = 2.0 * R - (w.grains.pos[1] - w.grains.pos[0]).length();
        if c.sample(w.time_s, overlap) {
            break;
        }
    }
    let rel = w.grains.vel[1].x - w.grains.vel[0].x;
    Ok([rel / v0, c.duration(), c.peak])
}

/// A grain resting on the floor of an incline of angle `theta` (gravity 9.81 m/s²
/// tilted), rolling down it at `v0`: its acceleration along the slope (m/s²),
/// measured after `settle` (s) over the next `window` (s), and its largest speed
/// then.
fn incline(
    s: &Scenario,
    theta: f64,
    v0: f64,
    settle: f64,
    window: f64,
) -> Result<(f64, f64), String> {
    let mut s = s.clone();
    let g = 9.81;
    s.gravity_m_s2 = [g * libm::sin(theta), -g * libm::cos(theta), 0.0];
    s.time_step.max_speed_m_s = Some(0.1_f64.max(v0));
    let gr = grain(
        DVec3::new(5.0, R - 1.4e-5, 5.0),
        DVec3::X * v0,
        DVec3::Z * (-v0 / R),
        R,
    );
    let mut w = World::new(&s, &[gr]).map_err(|e| e.to_string())?;
    for _ in 0..(settle / w.dt) as u64 {
        w.step().map_err(|e| e.to_string())?;
    }
    let (t0, v_start) = (w.time_s, w.grains.vel[0].x);
    let mut v_max: f64 = 0.0;
    for _ in 0..(window / w.dt) as u64 {
        w.step().map_err(|e| e.to_string())?;
        v_max = v_max.max(w.grains.vel[0].length());
    }
    Ok(((w.grains.vel[0].x - v_start) / (w.time_s - t0), v_max))
}

/// Adds the three cases of a normal impact: measured (restitution, contact duration
/// s, peak overlap m) against the RK4 reference, each within 1 %.
fn push_normal(
    push: &mut impl FnMut(String, &'static str, f64, f64, f64),
    name: String,
    measured: [f64; 3],
    reference: &NormalImpact,
) {
    push(
        name.clone(),
        "restitution",
        measured[0],
        reference.restitution,
        0.01,
    );
    push(
        name.clone(),
        "contact duration (s)",
        measured[1],
        reference.duration_s,
        0.01,
    );
    push(
        name,
        "peak overlap (m)",
        measured[2],
        reference.peak_overlap_m,
        0.01,
    );
}

/// Runs every case, prints the table, and fails when a case is out of tolerance.
pub fn verify(_a: VerifyArgs) -> CliResult<()> {
    let s = scenario();
    let (m, es) = (s.grains.material.sphere_mass(R), e_star(&s));
    let mut cases = Vec::new();
    let mut push = |name: String, quantity, measured, reference, tolerance| {
        cases.push(Case {
            name,
            quantity,
            measured,
            reference,
            tolerance,
        })
    };
    // Tests 1–3: normal impacts on a wall (R* = r, m* = m) and between two grains
    // (R* = r/2, m* = m/2), for three restitutions, at 0.2 m/s.
    let v0 = 0.2;
    for e in [0.5, 0.8, 0.95] {
        let mut s = s.clone();
        s.pairs.grain_wall.restitution = e;
        s.pairs.grain_grain.restitution = e;
        let wall = normal_impact(es, R, m, e, v0);
        let dt = wall.duration_s / 500.0;
        let [e_w, tc_w, peak_w, _, _] = wall_impact(&s, v0, 0.0, dt)?;
        let name = format!("1. sphere–wall normal, e = {e}");
        push_normal(&mut push, name, [e_w, tc_w, peak_w], &wall);
        let pair = normal_impact(es, 0.5 * R, 0.5 * m, e, v0);
        let dt = pair.duration_s / 500.0;
        let [e_p, tc_p, peak_p] = pair_impact(&s, v0, dt)?;
        let name = format!("2. sphere–sphere normal, e = {e}");
        push_normal(&mut push, name, [e_p, tc_p, peak_p], &pair);
    }
    // Tests 6–7 (sliding branch): oblique impacts on a wall at incidences where the
    // contact slides throughout, μ = 0.3, e = 0.8, 0.2 m/s.
    for angle_deg in [65.0f64, 75.0, 85.0] {
        let mut s = s.clone();
        s.pairs.grain_wall.friction = 0.3;
        s.pairs.grain_wall.restitution = 0.8;
        s.pairs.grain_wall.rolling_friction = 0.0;
        let a = angle_deg.to_radians();
        let (vn, vt) = (v0 * libm::cos(a), v0 * libm::sin(a));
        let n = normal_impact(es, R, m, 0.8, vn);
        if !slides_throughout(m, 0.3, n.elastic_impulse_n_s, vt) {
            return Err(format!(
                "verify: the {angle_deg}° case does not slide throughout"
            ));
        }
        let (vt_ref, om_ref) = sliding_rebound(m, R, 0.3, n.elastic_impulse_n_s, vt);
        let [e_m, _, _, vt_m, om_m] = wall_impact(&s, vn, vt, n.duration_s / 500.0)?;
        let name = format!("6. oblique on a wall, {angle_deg}°, μ = 0.3");
        push(name.clone(), "normal restitution", e_m, n.restitution, 0.01);
        push(
            name.clone(),
            "tangential speed after (m/s)",
            vt_m,
            vt_ref,
            0.01,
        );
        push(name, "spin after (rad/s)", om_m, om_ref, 0.01);
    }
    // Rolling: on the level, and on inclines gentler and steeper than μr.
    let mu_r = s.pairs.grain_wall.rolling_friction;
    // From 0.2 m/s it stops after 0.11 s: measure over 0.01–0.06 s.
    let (a_roll, _) = incline(&s, 0.0, 0.2, 0.01, 0.05)?;
    push(
        format!("8. rolling on a floor, μr = {mu_r}"),
        "deceleration (m/s²)",
        -a_roll,
        rolling_deceleration(mu_r, 9.81),
        0.02,
    );
    for tan in [0.2f64, 0.4] {
        let theta = libm::atan(tan);
        // Released at rest: the static overlap and static rolling resistance take
        // hold within a second.
        let (a_inc, v_max) = incline(&s, theta, 0.0, 1.0, 0.5)?;
        let reference = incline_acceleration(theta, mu_r, 9.81);
        let name = format!("8. incline tan θ = {tan}, μr = {mu_r}");
        if reference == 0.0 {
            push(name, "largest speed (m/s), at rest", v_max, 0.0, 1e-9);
        } else {
            push(name, "acceleration (m/s²)", a_inc, reference, 0.01);
        }
    }

    println!("| case | quantity | measured | reference | error | tolerance | |");
    println!("|---|---|---|---|---|---|---|");
    for c in &cases {
        println!(
            "| {} | {} | {:.6e} | {:.6e} | {:.2e} | {:.0e} | {} |",
            c.name,
            c.quantity,
            c.measured,
            c.reference,
            c.error(),
            c.tolerance,
            if c.ok() { "ok" } else { "FAILED" }
        );
    }
    let failed = cases.iter().filter(|c| !c.ok()).count();
    println!("verify: {} passed, {failed} failed", cases.len() - failed);
    if failed > 0 {
        return Err(format!("{failed} verification cases out of tolerance"));
    }
    Ok(())
}
