// tetherdem browser demo, simulation thread: loads the wasm core and the pre-settled
// bed, owns the core run, keeps it in step with the wall clock × the chosen speed,
// and answers the page's requests for the contract, frames, restarts and the CSV.
import init, { contract, Demo } from './pkg/tetherdem_web.js';

let wasm, demo;
let runId = 0;          // the run the page asked for last
let running = true;
let speed = 1;
let failed = null;      // message of a run that blew up
let target = 0;         // simulated time the run should have reached (s)
let last = 0;           // wall clock of the last loop (ms)
let sent = 0;           // samples already sent for this run
let msPerStep = 0.5;    // measured cost of one step (ms)
let frameWanted = false;
let visible = true;     // the page is shown (hidden pages take no steps)
let keepRunning = false; // ... unless the visitor chose to keep it running
let stepOnce = 0;       // simulated seconds of a single step while paused (s)
let frames = 0;         // frames sent
let shown = null;       // what the last frame showed: run, time, failure, end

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
  target = 0;
  sent = 0;
  keepRunning = false;
}

/** Whether the run is held at the end of the study's duration (its step count). */
function atEnd() {
  return !keepRunning && demo.steps() >= demo.study_steps();
}

function sendFrame() {
  frameWanted = false;
  const len = demo.update_frame();
  // The view over wasm memory is rebuilt every frame and copied out at once.
  const frame = new Float32Array(wasm.memory.buffer, demo.frame_ptr(), len).slice();
  const samples = demo.samples_since(sent);
  const twinSamples = demo.twin_samples_since(sent);
  sent = demo.sample_count();
  frames += 1;
  postMessage({
    type: 'frame', runId, seq: frames, time: demo.time_s(), frame, samples, twinSamples,
    detectors: demo.detectors(), tether: demo.tether(), twinDetectors: demo.twin_detectors(),
    metrics: demo.metrics(), compare: demo.compare(), params: demo.params(), failed, running,
    ended: atEnd(), stateHash: demo.state_hash(), twinStateHash: demo.twin_state_hash(),
  }, [frame.buffer, samples.buffer, twinSamples.buffer]);
}

function loop() {
  const now = performance.now();
  const wallDt = Math.min(0.25, (now - last) / 1000);
  last = now;
  // Active: the run can go on (loaded, not failed, shown, not held at the end).
  const active = demo && !failed && visible && !atEnd();
  const stepping = active && (running || stepOnce > 0);
  if (stepping) {
    if (running) target += speed * wallDt;
    else target = demo.time_s() + stepOnce;
    stepOnce = 0;
    // Never fall more than half a simulated second behind: a slow machine runs slower.
    target = Math.min(target, demo.time_s() + 0.5);
    const lag = target - demo.time_s();
    if (lag > 0) {
      const t0 = performance.now();
      try {
        let budget = Math.max(1, Math.floor(8 / msPerStep));
        if (!keepRunning) budget = Math.min(budget, demo.study_steps() - demo.steps());
        const steps = demo.advance(lag, budget);
        if (steps > 0) msPerStep = 0.8 * msPerStep + 0.2 * ((performance.now() - t0) / steps);
      } catch (e) {
        failed = String(e);
      }
    }
  } else if (demo) {
    target = demo.time_s();
  }
  // A frame only when something changed since the last one.
  const seen = demo && `${runId}:${demo.time_s()}:${failed}:${atEnd()}:${running}`;
  if (demo && frameWanted && seen !== shown) {
    shown = seen;
    sendFrame();
  }
  // Idle (paused, failed, hidden or at the end): no steps, and the loop only looks in
  // ten times a second instead of spinning.
  if (active && running) channel.port2.postMessage(0);
  else setTimeout(loop, 100);
}

// Yield to the message queue (frame requests, controls) and come straight back:
// a MessageChannel message, because nested setTimeout(0) is clamped to 4 ms, which
// would leave the core idle a third of the time.
const channel = new MessageChannel();
channel.port1.onmessage = () => loop();

onmessage = async (ev) => {
  const m = ev.data;
  try {
    switch (m.type) {
      case 'contract': {
        wasm = await init();
        postMessage({ type: 'contract', contract: contract() });
        break;
      }
      case 'init': {
        // The pre-settled bed and its contact histories, parsed (header checked) by
        // the core.
        const bed = await fetchText('bed.csv');
        const contacts = await fetchText('bed.contacts.csv', true);
        demo = new Demo(bed, contacts, m.params);
        restart(m.id);
        postMessage({ type: 'ready', grains: demo.grain_count(), groove: Array.from(demo.groove()), dt: demo.dt_s() });
        last = performance.now();
        loop();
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
      case 'running':
        running = m.value;
        break;
      case 'visible':
        visible = m.value;
        break;
      case 'keep':
        keepRunning = true;
        break;
      case 'step':
        stepOnce = m.seconds;
        break;
      case 'speed':
        speed = m.value;
        break;
      case 'frame':
        frameWanted = true;
        break;
      case 'csv':
        postMessage({ type: 'csv', text: demo.csv(), twin: demo.twin_csv() });
        break;
      default:
        break;
    }
  } catch (e) {
    postMessage({ type: 'error', message: String(e) });
  }
};
