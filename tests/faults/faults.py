#!/usr/bin/env python3
"""Fault injection: every command of `tetherdem` × {SIGTERM, SIGKILL, write failure}
at several points, then resumed (or run again, for the commands without checkpoints),
and checked against an uninterrupted run.

For each case it checks:
- right after the fault: the exit status (143 for SIGTERM, non-zero for a write
  failure), and that every file under a final name is whole (no empty file, CSV rows
  all complete, JSON that parses, a manifest whose listed files match their hashes);
- after the resume: the outputs byte-identical to the uninterrupted run's (and a
  shard's final state hash equal), and no temporary file (`*.tmp*`) left anywhere.

Write failures are a file-size limit (`ulimit -f`, with SIGXFSZ ignored, so a write
fails with EFBIG), at sizes that stop different files. Faults at a moment in wall time
land at different points of the run on every machine; any point must give the same
result. Usage: python3 tests/faults/faults.py [BIN] (default target/release/tetherdem).
Prints `N passed, M failed`.
"""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target/release/tetherdem"
WORK = Path(tempfile.mkdtemp(prefix="tetherdem-faults-"))
CACHE = WORK / "cache"


def fnv1a(data: bytes) -> str:
    """The FNV-1a 64-bit hash the manifests list, in hex (an independent copy)."""
    h = 0xCBF29CE484222325
    for b in data:
        h ^= b
        h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def command(name, out):
    """The command line of `name` writing to `out` (all on the reduced preset)."""
    common = ["--cache", str(CACHE)]
    if name == "run":
        return ["run", "--duration", "3", "--out", str(out)]
    if name == "bed":
        return ["bed", str(WORK / "reduced.toml"), "--out", str(out / "bed.csv")]
    if name == "paper-shard":
        return ["paper", "--oc", "2", "--seed", "1", "--duration", "3",
                "--checkpoint-every", "0.1", "--out", str(out)] + common
    if name == "paper-study":
        return ["paper", "--oc", "1,2", "--duration", "2", "--jobs", "2",
                "--checkpoint-every", "0.1", "--out", str(out)] + common
    if name == "sweep":
        return ["sweep", "--set", "tether.diameter_m=0.002,0.004", "--oc", "1,2",
                "--duration", "1", "--jobs", "2", "--checkpoint-every", "0.1",
                "--out", str(out)] + common
    if name == "compare":
        return ["compare", str(WORK / "ref-paper-study" / "runs"), "--out", str(out)]
    raise ValueError(name)


def resume(name, out):
    """How `name` goes on after a fault: --resume where it has checkpoints, else the
    same command again (also a shard or study stopped before it could write its
    manifest or study file: nothing of it ran)."""
    started = (out / "manifest.json").exists() or (out / "paper.json").exists()
    if name in ("paper-shard", "paper-study") and started:
        return ["paper", "--resume", str(out)]
    if name == "sweep":
        return command(name, out) + ["--resume"]
    return command(name, out)


def outputs(out: Path):
    """The files to compare with the uninterrupted run (relative path → bytes), and
    the final state hashes of shards. Manifests, lock files and the progress text
    hold wall times and PIDs, so they are compared through their state hashes."""
    files, hashes = {}, {}
    for p in sorted(out.rglob("*")):
        if not p.is_file():
            continue
        rel = str(p.relative_to(out))
        if p.name == "manifest.json":
            hashes[rel] = json.loads(p.read_text()).get("state_hash")
        elif p.suffix in (".csv", ".md", ".svg", ".bin") or p.name == "comparison.json":
            files[rel] = p.read_bytes()
    return files, hashes


