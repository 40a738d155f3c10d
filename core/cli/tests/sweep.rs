//! `tetherdem sweep` end to end on a small grid: its table has a row per grid point
//! and comparison with every metric, its plots are drawn, and bad keys or values
//! are refused before anything runs or is written, naming them.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

fn sweep(args: &[&str], out: &std::path::Path) -> (bool, String) {
    let mut a: Vec<OsString> = vec!["sweep".into()];
    a.extend(args.iter().map(OsString::from));
    a.extend(["--out".into(), out.as_os_str().to_owned()]);
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("jobs_bed_cache");
    a.extend(["--cache".into(), cache.into_os_string()]);
    let o = Command::new(env!("CARGO_BIN_EXE_tetherdem"))
        .args(&a)
        .output()
        .expect("runs");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_two_by_two_grid_gives_a_row_per_point_and_plots() {
    let d = tmp("sweep_grid");
    let out = d.join("sweep");
    let (ok, err) = sweep(
        &[
            "--set",
            "tether.diameter_m=0.002,0.004",
            "--set",
            "detectors.start_gap_m=0.005,0.02",
            "--oc",
            "1,2",
            "--duration",
            "0.2",
        ],
        &out,
    );
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("point,tether.diameter_m,detectors.start_gap_m,comparison,seeds,max_dev_x_mm,max_dev_x_mm_sd"),
        "{}",
        lines[0]
    );
    assert_eq!(
        lines.len(),
        5,
        "a header and 4 grid points × 1 comparison: {csv}"
    );
    assert!(lines[1].starts_with("p0,0.002,0.005,1,1,"), "{}", lines[1]);
    assert!(lines[4].starts_with("p3,0.004,0.02,1,1,"), "{}", lines[4]);
    let cols = lines[0].split(',').count();
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), cols, "{l}");
    }
    // No run reaches a wall in 0.2 s, so each metric up to the first wall contact is
    // the metric itself.
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {}", lines[0]))
    };
    let (full, before) = (col("max_dev_x_mm"), col("max_dev_x_before_wall_mm"));
    for l in &lines[1..] {
        let v: Vec<&str> = l.split(',').collect();
        assert_eq!(v[full], v[before], "max ΔX before the walls: {l}");
    }
    // The points differ: a thicker tether drags differently.
    assert_ne!(lines[1].split(',').nth(5), lines[3].split(',').nth(5));
    let md = std::fs::read_to_string(out.join("sweep.md")).expect("sweep.md");
    assert!(md.contains("| p3 | 0.004 | 0.02 | 1 |"), "{md}");
    for key in ["tether_diameter_m", "detectors_start_gap_m"] {
        let svg = std::fs::read_to_string(out.join(format!("sweep_{key}.svg"))).expect("svg");
        assert!(svg.contains("<svg") && svg.contains("<polyline"), "{key}");
    }
    assert!(out.join("points/p3/comparison.json").exists());
}

#[test]
fn bad_keys_and_values_are_refused_before_anything_runs() {
    let d = tmp("sweep_bad");
    for (args, expect) in [
        (
            vec!["--set", "tether.nope=1"],
            "`nope` is not a scenario key",
        ),
        (
            vec!["--set", "tether.diameter_m=0.004,-1"],
            "`tether.diameter_m` = -1; allowed: > 0",
        ),
        (
            vec!["--set", "tether.diameter_m=thick"],
            "--set tether.diameter_m=\"thick\": invalid type",
        ),
        (vec!["--set", "tether.diameter_m"], "allowed: KEY=V1,V2"),
    ] {
        let out = d.join("out");
        let (ok, err) = sweep(&args, &out);
        assert!(!ok, "{args:?} was accepted");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing is written");
    }
}

/// A point whose runs cannot start (a grain modulus so low that the preset's step
/// no longer resolves a grain–detector contact) fails with the reason, and the
/// sweep still writes its table and lists the failure.
#[test]
fn a_point_that_cannot_run_is_reported_not_lost() {
    let d = tmp("sweep_fail");
    let out = d.join("sweep");
    let (ok, err) = sweep(
        &[
            "--set",
            "grains.material.youngs_modulus_pa=2.6e6,2.6e7",
            "--oc",
            "1,2",
            "--duration",
            "0.1",
        ],
        &out,
    );
    assert!(!ok, "the failing point makes the sweep fail");
    assert!(
        err.contains("point p0") && err.contains("must span ≥ 10 steps"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
    assert!(csv.lines().any(|l| l.starts_with("p1,26000000")), "{csv}");
    let md = std::fs::read_to_string(out.join("points/p0/comparison.md")).expect("md");
    assert!(md.contains("OC1 seed 1: failed"), "{md}");
}
