//! Runs as jobs: shards merge into the same outputs as one `paper` run, runs killed
//! at any moment (SIGKILL, also during a checkpoint write) resume to byte-identical
//! outputs and final state, SIGTERM and SIGINT stop with a checkpoint and exit 143 or
//! 130, checkpoints resume across builds of one physics revision only, and jobs share a
//! bed cache safely.

mod support;

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use support::{args, checkpoint_steps, compare, manifest, read, run, signal, spawn, tmp, wait_for};

/// A shard of the reduced OC 2 over `DURATION` s with a checkpoint every 0.1 s.
const DURATION: &str = "1.0";

fn shard_args(dir: &Path) -> Vec<OsString> {
    support::shard(dir, DURATION)
}

/// The uninterrupted reference shard: its time series, final state hash and peak
/// overlap (the manifest's JSON of it).
type Reference = (String, String, String);

/// Runs the reference shard. Its peak overlap is that of a resting reduced bed
/// under a landing detector: above nothing and below the overlap limit (10 %), at a
/// step within the run.
fn reference(name: &str) -> Reference {
    let dir = tmp(name);
    let (code, _, err) = run(&shard_args(&dir));
    assert_eq!(code, 0, "reference shard: {err}");
    let m = manifest(&dir).expect("manifest");
    assert_eq!(m["status"], "done", "{m}");
    assert!(
        !dir.join("checkpoint.bin").exists(),
        "a done shard keeps no checkpoint"
    );
    let peak = &m["peak_overlap"];
    let (ratio, at) = (peak["ratio"].as_f64(), peak["time_s"].as_f64());
    println!("reference peak overlap: {ratio:?} of a radius at t = {at:?} s");
    let duration: f64 = DURATION.parse().expect("duration");
    assert!(
        ratio.is_some_and(|r| r > 0.0 && r < 0.1),
        "peak overlap {peak}"
    );
    assert!(
        at.is_some_and(|t| t > 0.0 && t <= duration),
        "peak overlap {peak}"
    );
    (
        read(&dir.join("oc2.csv")),
        m["state_hash"].as_str().expect("hash").to_string(),
        peak.to_string(),
    )
}

/// Resumes `dir` to the end and checks its outputs against the reference: the same
/// rows, final state and peak overlap (carried over from the sittings before).
fn resume_and_check(dir: &Path, reference: &Reference, case: &str) {
    let (code, _, err) = run(&args(&["paper"], &[("--resume", dir)]));
    assert_eq!(code, 0, "{case}: resume failed: {err}");
    let m = manifest(dir).expect("manifest");
    assert_eq!(m["status"], "done", "{case}: {m}");
    let csv = read(&dir.join("oc2.csv"));
    assert!(
        csv == reference.0,
        "{case}: the resumed time series differs from the uninterrupted one ({} vs {} bytes)",
        csv.len(),
        reference.0.len()
    );
    assert_eq!(
        m["state_hash"].as_str(),
        Some(reference.1.as_str()),
        "{case}: final state hash"
    );
    assert_eq!(
        m["peak_overlap"].to_string(),
        reference.2,
        "{case}: peak overlap"
    );
}

