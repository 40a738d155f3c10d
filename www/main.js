// tetherdem browser demo, page thread: the entry point. It starts two simulation
// threads (sim-worker.js, the wasm core on the pre-settled bed: the tethered run and
// its untethered twin, one per core; replay-worker.js for a study recording), wires
// the page's modules together and runs the frame loop. The page's parts, one job each:
// state.js (the page's state), lockstep.js (the two threads in lockstep), render.js
// (the frame loop), views.js, view-top.js and view-oblique.js (the views), plots.js
// (the live plots), metrics.js (the study's metrics and the end card), timeline.js
// (the time shown and scrubbing), words.js (the caption and the run in words),
// controls.js (buttons, sliders, shortcuts, help), share.js (CSV, link, text, PNG),
// source.js (live or recorded, and the way to the other), story.js (the headline,
// badge, key numbers, call to action and panel) and settings.js (the settings and
// the page address). window.tetherdem is what the tests read.

import init, { contract as pageContract } from './pkg/tetherdem_web.js';
import { state } from './state.js';
import { $, link, showMessage } from './dom.js';
import { applyLimits, sampleFields, settingsFromUrl, syncControls, writeUrl } from './settings.js';
import { MAX_PIXELS, TRACK_WINDOW_S, showColourBar } from './views.js';
import { Sim, atEnd, currentFrame, onRound, runParams, showPlayLabel } from './lockstep.js';
import { mergeClose, readableMarks, shownTime } from './timeline.js';
import { fillExplanations, showRound } from './metrics.js';
import { livePreset, showSource } from './source.js';
import { setPanel, showStory } from './story.js';
import { bindControls } from './controls.js';
import { bindShare } from './share.js';
import { tick } from './render.js';

// After each round: the metrics (ten times a second) and, at the study's end, its card.
onRound(showRound);

/** Starts the page: the wasm, the two threads on the bed, the controls, then the frame loop. */
async function start() {
  // The wasm is compiled once, here, and shared with both threads (one compilation
  // and one tier-up instead of three). The page thread runs the core too, for the
  // metrics of the pair (it takes no steps).
  const module = await WebAssembly.compileStreaming(fetch(new URL('./pkg/tetherdem_web_bg.wasm', import.meta.url)));
  await init({ module_or_path: module });
  const { s, notes } = settingsFromUrl(pageContract());
  state.settings = s;
  // The page opens on the full-scale recording; where none is served, on the live run.
  // (replay/index.json lists the recordings served).
  const listed = (r) => (r.ok ? r.json().then((j) => (j.recordings || []).some((x) => x.file === s.replay)) : false);
  if (s.defaultSource && !(await fetch('replay/index.json').then(listed).catch(() => false))) {
    notes.push(`No full-scale recording is served here (${s.replay}); running the live approximation instead.`);
    s.replay = undefined;
  }
  const script = s.replay ? './replay-worker.js' : './sim-worker.js';
  const main = new Sim(script), twin = new Sim(script);
  state.main = main;
  state.twin = twin;
  const { contract } = await main.ask('contract', 'contract', { module });
  state.contract = contract;
  applyLimits(contract);
  state.F = sampleFields(contract);
  fillExplanations();
  $('track-window').textContent = String(TRACK_WINDOW_S);
  syncControls(state.settings);
  if (notes.length) showMessage(notes.join(' '));
  state.asked = 1;
  state.runCompare = state.settings.compare;
  const [pm, pt] = runParams();
  // Both threads load the bed at once; the twin sends no grains (they are not drawn).
  const replay = state.settings.replay;
  const [ready] = await Promise.all([
    main.ask('init', 'ready', { id: state.asked, params: pm, replay, bed: livePreset() }),
    twin.ask('init', 'ready', { id: state.asked, params: pt, grains: false, module, replay, bed: livePreset() }),
  ]);
  state.groove = ready.groove;
  state.grainCount = ready.grainTotal || ready.grains;
  $('grains').textContent = ready.grainTotal
    ? `${ready.grainTotal.toLocaleString('en')} (${ready.grains.toLocaleString('en')} drawn)`
    : `${ready.grains}`;
  state.grainDiameter = ready.grainDiameter;
  if (replay) {
    state.replayInfo = ready;
    // A recording can be scrubbed to any of its drawn steps (a live run, to its kept frames).
    $('timeline').step = String(ready.dt);
    [state.settings.vx, state.settings.vy] = ready.speeds;
    syncControls(state.settings);
  }
  showSource(ready);
  showStory();
  setPanel(s.panel);
  showColourBar($('colour-bar'), state.settings.shade, state.groove[2]);
  writeUrl(state.settings);
  bindControls();
  bindShare();
  // A first visit opens paused on the recording, with the call to action over the scene.
  if (s.firstVisit && replay) {
    state.running = false;
    $('cta').hidden = false;
  }
  showPlayLabel();
  // Ready once the first frame of the run is in.
  await new Promise((resolve) => {
    const wait = () => (main.current() ? resolve() : setTimeout(wait, 20));
    wait();
  });
  state.lastIssue = performance.now();
  requestAnimationFrame(tick);
}

