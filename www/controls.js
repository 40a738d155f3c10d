// tetherdem browser demo, page thread: the controls: the sliders, toggles, preset and
// study buttons, play/pause, step, reset, speed and shading, the timeline's scrubbing,
// the keyboard shortcuts and the help dialog; each changes the settings or the run.

import { state } from './state.js';
import { $, showMessage } from './dom.js';
import { defaults, syncControls, urlFor, writeUrl } from './settings.js';
import { bindStory } from './story.js';
import { showColourBar } from './views.js';
import { bindCamera } from './view-oblique.js';
import { atEnd, newRun, plan, restart, runParams, setRunning, showPlayLabel } from './lockstep.js';
import { scrubTo, shownTime } from './timeline.js';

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

/** Plays or pauses; at the run's end, replays it from t = 0. */
function togglePlay() {
  if (atEnd()) {
    $('summary').close();
    $('reset').click();
    setRunning(true);
    return;
  }
  setRunning(!state.running);
}

/** Binds the controls, the shortcuts and the redraws on a resize or a turn of the camera. */
export function bindControls() {
  // Dragging shows the value; the run restarts once, on release, or after the last
  // of a series of key presses (every arrow press fires "change").
  const onSlider = (key, id) => {
    const el = $(id);
    let keyAt = -Infinity;
    let pending = 0;
    const commit = () => { clearTimeout(pending); pending = 0; restart(); };
    el.addEventListener('keydown', () => { keyAt = performance.now(); });
    el.addEventListener('input', () => {
      state.settings[key] = Number(el.value);
      syncControls(state.settings);
    });
    el.addEventListener('change', () => {
      state.settings[key] = Number(el.value);
      syncControls(state.settings);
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
    if (state.settings.compare) { syncControls(state.settings); return; } // both runs are shown
    state.settings.tether = $('tethered').checked;
    syncControls(state.settings);
    restart();
  });
  $('compare').addEventListener('change', () => {
    state.settings.compare = $('compare').checked;
    syncControls(state.settings);
    restart();
  });
  for (const b of document.querySelectorAll('.presets button')) {
    b.addEventListener('click', () => {
      // Replaying, a comparison's button opens its recording (when there is one).
      if (state.settings.replay) {
        location.href = urlFor({ ...state.settings, replay: `replay/replay_c${b.dataset.comparison}.bin` });
        return;
      }
      state.settings.vx = Number(b.dataset.vx);
      state.settings.vy = Number(b.dataset.vy);
      syncControls(state.settings);
      restart();
    });
  }
  $('step').addEventListener('click', () => {
    state.scrub = null;
    // One output interval, or one recorded frame.
    state.stepRequest = state.replayInfo ? state.replayInfo.frameSpacing
      : Math.max(state.contract.output_interval_s, state.main.latest ? state.main.latest.dt : 0);
    plan(performance.now());
  });
  $('keep').addEventListener('click', () => {
    state.keepRunning = true;
    $('summary').close();
    if (!state.running) togglePlay(); // from the run's latest, even if scrubbed back
    showPlayLabel(); // Pause again, not Replay
    plan(performance.now());
  });
  $('summary-close').addEventListener('click', () => { $('summary').close(); });
  document.addEventListener('visibilitychange', () => {
    state.hiddenPaused = document.hidden;
    state.perf.window = [];
    plan(performance.now());
  });
  $('speed').addEventListener('change', () => {
    state.settings.speed = Number($('speed').value);
    for (const o of $('speed').options) o.textContent = `${o.value}× real time`;
    $('rtf').classList.remove('warn');
    state.perf.window = [];
    writeUrl(state.settings);
  });
  $('shade').addEventListener('change', () => {
    state.settings.shade = $('shade').value;
    syncControls(state.settings);
    showColourBar($('colour-bar'), state.settings.shade, state.groove[2]);
    state.forceRedraw = true;
  });
  $('play').addEventListener('click', togglePlay);
  bindStory(togglePlay);
  // Another live bed is another pair of threads' worth of setup: the page reloads on it.
  $('preset').addEventListener('change', () => {
    state.settings.preset = $('preset').value;
    writeUrl(state.settings);
    location.reload();
  });
  // Another tether geometry restarts both runs on the same bed.
  $('geometry').addEventListener('change', () => {
    state.settings.geometry = $('geometry').value;
    writeUrl(state.settings);
    restart();
  });
  $('reset-all').addEventListener('click', () => {
    const d = defaults(state.contract);
    const other = !state.settings.replay && state.settings.preset !== d.preset;
    state.settings = { ...d, replay: state.settings.replay, compare: state.settings.replay ? true : d.compare };
    if (other) { writeUrl(state.settings); location.reload(); return; }
    if (state.replayInfo) [state.settings.vx, state.settings.vy] = state.replayInfo.speeds;
    syncControls(state.settings);
    showColourBar($('colour-bar'), state.settings.shade, state.groove[2]);
    if (!state.running) setRunning(true);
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
    state.asked += 1;
    state.runCompare = state.settings.compare;
    state.main.post({ type: 'reset', id: state.asked });
    // The twin may hold other settings (single mode): give it the current ones.
    state.twin.post({ type: 'params', id: state.asked, params: runParams()[1] });
    newRun();
    showMessage('');
  });
  // Redraw in every state when a view or a plot changes size (the observers in
  // views.js and plots.js have the new sizes by the next frame).
  const resized = new ResizeObserver(() => { state.forceRedraw = true; });
  for (const el of document.querySelectorAll('#top-view, #oblique-view, .charts')) resized.observe(el);
  bindCamera($('oblique-view'), () => { state.forceRedraw = true; });
}
