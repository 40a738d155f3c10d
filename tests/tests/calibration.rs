//! The calibrated preset lands as its report says: comparison 1 (OC 1 and 2) on bed
//! seed 1, over the first second, gives the figures that
//! `core/docs/coarse-graining/calibrated_seed1_1s.csv` holds (written by
//! `first_seconds.py` from `tetherdem paper --scale calibrated` runs, the source of the
//! report's calibration tables). The figures are computed here from the core's run,
//! its samples and its bed impacts, independently of the script.

use tetherdem::bed::prepare_bed;
use tetherdem::{Scale, Scenario};
use tetherdem_tests::landing_figures::{assert_matches, committed, comparison1};

/// Comparison 1 of the calibrated preset over the first second: each detector's
/// first-impact restitution, horizontal speed kept, hops and highest point, and the
/// pair's largest |ΔZ| and peak connection force, against the report's values.
#[test]
fn calibrated_preset_lands_as_its_report_says() {
    let bed = prepare_bed(&Scenario::preset(Scale::Calibrated), &mut |_| {}).expect("bed prepares");
    let got = comparison1(Scale::Calibrated, &bed, 1.0);
    assert_matches(
        &committed("core/docs/coarse-graining/calibrated_seed1_1s.csv"),
        &got,
    );
}
