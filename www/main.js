// tetherdem browser demo, page thread: starts two simulation threads (sim-worker.js,
// the wasm core on the pre-settled bed: the tethered run and its untethered twin, one
// per core), keeps them in lockstep by asking both for the same simulated time in
// rounds, and draws the views (views.js), the live plots (plots.js), the study's
// metrics (the core's, run here) and the readouts; settings.js keeps the settings.

import { applyLimits, defaults, settingsFromUrl, syncControls, writeUrl } from './settings.js';
import { drawOblique, drawTop, showColourBar } from './views.js';
import { drawPlots } from './plots.js';
import init, { compare_metrics } from './pkg/tetherdem_web.js';

const $ = (id) => document.getElementById(id);

let contract = null; // the core's layouts, limits and defaults (wasm `contract()`)
let asked = 0;       // the run last asked for (increments on every restart)
let runCompare = true; // whether the run asked for compares (the twin runs beside it)
let running = true;
let settings = null;
let drawn = -1;      // the round last drawn
let rounds = 0;      // rounds completed
let summaryShown = false; // the end-of-study card was shown for this run
let hiddenPaused = false; // the page is hidden, so no steps are asked for
let groove = [1.4, 1.1, 0.15];
let grainCount = 0;
let keepRunning = false; // past the study's end, on the visitor's word
let stepRequest = 0; // simulated seconds of one step while paused (s)
let goal = 0;        // simulated time the wall clock × speed asks for (s)
let lastIssue = 0;   // wall clock of the last round's planning (ms)
let inFlight = [];   // the rounds asked for and not yet complete: { targets, time }
let lastDone = null; // when the last round completed: { at (ms), time (s) }
let msPerSimS = 2000; // measured wall time per simulated second of a round (ms)
let metrics = null;  // the study's metrics of the pair so far
const ROUND_MS = 30; // a round of steps takes at most about this, for ≥ 30 frames a second
const QUEUED = 3;    // rounds in flight: the threads go on with the next while the page draws
const perf = { frames: 0, window: [], shown: 0, rtf: NaN, fps: NaN, drawMs: 0, plotted: -Infinity, measured: -Infinity };
const PLOT_MS = 100; // the plots are redrawn at most this often (ms)

/**
 * One simulation thread (sim-worker.js) with one core run: the tethered run, or in
 * compare mode also its untethered twin, on the other core.
 */
class Sim {
  constructor() {
    this.worker = new Worker(new URL('./sim-worker.js', import.meta.url), { type: 'module' });
    this.latest = null;  // the last frame of the current run
    this.queue = [];     // its frames not yet shown (a round completes when all runs are there)
    this.shown = null;   // the frame of the last completed round: what is drawn
    this.samples = [];   // one array of contract.sample_fields per output interval
    this.waiting = null; // the one request being waited for: { answer, resolve, reject }
    this.csvWaiter = null;
    this.worker.onmessage = (ev) => this.onMessage(ev.data);
    this.worker.onerror = (e) => {
      if (this.waiting) { this.waiting.reject(new Error(e.message)); this.waiting = null; }
    };
  }

  onMessage(m) {
    if (m.type === 'frame') onFrame(this, m);
    else if (m.type === 'csv' && this.csvWaiter) { this.csvWaiter(m.text); this.csvWaiter = null; }
    else if (m.type === 'error') {
      showMessage(m.message);
      if (this.waiting) { this.waiting.reject(new Error(m.message)); this.waiting = null; }
    } else if (this.waiting && m.type === this.waiting.answer) {
      const w = this.waiting;
      this.waiting = null;
      w.resolve(m);
    }
  }

  /** Asks for `type` and waits for the answer of type `answer`. */
  ask(type, answer, payload = {}) {
    return new Promise((resolve, reject) => {
      this.waiting = { answer, resolve, reject };
      this.worker.postMessage({ type, ...payload });
    });
  }

  post(m) { this.worker.postMessage(m); }

  /** Whether its last frame belongs to the current run. */
  current() { return this.latest && this.latest.runId === asked; }
}

let main, twin; // the tethered (or single) run, and the untethered twin

