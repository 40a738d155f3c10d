// tetherdem browser demo, page thread: starts two simulation threads (sim-worker.js,
// the wasm core on the pre-settled bed: the tethered run and its untethered twin, one
// per core), keeps them in lockstep by asking both for the same simulated time in
// rounds, and draws the views (views.js), the live plots (plots.js), the study's
// metrics (the core's, run here, over the whole run and up to the first wall
// contact), the run's marked moments with a caption that narrates the latest, a
// timeline that scrubs a finished or paused run (from a light record of frames),
// the run in words, and the readouts; settings.js keeps the settings.

import { applyLimits, defaults, sampleFields, settingsFromUrl, syncControls, writeUrl } from './settings.js';
import { TRACK_WINDOW_S, bindCamera, drawOblique, drawTop, showColourBar } from './views.js';
import { drawPlots } from './plots.js';
import init, { compare_metrics, contract as pageContract } from './pkg/tetherdem_web.js';

const $ = (id) => document.getElementById(id);

let contract = null; // the core's layouts, limits and defaults (wasm `contract()`)
let asked = 0;       // the run last asked for (increments on every restart)
let runCompare = true; // whether the run asked for compares (the twin runs beside it)
let running = true;
let settings = null;
let drawn = -1;      // the round last drawn
let rounds = 0;      // rounds completed
let startFailed = false; // the page could not start (its message stays up)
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
let metrics = null;  // the study's comparison of the pair so far (PairComparison)
let F = null;        // sample field positions, by name (settings.js sampleFields)
let scrub = null;    // the time shown while scrubbing (s); null: the run's latest
let forceRedraw = false; // a size, the camera or the scrub changed: draw again
let narrated = '';   // the mark the caption narrates
let grainDiameter;   // grain diameter of the runs shown (m); undefined: the live preset's
let replayInfo = null; // the recording played, in replay mode: its worker's 'ready' answer
let wordsAt = -Infinity; // when the run in words was last written (ms)
/** Simulated time between the frames kept for scrubbing (s). */
const HISTORY_DT_S = 0.1;
/** At most this many frames are kept; beyond, every other one is dropped. */
const HISTORY_MAX = 1200;
const ROUND_MS = 30; // a round of steps takes at most about this, for ≥ 30 frames a second
const QUEUED = 3;    // rounds in flight: the threads go on with the next while the page draws
const perf = { frames: 0, window: [], shown: 0, rtf: NaN, fps: NaN, drawMs: 0, plotted: -Infinity, measured: -Infinity };
const PLOT_MS = 100; // the plots are redrawn at most this often (ms)

/**
 * One simulation thread (sim-worker.js) with one core run: the tethered run, or in
 * compare mode also its untethered twin, on the other core.
 */
class Sim {
  /** On `script`: sim-worker.js (live) or replay-worker.js (a recording). */
  constructor(script) {
    this.worker = new Worker(new URL(script, import.meta.url), { type: 'module' });
    this.latest = null;  // the last frame of the current run
    this.queue = [];     // its frames not yet shown (a round completes when all runs are there)
    this.shown = null;   // the frame of the last completed round: what is drawn
    this.samples = [];   // one array of contract.sample_fields per output interval
    this.marks = [];     // the run's marked moments (the core's marks)
    this.history = [];   // frames kept for scrubbing: { time, frame, detectors, tether }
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
      // Once the start has failed, its message (with the way back) stays.
      if (!startFailed) showMessage(m.message);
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
  const p = { vx_mm_s: settings.vx, vy_mm_s: settings.vy, sleep: settings.sleep, preset: settings.preset, tether_geometry: settings.geometry };
  return [{ ...p, tethered: settings.tether || settings.compare }, { ...p, tethered: false }];
}

const fmt = (v, d = 1) => (Number.isFinite(v) ? v.toFixed(d) : '–');
const who = (k) => 'ab'[k];

/** The main run's frame last drawn (or, before the first round, its latest), or null. */
function currentFrame() {
  return main && main.current() ? main.shown || main.latest : null;
}

/** Detector `k`'s displacement along axis 0–2 from its start to the last of `samples` (mm). */
function movedMm(samples, k, axis) {
  if (!samples.length) return 0;
  const j = F.pos(k, axis);
  return 1000 * (samples[samples.length - 1][j] - samples[0][j]);
}

/** The time shown (s): the scrubbed one, or the run's latest. */
function shownTime() {
  const f = currentFrame();
  const t = f ? f.time : 0;
  return scrub === null ? t : Math.min(scrub, t);
}

/** The first entries of `list` (sorted by `key`) up to `t`. */
function upTo(list, t, key) {
  let lo = 0, hi = list.length;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (key(list[mid]) <= t + 1e-9) lo = mid + 1; else hi = mid; }
  return lo === list.length ? list : list.slice(0, lo);
}

/** The samples and marks of `sim` up to the time shown. */
function shownSamples(sim) { return scrub === null ? sim.samples : upTo(sim.samples, scrub, (x) => x[F.t_s]); }
function shownMarks(sim) { return scrub === null ? sim.marks : sim.marks.filter((m) => m.t_s <= scrub + 1e-9); }