/// SIGKILL before the first checkpoint, after some checkpoints, and in the middle of
/// a checkpoint write (held open by the test pause): each resumes to the same bytes
/// and final state hash as the uninterrupted run; so does a run killed twice.
#[test]
fn killed_runs_resume_byte_identical() {
    let reference = reference("jobs_kill_reference");

    // Before any checkpoint: as soon as the manifest says it is running.
    let dir = tmp("jobs_kill_early");
    let mut c = spawn(&shard_args(&dir), &[]);
    wait_for("the manifest", || manifest(&dir).is_some());
    c.kill().expect("kill");
    let _ = c.wait();
    resume_and_check(&dir, &reference, "killed before a checkpoint");

    // After three checkpoints, then again after six (resumed in between).
    let dir = tmp("jobs_kill_twice");
    let mut c = spawn(&shard_args(&dir), &[]);
    wait_for("three checkpoints", || {
        checkpoint_steps(&dir) > 0 && {
            let m = manifest(&dir).expect("manifest");
            m["checkpoint"]["time_s"].as_f64().unwrap_or(0.0) > 0.25
        }
    });
    c.kill().expect("kill");
    let _ = c.wait();
    let first = checkpoint_steps(&dir);
    let mut c = spawn(&args(&["paper"], &[("--resume", &dir)]), &[]);
    wait_for("a later checkpoint", || {
        checkpoint_steps(&dir) > first + 500
    });
    c.kill().expect("kill");
    let _ = c.wait();
    resume_and_check(&dir, &reference, "killed twice");

    // During a checkpoint write: the temporary file is there, not yet renamed.
    let dir = tmp("jobs_kill_writing");
    let mut c = spawn(
        &shard_args(&dir),
        &[("TETHERDEM_CHECKPOINT_PAUSE_MS", "400")],
    );
    wait_for("a checkpoint written once", || checkpoint_steps(&dir) > 0);
    wait_for("the next checkpoint being written", || {
        dir.join("checkpoint.bin.tmp").exists()
    });
    c.kill().expect("kill");
    let _ = c.wait();
    assert!(dir.join("checkpoint.bin").exists(), "the last checkpoint");
    resume_and_check(&dir, &reference, "killed during a checkpoint write");
}

/// SIGTERM stops a run after its step with a checkpoint, marks it interrupted and
/// exits with 143; SIGINT gives 130; two SIGINTs in a row exit at once (during the
/// checkpoint write) and leave the last checkpoint intact. Each resumes to the
/// uninterrupted result.
#[test]
fn signals_stop_runs_with_a_checkpoint() {
    let reference = reference("jobs_signal_reference");
    for (sig, code, name) in [
        (libc::SIGTERM, 143, "SIGTERM"),
        (libc::SIGINT, 130, "SIGINT"),
    ] {
        let dir = tmp(&format!("jobs_signal_{name}"));
        let c = spawn(&shard_args(&dir), &[]);
        wait_for("a checkpoint", || checkpoint_steps(&dir) > 0);
        signal(&c, sig);
        let out = c.wait_with_output().expect("waits");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{name}: {err}");
        assert!(
            err.contains(&format!("stopped by {name}")) && err.contains("--resume"),
            "{name}: says how to resume: {err}"
        );
        let m = manifest(&dir).expect("manifest");
        assert_eq!(m["status"], "interrupted", "{name}: {m}");
        assert!(
            read(&dir.join("oc2.csv")).lines().count() > 2,
            "{name}: rows so far"
        );
        resume_and_check(&dir, &reference, name);
    }

    let dir = tmp("jobs_signal_twice");
    let c = spawn(
        &shard_args(&dir),
        &[("TETHERDEM_CHECKPOINT_PAUSE_MS", "600")],
    );
    wait_for("a checkpoint", || checkpoint_steps(&dir) > 0);
    signal(&c, libc::SIGINT);
    wait_for("the interrupt's checkpoint being written", || {
        dir.join("checkpoint.bin.tmp").exists()
    });
    signal(&c, libc::SIGINT);
    let out = c.wait_with_output().expect("waits");
    assert_eq!(out.status.code(), Some(130), "second SIGINT");
    // It exited at once: the checkpoint it was writing was never renamed into
    // place, and the one before it is whole (the resume below reads it).
    assert!(
        dir.join("checkpoint.bin.tmp").exists(),
        "the second SIGINT exits during the write, not after it"
    );
    assert!(dir.join("checkpoint.bin").exists(), "the last checkpoint");
    resume_and_check(&dir, &reference, "two SIGINTs");
}