/** The runs of the current mode. */
function sims() {
  return runCompare ? [main, twin] : [main];
}

function showMessage(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = !text;
}

/** The settings of the main run and of the twin. */
function runParams() {
  const p = { vx_mm_s: settings.vx, vy_mm_s: settings.vy, sleep: settings.sleep };
  return [{ ...p, tethered: settings.tether || settings.compare }, { ...p, tethered: false }];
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
  runCompare = settings.compare;
  const [pm, pt] = runParams();
  main.post({ type: 'params', id: asked, params: pm });
  twin.post({ type: 'params', id: asked, params: pt });
  newRun();
  writeUrl(settings);
}

/** Forgets the last run's rounds: the new one starts at t = 0. */
function newRun() {
  for (const sim of [main, twin]) sim.shown = null;
  inFlight = [];
  lastDone = null;
  goal = 0;
  keepRunning = false;
  stepRequest = 0;
  metrics = null;
}

// ---------------------------------------------------------------- lockstep

/** A frame from a simulation thread: keep it if it belongs to the current run. */
function onFrame(sim, m) {
  if (m.runId !== asked) return;
  if (!sim.current()) {
    sim.samples = [];
    sim.queue = [];
    perf.window = []; // rates restart with the run
    summaryShown = false;
    $('summary').hidden = true;
  }
  const n = contract.sample_fields.length;
  for (let i = 0; i < m.samples.length; i += n) sim.samples.push(Array.from(m.samples.subarray(i, i + n)));
  sim.latest = m;
  sim.queue.push(m);
  if (m.failed) {
    // The run keeps what it computed; the controls go back to "Play".
    if (running) togglePlay();
    showMessage(`${sim === twin ? 'The untethered run' : 'The run'} stopped at t = ${m.time.toFixed(2)} s: ${m.failed}. `
      + 'Its data up to then can still be downloaded; choose other speeds or press Reset.');
  }
  const runs = sims();
  if (!runs.every((r) => r.current())) return;
  // A round is complete once every run reached its target (or failed); the frames
  // of a run arrive in order, so the rounds complete in order.
  const done = (rd) => runs.every((r, k) => r.latest.failed || r.latest.steps >= rd.targets[k]);
  if (inFlight.length && !done(inFlight[0])) return;
  if (!inFlight.length && lastDone) return; // a new run's first frames count once
  let rd = null;
  while (inFlight.length && done(inFlight[0])) rd = inFlight.shift();
  // Each run's frame at the round's target: the pair drawn is in lockstep.
  runs.forEach((r, k) => {
    while (r.queue.length > 1 && rd && !r.queue[0].failed && r.queue[0].steps < rd.targets[k]) r.queue.shift();
    r.shown = r.queue.shift() || r.latest;
  });
  const now = performance.now();
  const t = runs[0].latest.time;
  // Throughput: wall time per simulated second between completed rounds.
  if (lastDone && t > lastDone.time && inFlight.length + 1 >= QUEUED) {
    msPerSimS = 0.7 * msPerSimS + 0.3 * ((now - lastDone.at) / (t - lastDone.time));
  }
  lastDone = { at: now, time: t };
  rounds += 1;
  const ended = atEnd();
  // The metrics ten times a second (and at the end, or when stopped): the panel
  // needs no more, and each update costs the page a layout.
  if (runCompare && (now - perf.measured >= PLOT_MS || ended || !running || runs.some((r) => r.latest.failed))) {
    perf.measured = now;
    metrics = compare_metrics(flat(twin.samples), flat(main.samples));
    showMetrics(metrics);
  }
  if (ended && !summaryShown) {
    summaryShown = true;
    $('summary').hidden = !runCompare;
    if (runCompare) $('keep').focus();
  }
  plan(performance.now());
}

/** Samples as one flat Float64Array, for the core's metrics. */
function flat(samples) {
  const n = contract.sample_fields.length;
  const out = new Float64Array(samples.length * n);
  samples.forEach((s, i) => out.set(s, i * n));
  return out;
}

/**
 * Whether the run is held at the end of the study's duration (its step count): the
 * pair shown has reached it (the threads' targets stop there).
 */