/** The first side-wall contact of the shown runs: { t, k, wall, untethered }, or null. */
function firstWall() {
  let best = null;
  for (const [sim, untethered] of runCompare ? [[main, false], [twin, true]] : [[main, !settings.tether]]) {
    for (const m of shownMarks(sim)) {
      if (m.kind === 'wall' && (!best || m.t_s < best.t)) best = { t: m.t_s, k: m.detector, wall: m.wall, untethered };
    }
  }
  return best;
}

/** The comparison of the pair as shown (whole run and to the first wall), or null. */
function computeMetrics() {
  const w = firstWall();
  return compare_metrics(flat(shownSamples(twin)), flat(shownSamples(main)), w ? w.t : undefined, grainDiameter);
}

/**
 * One metric's cells for comparison `m` (metrics `mm`, findings `f`): text, and for
 * a ratio that is not meaningful, "n/m" with its reason.
 */
function metricCells(info, mm, f, untetheredSamples) {
  const v = mm[info.key];
  if (info.key === 'max_dev_mm') return [{ text: `${fmt(v.x)} / ${fmt(v.y)} / ${fmt(v.z)}` }];
  if (info.key === 'peak_connection_force_n') return [{ text: fmt(v, 2) }];
  const flags = info.key === 'final_dx_pct' ? f.final_dx_meaningful : f.z_spread_meaningful;
  const axis = info.key === 'final_dx_pct' ? 0 : 2;
  const cells = [0, 1].map((k) => {
    if (flags[who(k)]) return { text: info.key === 'final_dx_pct' ? fmt(v[who(k)]) : fmt(v[who(k)], 2) };
    const moved = Math.abs(movedMm(untetheredSamples, k, axis));
    return {
      text: 'n/m', nm: true,
      reason: `not meaningful: the untethered ${who(k)} moved ${moved.toFixed(1)} mm ${axis ? 'sideways (Z)' : 'forward (X)'}, `
        + `under one grain diameter (${((grainDiameter ?? contract.grain_diameter_m) * 1000).toFixed(0)} mm), so the ratio divides by almost nothing`,
    };
  });
  return [cells[0], { text: ' / ' }, cells[1]];
}

/**
 * Fills table `table` with the metrics of comparison `c`, whole run and to the wall;
 * `short` labels where space is short.
 */
function fillMetricsTable(table, c, wall, untetheredSamples, short) {
  const head = document.createElement('tr');
  const cols = ['', 'whole run'];
  if (wall && c.before_wall) cols.push(`to wall (${wall.t.toFixed(2)} s)`);
  for (const h of cols) { const th = document.createElement('th'); th.scope = 'col'; th.textContent = h; head.append(th); }
  const rows = [head];
  const cut = wall ? upTo(untetheredSamples, wall.t, (x) => x[F.t_s]) : untetheredSamples;
  for (const info of contract.metric_info) {
    const tr = document.createElement('tr');
    const label = document.createElement('td');
    const abbr = document.createElement('abbr');
    abbr.title = info.meaning;
    abbr.textContent = `${short ? info.short : info.label}${info.unit ? ` (${info.unit})` : ''}`;
    label.append(abbr);
    tr.append(label);
    const sets = [[c.whole, c.findings]];
    if (wall && c.before_wall) sets.push([c.before_wall, c.findings_before_wall]);
    sets.forEach(([mm, f], j) => {
      const td = document.createElement('td');
      for (const cell of metricCells(info, mm, f, j ? cut : untetheredSamples)) {
        const span = document.createElement('span');
        span.textContent = cell.text;
        if (cell.nm) { span.className = 'nm'; span.title = cell.reason; span.setAttribute('aria-label', `n/m, ${cell.reason}`); }
        td.append(span);
      }
      tr.append(td);
    });
    rows.push(tr);
  }
  table.replaceChildren(...rows);
}

/** The wall flag's words, short or in full. */
function wallText(wall, full) {
  if (!wall) return full ? 'No detector has touched a side wall: the whole run is free of the walls.' : 'No wall contact yet.';
  const text = `First wall contact: ${who(wall.k)}${wall.untethered && runCompare ? ' (untethered)' : ''}, ${wall.wall} wall, ${wall.t.toFixed(2)} s.`;
  return full ? `${text} After it the walls, not the tether, shape the paths: the right column stops there.` : text;
}

/** The study's metrics (as `tetherdem paper` defines them) in the panel and the card. */
function showMetrics(c) {
  const wall = firstWall();
  const u = shownSamples(twin);
  if (c) {
    fillMetricsTable($('metrics'), c, wall, u, true);
    fillMetricsTable($('summary-metrics'), c, wall, u, false);
  } else {
    $('metrics').replaceChildren();
    $('summary-metrics').replaceChildren();
  }
  for (const [id, full] of [['wall-flag', false], ['summary-wall', true]]) {
    $(id).textContent = wallText(wall, full);
    $(id).title = wallText(wall, true);
    $(id).classList.toggle('hit', Boolean(wall));
  }
}

