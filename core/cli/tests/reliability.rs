//! Reliability, third pass: one test per class of fault. Each injects the fault
//! (a flipped bit, a file cut short, a name that climbs out of its folder, a bed too
//! large, a signal during bed preparation, a second writer, a resume with other
//! options, a file-size limit, a senseless option) and checks the refusal, that its
//! message names the file or the field, and that nothing else changed on disk.

mod support;

use std::ffi::OsString;
use std::path::Path;
use support::{
    args, checkpoint_steps, compare, manifest, read, run, shard, signal, snapshot, spawn, tmp,
    wait_for,
};

/// A shard of `duration` s run to its end in `dir`.
fn done_shard(dir: &Path, duration: &str) {
    let (code, _, err) = run(&shard(dir, duration));
    assert_eq!(code, 0, "{err}");
}

/// A shard of 5 s killed (SIGKILL) once it has written a checkpoint.
fn killed_shard(dir: &Path) {
    let mut c = spawn(&shard(dir, "5.0"), &[]);
    wait_for("a checkpoint", || checkpoint_steps(dir) > 0);
    signal(&c, libc::SIGKILL);
    let _ = c.wait();
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir").flatten() {
        if e.path().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).expect("copy");
        }
    }
}

/// Temporary files left anywhere under `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    snapshot(dir)
        .keys()
        .map(|p| p.display().to_string())
        .filter(|p| p.contains(".tmp"))
        .collect()
}