function atEnd() {
  const f = main.current() && main.shown;
  return Boolean(!keepRunning && f && f.steps >= f.studySteps);
}

/**
 * Plans the next round: both runs to the same simulated time, what the wall clock
 * × the speed asks for, at most half a second ahead and about ROUND_MS of work, and
 * not past the study's end unless kept running. Paused, hidden, failed or ended,
 * no round is asked for and the threads idle.
 */
function plan(now) {
  const runs = sims();
  if (inFlight.length >= QUEUED || !runs.every((r) => r.current())) return;
  // From the last target asked for (or the runs' time).
  const t = inFlight.length ? inFlight[inFlight.length - 1].time : runs[0].latest.time;
  const failed = runs.some((r) => r.latest.failed);
  let wanted;
  if (failed || hiddenPaused || atEnd()) {
    wanted = t;
    stepRequest = 0;
  } else if (stepRequest > 0) {
    wanted = t + stepRequest;
    stepRequest = 0;
  } else if (running) {
    goal = Math.min(Math.max(goal, t) + settings.speed * Math.min(0.25, (now - lastIssue) / 1000), t + 0.5);
    wanted = Math.min(goal, t + Math.max(ROUND_MS / msPerSimS, contract.output_interval_s / 10));
  } else {
    wanted = t;
  }
  lastIssue = now;
  const last = inFlight.length ? inFlight[inFlight.length - 1].targets : runs.map((r) => r.latest.steps);
  const targets = runs.map((r) => {
    const steps = Math.round(wanted / r.latest.dt);
    return keepRunning ? steps : Math.min(steps, r.latest.studySteps);
  });
  if (targets.every((n, k) => n <= last[k])) return;
  inFlight.push({ targets, time: wanted });
  runs.forEach((r, k) => r.post({ type: 'to', id: asked, steps: targets[k] }));
  plan(now); // and queue the one after
}

function tick(now) {
  plan(now);
  // Redraw only after a new round: a paused, finished or hidden run costs nothing.
  if (main.current() && main.shown && rounds !== drawn && (!runCompare || (twin.current() && twin.shown))) {
    drawn = rounds;
    const t0 = performance.now();
    const latest = main.shown;
    const pair = runCompare ? { detectors: twin.shown.detectors, samples: twin.samples } : null;
    const view = {
      contract, groove, samples: main.samples, twin: pair, shade: settings.shade,
      tethered: settings.tether || runCompare,
    };
    drawTop($('top-view'), view, latest.frame, latest.detectors, latest.tether);
    drawOblique($('oblique-view'), view, latest.frame, latest.detectors, latest.tether);
    // The plots change slowly: ten times a second is enough, and leaves the cores
    // to the simulation (every plot redraw is also a canvas for the compositor).
    const plotted = now - perf.plotted >= PLOT_MS || !running || atEnd();
    if (plotted) {
      perf.plotted = now;
      drawPlots(view);
    }
    perf.drawMs = 0.9 * perf.drawMs + 0.1 * (performance.now() - t0);
    perf.frames += 1;
    // Rates over the last 3 s of wall time (a 1 s window jitters), shown twice a second.
    perf.window.push([now, latest.time, perf.frames]);
    while (perf.window.length > 2 && now - perf.window[0][0] > 3000) perf.window.shift();
    if (now - perf.shown >= 500 && now - perf.window[0][0] >= 900) {
      const [w0, s0, f0] = perf.window[0];
      const elapsed = (now - w0) / 1000;
      perf.rtf = running ? (latest.time - s0) / elapsed : 0;
      perf.fps = (perf.frames - f0) / elapsed;
      perf.shown = now;
      showRates(now - w0 >= 2500);
    }
    if (plotted) {
      $('time').textContent = `${latest.time.toFixed(2)} / ${contract.study_duration_s} s`;
      const lastSample = main.samples[main.samples.length - 1];
      $('force').textContent = view.tethered && lastSample ? `${lastSample[7].toFixed(3)} / ${lastSample[8].toFixed(3)} N` : 'no tether';
    }
  }
  requestAnimationFrame(tick);
}

