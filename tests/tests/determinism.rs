//! Determinism: the same scenario run twice gives a bit-identical state.

use tetherdem::bed::prepare_bed;
use tetherdem::World;
use tetherdem_tests::small_bed_scenario;

fn run_once() -> u64 {
    let mut s = small_bed_scenario(0.2, 0.06);
    s.bed.deposit_time_s = 0.3;
    s.bed.ramp_time_s = 0.2;
    s.bed.max_settle_time_s = 0.5;
    let bed = prepare_bed(&s, &mut |_| {}).expect("bed");
    let mut w = World::new(&s, &bed.grains).expect("valid");
    for _ in 0..500 {
        w.step().expect("stable");
    }
    w.state_hash()
}

/// The same scenario, bed preparation included, twice: identical state hashes.
#[test]
fn same_scenario_gives_identical_state_hash() {
    let (a, b) = (run_once(), run_once());
    println!("state hashes {a:#018x} {b:#018x}");
    assert_eq!(a, b, "hashes differ: {a:#018x} vs {b:#018x}");
}

/// Golden hash: the reduced OC 2 after a fixed number of steps has the state hash
/// recorded in `tetherdem::golden::REDUCED_OC2_HASH`, which the wasm test of the web
/// crate asserts too (native and browser runs are bit-identical).
#[test]
fn reduced_oc2_matches_the_golden_hash() {
    let h = format!("{:016x}", tetherdem::golden::reduced_oc2_hash());
    println!(
        "reduced OC 2 state hash after {} steps: {h}",
        tetherdem::golden::GOLDEN_STEPS
    );
    assert_eq!(
        h,
        tetherdem::golden::REDUCED_OC2_HASH,
        "state hash changed; if the physics change is intended, set REDUCED_OC2_HASH in core/src/golden.rs to {h}"
    );
}