/** The card's one-line explanations of the metrics. */
function fillExplanations() {
  $('summary-explain').replaceChildren(...contract.metric_info.flatMap((m) => {
    const dt = document.createElement('dt'); dt.textContent = `${m.label}${m.unit ? ` (${m.unit})` : ''}`;
    const dd = document.createElement('dd'); dd.textContent = m.ratio
      ? `${m.meaning}; "n/m" where the untethered detector moved less than a grain.` : m.meaning;
    return [dt, dd];
  }));
}

/** A mark in words: "b hit the front wall at 5.40 s". */
function markWords(m, untethered) {
  const d = m.detector == null ? '' : `${who(m.detector)}${untethered ? ' (untethered)' : ''}`;
  const at = `at ${m.t_s.toFixed(2)} s`;
  switch (m.kind) {
    case 'touchdown': return `${d} touched down ${at}, coming down at ${Math.abs(m.value * 1000).toFixed(0)} mm/s`;
    case 'hop_top': {
      // A hop's top can be below the start: the detectors start a little above the bed.
      const mm = m.value * 1000;
      return `${d} topped a hop ${Math.abs(mm).toFixed(0)} mm ${mm >= 0 ? 'above' : 'below'} its start height ${at}`;
    }
    case 'wall': return `${d} hit the ${m.wall} wall ${at}`;
    case 'taut': return `the tether jerked taut ${at} (${m.value.toFixed(1)} N)`;
    case 'tether_soil': return `the tether first touched the soil ${at}`;
    case 'peak_force': return `the tether's largest pull so far, ${m.value.toFixed(1)} N, came ${at}`;
    default: return '';
  }
}

/** The caption: the latest marked moment up to the time shown. */
function narrate() {
  const all = [...shownMarks(main).map((m) => [m, runCompare ? false : !settings.tether]),
    ...(runCompare ? shownMarks(twin).map((m) => [m, true]) : [])];
  // The peak-force mark moves as the peak grows: the caption follows events.
  const events = all.filter(([m]) => m.kind !== 'peak_force');
  let latest = null;
  for (const e of events) if (!latest || e[0].t_s >= latest[0].t_s) latest = e;
  const text = latest ? markWords(...latest) : 'Waiting for the touchdown.';
  const key = `${text}|${scrub !== null}`;
  if (key === narrated) return;
  narrated = key;
  const p = $('narration');
  p.textContent = latest ? `${latest[0].detector == null ? 'The' : 'Detector'} ${latest[0].detector == null ? text.slice(4) : text}.` : text;
}

/** The run in words: settings, what each detector did, the tether, the metrics. */
function runWords() {
  const t = shownTime();
  const parts = [`Vx ${settings.vx} mm/s, Vy ${settings.vy} mm/s, ${runCompare ? 'tethered against untethered on the same soil' : settings.tether ? 'tethered' : 'untethered'}; t = ${t.toFixed(2)} of ${contract.study_duration_s} s${scrub !== null ? ' (scrubbed)' : ''}.`];
  const describe = (sim, label) => {
    const ms = shownMarks(sim);
    const s = shownSamples(sim);
    for (let k = 0; k < 2; k++) {
      const mine = ms.filter((m) => m.detector === k);
      const down = mine.find((m) => m.kind === 'touchdown');
      const tops = mine.filter((m) => m.kind === 'hop_top');
      const wall = mine.find((m) => m.kind === 'wall');
      const moved = [0, 1, 2].map((i) => movedMm(s, k, i));
      let w = `${label}${who(k)}: `;
      w += down ? `touched down at ${down.t_s.toFixed(2)} s` : 'has not touched down';
      if (tops.length) w += `, ${tops.length} hop${tops.length > 1 ? 's' : ''} (highest ${Math.max(...tops.map((m) => m.value * 1000)).toFixed(0)} mm)`;
      w += wall ? `, hit the ${wall.wall} wall at ${wall.t_s.toFixed(2)} s` : ', no wall';
      w += `; moved ${moved.map((v) => v.toFixed(0)).join(' / ')} mm in X / Y / Z.`;
      parts.push(w);
    }
  };
  describe(main, runCompare ? 'tethered ' : '');
  if (runCompare) describe(twin, 'untethered ');
  const peak = shownMarks(main).find((m) => m.kind === 'peak_force');
  if (runCompare || settings.tether) parts.push(peak ? `Tether: largest pull ${peak.value.toFixed(2)} N at ${peak.t_s.toFixed(2)} s.` : 'Tether: no pull yet.');
  if (runCompare && metrics) {
    const m = metrics.whole;
    parts.push(`Max deviation X / Y / Z ${fmt(m.max_dev_mm.x)} / ${fmt(m.max_dev_mm.y)} / ${fmt(m.max_dev_mm.z)} mm over the whole run`
      + (metrics.first_wall_s != null && metrics.before_wall
        ? `, ${fmt(metrics.before_wall.max_dev_mm.x)} / ${fmt(metrics.before_wall.max_dev_mm.y)} / ${fmt(metrics.before_wall.max_dev_mm.z)} mm up to the first wall contact at ${metrics.first_wall_s.toFixed(2)} s.`
        : '; no wall contact.'));
  }
  return parts.join(' ');
}

