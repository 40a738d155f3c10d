// tetherdem browser demo, simulation thread: loads the wasm core and the pre-settled
// bed, owns one core run (the page starts two of these in compare mode, the tethered
// run and its untethered twin, one per core), takes the steps the page asks for and
// answers with a frame; it never steps on its own, so the page keeps the runs in
// lockstep and an idle page costs nothing.
import init, { contract, Demo } from './pkg/tetherdem_web.js';

let wasm, demo;
let runId = 0;       // the run the page asked for last
let targets = [];    // the step counts the page asked for, in order (a frame at each)
let failed = null;   // message of a run that blew up
let sent = 0;        // samples already sent for this run
let grains = true;   // whether frames carry the grains (the twin's are not drawn)
let working = false; // a chunk of steps is queued
let busyMs = 0;      // wall time spent stepping, over the thread's life (ms)
let frames = 0;      // frames sent
let hash = '';       // the state hash last computed, and its step count
let hashSteps = -1;

/** The text of `url`; for an `optional` file that is missing, an empty string. */
async function fetchText(url, optional = false) {
  const res = await fetch(url);
  if (!res.ok) {
    if (optional && res.status === 404) return '';
    throw new Error(`${url}: HTTP ${res.status}`);
  }
  return res.text();
}

function restart(id) {
  runId = id;
  failed = null;
  targets = [];
  sent = 0;
  sendFrame();
}

/** The run's state after the steps asked for (or its failure), for the page. */
function sendFrame() {
  let frame = new Float32Array(0);
  if (grains) {
    const len = demo.update_frame();
    // The view over wasm memory is rebuilt every frame and copied out at once.
    frame = new Float32Array(wasm.memory.buffer, demo.frame_ptr(), len).slice();
  }
  const samples = demo.samples_since(sent);
  sent = demo.sample_count();
  // The full state hash costs 0.7 ms: taken when the thread goes idle (paused, at
  // the end, at a restart) and every 16th frame, and sent with its step count.
  frames += 1;
  if (!targets.length || frames % 16 === 0) {
    hash = demo.state_hash();
    hashSteps = demo.steps();
  }
  postMessage({
    type: 'frame', runId, steps: demo.steps(), time: demo.time_s(), frame, samples,
    detectors: demo.detectors(), tether: demo.tether(), touching: Array.from(demo.tether_touching()),
    params: demo.params(), failed,
    stateHash: hash, hashSteps, awake: demo.awake_fraction(), dt: demo.dt_s(),
    studySteps: demo.study_steps(), busyMs, marks: demo.marks(),
  }, [frame.buffer, samples.buffer]);
}

/**
 * Steps towards the first target in slices of about 8 ms, so that messages get
 * through; sends a frame at each target (the page keeps the next one queued, so the
 * thread never waits for the page).
 */
function work() {
  working = false;
  if (!demo) return;
  while (targets.length && (failed || demo.steps() >= targets[0])) {
    targets.shift();
    sendFrame();
  }
  if (!targets.length || failed) return;
  const t0 = performance.now();
  try {
    const n = Math.min(targets[0] - demo.steps(), chunk);
    demo.advance(n);
    const ms = performance.now() - t0;
    busyMs += ms;
    chunk = Math.max(1, Math.round(n * (8 / Math.max(ms, 0.01))));
  } catch (e) {
    failed = String(e);
  }
  queue();
}
let chunk = 16; // steps per slice, adapted to about 8 ms

// Yield to the message queue and come straight back: a MessageChannel message,
// because nested setTimeout(0) is clamped to 4 ms.
const channel = new MessageChannel();
channel.port1.onmessage = () => work();
function queue() {
  if (!working) {
    working = true;
    channel.port2.postMessage(0);
  }
}

onmessage = async (ev) => {
  const m = ev.data;
  try {
    switch (m.type) {
      case 'contract': {
        // The page's compiled module (or, alone, the wasm file).
        wasm = await init(m.module ? { module_or_path: m.module } : undefined);
        postMessage({ type: 'contract', contract: contract() });
        break;
      }
      case 'init': {
        // The pre-settled bed and its contact histories, parsed (header checked) by
        // the core.
        wasm = wasm || await init(m.module ? { module_or_path: m.module } : undefined);
        // The preset's bed (the contract's `presets`), the reduced one's by default.
        const bed = await fetchText(m.bed ? m.bed.bed_file : 'bed.csv');
        const contacts = await fetchText(m.bed ? m.bed.contacts_file : 'bed.contacts.csv', true);
        demo = new Demo(bed, contacts, m.params);
        grains = m.grains !== false;
        postMessage({
          type: 'ready', grains: demo.grain_count(), groove: Array.from(demo.groove()),
          dt: demo.dt_s(), studySteps: demo.study_steps(), grainDiameter: demo.grain_diameter_m(),
        });
        restart(m.id);
        break;
      }
      case 'params':
        demo.set_params(m.params);
        restart(m.id);
        break;
      case 'reset':
        demo.reset();
        restart(m.id);
        break;
      case 'to':
        // Step until `steps` (the page's lockstep target) and answer with a frame.
        if (m.id === runId) {
          targets.push(m.steps);
          queue();
        }
        break;
      case 'csv':
        postMessage({ type: 'csv', text: demo.csv() });
        break;
      default:
        break;
    }
  } catch (e) {
    postMessage({ type: 'error', message: String(e) });
  }
};
