// tetherdem browser demo, page thread: the time shown and the timeline that scrubs a
// finished or paused run: what is shown of the run at that time (its samples, marks
// and the frames kept for scrubbing), and the timeline's slider and readout.

import { state } from './state.js';
import { $ } from './dom.js';
import { currentFrame, seekRecording, setRunning } from './lockstep.js';

/** The time shown (s): the scrubbed one, or the run's latest. */
export function shownTime() {
  const f = currentFrame();
  // Between a recording's seek and its first frame, the time sought.
  if (!f) return state.scrub ?? 0;
  const t = f.time;
  return state.scrub === null ? t : Math.min(state.scrub, t);
}

/** The first entries of `list` (sorted by `key`) up to `t`. */
export function upTo(list, t, key) {
  let lo = 0, hi = list.length;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (key(list[mid]) <= t + 1e-9) lo = mid + 1; else hi = mid; }
  return lo === list.length ? list : list.slice(0, lo);
}

/** The samples and marks of `sim` up to the time shown. */
export function shownSamples(sim) { return state.scrub === null ? sim.samples : upTo(sim.samples, state.scrub, (x) => x[state.F.t_s]); }
export function shownMarks(sim) { return state.scrub === null ? sim.marks : sim.marks.filter((m) => m.t_s <= state.scrub + 1e-9); }

/** The frame of `sim` kept nearest before time `t` (s), or its shown one. */
export function frameAt(sim, t) {
  if (t === null || !sim.history.length) return sim.shown;
  const h = upTo(sim.history, t, (x) => x.time);
  return h.length ? h[h.length - 1] : sim.history[0];
}

/** The end of the run that can be shown (s): a recording's whole run, or how far a live one has computed. */
function computedTime(f) {
  if (!f) return 0;
  return state.replayInfo ? Math.max(f.time, f.studySteps * f.dt) : f.time;
}

/** The timeline: the time shown over the study's, and how far the run has computed. */
export function showTimeline() {
  const { contract } = state;
  const f = currentFrame();
  const computed = computedTime(f);
  const end = Math.max(contract.study_duration_s, computed);
  const tl = $('timeline');
  if (Number(tl.max) !== end) tl.max = String(end);
  const t = shownTime();
  if (document.activeElement !== tl || state.scrub === null) tl.value = String(t);
  tl.style.setProperty('--computed', `${(100 * computed) / end}%`);
  $('timeline-out').textContent = state.scrub === null || state.replayInfo
    ? `${t.toFixed(2)} / ${contract.study_duration_s} s`
    : `${t.toFixed(2)} s (run at ${computed.toFixed(2)})`;
  tl.setAttribute('aria-valuetext', `${t.toFixed(2)} seconds of ${contract.study_duration_s}`);
}

/**
 * Shows the run at time `t` (s), pausing it first: any time of a recording (played on
 * from there), a live run's kept frames up to its latest.
 */
export function scrubTo(t) {
  if (state.running) setRunning(false);
  // A recording is the same whole run whichever seek its last frame answered.
  const f = state.replayInfo ? state.main.latest : currentFrame();
  if (!f) return;
  const to = Math.max(0, Math.min(t, computedTime(f)));
  $('cta').hidden = true; // the user has found the controls
  if (state.replayInfo) seekRecording(to);
  state.scrub = to;
  state.forceRedraw = true;
  state.perf.measured = -Infinity;
}

/** Hops that rise less than this above their lift-off are not narrated or marked (m). */
export const HOP_MIN_M = 0.003;
/** Marks of one kind closer in time than this are drawn on the plots as one (s). */
export const CLUSTER_S = 0.3;

/**
 * The marks of `sim` up to the time shown that read right: each hop top with its rise
 * above the lowest point since the detector's previous touchdown or hop top
 * (`rise_m`), and those under HOP_MIN_M left out.
 */
export function readableMarks(sim) {
  const { F } = state;
  const s = sim.samples;
  if (!s.length) return [];
  const since = [-Infinity, -Infinity];
  const out = [];
  for (const m of shownMarks(sim)) {
    const k = m.detector;
    if (m.kind === 'touchdown' && k != null) since[k] = m.t_s;
    if (m.kind !== 'hop_top' || k == null) { out.push(m); continue; }
    const j = F.pos(k, 1);
    const top = s[0][j] + m.value;
    let low = top;
    const seg = upTo(s, m.t_s, (x) => x[F.t_s]);
    for (let i = seg.length - 1; i >= 0 && seg[i][F.t_s] > since[k]; i--) low = Math.min(low, seg[i][j]);
    since[k] = m.t_s;
    const rise = top - low;
    if (rise >= HOP_MIN_M) out.push({ ...m, rise_m: rise });
  }
  return out;
}

/**
 * `marks` with those of one kind (and, `byDetector`, of one detector) within
 * CLUSTER_S of the last kept one merged into it (`count`).
 */
export function mergeClose(marks, byDetector = false) {
  const kept = [];
  const last = new Map();
  for (const m of [...marks].sort((a, b) => a.t_s - b.t_s)) {
    const key = byDetector ? `${m.kind}|${m.detector}` : m.kind;
    const prev = last.get(key);
    if (prev && m.t_s - prev.t_s < CLUSTER_S) { prev.count += 1; continue; }
    const c = { ...m, count: 1 };
    kept.push(c);
    last.set(key, c);
  }
  return kept;
}