/// Class 1: a checkpoint with one flipped bit is not resumed; a time series cut in
/// half, or holding a NaN, is not merged; a study folder missing one of its shards
/// names the missing run.
#[test]
fn corrupt_checkpoints_and_time_series_are_refused_naming_the_file() {
    let d = tmp("rel_integrity");
    // A flipped bit in the state of a checkpoint.
    let k = d.join("killed");
    killed_shard(&k);
    let cp = k.join("checkpoint.bin");
    let mut bytes = std::fs::read(&cp).expect("checkpoint");
    let at = bytes.len() - 1000;
    bytes[at] ^= 0x10;
    std::fs::write(&cp, &bytes).expect("flip");
    let before = snapshot(&k);
    let (code, _, err) = run(&args(&["paper"], &[("--resume", &k)]));
    println!("flipped bit: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("checkpoint.bin") && err.contains("hash"),
        "{err}"
    );
    assert_eq!(before, snapshot(&k), "a refused resume changes nothing");

    // A done shard whose time series is cut in half.
    let done = d.join("done");
    done_shard(&done, "0.3");
    let cut = d.join("cut");
    copy_dir(&done, &cut);
    let csv = read(&cut.join("oc2.csv"));
    std::fs::write(cut.join("oc2.csv"), &csv[..csv.len() / 2]).expect("cut");
    let out = d.join("merged_cut");
    let (code, err) = compare(&cut, &out);
    println!("cut in half: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("oc2.csv") && err.contains("cut short or changed"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");

    // A shard of a build before hashes (its manifest lists no files) with a NaN.
    let nan = d.join("nan");
    copy_dir(&done, &nan);
    let mut m = manifest(&nan).expect("manifest");
    m.as_object_mut().expect("object").remove("files");
    std::fs::write(nan.join("manifest.json"), m.to_string()).expect("manifest");
    let csv = read(&nan.join("oc2.csv"));
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
    cells[2] = "NaN".into();
    lines[3] = cells.join(",");
    std::fs::write(nan.join("oc2.csv"), lines.join("\n") + "\n").expect("nan");
    let out = d.join("merged_nan");
    let (code, err) = compare(&nan, &out);
    println!("NaN: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("oc2.csv") && err.contains("line 4") && err.contains("not a finite number"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");

    // A study folder with one of its two shards deleted.
    let study = d.join("study");
    let (code, _, err) = run(&args(
        &["paper", "--oc", "1,2", "--duration", "0.2", "--jobs", "2"],
        &[("--out", &study)],
    ));
    assert_eq!(code, 0, "{err}");
    std::fs::remove_dir_all(study.join("runs").join("oc2-seed1")).expect("delete");
    let (code, err) = compare(&study, &d.join("merged_study"));
    println!("deleted shard: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(err.contains("OC2 seed 1: missing"), "{err}");
}

/// Class 2: a scenario name cannot climb out of the folders the user named, and a
/// symbolic link under an output's name is replaced, not written through.
#[test]
fn names_and_links_cannot_write_outside_the_named_folders() {
    let d = tmp("rel_paths");
    let scen = d.join("climb.toml");
    std::fs::write(&scen, "name = \"../../../x\"\n").expect("write");
    let out = d.join("out");
    let mut a: Vec<OsString> = vec!["run".into(), scen.into_os_string()];
    a.extend(["--out".into(), out.clone().into_os_string()]);
    let (code, _, err) = run(&a);
    println!("climbing name: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("`name`") && err.contains("../../../x"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    assert!(!d.join("../../../x").exists() && !d.join("../../x").exists());

    // Every output of a run is a link to a file outside the output folder.
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "keep me\n").expect("victim");
    let linked = d.join("linked");
    std::fs::create_dir_all(&linked).expect("mkdir");
    let names = [
        "timeseries.csv",
        "detectors.csv",
        "events.csv",
        "grains_final.csv",
    ];
    for n in names {
        std::os::unix::fs::symlink(&victim, linked.join(n)).expect("symlink");
    }
    let (code, _, err) = run(&[
        "run".into(),
        "--duration".into(),
        "0.05".into(),
        "--out".into(),
        linked.clone().into_os_string(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&victim), "keep me\n", "nothing written through a link");
    for n in names {
        let meta = std::fs::symlink_metadata(linked.join(n)).expect("output");
        assert!(meta.file_type().is_file(), "{n} replaced by a file");
    }
    println!("links replaced: {names:?}; the file they pointed at unchanged");
}

/// Class 3: a bed far too large for the machine is refused before anything is
/// allocated (rc 1, not an abort), naming the fields that set its size; the limit
/// has an override.
#[test]
fn a_bed_too_large_is_refused_up_front_naming_its_fields() {
    let d = tmp("rel_resources");
    let scen = d.join("huge.toml");
    std::fs::write(
        &scen,
        "[groove]\nlength_x_m = 100\nwidth_z_m = 100\n[grains]\ndiameter_m = 0.005\n",
    )
    .expect("write");
    let out = d.join("out");
    let (code, _, err) = run(&[
        "run".into(),
        scen.clone().into_os_string(),
        "--out".into(),
        out.clone().into_os_string(),
    ]);
    println!("100 m groove of 5 mm grains: rc {code}: {err}");
    assert_eq!(code, 1, "refused, not aborted: {err}");
    for field in [
        "groove.length_x_m",
        "groove.width_z_m",
        "bed.depth_m",
        "grains.diameter_m",
        "TETHERDEM_MAX_GRAINS",
    ] {
        assert!(err.contains(field), "names {field}: {err}");
    }
    assert!(!out.exists(), "nothing written");
    // The same through `paper`'s --set, and the override lowering the limit.
    let (code, _, err) = run(&args(
        &[
            "paper",
            "--oc",
            "1",
            "--set",
            "groove.length_x_m=100",
            "--set",
            "groove.width_z_m=100",
        ],
        &[("--out", &out)],
    ));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("bed too large"), "{err}");
    let out_env = bin_with_env(
        &["run", "--duration", "0.01", "--out"],
        &out,
        &[("TETHERDEM_MAX_GRAINS", "100")],
    );
    println!("TETHERDEM_MAX_GRAINS=100 on the reduced bed: {out_env}");
    assert!(
        out_env.contains("above the limit of 1.000e2 grains"),
        "{out_env}"
    );
    assert!(!out.exists(), "nothing written");
}

/// Runs `tetherdem words… out` with `env`; its stderr.
fn bin_with_env(words: &[&str], out: &Path, env: &[(&str, &str)]) -> String {
    let mut c = support::bin();
    c.args(words).arg(out);
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().expect("runs");
    assert!(!o.status.success());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Class 4: SIGTERM stops bed preparation (of `bed` and of a shard, at full scale,
/// where it takes minutes) and a `run`, each with 143; the shard's manifest says it
/// was interrupted; `run` leaves its rows so far under the final name, whole, and no
/// temporary file.
#[test]
fn sigterm_stops_every_phase_with_143() {
    let d = tmp("rel_signals");
    // `bed` at full scale (the default scenario), stopped during its deposition.
    let bed = d.join("full.csv");
    let c = spawn(
        &[OsString::from("bed"), "--out".into(), bed.clone().into()],
        &[],
    );
    wait_for("the bed's lock", || d.join("full.csv.lock").exists());
    std::thread::sleep(std::time::Duration::from_millis(300));
    signal(&c, libc::SIGTERM);
    let out = c.wait_with_output().expect("waits");
    let err = String::from_utf8_lossy(&out.stderr);
    println!("bed: {:?}: {err}", out.status.code());
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(
        !bed.exists() && temporaries(&d).is_empty(),
        "nothing written"
    );

    // A full-scale shard on a fresh cache, stopped while its bed is prepared.
    let fresh = d.join("cache");
    let dir = d.join("shard");
    let mut a: Vec<OsString> = ["paper", "--scale", "full", "--oc", "1", "--seed", "1"]
        .iter()
        .map(OsString::from)
        .collect();
    a.extend([
        "--cache".into(),
        fresh.clone().into(),
        "--out".into(),
        dir.clone().into(),
    ]);
    let c = spawn(&a, &[]);
    wait_for("the shard's manifest", || manifest(&dir).is_some());
    std::thread::sleep(std::time::Duration::from_millis(300));
    signal(&c, libc::SIGTERM);
    let out = c.wait_with_output().expect("waits");
    let err = String::from_utf8_lossy(&out.stderr);
    println!("shard preparing its bed: {:?}: {err}", out.status.code());
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert_eq!(manifest(&dir).expect("manifest")["status"], "interrupted");
    assert!(err.contains("--resume"), "says how to go on: {err}");
    let beds: Vec<_> = snapshot(&fresh)
        .into_keys()
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    assert!(beds.is_empty(), "no partial bed cached: {beds:?}");

    // `run`, stopped part way: its rows so far, whole, under the final name.
    let r = d.join("run");
    let c = spawn(
        &[
            OsString::from("run"),
            "--duration".into(),
            "20".into(),
            "--out".into(),
            r.clone().into(),
        ],
        &[],
    );
    wait_for("rows", || {
        std::fs::metadata(r.join("timeseries.csv.tmp")).is_ok_and(|m| m.len() > 200)
    });
    signal(&c, libc::SIGTERM);
    let out = c.wait_with_output().expect("waits");
    let err = String::from_utf8_lossy(&out.stderr);
    println!("run: {:?}: {err}", out.status.code());
    assert_eq!(out.status.code(), Some(143), "{err}");
    let ts = read(&r.join("timeseries.csv"));
    assert!(ts.lines().count() > 2 && ts.ends_with('\n'), "{ts}");
    assert!(ts.lines().all(|l| l.split(',').count() == 5), "whole rows");
    assert!(temporaries(&r).is_empty(), "{:?}", temporaries(&r));
}

/// Class 5: a second job writing into an output another job is writing is refused
/// at once, naming the first job's PID, for `run`, `bed`, `sweep` and `compare`.
#[test]
fn a_second_writer_is_refused_for_every_command() {
    let d = tmp("rel_locks");
    let o = d.join("run");
    let long_run = |out: &Path| -> Vec<OsString> {
        vec![
            "run".into(),
            "--duration".into(),
            "20".into(),
            "--out".into(),
            out.as_os_str().to_owned(),
        ]
    };
    let study = d.join("study");
    let sweep = d.join("sweep");
    let sweep_args = args(
        &[
            "sweep",
            "--set",
            "tether.diameter_m=0.002,0.004",
            "--oc",
            "1,2",
            "--duration",
            "20",
        ],
        &[("--out", &sweep)],
    );
    let bed = d.join("full.csv");
    let firsts = [
        (
            "run",
            spawn(&long_run(&o), &[]),
            o.join("job.lock"),
            long_run(&o),
        ),
        (
            "bed",
            spawn(&["bed".into(), "--out".into(), bed.clone().into()], &[]),
            d.join("full.csv.lock"),
            vec!["bed".into(), "--out".into(), bed.clone().into()],
        ),
        (
            "sweep",
            spawn(&sweep_args, &[]),
            sweep.join("job.lock"),
            sweep_args.clone(),
        ),
        (
            "compare",
            spawn(
                &args(
                    &["paper", "--oc", "1,2", "--duration", "20"],
                    &[("--out", &study)],
                ),
                &[],
            ),
            study.join("job.lock"),
            vec![
                "compare".into(),
                study.join("runs").into_os_string(),
                "--out".into(),
                study.clone().into_os_string(),
            ],
        ),
    ];
    for (name, mut first, lock, second) in firsts {
        wait_for(&format!("{name}'s lock"), || {
            std::fs::read_to_string(&lock).is_ok_and(|p| p.trim() == first.id().to_string())
        });
        if name == "compare" {
            wait_for("a shard", || {
                study.join("runs/oc1-seed1/manifest.json").exists()
            });
        }
        let (code, _, err) = run(&second);
        println!("second {name}: rc {code}: {err}");
        assert_ne!(code, 0, "{name}");
        assert!(
            err.contains(&format!("another job (PID {})", first.id())),
            "{name}: {err}"
        );
        let _ = first.kill();
        let _ = first.wait();
    }
}

/// Class 6: a resume that asks for other options than its manifests record is
/// refused before anything is written, naming the option and both values; one that
/// agrees goes on. A sweep resumed with other grid values leaves its tables as they
/// were.
#[test]
fn a_resume_with_other_options_writes_nothing() {
    let d = tmp("rel_resume");
    let k = d.join("killed");
    killed_shard(&k);
    let before = snapshot(&k);
    let (code, _, err) = run(&args(&["paper", "--duration", "3"], &[("--resume", &k)]));
    println!("resume --duration 3: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("--duration 3 s (it was 5 s)"),
        "names the option and both values: {err}"
    );
    assert_eq!(before, snapshot(&k), "nothing written");
    let (code, _, err) = run(&args(
        &["paper", "--duration", "5", "--jobs", "1"],
        &[("--resume", &k)],
    ));
    assert_eq!(code, 0, "an agreeing option is fine: {err}");

    let sw = d.join("sweep");
    let sweep = |values: &str| {
        args(
            &[
                "sweep",
                "--set",
                values,
                "--oc",
                "1,2",
                "--duration",
                "0.2",
                "--jobs",
                "2",
            ],
            &[("--out", &sw)],
        )
    };
    let (code, _, err) = run(&sweep("tether.diameter_m=0.002,0.004"));
    assert_eq!(code, 0, "{err}");
    let before = snapshot(&sw);
    let mut again = sweep("tether.diameter_m=0.002,0.008");
    again.push("--resume".into());
    let (code, _, err) = run(&again);
    println!("sweep --resume with another value: rc {code}: {err}");
    assert_ne!(code, 0);
    assert!(err.contains("point p1") && err.contains("--set"), "{err}");
    assert_eq!(before, snapshot(&sw), "sweep.csv and every point unchanged");
}

/// Class 7: a checkpoint that cannot be written (a file-size limit) names the file
/// and the cause, marks the shard failed and leaves no temporary file; options that
/// make no sense are refused naming the option and its allowed values.
#[test]
fn write_failures_and_senseless_options_name_their_cause() {
    let d = tmp("rel_errors");
    // The bed first (cached), so that the limit meets the checkpoint.
    done_shard(&d.join("primer"), "0.01");
    let dir = d.join("limited");
    let mut c = std::process::Command::new("bash");
    c.arg("-c")
        .arg("trap '' XFSZ; ulimit -f 64; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_tetherdem"))
        .args(shard(&dir, "1.0"));
    let out = c.output().expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    println!(
        "checkpoint under a 64 KiB file-size limit: {:?}: {err}",
        out.status.code()
    );
    assert_ne!(out.status.code(), Some(0));
    assert!(
        err.contains("checkpoint.bin") && err.contains("file-size limit"),
        "{err}"
    );
    let m = manifest(&dir).expect("manifest");
    assert_eq!(m["status"], "failed", "{m}");
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));

    let bed = d.join("bed.csv");
    let scen = d.join("reduced.toml");
    std::fs::write(&scen, "preset = \"reduced\"\n").expect("write");
    let (code, _, err) = run(&[
        "bed".into(),
        scen.into_os_string(),
        "--out".into(),
        bed.clone().into_os_string(),
    ]);
    assert_eq!(code, 0, "{err}");
    let out = d.join("never");
    let o = out.to_str().expect("utf-8");
    let b = bed.to_str().expect("utf-8");
    let cases: [(&[&str], &str); 5] = [
        (&["paper", "--jobs", "0", "--out", o], "invalid --jobs 0"),
        (
            &["run", "--gravity", "-5", "--out", o],
            "invalid --gravity -5",
        ),
        (
            &[
                "run",
                "--set",
                "duration_s=1",
                "--set",
                "duration_s=2",
                "--out",
                o,
            ],
            "`duration_s` is already set",
        ),
        (
            &[
                "sweep",
                "--set",
                "tether.diameter_m=0.002",
                "--set",
                "tether.diameter_m=0.004",
                "--out",
                o,
            ],
            "swept twice",
        ),
        (
            &["bench", "--bed", b, "--side", "0.1"],
            "the box of --side 0.1 m",
        ),
    ];
    for (words, want) in cases {
        let a: Vec<OsString> = words.iter().map(OsString::from).collect();
        let (code, _, err) = run(&a);
        println!("{}: rc {code}: {err}", words.join(" "));
        assert_ne!(code, 0, "{words:?}");
        assert!(err.contains(want), "{words:?}: {err}");
    }
    assert!(!out.exists(), "nothing written");
}
