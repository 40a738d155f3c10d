//! The binding layer under Node (wasm-bindgen-test): construct, set parameters, step,
//! read state, refuse bad settings, and the golden hash that the native test asserts.

use tetherdem::golden::REDUCED_OC2_HASH;
use tetherdem_web::{golden_hash, page_contract, Demo, DemoParams, DETECTOR_LAYOUT, FRAME_STRIDE};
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

/// Single-run settings.
fn params(vx: f64, vy: f64, tethered: bool) -> JsValue {
    settings(vx, vy, tethered, false)
}

fn settings(vx: f64, vy: f64, tethered: bool, compare: bool) -> JsValue {
    serde_wasm_bindgen::to_value(&DemoParams {
        vx_mm_s: vx,
        vy_mm_s: vy,
        tethered,
        compare,
    })
    .expect("serialises")
}

/// Construct, step, read the grain buffer, the detectors, the tether and the samples.
#[wasm_bindgen_test]
fn construct_step_and_read_state() {
    let mut d = Demo::new(&bed(), "", params(300.0, -100.0, true)).expect("constructs");
    assert_eq!(d.grain_count(), 320);
    let steps = d.advance(0.2, 10_000).expect("steps");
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
    assert_eq!(c.sample_fields.len(), 9);
    assert!(det[0] > 0.3, "detector a moved forward: x = {}", det[0]);
    assert_eq!(d.tether().len(), 11 * 3, "tether buffer");
    assert!(d.sample_count() >= 4, "{} samples", d.sample_count());
    assert_eq!(d.samples_since(0).len(), d.sample_count() * 9);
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
    d.advance(0.1, 10_000).expect("steps");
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
            compare: false,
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
    d.advance(0.1, 10_000).expect("steps");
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

/// Compare mode (the default): the tethered run and its untethered twin advance in
/// lockstep on the same bed, each bit-identical to the same run alone, and the
/// study's metrics of the pair come out.
#[wasm_bindgen_test]
fn compare_mode_runs_both_in_lockstep() {
    let mut pair = Demo::new(&bed(), "", JsValue::UNDEFINED).expect("constructs");
    assert!(pair.compare(), "compare mode is the default");
    let mut tethered = Demo::new(&bed(), "", params(300.0, -100.0, true)).expect("constructs");
    let mut untethered = Demo::new(&bed(), "", params(300.0, -100.0, false)).expect("constructs");
    let n = pair.advance(0.3, 10_000).expect("steps");
    assert_eq!(tethered.advance(0.3, 10_000).expect("steps"), n);
    assert_eq!(untethered.advance(0.3, 10_000).expect("steps"), n);
    assert_eq!(pair.state_hash(), tethered.state_hash(), "the tethered run");
    assert_eq!(
        pair.twin_state_hash(),
        untethered.state_hash(),
        "the untethered twin"
    );
    assert_eq!(pair.twin_detectors(), untethered.detectors());
    assert_eq!(pair.twin_samples_since(0), untethered.samples_since(0));
    let m: tetherdem::metrics::Metrics =
        serde_wasm_bindgen::from_value(pair.metrics().expect("metrics")).expect("deserialises");
    assert!(
        m.max_dev_mm.x.is_finite() && m.peak_connection_force_n > 0.0,
        "{m:?}"
    );
    assert!(
        tethered.metrics().expect("null").is_null(),
        "no metrics alone"
    );
}
