//! The example scenarios in `core/scenarios/` parse, validate, and the commented
//! `reduced.toml` and `paper.toml` are exactly the presets they document.

use tetherdem::io::scenario_from_toml;
use tetherdem::{Scale, Scenario};

fn load(name: &str) -> Scenario {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    let text = std::fs::read_to_string(&p).expect("scenario file");
    let s = scenario_from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    s.validate()
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    s
}

/// Every key of `reduced.toml` states the reduced preset's value, and `paper.toml`
/// is the full preset.
#[test]
fn example_scenarios_are_the_presets() {
    assert_eq!(load("reduced.toml"), Scenario::preset(Scale::Reduced));
    assert_eq!(load("paper.toml"), Scenario::preset(Scale::Full));
    let small = load("small.toml");
    assert!(
        !small.detectors.enabled && small.duration_s == 1.0,
        "detectors {}, duration {} s",
        small.detectors.enabled,
        small.duration_s
    );
}

/// Unknown keys and a bad preset are refused with their names.
#[test]
fn unknown_keys_are_refused() {
    let err = scenario_from_toml("[groove]\nlenght_x_m = 2.0\n").expect_err("typo");
    assert!(err.contains("lenght_x_m"), "{err}");
    let err = scenario_from_toml("preset = \"huge\"\n").expect_err("bad preset");
    assert!(err.contains("preset") && err.contains("reduced"), "{err}");
}

/// A detector's own keys (`[detectors.a]`, `[detectors.b]`) override the shared ones
/// for that detector only; keys left out keep the shared values.
#[test]
fn per_detector_keys_override_the_shared_ones() {
    let s = scenario_from_toml(
        "[detectors]\ncontrol_force_n = [0.0, 1.0, 0.0]\n[detectors.b]\nvelocity_m_s = [0.0, 0.0, -0.5]\nangular_velocity_rad_s = [1.0, 0.0, 0.0]\n",
    )
    .expect("parses");
    let d = &s.detectors;
    assert_eq!(d.velocity(0), d.velocity_m_s);
    assert_eq!(d.velocity(1), [0.0, 0.0, -0.5]);
    assert_eq!(d.angular_velocity(0), [0.0; 3]);
    assert_eq!(d.angular_velocity(1), [1.0, 0.0, 0.0]);
    assert_eq!(d.control_force(0), [0.0, 1.0, 0.0]);
    assert_eq!(d.control_force(1), [0.0, 1.0, 0.0]);
    let err = scenario_from_toml("[detectors.c]\nvelocity_m_s = [0.0, 0.0, 0.0]\n")
        .expect_err("no detector c");
    assert!(err.contains('c'), "{err}");
}
