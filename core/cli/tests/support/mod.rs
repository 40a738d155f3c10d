//! Helpers of the command-line tests: the binary, scratch folders, a shared bed
//! cache, running and signalling jobs, and snapshots of folders.
#![allow(dead_code)]

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The `tetherdem` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tetherdem"))
}

/// A fresh scratch folder `name` under the target's tmp folder.
pub fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

/// The bed cache all tests here share (jobs may use one cache at once).
pub fn cache() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("jobs_bed_cache")
}

/// The command line `words` then each flag with its path, then `--cache` (the shared one).
pub fn args(words: &[&str], paths: &[(&str, &Path)]) -> Vec<OsString> {
    let mut v: Vec<OsString> = words.iter().map(OsString::from).collect();
    for (flag, p) in paths {
        v.push(flag.into());
        v.push(p.as_os_str().to_owned());
    }
    v.push("--cache".into());
    v.push(cache().into_os_string());
    v
}

/// Runs `tetherdem` to the end: (exit code, stdout, stderr).
pub fn run(a: &[OsString]) -> (i32, String, String) {
    let out = bin().args(a).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `tetherdem compare SHARDS --out OUT`: its exit code and stderr.
pub fn compare(shards: &Path, out: &Path) -> (i32, String) {
    let (code, _, err) = run(&[
        "compare".into(),
        shards.as_os_str().to_owned(),
        "--out".into(),
        out.as_os_str().to_owned(),
    ]);
    (code, err)
}

/// Starts `tetherdem` with `a` and the environment `env`; stderr is piped.
pub fn spawn(a: &[OsString], env: &[(&str, &str)]) -> Child {
    let mut c = bin();
    c.args(a).stdout(Stdio::null()).stderr(Stdio::piped());
    for (k, v) in env {
        c.env(k, v);
    }
    c.spawn().expect("spawns")
}

/// The text of `p` (the test fails if it cannot be read).
pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The manifest of shard `dir` as JSON, if it is there and whole.
pub fn manifest(dir: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).ok()?).ok()
}

/// Waits (up to 120 s) until `cond` holds, checking every 2 ms.
pub fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Sends `sig` to `child`.
pub fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on the PID of a child we spawned and have not reaped.
    let r = unsafe { libc::kill(child.id() as i32, sig) };
    assert_eq!(r, 0, "kill failed");
}

/// Every file under `dir` (but lock files, which only a live job holds) with its
/// bytes: what a refused command must leave as it was.
pub fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_none_or(|x| x != "lock") {
                out.insert(p.clone(), std::fs::read(&p).unwrap_or_default());
            }
        }
    }
    out
}

/// Steps in the last checkpoint the manifest of `dir` records.
pub fn checkpoint_steps(dir: &Path) -> u64 {
    manifest(dir)
        .and_then(|m| m["checkpoint"]["steps"].as_u64())
        .unwrap_or(0)
}

/// A reduced shard of OC 2 on seed 1 over `duration` s, a checkpoint every 0.1 s,
/// in `dir`.
pub fn shard(dir: &Path, duration: &str) -> Vec<OsString> {
    args(
        &[
            "paper",
            "--oc",
            "2",
            "--seed",
            "1",
            "--duration",
            duration,
            "--checkpoint-every",
            "0.1",
        ],
        &[("--out", dir)],
    )
}