/**
 * The real-time factor and frame rate; a speed that this machine cannot keep up
 * with (measured over a full window, while running) is marked as such, in the
 * readout and in the speed list.
 */
function showRates(settled) {
  $('rtf').textContent = `×${perf.rtf.toFixed(2)}`;
  $('fps').textContent = `${perf.fps.toFixed(0)} fps`;
  if (!settled || !running || atEnd() || hiddenPaused) return;
  const short = perf.rtf < 0.9 * settings.speed;
  $('rtf').classList.toggle('warn', short);
  $('rtf').title = short ? `this machine reaches ×${perf.rtf.toFixed(2)}, not the ×${settings.speed} chosen` : '';
  const opt = $('speed').selectedOptions[0];
  if (opt) {
    opt.textContent = short ? `${settings.speed}× (×${perf.rtf.toFixed(2)} here)` : `${settings.speed}× real time`;
  }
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
    stepRequest = contract.output_interval_s;
    plan(performance.now());
  });
  $('keep').addEventListener('click', () => {
    keepRunning = true;
    $('summary').hidden = true;
    plan(performance.now());
  });
  $('summary-close').addEventListener('click', () => { $('summary').hidden = true; });
  document.addEventListener('visibilitychange', () => {
    hiddenPaused = document.hidden;
    perf.window = [];
    plan(performance.now());
  });
  $('speed').addEventListener('change', () => {
    settings.speed = Number($('speed').value);
    for (const o of $('speed').options) o.textContent = `${o.value}× real time`;
    $('rtf').classList.remove('warn');
    perf.window = [];
    writeUrl(settings);
  });
  $('shade').addEventListener('change', () => {
    settings.shade = $('shade').value;
    syncControls(settings);
    showColourBar($('colour-bar'), settings.shade, groove[2]);
    drawn = -1;
  });
  $('play').addEventListener('click', togglePlay);
  $('reset-all').addEventListener('click', () => {
    settings = defaults(contract);
    syncControls(settings);
    showColourBar($('colour-bar'), settings.shade, groove[2]);
    if (!running) togglePlay();
    restart();
  });
  $('help-close').addEventListener('click', () => { $('help').hidden = true; });
  $('help-open').addEventListener('click', () => { $('help').hidden = !$('help').hidden; });
  // Keyboard shortcuts, outside the form controls: space play/pause, s step,
  // r reset, a reset all, c compare, ? help.
  document.addEventListener('keydown', (ev) => {
    const t = ev.target;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    // Escape closes the dialogs wherever the focus is (the summary's buttons hold it).
    if (ev.key === 'Escape') { $('help').hidden = true; $('summary').hidden = true; return; }
    if (t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'BUTTON' || t.tagName === 'SUMMARY')) return;
    const click = (id) => { ev.preventDefault(); $(id).click(); };
    if (ev.key === ' ') click('play');
    else if (ev.key === 's') click('step');
    else if (ev.key === 'r') click('reset');
    else if (ev.key === 'a') click('reset-all');
    else if (ev.key === 'c') click('compare');
    else if (ev.key === '?') { ev.preventDefault(); $('help').hidden = !$('help').hidden; }
  });
  $('reset').addEventListener('click', () => {
    asked += 1;
    runCompare = settings.compare;
    main.post({ type: 'reset', id: asked });
    // The twin may hold other settings (single mode): give it the current ones.
    twin.post({ type: 'params', id: asked, params: runParams()[1] });
    newRun();
    showMessage('');
  });
  $('download').addEventListener('click', async () => {
    const runs = runCompare ? [[main, 'tethered'], [twin, 'untethered']] : [[main, settings.tether ? 'tethered' : 'untethered']];
    for (const [sim, label] of runs) {
      const text = await new Promise((resolve) => { sim.csvWaiter = resolve; sim.post({ type: 'csv' }); });
      const blob = new Blob([text], { type: 'text/csv' });
      const a = document.createElement('a');
      a.href = URL.createObjectURL(blob);
      a.download = `tetherdem_vx${settings.vx}_vy${settings.vy}_${label}.csv`;
      document.body.appendChild(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(a.href), 1000);
    }
  });
}

