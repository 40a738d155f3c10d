//! The chain-rod tether against statics and conservation: the hanging tension
//! profile, the stretch F·L/(EA), and two tethered detectors drifting apart.

use tetherdem::tether::{Anchor, Tether};
use tetherdem::{DVec3, World};
use tetherdem_tests::{bare_scenario, total_momentum};

fn steel_tether(top: DVec3, bottom: DVec3, anchors: [Anchor; 2]) -> Tether {
    Tether::straight(
        top,
        bottom,
        10,
        0.004,
        200e9,
        7850.0,
        1e-4,
        DVec3::ZERO,
        anchors,
    )
}

fn world_with(t: Tether, g: f64) -> World {
    let mut s = bare_scenario();
    s.gravity_m_s2 = [0.0, -g, 0.0];
    s.time_step.dt_s = Some(1e-4);
    let mut w = World::new(&s, &[]).expect("valid");
    w.insert_tether(t);
    w
}

/// Statics of a hanging chain: each rod carries the weight below it, so the tension
/// at the rod midpoints follows T(s) = ρ A g (L − s) of a uniform tether, and the
/// fixed end carries the weight of the free nodes. Checked within 1%.
#[test]
fn hanging_tether_has_the_static_tension_profile() {
    let g = 9.81;
    let l = 0.5;
    let t = steel_tether(
        DVec3::ZERO,
        DVec3::new(0.0, -l, 0.0),
        [Anchor::Fixed(DVec3::ZERO), Anchor::Free],
    );
    let rho_a = 7850.0 * std::f64::consts::PI * 0.002 * 0.002;
    let mut w = world_with(t, g);
    for _ in 0..5000 {
        w.step().expect("stable");
    }
    let t = w.tether().expect("tether");
    let l0 = l / 10.0;
    for (k, &tension) in t.tension.iter().enumerate() {
        let s_mid = (k as f64 + 0.5) * l0;
        let expect = rho_a * g * (l - s_mid);
        assert!(
            (tension / expect - 1.0).abs() < 0.01,
            "rod {k}: tension {tension} N vs {expect} N"
        );
    }
    let top = t.connection_force[0].length();
    let expect = rho_a * g * (l - 0.5 * l0);
    println!(
        "tensions {:?} N; top force {top:.5} N vs {expect:.5} N",
        t.tension
    );
    assert!(
        (top / expect - 1.0).abs() < 0.01,
        "top force {top} vs {expect}"
    );
}

/// Hooke's law of the rods: a tether pulled by F at its free end stretches F·L/(EA)
/// within 1%.
#[test]
fn pulled_tether_stretches_f_l_over_ea() {
    let l = 0.5;
    let f = 1000.0;
    let mut t = steel_tether(
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, l),
        [Anchor::Fixed(DVec3::ZERO), Anchor::Free],
    );
    t.node_force[10] = DVec3::new(0.0, 0.0, f);
    let mut w = world_with(t, 0.0);
    for _ in 0..3000 {
        w.step().expect("stable");
    }
    let t = w.tether().expect("tether");
    let ea = 200e9 * std::f64::consts::PI * 0.002 * 0.002;
    let expect = f * l / ea;
    let stretch = t.length() - l;
    println!("stretch {stretch:.6e} m vs F L/(EA) = {expect:.6e} m");
    assert!(
        (stretch / expect - 1.0).abs() < 0.01,
        "stretch {stretch} vs {expect}"
    );
}

/// Two tethered detectors drifting apart in free space: the tether stops them, its
/// length stays within 0.1% of 0.5 m, total momentum is kept to round-off, and the
/// system gains no energy (the implicit rods only dissipate).
#[test]
fn drifting_detectors_keep_the_tether_length_and_gain_no_energy() {
    let mut s = bare_scenario();
    s.detectors.enabled = true;
    s.tether.enabled = true;
    s.detectors.velocity_m_s = [0.0; 3];
    s.time_step.dt_s = Some(2e-4);
    s.time_step.max_speed_m_s = Some(0.1);
    let mut w = World::new(&s, &[]).expect("valid");
    w.detectors_mut()[0].momentum = DVec3::new(0.0, 0.01, -0.5);
    w.detectors_mut()[1].momentum = DVec3::new(0.0, 0.0, 0.5);
    let e0 = w.kinetic_energy();
    let p0 = total_momentum(&w);
    let (mut worst_len, mut worst_e) = (0.0f64, f64::NEG_INFINITY);
    for _ in 0..20_000 {
        w.step().expect("stable");
        let t = w.tether().expect("tether");
        worst_len = worst_len.max((t.length() - 0.5).abs());
        worst_e = worst_e.max(w.kinetic_energy() + t.elastic_energy() - e0);
    }
    let dp = (total_momentum(&w) - p0).length();
    let za = w.detectors()[0].position().z;
    println!("max |length − L| = {worst_len:.3e} m, max energy gain {worst_e:.3e} J of {e0:.3e} J, momentum drift {dp:.2e}, z_a {za}");
    assert!(worst_len < 5e-4, "tether length off by {worst_len} m");
    assert!(worst_e <= 1e-9 * e0, "energy gained: {worst_e} J");
    assert!(dp < 1e-12, "momentum drift {dp}");
    let gap = w.detectors()[1].position().z - w.detectors()[0].position().z;
    assert!(
        gap <= 0.7 + 5e-4,
        "the detectors must not drift apart: centre gap {gap} m"
    );
}