/// A checkpoint written by another build of the same physics revision (a refactor
/// that leaves the step bit-identical) resumes, to the bytes of an uninterrupted
/// run; one written under another physics revision, or for another scenario, is
/// refused with a message saying why.
#[test]
fn checkpoints_resume_across_builds_of_one_physics_revision_only() {
    let reference = reference("jobs_foreign_ref");
    let dir = tmp("jobs_foreign");
    let mut c = spawn(&shard_args(&dir), &[]);
    wait_for("a checkpoint", || checkpoint_steps(&dir) > 0);
    c.kill().expect("kill");
    let _ = c.wait();
    let path = dir.join("checkpoint.bin");
    let bytes = std::fs::read(&path).expect("checkpoint");
    let text = String::from_utf8_lossy(&bytes[..300.min(bytes.len())]).into_owned();
    let field = |name: &str, quoted: bool| {
        let open = if quoted {
            format!("\"{name}\":\"")
        } else {
            format!("\"{name}\":")
        };
        text.split(open.as_str())
            .nth(1)
            .and_then(|r| r.split(['"', ',']).next())
            .unwrap_or_else(|| panic!("{name} in the header: {text}"))
            .to_string()
    };
    let (build, physics) = (field("build", true), field("physics_revision", false));
    let swap = |from: &str, to: &str| {
        let pos = bytes
            .windows(from.len())
            .position(|w| w == from.as_bytes())
            .expect("field in header");
        let mut b = bytes[..pos].to_vec();
        b.extend_from_slice(to.as_bytes());
        b.extend_from_slice(&bytes[pos + from.len()..]);
        std::fs::write(&path, b).expect("write");
    };
    // Another physics revision: refused, saying the step changed.
    swap(
        &format!("\"physics_revision\":{physics}"),
        "\"physics_revision\":9999",
    );
    let (code, _, err) = run(&args(&["paper"], &[("--resume", &dir)]));
    println!("another physics revision: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("physics revision 9999") && err.contains("the time step has changed"),
        "{err}"
    );
    // Another scenario: refused.
    let hash = manifest(&dir).expect("manifest")["scenario_hash"]
        .as_str()
        .expect("hash")
        .to_string();
    swap(&hash, "0123456789abcdef");
    let (code, _, err) = run(&args(&["paper"], &[("--resume", &dir)]));
    assert_ne!(code, 0);
    assert!(err.contains("written for another scenario"), "{err}");
    // Another build (another version and git revision) of the same physics
    // revision: resumes, to the reference's bytes.
    swap(&build, "0.0.1 (0000000)");
    resume_and_check(&dir, &reference, "a checkpoint of another build");
}