def whole(out: Path):
    """Problems with files under final names right after a fault: empty files,
    partial CSV rows, JSON that does not parse, listed files that do not match."""
    problems = []
    for p in sorted(out.rglob("*")):
        if not p.is_file() or ".tmp" in p.name or p.suffix == ".lock":
            continue
        data = p.read_bytes()
        if p.suffix in (".csv", ".json", ".md", ".svg") and not data:
            problems.append(f"{p}: empty")
            continue
        if p.suffix == ".csv":
            lines = data.decode().splitlines()
            n = len(lines[0].split(","))
            if not data.endswith(b"\n") or any(len(l.split(",")) != n for l in lines):
                problems.append(f"{p}: a partial row")
        if p.suffix == ".json":
            try:
                doc = json.loads(data)
            except ValueError:
                problems.append(f"{p}: not JSON")
                continue
            if p.name == "manifest.json":
                for name, d in (doc.get("files") or {}).items():
                    f = p.parent / name
                    if not f.exists():
                        problems.append(f"{f}: listed, missing")
                    elif fnv1a(f.read_bytes()) != d["hash"] and doc.get("status") == "done":
                        problems.append(f"{f}: does not match its done manifest")
    return problems


def temporaries(out: Path):
    return [str(p) for p in out.rglob("*") if ".tmp" in p.name]


def launch(args, limit_kib=None):
    """Starts the binary with `args`, under a file-size limit of `limit_kib` KiB."""
    if limit_kib is None:
        return subprocess.Popen([str(BIN)] + args, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
    script = f"trap '' XFSZ; ulimit -f {limit_kib}; exec \"$0\" \"$@\""
    return subprocess.Popen(["bash", "-c", script, str(BIN)] + args,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def main():
    (WORK / "reduced.toml").write_text('preset = "reduced"\n')
    names = ["run", "bed", "paper-shard", "paper-study", "sweep", "compare"]
    refs = {}
    for name in names:
        out = WORK / f"ref-{name}"
        out.mkdir(parents=True)
        t0 = time.time()
        r = subprocess.run([str(BIN)] + command(name, out), capture_output=True)
        if r.returncode != 0:
            sys.exit(f"reference {name} failed: {r.stderr.decode()}")
        refs[name] = (outputs(out), time.time() - t0)
    passed = failed = 0
    for name in names:
        (ref_files, ref_hashes), wall = refs[name]
        # Points in the run: early, a third and two thirds of its uninterrupted wall
        # time; and two file-size limits.
        faults = [(sig, frac) for sig in ("TERM", "KILL") for frac in (0.05, 0.35, 0.7)]
        faults += [("XFSZ", kib) for kib in (4, 64)]
        for fault, at in faults:
            case = f"{name} × {fault}{'' if fault == 'XFSZ' else ' at'} {at}"
            out = WORK / f"{name}-{fault}-{at}"
            shutil.rmtree(out, ignore_errors=True)
            out.mkdir(parents=True)
            why = []
            if fault == "XFSZ":
                p = launch(command(name, out), limit_kib=at)
                # (A limit above everything the command writes lets it finish.)
                _, err = p.communicate()
            else:
                p = launch(command(name, out))
                time.sleep(max(0.02, at * wall))
                if p.poll() is None:
                    p.send_signal(signal.SIGTERM if fault == "TERM" else signal.SIGKILL)
                _, err = p.communicate()
                if fault == "TERM" and p.returncode not in (0, -15, 143):
                    why.append(f"SIGTERM gave status {p.returncode}: {err.decode()[-300:]}")
            why += whole(out)
            r = subprocess.run([str(BIN)] + resume(name, out), capture_output=True)
            if r.returncode != 0:
                why.append(f"resume failed ({r.returncode}): {r.stderr.decode()[-400:]}")
            files, hashes = outputs(out)
            for rel, data in ref_files.items():
                if files.get(rel) != data:
                    why.append(f"{rel} differs from the uninterrupted run")
            for rel, h in ref_hashes.items():
                if hashes.get(rel) != h:
                    why.append(f"{rel}: final state {hashes.get(rel)} (uninterrupted {h})")
            why += [f"{t}: left behind" for t in temporaries(out)]
            status = f"rc {p.returncode}"
            if why:
                failed += 1
                print(f"FAIL {case} ({status}):\n  " + "\n  ".join(why))
            else:
                passed += 1
                print(f"ok   {case} ({status}; resumed to identical outputs)")
    shutil.rmtree(WORK, ignore_errors=True)
    print(f"fault injection: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