/// A grain striking the middle of a free rod head on, at the step and grain size of
/// preset `scale`: (measured e, measured energy loss fraction, pair e, the two-body
/// impact theory's loss (1 − e²) m_rod / (m_grain + m_rod)).
fn grain_on_free_rod(scale: tetherdem::Scale, v0: f64) -> (f64, f64, f64, f64) {
    let mut s = tetherdem::Scenario::preset(scale);
    s.detectors.enabled = false;
    s.tether.enabled = false;
    s.groove.walls = false;
    s.gravity_m_s2 = [0.0; 3];
    s.sleep.enabled = false;
    let r = 0.5 * s.grains.diameter_m;
    let te = &s.tether;
    let rod = te.length_m / te.segments as f64;
    let rt = 0.5 * te.diameter_m;
    let gap = 1e-5;
    let g = tetherdem::GrainRecord {
        pos: DVec3::new(0.0, r + rt + gap, 0.0),
        radius: r,
        vel: DVec3::new(0.0, -v0, 0.0),
        omega: DVec3::ZERO,
    };
    let mut w = World::new(&s, &[g]).expect("valid");
    let t = Tether::straight(
        DVec3::new(-0.5 * rod, 0.0, 0.0),
        DVec3::new(0.5 * rod, 0.0, 0.0),
        1,
        te.diameter_m,
        te.material.youngs_modulus_pa,
        te.material.density_kg_m3,
        te.damping_s,
        DVec3::ZERO,
        [Anchor::Free, Anchor::Free],
    );
    // The rod's mass, in its two end nodes.
    let m_rod: f64 = t.inv_mass.iter().map(|w| 1.0 / w).sum();
    w.set_tether(t);
    let m_g = s.grains.material.sphere_mass(r);
    let ke0 = 0.5 * m_g * v0 * v0;
    let mut touched = false;
    for _ in 0..100_000 {
        w.step().expect("stable");
        let t = w.tether().expect("tether");
        let d = w.grains().pos[0].y - 0.5 * (t.pos[0].y + t.pos[1].y);
        if d < r + rt {
            touched = true;
        } else if touched {
            break;
        }
    }
    let t = w.tether().expect("tether");
    let v_rod = 0.5 * (t.vel[0].y + t.vel[1].y);
    let vg = w.grains().vel[0].y;
    let e = (vg - v_rod) / v0;
    let ke1 = 0.5 * m_g * w.grains().vel[0].length_squared() + t.kinetic_energy();
    let e_pair = s.pairs.grain_tether.restitution;
    let expected = (1.0 - e_pair * e_pair) * m_rod / (m_g + m_rod);
    (e, (ke0 - ke1) / ke0, e_pair, expected)
}

/// Two-body impact theory for a grain striking a free rod (the grain–tether
/// contact resolved in the tether's substeps, grains included): the relative normal
/// velocity reverses with the P–T pair's e within 1 %, and the energy lost is
/// (1 − e²) m_rod / (m_grain + m_rod) of the grain's: within 0.5 % with the measured
/// e (momentum and energy are accounted for), and within 4 % with the pair's (what
/// 1 % in e allows: d ln(1 − e²) = 2e²/(1 − e²) d ln e ≈ 3.6 d ln e), at both
/// presets' steps and grain sizes.
#[test]
fn grain_on_a_free_rod_rebounds_with_the_pair_restitution() {
    for scale in [tetherdem::Scale::Full, tetherdem::Scale::Reduced] {
        for v0 in [0.1, 0.4] {
            let (e, loss, e_pair, expected) = grain_on_free_rod(scale, v0);
            let mass_share = expected / (1.0 - e_pair * e_pair);
            let with_e = (1.0 - e * e) * mass_share;
            let name = format!("{} scale, {v0} m/s", scale.name());
            println!(
                "{name}: e = {e:.4} (pair {e_pair}), energy loss {loss:.4} (theory {expected:.4} with the pair's e, {with_e:.4} with the measured e)"
            );
            assert!(
                (e - e_pair).abs() < 0.01 * e_pair,
                "{name}: e = {e} against the pair's {e_pair}"
            );
            assert!(
                (loss - with_e).abs() < 0.005 * with_e,
                "{name}: energy loss {loss} against {with_e} for the measured e"
            );
            assert!(
                (loss - expected).abs() < 0.04 * expected,
                "{name}: energy loss {loss} against {expected}"
            );
        }
    }
}