/** Plays or pauses; the button is named after what it does next. */
function togglePlay() {
  running = !running;
  $('play').textContent = running ? 'Pause' : 'Play';
  $('play').setAttribute('aria-label', running ? 'Pause the simulation' : 'Play the simulation');
  perf.window = [];
  plan(performance.now());
}

async function start() {
  // The wasm is compiled once, here, and shared with both threads (one compilation
  // and one tier-up instead of three). The page thread runs the core too, for the
  // metrics of the pair (it takes no steps).
  const module = await WebAssembly.compileStreaming(fetch(new URL('./pkg/tetherdem_web_bg.wasm', import.meta.url)));
  await init({ module_or_path: module });
  main = new Sim();
  twin = new Sim();
  contract = (await main.ask('contract', 'contract', { module })).contract;
  applyLimits(contract);
  const { s, notes } = settingsFromUrl(contract);
  settings = s;
  syncControls(settings);
  if (notes.length) showMessage(notes.join(' '));
  asked = 1;
  runCompare = settings.compare;
  const [pm, pt] = runParams();
  // Both threads load the bed at once; the twin sends no grains (they are not drawn).
  const [ready] = await Promise.all([
    main.ask('init', 'ready', { id: asked, params: pm }),
    twin.ask('init', 'ready', { id: asked, params: pt, grains: false, module }),
  ]);
  groove = ready.groove;
  grainCount = ready.grains;
  $('grains').textContent = `${ready.grains}`;
  showColourBar($('colour-bar'), settings.shade, groove[2]);
  writeUrl(settings);
  bindControls();
  $('play').setAttribute('aria-label', 'Pause the simulation');
  // Ready once the first frame of the run is in.
  await new Promise((resolve) => {
    const wait = () => (main.current() ? resolve() : setTimeout(wait, 20));
    wait();
  });
  lastIssue = performance.now();
  requestAnimationFrame(tick);
}

const ready = start();
window.tetherdem = {
  ready: ready.then(() => true),
  // Wall time each simulation thread has spent stepping (ms), for benchmarks.
  busy: () => [main, twin].map((s) => (s.latest ? s.latest.busyMs : 0)),
  state: () => {
    // The pair last drawn (both at the same step).
    const latest = main && main.current() ? main.shown || main.latest : null;
    const pair = runCompare && twin && twin.current() ? twin.shown || twin.latest : null;
    return {
      vx_mm_s: settings ? settings.vx : NaN,
      vy_mm_s: settings ? settings.vy : NaN,
      tethered: settings ? settings.tether : true,
      time_s: latest ? latest.time : 0,
      running,
      grains: grainCount,
      tether_nodes: latest ? latest.tether.length / 3 : 0,
      realtime_factor: perf.rtf,
      fps: perf.fps,
      draw_ms: perf.drawMs,
      ms_per_sim_s: msPerSimS,
      run_id: latest ? latest.runId : 0,
      // What the core runs in the threads actually have (not the page's controls).
      core: latest ? { ...latest.params, compare: Boolean(pair) } : null,
      failed: latest ? latest.failed || (pair && pair.failed) : null,
      compare: latest ? Boolean(pair) : null,
      ended: atEndSafe(),
      metrics,
      // The threads' state hashes, as of their steps `*_hash_steps` (taken when a
      // thread goes idle and every 16th frame).
      state_hash: latest ? latest.stateHash : null,
      state_hash_steps: latest ? latest.hashSteps : null,
      twin_state_hash: pair ? pair.stateHash : null,
      twin_state_hash_steps: pair ? pair.hashSteps : null,
      steps: latest ? latest.steps : null,
      twin_time_s: pair ? pair.time : null,
      samples: main ? main.samples.length : 0,
      twin_samples: pair ? twin.samples.length : 0,
      awake: latest ? latest.awake : null,
      hidden: hiddenPaused,
      // Whether steps were asked of the simulation threads and not yet all taken.
      worker_running: inFlight.length > 0,
    };
  },
};
function atEndSafe() { return Boolean(main && contract && atEnd()); }
ready.catch((e) => showMessage(`The demo could not start: ${e}`));