/** Writes the run in words, and the plots' accessible names, with their values now. */
function describeRun(now, force) {
  if (!force && now - wordsAt < 500) return;
  wordsAt = now;
  const text = runWords();
  $('run-text').textContent = text;
  const s = shownSamples(main);
  const last = s[s.length - 1];
  if (last) {
    const d = (k) => ['X', 'Y', 'Z'].map((a, i) => `${a} ${movedMm(s, k, i).toFixed(0)}`).join(', ');
    $('plot-disp').setAttribute('aria-label', `Displacement from the start at ${last[F.t_s].toFixed(2)} s: a ${d(0)} mm; b ${d(1)} mm`);
    $('plot-force').setAttribute('aria-label', `Tether connection force at ${last[F.t_s].toFixed(2)} s: a ${last[F.force_a_n].toFixed(3)} N, b ${last[F.force_b_n].toFixed(3)} N; the soil's force on the tether ${last[F.soil_tether_force_n].toFixed(3)} N`);
  }
}

/** The timeline: the time shown over the study's, and how far the run has computed. */
function showTimeline() {
  const f = currentFrame();
  const computed = f ? f.time : 0;
  const end = Math.max(contract.study_duration_s, computed);
  const tl = $('timeline');
  if (Number(tl.max) !== end) tl.max = String(end);
  const t = shownTime();
  if (document.activeElement !== tl || scrub === null) tl.value = String(t);
  tl.style.setProperty('--computed', `${(100 * computed) / end}%`);
  $('timeline-out').textContent = scrub === null
    ? `${t.toFixed(2)} / ${contract.study_duration_s} s`
    : `${t.toFixed(2)} s (run at ${computed.toFixed(2)})`;
  tl.setAttribute('aria-valuetext', `${t.toFixed(2)} seconds of ${contract.study_duration_s}`);
}

/** Shows the run at time `t` (s), pausing it first; past the run's latest, the latest. */
function scrubTo(t) {
  if (running) setRunning(false);
  const f = currentFrame();
  if (!f) return;
  scrub = Math.max(0, Math.min(t, f.time));
  forceRedraw = true;
  perf.measured = -Infinity;
}

/** The frame of `sim` kept nearest before time `t` (s), or its shown one. */
function frameAt(sim, t) {
  if (t === null || !sim.history.length) return sim.shown;
  const h = upTo(sim.history, t, (x) => x.time);
  return h.length ? h[h.length - 1] : sim.history[0];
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
  scrub = null;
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
    sim.marks = [];
    sim.history = [];
    sim.queue = [];
    perf.window = []; // rates restart with the run
    summaryShown = false;
    if ($('summary').open) $('summary').close();
    $('play').textContent = running ? 'Pause' : 'Play'; // not "Keep running" any more
  }
  const n = contract.sample_fields.length;
  for (let i = 0; i < m.samples.length; i += n) sim.samples.push(Array.from(m.samples.subarray(i, i + n)));
  sim.latest = m;
  sim.marks = m.marks;
  // A light record for scrubbing: a frame every HISTORY_DT_S of simulated time.
  const h = sim.history;
  if (!h.length || m.time - h[h.length - 1].time >= HISTORY_DT_S - 1e-9) {
    h.push({ time: m.time, frame: m.frame, detectors: m.detectors, tether: m.tether, touching: m.touching });
    if (h.length > HISTORY_MAX) sim.history = h.filter((_, i) => i % 2 === 0 || i === h.length - 1);
  }
  sim.queue.push(m);
  if (m.failed) {
    // The run keeps what it computed; the controls go back to "Play".
    if (running) setRunning(false);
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
  if (runCompare && scrub === null && (now - perf.measured >= PLOT_MS || ended || !running || runs.some((r) => r.latest.failed))) {
    perf.measured = now;
    metrics = computeMetrics();
    showMetrics(metrics);
  }
  if (ended && !summaryShown) {
    summaryShown = true;
    // Live runs are this page's, not the study's own: the card says which it is.
    const dur = contract.study_duration_s;
    $('summary-title').textContent = replayInfo
      ? `The study's ${dur} s are over (a recording of its native run)`
      : `This live run has reached the study's ${dur} s`;
    $('summary-metrics').hidden = !runCompare;
    $('summary-text').textContent = runCompare
      ? runWords()
      : `The run stopped at ${dur} s, the study's duration. Keep running to go on past it, or reset to start again.`;
    if (!$('summary').open) $('summary').show();
    $('keep').focus();
    // The play button now says what it does at the end.
    $('play').textContent = 'Keep running';
    $('play').setAttribute('aria-label', 'Keep running past the study\'s duration');
  }
  plan(performance.now());
}

/**
 * The line that says what the page runs: the live preset and how far its landing is
 * from the study's full bed, or the recording and that it is one; with the way to
 * the other.
 */