/// Four shards (two conditions × two seeds) run as separate jobs, two of them at
/// once on a fresh cache (both need the bed of seed 2; one bed file results), then
/// merged, give the same bytes as one `paper` run; shards that do not belong together are refused, naming
/// the shard; a missing one is listed.
#[test]
fn shards_merge_to_the_outputs_of_one_paper_run() {
    let d = tmp("jobs_merge");
    let fresh_cache = d.join("cache");
    let with_cache = |mut a: Vec<OsString>, c: &Path| {
        let n = a.len();
        a[n - 1] = c.as_os_str().to_owned();
        a
    };
    let dur = "0.4";
    let paper = d.join("paper");
    let (code, _, err) = run(&args(
        &["paper", "--oc", "1,2", "--seeds", "2", "--duration", dur],
        &[("--out", &paper)],
    ));
    assert_eq!(code, 0, "paper: {err}");

    let shard = |oc: &str, seed: &str| -> (PathBuf, Vec<OsString>) {
        let dir = d.join("shards").join(format!("oc{oc}-seed{seed}"));
        let a = args(
            &["paper", "--oc", oc, "--seed", seed, "--duration", dur],
            &[("--out", &dir)],
        );
        (dir, a)
    };
    // Two jobs at once on a fresh cache: both need the bed of seed 2.
    let (_, a1) = shard("1", "2");
    let (_, a2) = shard("2", "2");
    let c1 = spawn(&with_cache(a1, &fresh_cache), &[]);
    let c2 = spawn(&with_cache(a2, &fresh_cache), &[]);
    for c in [c1, c2] {
        let out = c.wait_with_output().expect("waits");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let beds: Vec<_> = std::fs::read_dir(&fresh_cache)
        .expect("cache")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    assert_eq!(beds.len(), 2, "one bed and its contacts: {beds:?}");
    for (oc, seed) in [("1", "1"), ("2", "1")] {
        let (_, a) = shard(oc, seed);
        let (code, _, err) = run(&a);
        assert_eq!(code, 0, "shard OC{oc} seed {seed}: {err}");
    }
    let shards = d.join("shards");
    let merged = d.join("merged");
    let (code, err) = compare(&shards, &merged);
    assert_eq!(code, 0, "compare: {err}");
    let mut files = vec![
        "comparison.json".to_string(),
        "comparison.md".into(),
        "oc1.csv".into(),
        "oc2.csv".into(),
        "seed1/oc1.csv".into(),
        "seed2/oc2.csv".into(),
        "oc1_events.csv".into(),
        "seed2/oc2_events.csv".into(),
    ];
    for kind in ["top_view", "displacement", "difference", "connection_force"] {
        files.push(format!("plots/comparison1_{kind}.svg"));
    }
    for f in &files {
        assert!(
            read(&paper.join(f)) == read(&merged.join(f)),
            "{f} differs between paper and the merged shards"
        );
    }

    // A shard of another duration does not belong.
    let odd = d.join("odd");
    let (code, _, err) = run(&args(
        &["paper", "--oc", "3", "--seed", "1", "--duration", "0.2"],
        &[("--out", &odd)],
    ));
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[
        "compare".into(),
        shards.as_os_str().to_owned(),
        odd.as_os_str().to_owned(),
        "--out".into(),
        d.join("bad").into_os_string(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("odd") && err.contains("OC3 seed 1") && err.contains("duration 0.2 s"),
        "{err}"
    );

    // Shards belong together by their scenarios, not by the study hash a manifest
    // recorded (an older build's hash held the overlap limit): a stale recorded
    // hash merges to the same comparison, a scenario changed beyond condition and
    // seed is refused.
    let path = shards.join("oc2-seed1").join("manifest.json");
    let original = read(&path);
    let mut m: serde_json::Value = serde_json::from_str(&original).expect("manifest");
    m["study_hash"] = "0000000000000000".into();
    std::fs::write(&path, m.to_string()).expect("write");
    let stale = d.join("stale");
    let (code, err) = compare(&shards, &stale);
    assert_eq!(code, 0, "a stale recorded study hash: {err}");
    assert!(
        read(&stale.join("comparison.json")) == read(&merged.join("comparison.json")),
        "the same comparison"
    );
    m["scenario"]["grains"]["material"]["youngs_modulus_pa"] = 1e7.into();
    std::fs::write(&path, m.to_string()).expect("write");
    let (code, err) = compare(&shards, &d.join("other"));
    println!("another scenario: {err}");
    assert_ne!(code, 0);
    assert!(
        err.contains("OC2 seed 1") && err.contains("differs beyond condition and seed"),
        "{err}"
    );
    std::fs::write(&path, original).expect("restore");

    // A missing shard is listed, and the merge says so in its exit status.
    std::fs::remove_dir_all(shards.join("oc2-seed2")).expect("remove");
    let part = d.join("part");
    let (code, err) = compare(&shards, &part);
    assert_ne!(code, 0);
    assert!(err.contains("OC2 seed 2: missing"), "{err}");
    assert!(
        read(&part.join("comparison.md")).contains("OC2 seed 2: missing"),
        "listed in comparison.md"
    );
}

/// A study of several runs in threads, stopped by SIGINT: every running shard writes
/// its checkpoint and the study exits with 130; `--resume` on the study folder
/// finishes it with the same bytes as a study that was never stopped.
#[test]
fn an_interrupted_study_resumes_to_the_same_outputs() {
    let d = tmp("jobs_study");
    let words = [
        "paper",
        "--oc",
        "1,2",
        "--duration",
        "1.0",
        "--jobs",
        "2",
        "--checkpoint-every",
        "0.1",
    ];
    let whole = d.join("whole");
    let (code, _, err) = run(&args(&words, &[("--out", &whole)]));
    assert_eq!(code, 0, "{err}");
    let stopped = d.join("stopped");
    let c = spawn(&args(&words, &[("--out", &stopped)]), &[]);
    let shard = |oc: u8| stopped.join("runs").join(format!("oc{oc}-seed1"));
    wait_for("a checkpoint in both runs", || {
        checkpoint_steps(&shard(1)) > 0 && checkpoint_steps(&shard(2)) > 0
    });
    signal(&c, libc::SIGINT);
    let out = c.wait_with_output().expect("waits");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    for oc in [1, 2] {
        let m = manifest(&shard(oc)).expect("manifest");
        assert!(
            m["status"] == "interrupted" || m["status"] == "done",
            "OC{oc}: {m}"
        );
    }
    assert!(
        err.contains(&format!("--resume {}", stopped.display())),
        "{err}"
    );
    let (code, _, err) = run(&args(&["paper"], &[("--resume", &stopped)]));
    assert_eq!(code, 0, "resume: {err}");
    for f in ["comparison.json", "comparison.md", "oc1.csv", "oc2.csv"] {
        assert!(
            read(&whole.join(f)) == read(&stopped.join(f)),
            "{f} differs after the resume"
        );
    }
}

/// A second job on a shard folder a running job holds is refused at once, naming
/// the holder's PID, and writes nothing; the first job ends as if alone. The lock
/// is the kernel's (`flock`): once the holder is killed, the folder can be resumed.
#[test]
fn a_second_job_on_a_held_shard_folder_is_refused_naming_the_holder() {
    let reference = reference("jobs_lock_ref");
    let dir = tmp("jobs_lock");
    // The first job pauses at each checkpoint write, so it is still running.
    let mut first = spawn(
        &shard_args(&dir),
        &[("TETHERDEM_CHECKPOINT_PAUSE_MS", "300")],
    );
    wait_for("the first job running", || {
        manifest(&dir).is_some_and(|m| m["status"] == "running")
    });
    let t0 = Instant::now();
    let (code, _, err) = run(&shard_args(&dir));
    println!("second job: {err}");
    assert_ne!(code, 0, "the second job must fail");
    assert!(
        err.contains(&format!("PID {}", first.id())) && err.contains("is running this shard"),
        "{err}"
    );
    assert!(
        t0.elapsed() < Duration::from_secs(30),
        "refused at once, not after waiting"
    );
    // The second job wrote nothing: the manifest is the first job's (it may have
    // moved on, but never to a fresh start).
    let now = manifest(&dir).expect("manifest");
    assert_eq!(now["status"], "running", "{now}");
    // Kill the holder: its lock goes with it, and the folder resumes to the bytes of
    // an uninterrupted run.
    first.kill().expect("kill");
    let _ = first.wait();
    resume_and_check(&dir, &reference, "after the lock holder was killed");
}

/// A cached bed cut short (the first 2,000 bytes of its file) fails its check and is
/// prepared again, with a warning naming the file and why; the run then gives the
/// same rows as on the whole bed.
#[test]
fn a_cut_cached_bed_is_prepared_again_with_a_warning() {
    let d = tmp("jobs_cut_bed");
    let cache = d.join("cache");
    let study = |out: &Path| {
        let mut a: Vec<OsString> = ["paper", "--oc", "1", "--duration", "0.2", "--out"]
            .iter()
            .map(OsString::from)
            .collect();
        a.push(out.as_os_str().to_owned());
        a.push("--cache".into());
        a.push(cache.as_os_str().to_owned());
        run(&a)
    };
    let (code, _, err) = study(&d.join("first"));
    assert_eq!(code, 0, "{err}");
    let bed = std::fs::read_dir(&cache)
        .expect("cache")
        .map(|e| e.expect("entry").path())
        .find(|p| {
            let n = p.to_string_lossy();
            n.ends_with(".csv") && !n.ends_with(".contacts.csv")
        })
        .expect("a cached bed");
    let bytes = std::fs::read(&bed).expect("bed");
    std::fs::write(&bed, &bytes[..2000]).expect("cut");
    let (code, _, err) = study(&d.join("second"));
    println!("{err}");
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("is not used") && err.contains("preparing it again"),
        "{err}"
    );
    assert!(err.contains(&bed.display().to_string()), "{err}");
    assert_eq!(
        std::fs::read(&bed).expect("bed again"),
        bytes,
        "the bed prepared again is the same bed"
    );
    assert_eq!(
        read(&d.join("first").join("oc1.csv")),
        read(&d.join("second").join("oc1.csv"))
    );
}

/// Negative numbers reach the range checks: `--dt -1` and `--duration -1` are
/// refused naming the field and its range, not taken for flags.
#[test]
fn negative_numbers_reach_the_range_checks() {
    let d = tmp("jobs_negative");
    for (cmd, flag, field) in [
        ("run", "--dt", "time_step.dt_s"),
        ("run", "--duration", "duration_s"),
        ("paper", "--duration", "duration_s"),
    ] {
        let out = d.join(format!("{cmd}{flag}"));
        let a: Vec<OsString> = [cmd, flag, "-1", "--out"]
            .iter()
            .map(OsString::from)
            .chain([out.as_os_str().to_owned()])
            .collect();
        let (code, _, err) = run(&a);
        assert_ne!(code, 0, "{cmd} {flag} -1");
        assert!(
            err.contains(&format!("`{field}` = -1")) && err.contains("allowed"),
            "{cmd} {flag} -1: {err}"
        );
        assert!(!out.exists(), "{cmd} {flag} -1 wrote {}", out.display());
    }
}

/// A recorded shard (`--record`) killed after some checkpoints resumes its recording
/// from the last one: its recorder state and marks equal those of an uninterrupted
/// recorded run byte for byte; and a recorded comparison merges into a replay file
/// that reads back with both runs, their frames every 0.1 s to the end, and their
/// time series equal to the merged CSVs.
#[test]
fn recorded_runs_resume_their_recording_and_merge_into_a_replay() {
    let recorded = |dir: &Path| {
        let mut a = shard_args(dir);
        a.push("--record".into());
        a
    };
    let whole = tmp("jobs_record_whole");
    let (code, _, err) = run(&recorded(&whole));
    assert_eq!(code, 0, "recorded shard: {err}");
    let dir = tmp("jobs_record_killed");
    let mut c = spawn(&recorded(&dir), &[]);
    wait_for("two checkpoints", || {
        manifest(&dir).is_some_and(|m| m["checkpoint"]["time_s"].as_f64().unwrap_or(0.0) > 0.15)
    });
    c.kill().expect("kill");
    let _ = c.wait();
    let (code, _, err) = run(&args(&["paper"], &[("--resume", &dir)]));
    assert_eq!(code, 0, "resume: {err}");
    for f in ["replay.rec", "marks.json", "oc2.csv"] {
        let (a, b) = (
            std::fs::read(whole.join(f)).expect(f),
            std::fs::read(dir.join(f)).expect(f),
        );
        assert!(
            a == b,
            "{f}: the resumed recording differs ({} vs {} bytes)",
            b.len(),
            a.len()
        );
    }

    let out = tmp("jobs_record_merge");
    let (code, _, err) = run(&args(
        &["paper", "--oc", "1,2", "--duration", "0.5", "--record"],
        &[("--out", &out)],
    ));
    assert_eq!(code, 0, "recorded comparison: {err}");
    let bytes = std::fs::read(out.join("replay_c1.bin")).expect("replay_c1.bin");
    let replay = tetherdem::study::replay::Replay::from_bytes(&bytes).expect("reads back");
    assert_eq!(replay.runs.len(), 2);
    for (r, (oc, tethered)) in replay.runs.iter().zip([(1, false), (2, true)]) {
        assert_eq!((r.oc, r.tethered), (oc, tethered));
        assert_eq!(
            r.samples_csv,
            read(&out.join(format!("oc{oc}.csv"))),
            "OC{oc} samples"
        );
        let last = r.frames.last().map_or(0.0, |f| f.t_s);
        println!(
            "OC{oc}: {} frames to {last:.3} s, {} marks",
            r.frames.len(),
            r.marks.len()
        );
        assert!(
            r.frames.len() >= 6 && (last - 0.5).abs() < 1e-3,
            "frames to the end"
        );
        assert_eq!(r.frames[0].detectors.len(), 16, "both detectors' poses");
        assert_eq!(
            r.frames[0].tether.is_empty(),
            !tethered,
            "tether nodes when tethered"
        );
    }
    println!(
        "replay_c1.bin: {} bytes, {} drawn grains",
        bytes.len(),
        replay.drawn.len()
    );
}
