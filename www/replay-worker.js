// tetherdem browser demo, replay thread: plays one run of a recorded comparison
// (`tetherdem paper --record`'s replay_c{K}.bin, read by the wasm core's StudyReplay)
// with the protocol of sim-worker.js, so the page draws a recording exactly as it
// draws a live run. A "step" here is a quarter of a recorded frame's spacing (0.1 s
// of simulated time): the three steps between two recorded frames are drawn from
// them by linear interpolation (positions and speeds of the grains, the detectors'
// centres and attitudes, the tether's nodes), so a replay draws 40 frames per
// simulated second; samples, marks, metrics and the rods' grain contacts are the
// recorded ones, never interpolated. The page asks for steps in lockstep as it asks a live run.
import init, { contract, StudyReplay } from './pkg/tetherdem_web.js';

/** Steps drawn per recorded frame: one recorded, the others interpolated. */
const SUBSTEPS = 4;

let wasm, replay;
let run = 0;         // the recorded run this thread plays
let runId = 0;       // the run the page asked for last
let at = 0;          // the frame last sent
let sent = 0;        // samples already sent for this run
let grains = true;   // whether frames carry the grains (the twin's are not drawn)
let info = null;     // what the page is told of the recording
let cached = [];     // the recorded frames' grains last decoded: { run, k, grains }
let layout = null;   // the detectors' buffer layout (the contract's)

/** The recording at `url`, as bytes. */
async function fetchBytes(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  return new Uint8Array(await res.arrayBuffer());
}

/** Plays the run again from step `from` (0: its start), as run `id`, its samples resent. */
function restart(id, from = 0) {
  runId = id;
  at = Math.max(0, Math.min(from, info.studySteps));
  sent = 0;
  sendFrame();
}

/** The grains of recorded frame `k` of the run (x, y, z, radius, speed each), decoded once. */
function grainsOf(k) {
  let c = cached.find((e) => e.run === run && e.k === k);
  if (!c) {
    const len = replay.update_frame(run, k);
    c = { run, k, grains: new Float32Array(wasm.memory.buffer, replay.frame_ptr(), len).slice() };
    cached = [c, ...cached].slice(0, 2);
  }
  return c.grains;
}

/** `a` + (`b` − `a`) × `f`, elementwise (`a` when the lengths differ). */
function lerp(a, b, f, out = new Float64Array(a.length)) {
  if (a.length !== b.length) { out.set(a); return out; }
  for (let i = 0; i < a.length; i++) out[i] = a[i] + (b[i] - a[i]) * f;
  return out;
}

/**
 * The detectors between two recorded frames: centres lerped, attitudes by
 * normalised lerp of the quaternions (the shorter way round), radii kept.
 */
function detectorsBetween(a, b, f) {
  const L = layout;
  if (a.length !== L.len || b.length !== L.len) return a;
  const out = lerp(a, b, f);
  for (const q of [L.attitude, L.attitude + 4]) {
    const dot = a[q] * b[q] + a[q + 1] * b[q + 1] + a[q + 2] * b[q + 2] + a[q + 3] * b[q + 3];
    const s = dot < 0 ? -1 : 1;
    let n = 0;
    for (let i = 0; i < 4; i++) { out[q + i] = a[q + i] + (s * b[q + i] - a[q + i]) * f; n += out[q + i] * out[q + i]; }
    n = Math.sqrt(n) || 1;
    for (let i = 0; i < 4; i++) out[q + i] /= n;
  }
  out[L.radius] = a[L.radius];
  out[L.radius + 1] = a[L.radius + 1];
  return Array.from(out);
}

