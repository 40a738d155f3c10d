//! The command line end to end: `bed`, `run` (with its outputs and its refusal of bad
//! input), `bench`, and a run that blows up keeping its time series.

use std::path::PathBuf;
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tetherdem"))
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

const TINY: &str = r#"
preset = "full"
duration_s = 0.05
[groove]
length_x_m = 0.2
width_z_m = 0.2
[bed]
depth_m = 0.05
deposit_time_s = 0.3
ramp_time_s = 0.2
max_settle_time_s = 0.3
[detectors]
enabled = false
[tether]
enabled = false
"#;

/// `bed` writes a settled bed, `run` steps it and writes its outputs with SI headers,
/// and `bench` prints its one-line throughput.
#[test]
fn bed_run_and_bench_write_their_outputs() {
    let d = tmp("cli_ok");
    let bed = d.join("bed.csv");
    let out = exe()
        .args([
            "bed", "--side", "0.2", "--depth", "0.05", "--seed", "3", "--out",
        ])
        .arg(&bed)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "bed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&bed).expect("bed file");
    assert!(
        text.starts_with("x,y,z,radius,vx,vy,vz,wx,wy,wz"),
        "{}",
        &text[..60]
    );
    let scen = d.join("tiny.toml");
    std::fs::write(&scen, TINY).expect("write");
    let run_dir = d.join("run");
    let out = exe()
        .arg("run")
        .arg(&scen)
        .arg("--grains")
        .arg(&bed)
        .arg("--out")
        .arg(&run_dir)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "run: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ts = std::fs::read_to_string(run_dir.join("timeseries.csv")).expect("timeseries");
    assert!(ts.starts_with("t_s,kinetic_energy_j,contacts"), "{ts}");
    assert!(ts.lines().count() >= 3, "{ts}");
    let gf = std::fs::read_to_string(run_dir.join("grains_final.csv")).expect("grains");
    assert_eq!(
        gf.lines().count(),
        text.lines().count(),
        "grain count changed"
    );
    let out = exe()
        .args([
            "bench",
            "--side",
            "0.2",
            "--steps",
            "20",
            "--gravity",
            "9.81",
            "--dt",
            "5e-5",
            "--bed",
        ])
        .arg(&bed)
        .output()
        .expect("runs");
    let line = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success()
            && line.starts_with("natoms=")
            && line.contains("particle_steps_per_cpu_s="),
        "{line}"
    );
}

