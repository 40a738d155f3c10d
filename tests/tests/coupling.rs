//! Coupling of detectors, tether and soil: Newton's third law across every contact
//! kind (grain–grain, grain–detector, grain–tether, detector–detector, the tether's
//! joints) keeps total linear momentum.

use tetherdem::{DVec3, GrainRecord, World};
use tetherdem_tests::{bare_scenario, total_momentum, Lcg};

/// Momentum: tethered detectors striking a loose cloud of grains, gravity and walls
/// off, keep the total linear momentum of grains, detectors and tether nodes.
#[test]
fn detectors_striking_loose_grains_conserve_momentum() {
    let mut s = bare_scenario();
    s.detectors.enabled = true;
    s.tether.enabled = true;
    s.detectors.velocity_m_s = [0.0, -0.3, 0.0];
    s.groove.width_z_m = 2.0;
    let mut rng = Lcg(5);
    // A loose slab of grains under the detectors and the tether (y from 0 to 0.12).
    let mut grains = Vec::new();
    for i in 0..30 {
        for j in 0..3 {
            for k in 0..40 {
                let pos = DVec3::new(
                    0.05 + 0.025 * i as f64,
                    0.01 + 0.025 * j as f64,
                    0.5 + 0.025 * k as f64,
                ) + DVec3::new(rng.sym(), rng.sym(), rng.sym()) * 0.002;
                grains.push(GrainRecord {
                    pos,
                    radius: 0.01,
                    vel: DVec3::ZERO,
                    omega: DVec3::ZERO,
                });
            }
        }
    }
    let mut w = World::new(&s, &grains).expect("valid");
    let p0 = total_momentum(&w);
    let (mut det_contacts, mut rod_contacts) = (0, 0);
    for _ in 0..(0.6 / w.dt) as u64 {
        w.step().expect("stable");
        det_contacts += w
            .detector_history
            .iter()
            .map(|h| h.grains.len())
            .sum::<usize>();
        rod_contacts += w.tether.as_ref().map_or(0, |t| t.touching);
    }
    let dp = (total_momentum(&w) - p0).length() / p0.length();
    println!("relative momentum drift {dp:.3e}; detector contact-steps {det_contacts}, rod contact-steps {rod_contacts}");
    assert!(
        det_contacts > 100,
        "the detectors must strike the grains: {det_contacts}"
    );
    assert!(
        rod_contacts > 10,
        "the tether must touch the grains: {rod_contacts}"
    );
    assert!(dp < 1e-10, "momentum drift {dp}");
}
