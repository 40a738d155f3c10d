// tetherdem browser demo, page thread: starts the simulation thread (sim-worker.js,
// the wasm core, which loads the pre-settled bed), reads the core's contract from it,
// and draws the views (views.js), the live plots (plots.js) and the readouts from the
// frames it sends; settings.js keeps the visitor's settings.

import { applyLimits, defaults, settingsFromUrl, syncControls, writeUrl } from './settings.js';
import { drawOblique, drawTop } from './views.js';
import { drawPlots } from './plots.js';

const $ = (id) => document.getElementById(id);

let worker;          // the simulation thread
let contract = null; // the core's layouts, limits and defaults (wasm `contract()`)
let asked = 0;       // the run last asked for (increments on every restart)
let running = true;
let settings = null;
let samples = [];    // one array of contract.sample_fields per output interval
let twinSamples = []; // the same for the untethered twin (compare mode)
let drawn = 0;       // the frame last drawn (its seq)
let summaryShown = false; // the end-of-study card was shown for this run
let hiddenPaused = false; // the page is hidden, so the worker was told to idle
let groove = [1.4, 1.1, 0.15];
let grainCount = 0;
let latest = null;   // the last frame of the current run
let csvWaiter = null;
const perf = { frames: 0, window: [], shown: 0, rtf: NaN, fps: NaN };

function showMessage(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = !text;
}

function params() {
  return { vx_mm_s: settings.vx, vy_mm_s: settings.vy, tethered: settings.tether, compare: settings.compare };
}

const fmt = (v, d = 1) => (Number.isFinite(v) ? v.toFixed(d) : '–');

/** The study's metrics (as `tetherdem paper` defines them) in the panel and the card. */
function showMetrics(m) {
  const rows = m ? [
    ['max deviation X / Y / Z', `${fmt(m.max_dev_mm.x)} / ${fmt(m.max_dev_mm.y)} / ${fmt(m.max_dev_mm.z)} mm`],
    ['final ΔX a / b', `${fmt(m.final_dx_pct.a)} / ${fmt(m.final_dx_pct.b)} %`],
    ['Z spread ratio a / b', `${fmt(m.z_spread_ratio.a, 2)} / ${fmt(m.z_spread_ratio.b, 2)}`],
    ['peak connection force', `${fmt(m.peak_connection_force_n, 2)} N`],
  ] : [];
  ['m-dev', 'm-final', 'm-spread', 'm-force'].forEach((id, k) => { $(id).textContent = rows[k] ? rows[k][1] : '–'; });
  $('summary-metrics').replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = document.createElement('dt'); dt.textContent = k;
    const dd = document.createElement('dd'); dd.textContent = v;
    return [dt, dd];
  }));
}

/** Restarts the run with the current settings from the same bed. */
function restart() {
  showMessage(''); // a note about the address no longer applies
  asked += 1;
  worker.postMessage({ type: 'params', id: asked, params: params() });
  writeUrl(settings);
}

// ---------------------------------------------------------------- loop

/** A frame from the simulation thread: keep it if it belongs to the current run. */
function onFrame(m) {
  if (m.runId !== asked) return;
  if (!latest || latest.runId !== m.runId) {
    samples = [];
    twinSamples = [];
    perf.window = []; // rates restart with the run
    summaryShown = false;
    $('summary').hidden = true;
  }
  const n = contract.sample_fields.length;
  for (let i = 0; i < m.samples.length; i += n) samples.push(Array.from(m.samples.subarray(i, i + n)));
  for (let i = 0; i < m.twinSamples.length; i += n) twinSamples.push(Array.from(m.twinSamples.subarray(i, i + n)));
  showMetrics(m.metrics);
  if (m.ended && !summaryShown) {
    summaryShown = true;
    $('summary').hidden = !m.compare;
    if (m.compare) $('keep').focus();
  }
  if (m.failed && !(latest && latest.failed)) {
    showMessage(`The run stopped: ${m.failed}. Its data up to then can still be downloaded; change a setting or press Reset.`);
  }
  latest = m;
}