function showSource(ready) {
  const el = $('source-note');
  el.textContent = '';
  if (replayInfo) {
    $('about-source').textContent = `Study replay: ${ready.label}. The engineering runs' native solver computed every `
      + `one of the ${ready.grainTotal.toLocaleString('en')} grains; the recording keeps ten frames per simulated second, `
      + `with the ${ready.grains.toLocaleString('en')} grains near the surface or ever in motion (positions to 0.25 mm, `
      + 'each written again once it moved 2 mm), and the runs\' samples and events in full, so the plots, marks and '
      + 'metrics are the study\'s own. Scrub the timeline, pause, or change the speed; the Study buttons open the other comparisons\' recordings.';
    el.append(`Study replay: a recording of a ${ready.grainTotal.toLocaleString('en')}-grain native run (${ready.label}); not live, the controls show its settings. `,
      link('Back to the live demo', location.pathname));
  } else {
    const p = livePreset();
    const mm = (p.grain_diameter_m * 1000).toFixed(0);
    $('about-source').textContent = `The live bed: the ${p.name} preset, ${ready.grains.toLocaleString('en')} grains of ${mm} mm `
      + `(the study's are 20 mm, about 162,000), ${ready.groove[2]} m deep in a ${ready.groove[0]} m × ${ready.groove[1]} m groove; `
      + `detectors, tether, materials and gravity as in the study. What the preset changes: ${p.changes} `
      + '(see the calibration report, linked under the caption). The run stops at the study\'s 20 s.';
    el.append(`Live: the ${p.name} preset (${ready.grains.toLocaleString('en')} grains of ${mm} mm), computed in your browser; ${p.fidelity}. See `,
      link('the calibration report', 'docs/coarse-graining.html'), '. ');
  }
  offerReplays(el);
}

/** The live preset's description in the contract. */
function livePreset() {
  return contract.presets.find((p) => p.name === settings.preset) || contract.presets[0];
}

/** A link with `text` to `href`. */
function link(text, href) {
  const a = document.createElement('a');
  a.textContent = text;
  a.href = href;
  return a;
}

/** Links to the recorded comparisons that `replay/index.json` lists, if any. */
async function offerReplays(el) {
  let list = [];
  try {
    const res = await fetch('replay/index.json');
    if (res.ok) list = (await res.json()).recordings || [];
  } catch { /* no recordings */ }
  const here = settings.replay;
  // Replaying, a Study button opens its comparison's recording: only where there is one.
  if (here) {
    for (const b of document.querySelectorAll('.presets button')) {
      const file = `replay/replay_c${b.dataset.comparison}.bin`;
      const there = file === here || list.some((r) => r.file === file);
      b.disabled = !there;
      if (!there) b.title = `No recording of comparison ${b.dataset.comparison} yet`;
    }
  }
  const others = list.filter((r) => r.file !== here);
  if (!others.length) return;
  el.append(here ? ' Other recordings: ' : ' Study replay (full scale, recorded): ');
  others.forEach((r, i) => {
    if (i) el.append(', ');
    el.append(link(r.title, `${location.pathname}?replay=${encodeURIComponent(r.file)}`));
  });
  el.append('.');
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
    // The wall time since the last planning: plan() is called with rAF's frame time
    // and with performance.now(), which can be a little later; a negative interval
    // counts as none (else max(goal, t) would drop it and the clock would run fast).
    const wall = Math.max(0, Math.min(0.25, (now - lastIssue) / 1000));
    goal = Math.min(Math.max(goal, t) + settings.speed * wall, t + 0.5);
    // A live round is about ROUND_MS of work; a recording's frames cost nothing.
    wanted = replayInfo ? goal : Math.min(goal, t + Math.max(ROUND_MS / msPerSimS, contract.output_interval_s / 10));
  } else {
    wanted = t;
  }
  lastIssue = Math.max(lastIssue, now);
  const last = inFlight.length ? inFlight[inFlight.length - 1].targets : runs.map((r) => r.latest.steps);
  const targets = runs.map((r) => {
    // A recording's frames are 0.1 s apart: the last one the clock has passed (a
    // live run takes the step nearest the time asked for).
    const steps = replayInfo ? Math.floor(wanted / r.latest.dt + 1e-9) : Math.round(wanted / r.latest.dt);
    return keepRunning ? steps : Math.min(steps, r.latest.studySteps);
  });
  if (targets.every((n, k) => n <= last[k])) return;
  inFlight.push({ targets, time: wanted });
  runs.forEach((r, k) => r.post({ type: 'to', id: asked, steps: targets[k] }));
  plan(now); // and queue the one after
}

