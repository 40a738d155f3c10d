//! The binding layer under Node (wasm-bindgen-test): construct, set parameters, step,
//! read state, refuse bad settings, and the golden hash that the native test asserts.

use tetherdem::comparison::PairComparison;
use tetherdem::golden::REDUCED_OC2_HASH;
use tetherdem::marks::{marks, Mark};
use tetherdem::metrics::Metrics;
use tetherdem::run::Run;
use tetherdem::GrainRecord;
use tetherdem_web::{
    compare_metrics, golden_hash, page_contract, Demo, DemoParams, DETECTOR_LAYOUT, FRAME_STRIDE,
    PAGE_FIELDS,
};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::wasm_bindgen_test;

/// A small loose bed under the detectors' start, as bed CSV text.
fn bed() -> String {
    let mut v = String::from("x,y,z,radius,vx,vy,vz,wx,wy,wz\n");
    for i in 0..20 {
        for k in 0..16 {
            let (x, z) = (0.1 + 0.06 * i as f64, 0.1 + 0.06 * k as f64);
            v.push_str(&format!("{x},0.025,{z},0.025,0,0,0,0,0,0\n"));
        }
    }
    v
}

/// The settings of one run (sleeping on, as by default).
fn params(vx: f64, vy: f64, tethered: bool) -> JsValue {
    serde_wasm_bindgen::to_value(&DemoParams {
        vx_mm_s: vx,
        vy_mm_s: vy,
        tethered,
        sleep: true,
    })
    .expect("serialises")
}

/// Steps of `seconds` of the demo's run.
fn steps_of(d: &Demo, seconds: f64) -> u32 {
    (seconds / d.dt_s()).ceil() as u32
}

/// Construct, step, read the grain buffer, the detectors, the tether and the samples.
#[wasm_bindgen_test]
fn construct_step_and_read_state() {
    let mut d = Demo::new(&bed(), "", params(300.0, -100.0, true)).expect("constructs");
    assert_eq!(d.grain_count(), 320);
    let steps = d.advance(steps_of(&d, 0.2)).expect("steps");
    assert!(
        steps > 0 && d.time_s() >= 0.2,
        "{steps} steps, t = {}",
        d.time_s()
    );
    let len = d.update_frame();
    assert_eq!(len, 320 * FRAME_STRIDE);
    assert!(!d.frame_ptr().is_null());
    let det = d.detectors();
    assert_eq!(det.len(), DETECTOR_LAYOUT.len);
    let c = page_contract();
    assert_eq!(
        det[DETECTOR_LAYOUT.radius], 0.1,
        "detector a's radius where the layout says"
    );
    assert_eq!(
        d.tether().len(),
        3 * (c.tether_rods + 1),
        "tether nodes as the contract says"
    );
    assert_eq!(c.sample_fields.len(), PAGE_FIELDS.len());
    // The page's fields are the core's, by name (none missing), with their units.
    assert_eq!(c.sample_fields, PAGE_FIELDS.map(String::from).to_vec());
    for (name, unit) in c.sample_fields.iter().zip(&c.sample_units) {
        let f = tetherdem::run::sample_field(name).expect("a field of the core's samples");
        assert_eq!(f.unit, unit, "{name}");
    }
    assert!(det[0] > 0.3, "detector a moved forward: x = {}", det[0]);
    assert_eq!(d.tether().len(), 11 * 3, "tether buffer");
    assert!(d.sample_count() >= 4, "{} samples", d.sample_count());
    assert_eq!(
        d.samples_since(0).len(),
        d.sample_count() * PAGE_FIELDS.len()
    );
    let csv = d.csv();
    assert!(
        csv.starts_with("t_s,a_x_m,a_y_m,a_z_m,b_x_m,b_y_m,b_z_m,force_a_n,force_b_n"),
        "{}",
        &csv[..csv.len().min(120)]
    );
}

/// Setting parameters restarts from the same bed; untethered runs have no tether;
/// invalid settings are refused with a readable message and the run goes on.
#[wasm_bindgen_test]
fn set_params_restarts_and_refuses_bad_values() {
    let mut d = Demo::new(&bed(), "", params(300.0, -100.0, true)).expect("constructs");
    d.advance(steps_of(&d, 0.1)).expect("steps");
    d.set_params(params(150.0, -50.0, false)).expect("valid");
    assert_eq!(d.time_s(), 0.0, "t = {} after set_params", d.time_s());
    assert!(d.tether().is_empty(), "tether of an untethered run");
    let p: DemoParams =
        serde_wasm_bindgen::from_value(d.params().expect("params")).expect("deserialises");
    assert_eq!(
        p,
        DemoParams {
            vx_mm_s: 150.0,
            vy_mm_s: -50.0,
            tethered: false,
            sleep: true,
        }
    );
    let err = d
        .set_params(params(999.0, -100.0, true))
        .expect_err("out of range");
    let msg = err.as_string().unwrap_or_default();
    assert!(msg.contains("vx_mm_s") && msg.contains("0 to 400"), "{msg}");
    // A bed without its header, or contacts with a wrong one, are refused, naming
    // the file and the line.
    let e = Demo::new("1,2,3,0.1\n", "", JsValue::UNDEFINED)
        .err()
        .expect("no header");
    assert!(
        e.as_string()
            .unwrap_or_default()
            .contains("bed.csv, line 1"),
        "{e:?}"
    );
    let e = Demo::new(&bed(), "a,b\n", JsValue::UNDEFINED)
        .err()
        .expect("bad contacts");
    assert!(
        e.as_string()
            .unwrap_or_default()
            .contains("bed.contacts.csv"),
        "{e:?}"
    );
    // The refused setting left the run as it was (t = 0 after the restart above).
    let h0 = d.state_hash();
    d.advance(steps_of(&d, 0.1)).expect("steps");
    let moved = d.state_hash();
    assert_ne!(moved, h0, "stepping changes the state");
    d.reset().expect("resets");
    assert_eq!(d.time_s(), 0.0, "t = {} after reset", d.time_s());
    assert_eq!(
        d.state_hash(),
        h0,
        "a reset returns to the same initial state: {} vs {h0}",
        d.state_hash()
    );
}