/// Bad input: an out-of-range value names the field, the value and the allowed
/// range, exits non-zero, and writes nothing.
#[test]
fn invalid_scenario_is_refused_before_writing() {
    let d = tmp("cli_bad");
    let scen = d.join("bad.toml");
    std::fs::write(&scen, "[grains]\ndiameter_m = -0.02\n").expect("write");
    let out_dir = d.join("never");
    let out = exe()
        .arg("run")
        .arg(&scen)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("grains.diameter_m") && err.contains("-0.02") && err.contains("allowed"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing may be written");
    std::fs::write(&scen, "[grains]\ndiametre_m = 0.02\n").expect("write");
    let out = exe()
        .arg("run")
        .arg(&scen)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("diametre_m"), "{err}");
    let out = exe()
        .args(["run", "--grains", "/nonexistent/bed.csv", "--out"])
        .arg(&out_dir)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("/nonexistent/bed.csv"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing may be written");
}

/// Blow-up: two grains driven into each other far faster than the step resolves stop
/// the run with when and where, a non-zero exit, and the time series so far.
#[test]
fn blow_up_stops_with_a_message_and_keeps_the_time_series() {
    let d = tmp("cli_blowup");
    let bed = d.join("pair.csv");
    std::fs::write(&bed, "x,y,z,radius,vx,vy,vz,wx,wy,wz\n0.5,0.5,0.5,0.01,0,0,0,0,0,0\n0.6,0.5,0.5,0.01,-20,0,0,0,0,0\n").expect("write");
    let scen = d.join("s.toml");
    std::fs::write(&scen, "preset = \"full\"\nduration_s = 0.05\noutput_interval_s = 0.001\n[time_step]\nmax_speed_m_s = 0.1\n[groove]\nwalls = false\n[detectors]\nenabled = false\n[tether]\nenabled = false\n").expect("write");
    let run_dir = d.join("run");
    let out = exe()
        .arg("run")
        .arg(&scen)
        .arg("--grains")
        .arg(&bed)
        .arg("--gravity")
        .arg("0")
        .arg("--out")
        .arg(&run_dir)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert!(!out.status.success(), "must fail");
    assert!(
        err.contains("unstable at t =") && err.contains("overlap"),
        "{err}"
    );
    let ts = std::fs::read_to_string(run_dir.join("timeseries.csv")).expect("kept");
    let rows = ts.lines().count() - 1;
    assert!(
        rows >= 3,
        "time series up to the last good step: {rows} rows"
    );
    assert!(run_dir.join("grains_last_good.csv").exists());
}

/// The reduced comparison end to end (0.5 s instead of 20 s): every output exists,
/// the CSVs carry their SI headers, the JSON has every metric of every comparison,
/// and the ParaView frames are written.
#[test]
fn paper_writes_every_output() {
    let d = tmp("cli_paper");
    let out = d.join("paper");
    let res = exe()
        .args([
            "paper",
            "--scale",
            "reduced",
            "--duration",
            "0.5",
            "--vtk-every",
            "0.25",
            "--out",
        ])
        .arg(&out)
        .arg("--cache")
        .arg(d.join("cache"))
        .output()
        .expect("runs");
    assert!(
        res.status.success(),
        "paper: {}",
        String::from_utf8_lossy(&res.stderr)
    );
    for oc in 1..=6 {
        let text = std::fs::read_to_string(out.join(format!("oc{oc}.csv"))).expect("oc csv");
        assert!(
            text.starts_with("t_s,a_x_m,a_y_m,a_z_m,b_x_m,b_y_m,b_z_m,force_a_n,force_b_n"),
            "oc{oc}: {}",
            &text[..80]
        );
        assert!(
            text.lines().count() >= 10,
            "oc{oc}: {} rows",
            text.lines().count()
        );
    }
    let json = std::fs::read_to_string(out.join("comparison.json")).expect("json");
    let v: serde_json::Value = serde_json::from_str(&json).expect("valid json");
    assert_eq!(v["scale"], "reduced");
    assert_eq!(v["seeds"], 1);
    let comps = v["comparisons"].as_array().expect("array");
    assert_eq!(comps.len(), 3);
    for (k, c) in comps.iter().enumerate() {
        assert_eq!(c["id"], k as u64 + 1);
        for key in ["max_dev_mm", "final_dx_pct", "z_spread_ratio"] {
            assert!(c[key].is_object(), "{key} missing in {c}");
        }
        assert!(
            c["peak_connection_force_n"].as_f64().expect("force") > 0.0,
            "{c}"
        );
        assert!(c["max_dev_mm"]["z"].is_number(), "{c}");
    }
    assert!(std::fs::read_to_string(out.join("comparison.md"))
        .expect("md")
        .contains("| 1 | OC1 vs OC2 |"));
    for id in 1..=3 {
        for kind in ["top_view", "displacement", "difference", "connection_force"] {
            let p = out.join("plots").join(format!("comparison{id}_{kind}.svg"));
            let svg = std::fs::read_to_string(&p).expect("svg");
            assert!(
                svg.contains("<svg") && svg.contains("<polyline"),
                "{}",
                p.display()
            );
        }
    }
    assert!(out.join("vtk").join("oc2_tether_00001.vtk").exists());
    assert!(out.join("vtk").join("oc1_grains_00000.vtk").exists());
    // The second run reuses the cached bed.
    let cached = std::fs::read_dir(d.join("cache")).expect("cache").count();
    assert_eq!(cached, 1, "one bed for one seed");
}

/// Bad conditions: an unknown operating condition or seed count is refused with the
/// allowed range.
#[test]
fn paper_refuses_bad_conditions() {
    let d = tmp("cli_paper_bad");
    for (args, expect) in [
        (vec!["--oc", "7"], "1 to 6"),
        (vec!["--oc", "2-1"], "1 to 6"),
        (vec!["--seeds", "0"], "1 to 100"),
        (vec!["--vtk-every=-1"], "> 0"),
    ] {
        let res = exe()
            .arg("paper")
            .args(&args)
            .arg("--out")
            .arg(d.join("x"))
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&res.stderr);
        assert!(
            !res.status.success() && err.contains(expect),
            "{args:?}: {err}"
        );
    }
    assert!(!d.join("x").exists(), "nothing may be written");
}