function tick(now) {
  plan(now);
  // Redraw only after a new round, or when a size, the camera or the scrub changed:
  // a paused, finished or hidden run costs nothing.
  const ready = main.current() && main.shown && (!runCompare || (twin.current() && twin.shown));
  if (ready && (rounds !== drawn || forceRedraw)) {
    const forced = forceRedraw;
    forceRedraw = false;
    drawn = rounds;
    const t0 = performance.now();
    const latest = main.shown;
    const tShown = shownTime();
    const mf = scrub === null ? main.shown : frameAt(main, scrub);
    const tf = runCompare ? (scrub === null ? twin.shown : frameAt(twin, scrub)) : null;
    const pair = runCompare ? { detectors: tf.detectors, samples: shownSamples(twin) } : null;
    const view = {
      contract, groove, F, samples: shownSamples(main), twin: pair, shade: settings.shade,
      tethered: settings.tether || runCompare, marks: shownMarks(main), twinMarks: runCompare ? shownMarks(twin) : [],
      now: tShown, scrubbing: scrub !== null,
    };
    drawTop($('top-view'), view, mf.frame, mf.detectors, mf.tether, mf.touching);
    drawOblique($('oblique-view'), view, mf.frame, mf.detectors, mf.tether, mf.touching);
    // The plots change slowly: ten times a second is enough, and leaves the cores
    // to the simulation (every plot redraw is also a canvas for the compositor).
    const plotted = forced || now - perf.plotted >= PLOT_MS || !running || atEnd();
    if (plotted) {
      perf.plotted = now;
      drawPlots(view);
      if (scrub !== null && runCompare && now - perf.measured >= PLOT_MS) {
        perf.measured = now;
        metrics = computeMetrics();
        showMetrics(metrics);
      }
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
      showTimeline();
      narrate();
      describeRun(now, forced);
      const s = view.samples;
      const last = s[s.length - 1];
      $('force').textContent = view.tethered && last ? `${last[F.force_a_n].toFixed(3)} / ${last[F.force_b_n].toFixed(3)} N` : 'no tether';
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

/** How long after the last key press a slider moved by keys restarts the run (ms). */
const KEY_COMMIT_MS = 600;

/** Whether `t` takes typed text (where letters and Space are the visitor's own). */
function typing(t) {
  if (!t) return false;
  if (t.isContentEditable || t.tagName === 'TEXTAREA') return true;
  return t.tagName === 'INPUT' && /^(text|search|number|email|url|password|tel)$/.test(t.type);
}

/** Opens or closes the help dialog (modal, focused on its Close button). */
function toggleHelp() {
  const h = $('help');
  if (h.open) h.close();
  else { h.showModal(); $('help-close').focus(); }
}

/** Copies `text` to the clipboard (with a fallback where the API is refused); resolves to success. */
async function copyText(text) {
  try {
    await navigator.clipboard.writeText(text);
    return true;
  } catch {
    const ta = document.createElement('textarea');
    ta.value = text;
    ta.setAttribute('readonly', '');
    ta.style.position = 'fixed';
    ta.style.opacity = '0';
    document.body.append(ta);
    ta.select();
    const ok = document.execCommand('copy');
    ta.remove();
    return ok;
  }
}

/** Names button `b` `done` for a moment after it did its job. */
function confirmButton(b, done) {
  const text = b.dataset.label || b.textContent;
  b.dataset.label = text;
  b.textContent = done;
  setTimeout(() => { b.textContent = text; }, 1500);
}

/**
 * The stage (both views, the timeline and the three plots) as one PNG canvas, at
 * the views' pixel ratio, with a caption line of the settings and the time.
 */
function stagePicture() {
  const stage = document.querySelector('.stage');
  const box = stage.getBoundingClientRect();
  const ratio = Math.min(2, window.devicePixelRatio || 1);
  const out = document.createElement('canvas');
  const footer = 24;
  out.width = Math.round(box.width * ratio);
  out.height = Math.round((box.height + footer) * ratio);
  const g = out.getContext('2d');
  g.fillStyle = '#0f1419';
  g.fillRect(0, 0, out.width, out.height);
  for (const c of stage.querySelectorAll('canvas')) {
    const r = c.getBoundingClientRect();
    if (!r.width || !r.height || !c.width) continue;
    g.drawImage(c, (r.left - box.left) * ratio, (r.top - box.top) * ratio, r.width * ratio, r.height * ratio);
  }
  g.fillStyle = '#e6edf3';
  g.font = `${12 * ratio}px system-ui`;
  if (replayInfo) {
    g.fillText(`tetherdem study replay (recorded, ${replayInfo.grainTotal.toLocaleString('en')} grains): Vx ${settings.vx} mm/s, Vy ${settings.vy} mm/s, t = ${shownTime().toFixed(2)} s`,
      8 * ratio, (box.height + 16) * ratio);
    return out;
  }
  g.fillText(`tetherdem, ${settings.replay ? 'study replay' : `${settings.preset} preset`}: Vx ${settings.vx} mm/s, Vy ${settings.vy} mm/s, ${runCompare ? 'tethered (solid) against untethered (dashed)' : settings.tether ? 'tethered' : 'untethered'}, t = ${shownTime().toFixed(2)} s`,
    8 * ratio, (box.height + 16) * ratio);
  return out;
}

function bindControls() {
  // Dragging shows the value; the run restarts once, on release, or after the last
  // of a series of key presses (every arrow press fires "change").
  const onSlider = (key, id) => {
    const el = $(id);
    let keyAt = -Infinity;
    let pending = 0;
    const commit = () => { clearTimeout(pending); pending = 0; restart(); };
    el.addEventListener('keydown', () => { keyAt = performance.now(); });
    el.addEventListener('input', () => {
      settings[key] = Number(el.value);
      syncControls(settings);
    });
    el.addEventListener('change', () => {
      settings[key] = Number(el.value);
      syncControls(settings);
      if (performance.now() - keyAt < 400) {
        clearTimeout(pending);
        pending = setTimeout(commit, KEY_COMMIT_MS);
      } else {
        commit();
      }
    });
    el.addEventListener('blur', () => { if (pending) commit(); });
  };
  onSlider('vx', 'vx');
  onSlider('vy', 'vy');
  $('tethered').addEventListener('change', () => {
    if (settings.compare) { syncControls(settings); return; } // both runs are shown
    settings.tether = $('tethered').checked;
    syncControls(settings);
    restart();
  });
  $('compare').addEventListener('change', () => {
    settings.compare = $('compare').checked;
    syncControls(settings);
    restart();
  });
  for (const b of document.querySelectorAll('.presets button')) {
    b.addEventListener('click', () => {
      // Replaying, a comparison's button opens its recording (when there is one).
      if (settings.replay) {
        const k = b.dataset.comparison;
        location.search = `?replay=${encodeURIComponent(`replay/replay_c${k}.bin`)}`;
        return;
      }
      settings.vx = Number(b.dataset.vx);
      settings.vy = Number(b.dataset.vy);
      syncControls(settings);
      restart();
    });
  }
  $('step').addEventListener('click', () => {
    scrub = null;
    // One output interval, or one recorded frame.
    stepRequest = Math.max(contract.output_interval_s, main.latest ? main.latest.dt : 0);
    plan(performance.now());
  });
  $('keep').addEventListener('click', () => {
    keepRunning = true;
    $('summary').close();
    if (!running) togglePlay(); // from the run's latest, even if scrubbed back
    plan(performance.now());
  });
  $('summary-close').addEventListener('click', () => { $('summary').close(); });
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
    forceRedraw = true;
  });
  $('play').addEventListener('click', togglePlay);
  // Another live bed is another pair of threads' worth of setup: the page reloads on it.
  $('preset').addEventListener('change', () => {
    settings.preset = $('preset').value;
    writeUrl(settings);
    location.reload();
  });
  // Another tether geometry restarts both runs on the same bed.
  $('geometry').addEventListener('change', () => {
    settings.geometry = $('geometry').value;
    writeUrl(settings);
    restart();
  });
  $('reset-all').addEventListener('click', () => {
    const d = defaults(contract);
    const other = !settings.replay && settings.preset !== d.preset;
    settings = { ...d, replay: settings.replay, compare: settings.replay ? true : d.compare };
    if (other) { writeUrl(settings); location.reload(); return; }
    if (replayInfo) [settings.vx, settings.vy] = replayInfo.speeds;
    syncControls(settings);
    showColourBar($('colour-bar'), settings.shade, groove[2]);
    if (!running) setRunning(true);
    restart();
  });
  $('help-close').addEventListener('click', () => $('help').close());
  $('help-open').addEventListener('click', toggleHelp);
  $('help').addEventListener('close', () => $('help-open').focus());
  // The timeline: dragging (or its arrow keys) pauses and shows that time.
  $('timeline').addEventListener('input', () => scrubTo(Number($('timeline').value)));
  // Keyboard shortcuts wherever the focus is, except in a text field: space
  // play/pause, s step, , and . scrub, r reset, a reset all, c compare, ? help.
  document.addEventListener('keydown', (ev) => {
    const t = ev.target;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    // Escape closes the dialogs wherever the focus is (the modal help closes itself).
    if (ev.key === 'Escape') { if ($('summary').open) $('summary').close(); return; }
    if (typing(t)) return;
    if ($('help').open && ev.key !== '?') return; // the modal help has the keyboard
    const act = (fn) => { ev.preventDefault(); fn(); };
    const click = (id) => act(() => $(id).click());
    if (ev.key === ' ') act(togglePlay); // not the focused button's or box's own Space
    else if (ev.key === 's') click('step');
    else if (ev.key === ',' || ev.key === '.') act(() => scrubTo(shownTime() + (ev.key === ',' ? -0.1 : 0.1)));
    else if (ev.key === 'r') click('reset');
    else if (ev.key === 'a') click('reset-all');
    else if (ev.key === 'c') click('compare');
    else if (ev.key === '?') act(toggleHelp);
  });
  // A focused button or box acts on Space's key-up: the shortcut above had it.
  document.addEventListener('keyup', (ev) => { if (ev.key === ' ' && !typing(ev.target)) ev.preventDefault(); });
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
      save(new Blob([text], { type: 'text/csv' }), `tetherdem_vx${settings.vx}_vy${settings.vy}_${label}.csv`);
    }
  });
  $('copy-link').addEventListener('click', async () => {
    writeUrl(settings);
    confirmButton($('copy-link'), (await copyText(location.href)) ? 'Copied' : 'Copy failed');
  });
  $('copy-text').addEventListener('click', async () => {
    confirmButton($('copy-text'), (await copyText(runWords())) ? 'Copied' : 'Copy failed');
  });
  $('save-png').addEventListener('click', () => {
    stagePicture().toBlob((blob) => {
      if (blob) save(blob, `tetherdem_vx${settings.vx}_vy${settings.vy}_t${shownTime().toFixed(2)}s.png`);
    }, 'image/png');
  });
  // Redraw in every state when a view or a plot changes size (the observers in
  // views.js and plots.js have the new sizes by the next frame).
  const resized = new ResizeObserver(() => { forceRedraw = true; });
  for (const el of document.querySelectorAll('.views canvas, .charts')) resized.observe(el);
  bindCamera($('oblique-view'), () => { forceRedraw = true; });
}