/// Bit-identical to native: the golden hash of the reduced OC 2 equals the one the
/// native test asserts.
#[wasm_bindgen_test]
fn golden_hash_matches_native() {
    assert_eq!(golden_hash(), REDUCED_OC2_HASH);
}

/// Compare mode's metrics: the page's two runs (two demos stepped alike) compared by
/// `compare_metrics` from their sample buffers give the same [`Metrics`] as
/// `tetherdem paper`'s comparison of the same two core runs, and each demo's state
/// is the core run's.
#[wasm_bindgen_test]
fn compare_metrics_of_two_demos_equal_the_core_comparison() {
    let mut tethered = Demo::new(&bed(), "", params(300.0, -100.0, true)).expect("constructs");
    let mut untethered = Demo::new(&bed(), "", params(300.0, -100.0, false)).expect("constructs");
    let n = steps_of(&tethered, 0.3);
    assert_eq!(tethered.advance(n).expect("steps"), n);
    assert_eq!(untethered.advance(n).expect("steps"), n);
    assert_eq!(tethered.time_s(), untethered.time_s(), "in lockstep");
    let c: PairComparison = serde_wasm_bindgen::from_value(
        compare_metrics(
            &untethered.samples_since(0),
            &tethered.samples_since(0),
            None,
        )
        .expect("metrics"),
    )
    .expect("deserialises");
    let m = c.whole;
    // The same two runs in the core, as `tetherdem paper` makes them.
    let grains: Vec<GrainRecord> = tetherdem::bed_csv::parse_bed(&bed()).expect("bed").0;
    let core_run = |tethered: bool| {
        let p = DemoParams {
            vx_mm_s: 300.0,
            vy_mm_s: -100.0,
            tethered,
            sleep: true,
        };
        let mut r = Run::with_contacts(&p.scenario(), &grains, &[]).expect("run");
        for _ in 0..n {
            r.step().expect("steps");
        }
        r
    };
    let (rt, ru) = (core_run(true), core_run(false));
    assert_eq!(
        format!("{:016x}", rt.world.state_hash()),
        tethered.state_hash()
    );
    assert_eq!(
        format!("{:016x}", ru.world.state_hash()),
        untethered.state_hash()
    );
    let want = Metrics::compare(&ru.samples, &rt.samples).expect("two samples");
    // Debug text, so that a NaN ratio (no displacement) compares equal to itself.
    assert_eq!(
        format!("{m:?}"),
        format!("{want:?}"),
        "compare_metrics against the core's"
    );
    assert!(
        m.max_dev_mm.x.is_finite() && m.peak_connection_force_n > 0.0,
        "{m:?}"
    );
    // A buffer that is not whole samples is refused with a message.
    // Up to a wall contact at 0.1 s, the core's comparison of the samples up to it.
    let cut = |s: &[tetherdem::run::Sample]| -> Vec<tetherdem::run::Sample> {
        s.iter().filter(|p| p.t_s <= 0.1).copied().collect()
    };
    let c: PairComparison = serde_wasm_bindgen::from_value(
        compare_metrics(
            &untethered.samples_since(0),
            &tethered.samples_since(0),
            Some(0.1),
        )
        .expect("metrics"),
    )
    .expect("deserialises");
    let want_before = Metrics::compare(&cut(&ru.samples), &cut(&rt.samples)).expect("two samples");
    assert_eq!(
        format!("{:?}", c.before_wall),
        format!("{:?}", Some(want_before)),
        "metrics before the wall"
    );
    assert_eq!(c.first_wall_s, Some(0.1));
    // The marks the page draws are the core's, of the same run.
    let got: Vec<Mark> =
        serde_wasm_bindgen::from_value(tethered.marks().expect("marks")).expect("deserialises");
    assert_eq!(
        got,
        marks(&rt.events, &rt.samples),
        "marks against the core's"
    );
    let e = compare_metrics(&[1.0, 2.0], &[], None).expect_err("not whole samples");
    assert!(
        e.as_string()
            .unwrap_or_default()
            .contains("values per sample"),
        "{e:?}"
    );
}