function tick(now) {
  worker.postMessage({ type: 'frame' });
  // Redraw only for a new frame: a paused, finished or hidden run costs nothing.
  if (latest && latest.seq !== drawn) {
    drawn = latest.seq;
    const twin = latest.compare ? { detectors: latest.twinDetectors, samples: twinSamples } : null;
    const view = { contract, groove, samples, twin, shade: settings.shade, tethered: settings.tether || settings.compare };
    drawTop($('top-view'), view, latest.frame, latest.detectors, latest.tether);
    drawOblique($('oblique-view'), view, latest.frame, latest.detectors, latest.tether);
    drawPlots(view);
    perf.frames += 1;
    // Rates over the last 3 s of wall time (a 1 s window jitters with the worker's
    // stepping chunks), shown twice a second.
    perf.window.push([now, latest.time, perf.frames]);
    while (perf.window.length > 2 && now - perf.window[0][0] > 3000) perf.window.shift();
    if (now - perf.shown >= 500 && now - perf.window[0][0] >= 900) {
      const [w0, s0, f0] = perf.window[0];
      const elapsed = (now - w0) / 1000;
      perf.rtf = running ? (latest.time - s0) / elapsed : 0;
      perf.fps = (perf.frames - f0) / elapsed;
      perf.shown = now;
      $('rtf').textContent = `×${perf.rtf.toFixed(2)}`;
      $('fps').textContent = `${perf.fps.toFixed(0)} fps`;
    }
    $('time').textContent = `${latest.time.toFixed(2)} / ${contract.study_duration_s} s`;
    const lastSample = samples[samples.length - 1];
    $('force').textContent = (settings.tether || settings.compare) && lastSample ? `${lastSample[7].toFixed(3)} / ${lastSample[8].toFixed(3)} N` : 'no tether';
  }
  requestAnimationFrame(tick);
}