/** Saves `blob` as a download named `name`. */
function save(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** Runs or pauses the simulation; the button is named after what it does next. */
function setRunning(on) {
  running = on;
  if (running) scrub = null; // play goes on from the run's latest
  forceRedraw = true;
  $('play').textContent = running ? 'Pause' : 'Play';
  $('play').setAttribute('aria-label', running ? 'Pause the simulation' : 'Play the simulation');
  perf.window = [];
  plan(performance.now());
}

/** Plays or pauses; at the study's end, keeps running past it. */
function togglePlay() {
  if (atEnd()) {
    keepRunning = true;
    $('summary').close();
    setRunning(true);
    return;
  }
  setRunning(!running);
}

async function start() {
  // The wasm is compiled once, here, and shared with both threads (one compilation
  // and one tier-up instead of three). The page thread runs the core too, for the
  // metrics of the pair (it takes no steps).
  const module = await WebAssembly.compileStreaming(fetch(new URL('./pkg/tetherdem_web_bg.wasm', import.meta.url)));
  await init({ module_or_path: module });
  const { s, notes } = settingsFromUrl(pageContract());
  settings = s;
  const script = settings.replay ? './replay-worker.js' : './sim-worker.js';
  main = new Sim(script);
  twin = new Sim(script);
  contract = (await main.ask('contract', 'contract', { module })).contract;
  applyLimits(contract);
  F = sampleFields(contract);
  fillExplanations();
  $('track-window').textContent = String(TRACK_WINDOW_S);
  syncControls(settings);
  if (notes.length) showMessage(notes.join(' '));
  asked = 1;
  runCompare = settings.compare;
  const [pm, pt] = runParams();
  // Both threads load the bed at once; the twin sends no grains (they are not drawn).
  const replay = settings.replay;
  const [ready] = await Promise.all([
    main.ask('init', 'ready', { id: asked, params: pm, replay, bed: livePreset() }),
    twin.ask('init', 'ready', { id: asked, params: pt, grains: false, module, replay, bed: livePreset() }),
  ]);
  groove = ready.groove;
  grainCount = ready.grainTotal || ready.grains;
  $('grains').textContent = ready.grainTotal
    ? `${ready.grainTotal.toLocaleString('en')} (${ready.grains.toLocaleString('en')} drawn)`
    : `${ready.grains}`;
  grainDiameter = ready.grainDiameter;
  if (replay) {
    replayInfo = ready;
    [settings.vx, settings.vy] = ready.speeds;
    syncControls(settings);
  }
  showSource(ready);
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
    const latest = currentFrame();
    const pair = runCompare && twin && twin.current() ? twin.shown || twin.latest : null;
    return {
      mode: settings && settings.replay ? 'replay' : 'live',
      replay: replayInfo ? { label: replayInfo.label, grains: replayInfo.grainTotal, drawn: replayInfo.grains, bytes: replayInfo.bytes, load_ms: replayInfo.loadMs } : null,
      source_note: document.getElementById('source-note').textContent,
      vx_mm_s: settings ? settings.vx : NaN,
      vy_mm_s: settings ? settings.vy : NaN,
      tethered: settings ? settings.tether : true,
      time_s: latest ? latest.time : 0,
      running,
      grains: grainCount,
      tether_nodes: latest ? latest.tether.length / 3 : 0,
      tether_geometry: latest && latest.params ? latest.params.tether_geometry : null,
      // Grains touching each rod, as drawn (rods on the soil are violet).
      tether_touching: latest && latest.touching ? latest.touching : [],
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
      // The whole run's metrics; `comparison` adds those to the first wall contact.
      metrics: metrics ? metrics.whole : null,
      comparison: metrics,
      marks: main ? main.marks : [],
      twin_marks: twin ? twin.marks : [],
      scrub_s: scrub,
      shown_time_s: main ? shownTime() : 0,
      narration: document.getElementById('narration').textContent,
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
ready.catch((e) => {
  startFailed = true;
  showMessage(`The demo could not start: ${e && e.message ? e.message : e}. `);
  // A recording that cannot be read (a mistyped address): the way back.
  if (new URLSearchParams(location.search).has('replay')) {
    $('message').append(link('Open the live demo instead', location.pathname), '.');
  }
});