const ready = start();
window.tetherdem = {
  ready: ready.then(() => true),
  // Wall time each simulation thread has spent stepping (ms), for benchmarks.
  busy: () => [state.main, state.twin].map((s) => (s.latest ? s.latest.busyMs : 0)),
  state: () => {
    const { settings, main, twin, perf, replayInfo, metrics } = state;
    // The pair last drawn (both at the same step).
    const latest = currentFrame();
    const pair = state.runCompare && twin && twin.current() ? twin.shown || twin.latest : null;
    return {
      mode: settings && settings.replay ? 'replay' : 'live',
      replay: replayInfo ? { label: replayInfo.label, grains: replayInfo.grainTotal, drawn: replayInfo.grains, bytes: replayInfo.bytes, load_ms: replayInfo.loadMs,
        frame_spacing_s: replayInfo.frameSpacing, step_s: replayInfo.dt } : null,
      source_note: document.getElementById('source-note').textContent,
      badge: document.getElementById('badge').textContent,
      approx_note: document.getElementById('approx').hidden ? '' : document.getElementById('approx').textContent,
      panel_open: state.panelOpen,
      vx_mm_s: settings ? settings.vx : NaN,
      vy_mm_s: settings ? settings.vy : NaN,
      tethered: settings ? settings.tether : true,
      time_s: latest ? latest.time : 0,
      running: state.running,
      grains: state.grainCount,
      tether_nodes: latest ? latest.tether.length / 3 : 0,
      // The detectors of the frame last drawn: centres of a and b (m), attitudes, radii.
      detectors: latest ? Array.from(latest.detectors) : [],
      tether_geometry: latest && latest.params ? latest.params.tether_geometry : null,
      // Grains touching each rod, as drawn (rods on the soil are violet).
      tether_touching: latest && latest.touching ? latest.touching : [],
      realtime_factor: perf.rtf,
      fps: perf.fps,
      draw_ms: perf.drawMs,
      view_max_pixels: MAX_PIXELS,
      ms_per_sim_s: state.msPerSimS,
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
      // The marks narrated and drawn (small hops left out), and those the plots draw.
      readable_marks: main && main.samples.length ? readableMarks(main) : [],
      readable_twin_marks: twin && twin.samples.length ? readableMarks(twin) : [],
      plot_marks: main && main.samples.length ? mergeClose(readableMarks(main)) : [],
      scrub_s: state.scrub,
      shown_time_s: main ? shownTime() : 0,
      narration: document.getElementById('narration').textContent,
      label_boxes: state.labelBoxes,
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
      hidden: state.hiddenPaused,
      // Whether steps were asked of the simulation threads and not yet all taken.
      worker_running: state.inFlight.length > 0,
    };
  },
};
function atEndSafe() { return Boolean(state.main && state.contract && atEnd()); }
ready.catch((e) => {
  state.startFailed = true;
  showMessage(`The demo could not start: ${e && e.message ? e.message : e}. `);
  // A recording that cannot be read (a mistyped address): the way back.
  if (new URLSearchParams(location.search).has('replay')) {
    $('message').append(link('Open the live demo instead', `${location.pathname}?live=1`), '.');
  }
});