function bindControls() {
  // Dragging shows the value; the run restarts once, on release (or a key press).
  const onSlider = (key, id) => {
    $(id).addEventListener('input', () => {
      settings[key] = Number($(id).value);
      syncControls(settings);
    });
    $(id).addEventListener('change', () => {
      settings[key] = Number($(id).value);
      syncControls(settings);
      restart();
    });
  };
  onSlider('vx', 'vx');
  onSlider('vy', 'vy');
  $('tethered').addEventListener('change', () => { settings.tether = $('tethered').checked; restart(); });
  $('compare').addEventListener('change', () => {
    settings.compare = $('compare').checked;
    syncControls(settings);
    restart();
  });
  for (const b of document.querySelectorAll('.presets button')) {
    b.addEventListener('click', () => {
      settings.vx = Number(b.dataset.vx);
      settings.vy = Number(b.dataset.vy);
      syncControls(settings);
      restart();
    });
  }
  $('step').addEventListener('click', () => {
    worker.postMessage({ type: 'step', seconds: contract.output_interval_s });
  });
  $('keep').addEventListener('click', () => {
    worker.postMessage({ type: 'keep' });
    $('summary').hidden = true;
  });
  $('summary-close').addEventListener('click', () => { $('summary').hidden = true; });
  document.addEventListener('visibilitychange', () => {
    hiddenPaused = document.hidden;
    worker.postMessage({ type: 'visible', value: !document.hidden });
  });
  $('speed').addEventListener('change', () => {
    settings.speed = Number($('speed').value);
    worker.postMessage({ type: 'speed', value: settings.speed });
    writeUrl(settings);
  });
  $('shade').addEventListener('change', () => {
    settings.shade = $('shade').value;
    $('legend-shade').textContent = `grains coloured by ${settings.shade}`;
  });
  $('play').addEventListener('click', togglePlay);
  $('reset-all').addEventListener('click', () => {
    settings = { ...defaults(contract), shade: 'height' };
    $('shade').value = 'height';
    $('legend-shade').textContent = 'grains coloured by height';
    syncControls(settings);
    worker.postMessage({ type: 'speed', value: settings.speed });
    if (!running) togglePlay();
    restart();
  });
  $('help-close').addEventListener('click', () => { $('help').hidden = true; });
  // Keyboard shortcuts, outside the form controls: space play/pause, s step,
  // r reset, a reset all, c compare, ? help.
  document.addEventListener('keydown', (ev) => {
    const t = ev.target;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    if (t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'BUTTON' || t.tagName === 'SUMMARY')) return;
    const click = (id) => { ev.preventDefault(); $(id).click(); };
    if (ev.key === ' ') click('play');
    else if (ev.key === 's') click('step');
    else if (ev.key === 'r') click('reset');
    else if (ev.key === 'a') click('reset-all');
    else if (ev.key === 'c') click('compare');
    else if (ev.key === '?') { ev.preventDefault(); $('help').hidden = !$('help').hidden; }
    else if (ev.key === 'Escape') { $('help').hidden = true; $('summary').hidden = true; }
  });
  $('reset').addEventListener('click', () => {
    asked += 1;
    worker.postMessage({ type: 'reset', id: asked });
    showMessage('');
  });
  $('download').addEventListener('click', async () => {
    const text = await new Promise((resolve) => { csvWaiter = resolve; worker.postMessage({ type: 'csv' }); });
    const blob = new Blob([text], { type: 'text/csv' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `tetherdem_vx${settings.vx}_vy${settings.vy}_${settings.tether ? 'tethered' : 'untethered'}.csv`;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  });
}

/** Plays or pauses; the button is named after what it does next. */
function togglePlay() {
  running = !running;
  worker.postMessage({ type: 'running', value: running });
  $('play').textContent = running ? 'Pause' : 'Play';
  perf.window = [];
}

/** Asks the simulation thread for `type` and waits for its answer of `answer`. */
function ask(type, answer, payload = {}) {
  return new Promise((resolve, reject) => {
    waiting = { answer, resolve, reject };
    worker.postMessage({ type, ...payload });
  });
}
let waiting = null;  // the one request being waited for: { answer, resolve, reject }

async function main() {
  worker = new Worker(new URL('./sim-worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = (ev) => {
    const m = ev.data;
    if (m.type === 'frame') onFrame(m);
    else if (m.type === 'csv' && csvWaiter) { csvWaiter(m.text); csvWaiter = null; }
    else if (m.type === 'error') {
      showMessage(m.message);
      if (waiting) { waiting.reject(new Error(m.message)); waiting = null; }
    } else if (waiting && m.type === waiting.answer) {
      const w = waiting;
      waiting = null;
      w.resolve(m);
    }
  };
  worker.onerror = (e) => {
    if (waiting) { waiting.reject(new Error(e.message)); waiting = null; }
  };
  contract = (await ask('contract', 'contract')).contract;
  applyLimits(contract);
  const { s, notes } = settingsFromUrl(contract);
  settings = { ...s, shade: 'height' };
  syncControls(settings);
  if (notes.length) showMessage(notes.join(' '));
  asked = 1;
  const ready = await ask('init', 'ready', { id: asked, params: params() });
  groove = ready.groove;
  grainCount = ready.grains;
  $('grains').textContent = `${ready.grains}`;
  worker.postMessage({ type: 'speed', value: settings.speed });
  writeUrl(settings);
  bindControls();
  // Ready once the first frame of the run is in.
  await new Promise((resolve) => {
    const wait = () => (latest ? resolve() : (worker.postMessage({ type: 'frame' }), setTimeout(wait, 20)));
    wait();
  });
  requestAnimationFrame(tick);
}

const ready = main();
window.tetherdem = {
  ready: ready.then(() => true),
  state: () => ({
    vx_mm_s: settings ? settings.vx : NaN,
    vy_mm_s: settings ? settings.vy : NaN,
    tethered: settings ? settings.tether : true,
    time_s: latest ? latest.time : 0,
    running,
    grains: grainCount,
    tether_nodes: latest ? latest.tether.length / 3 : 0,
    realtime_factor: perf.rtf,
    fps: perf.fps,
    run_id: latest ? latest.runId : 0,
    // The parameters the core run in the worker actually has (not the page's controls).
    core: latest ? latest.params : null,
    failed: latest ? latest.failed : null,
    compare: latest ? latest.compare : null,
    ended: latest ? latest.ended : false,
    metrics: latest ? latest.metrics : null,
    state_hash: latest ? latest.stateHash : null,
    twin_state_hash: latest ? latest.twinStateHash : null,
    samples: samples.length,
    twin_samples: twinSamples.length,
    hidden: hiddenPaused,
    // Whether the simulation thread itself was running at the last frame.
    worker_running: latest ? latest.running : null,
  }),
};
ready.catch((e) => showMessage(`The demo could not start: ${e}`));
