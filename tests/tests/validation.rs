//! Bad input: every invalid scenario field is refused with its name, its value and
//! the allowed range; an unstable time step is refused before anything runs.

use tetherdem::{Scale, Scenario, World};

/// A table of invalid fields, each with the field and the value its error must name.
#[test]
fn invalid_fields_are_named() {
    type Edit = fn(&mut Scenario);
    let cases: Vec<(&str, &str, Edit)> = vec![
        ("duration_s", "-1", |s| s.duration_s = -1.0),
        ("duration_s", "NaN", |s| s.duration_s = f64::NAN),
        ("output_interval_s", "0", |s| s.output_interval_s = 0.0),
        ("gravity_m_s2[1]", "inf", |s| {
            s.gravity_m_s2[1] = f64::INFINITY
        }),
        ("time_step.dt_s", "-0.0001", |s| {
            s.time_step.dt_s = Some(-1e-4)
        }),
        ("time_step.rayleigh_fraction", "2", |s| {
            s.time_step.rayleigh_fraction = 2.0
        }),
        ("groove.length_x_m", "0", |s| s.groove.length_x_m = 0.0),
        ("groove.width_z_m", "0.5", |s| s.groove.width_z_m = 0.5),
        ("grains.diameter_m", "-0.02", |s| {
            s.grains.diameter_m = -0.02
        }),
        ("grains.diameter_spread", "0.9", |s| {
            s.grains.diameter_spread = 0.9
        }),
        ("grains.material.density_kg_m3", "0", |s| {
            s.grains.material.density_kg_m3 = 0.0
        }),
        ("grains.material.poisson_ratio", "0.5", |s| {
            s.grains.material.poisson_ratio = 0.5
        }),
        ("grains.material.youngs_modulus_pa", "-1", |s| {
            s.grains.material.youngs_modulus_pa = -1.0
        }),
        ("bed.depth_m", "0.001", |s| s.bed.depth_m = 0.001),
        ("bed.rest_speed_m_s", "0", |s| s.bed.rest_speed_m_s = 0.0),
        ("bed.rest_acceleration_m_s2", "0", |s| {
            s.bed.rest_acceleration_m_s2 = 0.0
        }),
        ("sleep.speed_m_s", "-1", |s| s.sleep.speed_m_s = -1.0),
        ("sleep.wake_acceleration_m_s2", "0", |s| {
            s.sleep.wake_acceleration_m_s2 = 0.0
        }),
        ("sleep.time_s", "-1", |s| s.sleep.time_s = -1.0),
        ("pairs.grain_grain.restitution", "0", |s| {
            s.pairs.grain_grain.restitution = 0.0
        }),
        ("pairs.grain_wall.friction", "-0.1", |s| {
            s.pairs.grain_wall.friction = -0.1
        }),
        ("pairs.grain_tether.rolling_friction", "NaN", |s| {
            s.pairs.grain_tether.rolling_friction = f64::NAN
        }),
        ("detectors.radius_m", "0", |s| s.detectors.radius_m = 0.0),
        ("detectors.mass_kg", "-10", |s| s.detectors.mass_kg = -10.0),
        ("detectors.inertia_kg_m2", "0.01", |s| {
            s.detectors.inertia_kg_m2[0][1] = 0.01
        }),
        ("detectors.inertia_kg_m2", "0.05", |s| {
            s.detectors.inertia_kg_m2 = [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.05]]
        }),
        ("detectors.velocity_m_s[0]", "50", |s| {
            s.detectors.velocity_m_s[0] = 50.0
        }),
        ("detectors.a.velocity_m_s[2]", "-12", |s| {
            s.detectors.a.velocity_m_s = Some([0.0, 0.0, -12.0])
        }),
        ("detectors.b.angular_velocity_rad_s[0]", "500", |s| {
            s.detectors.b.angular_velocity_rad_s = Some([500.0, 0.0, 0.0])
        }),
        ("detectors.start_from_rear_wall_m", "0.05", |s| {
            s.detectors.start_from_rear_wall_m = 0.05
        }),
        ("tether.segments", "0", |s| s.tether.segments = 0),
        ("tether.length_m", "-0.5", |s| s.tether.length_m = -0.5),
        ("tether.diameter_m", "0", |s| s.tether.diameter_m = 0.0),
        ("tether.damping_s", "-1", |s| s.tether.damping_s = -1.0),
        ("tether.enabled", "true", |s| s.detectors.enabled = false),
    ];
    for (field, value, edit) in cases {
        let mut s = Scenario::preset(Scale::Reduced);
        edit(&mut s);
        let err = s.validate().expect_err(field);
        let msg = err.to_string();
        println!("{msg}");
        assert_eq!(err.field, field, "wrong field for {field}: {msg}");
        assert!(
            msg.contains("allowed")
                && msg.contains(&format!("`{field}`"))
                && err.value.contains(value),
            "message: {msg} (want the value {value})"
        );
    }
}

/// Time step: a step above the Rayleigh limit, or one that resolves a binary Hertz
/// contact at the scenario's largest speed in fewer than 10 steps, is refused.
#[test]
fn unstable_time_steps_are_refused() {
    let mut s = Scenario::preset(Scale::Full);
    s.detectors.enabled = false;
    s.tether.enabled = false;
    s.time_step.dt_s = Some(1e-3);
    let err = World::new(&s, &[]).expect_err("above Rayleigh").to_string();
    println!("{err}");
    assert!(err.contains("Rayleigh"), "{err}");
    s.time_step.dt_s = Some(4e-4);
    s.time_step.max_speed_m_s = Some(5.0);
    let err = World::new(&s, &[])
        .expect_err("contact under-resolved")
        .to_string();
    println!("{err}");
    assert!(
        err.contains("must span") && err.contains("time_step.dt_s"),
        "{err}"
    );
    s.time_step.dt_s = None;
    s.time_step.max_speed_m_s = Some(0.3);
    let ok = World::new(&s, &[]);
    assert!(ok.is_ok(), "{:?}", ok.err());
}