/** Step `at` of the run (recorded, or between two recorded frames), with the samples and marks up to its time. */
function sendFrame() {
  const frames = replay.frame_count(run);
  const k = Math.min(Math.floor(at / SUBSTEPS), frames - 1);
  const f = k < frames - 1 ? (at - k * SUBSTEPS) / SUBSTEPS : 0;
  const t0 = replay.frame_time(run, k);
  const time = f ? t0 + (replay.frame_time(run, k + 1) - t0) * f : t0;
  let frame = new Float32Array(0);
  if (grains) {
    const a = grainsOf(k);
    if (f) {
      frame = lerp(a, grainsOf(k + 1), f, new Float32Array(a.length));
    } else {
      frame = a.slice();
    }
  }
  let detectors = replay.detectors(run, k);
  let tether = replay.tether(run, k);
  // The grains touching each rod, as recorded at the nearer frame (none in a
  // recording of version 1).
  const touching = Array.from(replay.tether_touching(run, f < 0.5 ? k : k + 1));
  if (f) {
    detectors = detectorsBetween(detectors, replay.detectors(run, k + 1), f);
    tether = Array.from(lerp(tether, replay.tether(run, k + 1), f));
  }
  const samples = new Float64Array(replay.samples_until(run, sent, time));
  sent = replay.sample_count_until(run, time);
  postMessage({
    type: 'frame', runId, steps: at, time, frame, samples,
    detectors, tether, touching,
    params: { oc: replay.oc(run), tethered: info.tethered, recorded: true }, failed: null,
    stateHash: '', hashSteps: -1, awake: null, dt: info.dt, studySteps: info.studySteps,
    busyMs: 0, marks: replay.marks_until(run, time),
  }, [frame.buffer, samples.buffer]);
}

onmessage = async (ev) => {
  const m = ev.data;
  try {
    switch (m.type) {
      case 'contract':
        wasm = await init(m.module ? { module_or_path: m.module } : undefined);
        postMessage({ type: 'contract', contract: contract() });
        break;
      case 'init': {
        wasm = wasm || await init(m.module ? { module_or_path: m.module } : undefined);
        const t0 = performance.now();
        const bytes = await fetchBytes(m.replay);
        replay = new StudyReplay(bytes);
        layout = contract().detectors;
        const tethered = Boolean(m.params.tethered);
        const r = replay.run_index(tethered);
        if (r === undefined) throw new Error(`${m.replay} has no ${tethered ? 'tethered' : 'untethered'} run`);
        run = r;
        grains = m.grains !== false;
        const frames = replay.frame_count(run);
        // Frames lie on a grid of one spacing, but the last (the run's end).
        const spacing = frames > 1 ? replay.frame_time(run, 1) - replay.frame_time(run, 0) : 0.1;
        info = { tethered, studySteps: (frames - 1) * SUBSTEPS, dt: spacing / SUBSTEPS, spacing };
        postMessage({
          type: 'ready', grains: replay.drawn_count(), grainTotal: replay.grain_total(),
          groove: Array.from(replay.groove()), dt: info.dt, studySteps: info.studySteps, frameSpacing: info.spacing,
          label: replay.label(), oc: replay.oc(run), speeds: Array.from(replay.speeds_mm_s(run)),
          grainDiameter: replay.grain_diameter_m(), bytes: bytes.length, loadMs: performance.now() - t0,
        });
        restart(m.id);
        break;
      }
      case 'params': {
        // A recording has no settings but which of its runs is played (the tether
        // toggle of a single run): it starts again on that run.
        const r = replay && m.params ? replay.run_index(Boolean(m.params.tethered)) : undefined;
        if (r !== undefined) {
          run = r;
          info.tethered = Boolean(m.params.tethered);
        }
        restart(m.id);
        break;
      }
      case 'reset':
        restart(m.id);
        break;
      case 'seek':
        // Scrubbed to any time: the recording holds the whole run, so the page can
        // show any step of it, ahead of what has played too.
        if (replay) restart(m.id, m.steps);
        break;
      case 'to':
        if (m.id === runId && replay) {
          at = Math.min(m.steps, info.studySteps);
          sendFrame();
        }
        break;
      case 'csv':
        postMessage({ type: 'csv', text: replay.csv(run) });
        break;
      default:
        break;
    }
  } catch (e) {
    postMessage({ type: 'error', message: String(e) });
  }
};
