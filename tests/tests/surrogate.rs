//! The surrogate lands as its report says: comparison 1 (OC 1 and 2) on its bed of
//! seed 1, with its frozen far field and softer grains, over the first second, gives
//! the figures that `core/docs/surrogate/surrogate_seed1_1s.csv` holds (written by
//! `core/docs/coarse-graining/first_seconds.py` from `tetherdem paper --scale
//! surrogate` shards, the runs of the report's tables). The figures are computed here
//! from the core's runs, independently of the script. The bed (the full preset's
//! groove, depth and 20 mm grains, three times softer) is prepared here: this is the
//! suite's longest test.

use tetherdem::bed::prepare_bed;
use tetherdem::{Scale, Scenario};
use tetherdem_tests::landing_figures::{assert_matches, committed, comparison1};

/// Comparison 1 of the surrogate over the first second: each detector's first-impact
/// restitution, horizontal speed kept, hops and highest point, and the pair's largest
/// |ΔZ| and peak connection force, against the report's values.
#[test]
fn surrogate_lands_as_its_report_says() {
    let s = Scenario::preset(Scale::Surrogate);
    assert!(s.active_zone.enabled, "the surrogate has no active zone");
    let bed = prepare_bed(&s, &mut |_| {}).expect("bed prepares");
    println!(
        "{} grains in the surrogate's bed of seed 1",
        bed.grains.len()
    );
    let got = comparison1(Scale::Surrogate, &bed, 1.0);
    assert_matches(
        &committed("core/docs/surrogate/surrogate_seed1_1s.csv"),
        &got,
    );
}
