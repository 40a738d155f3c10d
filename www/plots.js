// tetherdem browser demo: the live plots against time, drawn with uPlot (vendored
// into www/vendor by web/build.sh; device-pixel-ratio aware, with proper ticks):
// the displacement of both detectors (tethered solid, untethered dashed), the
// difference tethered − untethered, and the tether's connection force on a log axis
// that the landing spike does not flatten. Lines carry direct a/b labels, so that
// they are told apart without colour.

import { COLOR_A, COLOR_B } from './views.js';

const uPlot = window.uPlot;
const AXIS = { stroke: '#9aa7b4', grid: { stroke: '#223041', width: 1 }, ticks: { stroke: '#35506b', width: 1, size: 4 }, font: '11px system-ui', size: 44 };
const DASH = [6, 4];
/** Connection forces below this are drawn at it (N): the log axis has no zero. */
const FORCE_FLOOR_N = 1e-3;

/** A chart, kept per container and kind; remade when its series change. */
const charts = new Map();
/** The time axis's end (s) and the force axis's top (N), for the scales' ranges. */
let tMax = 20, forceTop = 10;

/** Direct labels at the last point of each labelled series ("a", "b"), in its colour. */
function directLabels(u) {
  const g = u.ctx;
  const px = uPlot.pxRatio;
  g.save();
  g.font = `bold ${12 * px}px system-ui`;
  g.textBaseline = 'middle';
  const used = [];
  u.series.forEach((s, i) => {
    if (i === 0 || !s.show || !s.label_short) return;
    const ys = u.data[i];
    let j = ys.length - 1;
    while (j >= 0 && (ys[j] === null || ys[j] === undefined)) j--;
    if (j < 0) return;
    const x = u.valToPos(u.data[0][j], 'x', true);
    let y = u.valToPos(ys[j], s.scale, true);
    // Keep labels of lines that end close together apart.
    for (const v of used) if (Math.abs(v - y) < 12 * px) y = v + (y >= v ? 12 : -12) * px;
    used.push(y);
    g.fillStyle = s._stroke || s.stroke();
    g.fillText(s.label_short, Math.min(x + 4 * px, u.bbox.left + u.bbox.width - 10 * px), y);
  });
  g.restore();
}

/**
 * The chart `key` in `box` (a container element), with `series` ([{label, short,
 * colour, dash}]), y label `yLabel` and y scale options `yScale`; created on first
 * use and sized to its container.
 */
function chart(box, key, series, yLabel, yScale, xLabel) {
  let c = charts.get(box.id + key);
  if (!c) {
    const el = document.createElement('div');
    el.className = 'chart';
    box.append(el);
    const opts = {
      width: 200, height: 100,
      legend: { show: false },
      cursor: { show: false },
      select: { show: false },
      padding: [6, 14, 0, 0],
      scales: { x: { time: false, range: () => [0, tMax] }, y: yScale },
      axes: [
        { ...AXIS, size: xLabel ? 30 : 22, label: xLabel, labelSize: 14, labelFont: '11px system-ui' },
        { ...AXIS, space: 18, label: yLabel, labelSize: 16, labelFont: '11px system-ui', ...(yScale.distr === 3 ? { values: (u, v) => v.map(logTick), splits: decades } : {}) },
      ],
      series: [{}, ...series.map((s) => ({ label: s.label, label_short: s.short, stroke: s.colour, width: 1.6, dash: s.dash, points: { show: false }, spanGaps: false }))],
      hooks: { draw: [directLabels] },
    };
    c = { el, u: new uPlot(opts, [[], ...series.map(() => [])], el), size: [el.clientWidth, el.clientHeight] };
    // Sized to its box, as the box changes (not read while drawing: that forces a layout).
    new ResizeObserver(([e]) => { c.size = [e.contentRect.width, e.contentRect.height]; }).observe(el);
    charts.set(box.id + key, c);
  }
  const [w, h] = c.size.map(Math.floor);
  if (w > 0 && h > 0 && (w !== c.u.width || h !== c.u.height)) c.u.setSize({ width: w, height: h });
  return c.u;
}

/** The decades of a log axis from `min` to `max`: one grid line each. */
function decades(u, i, min, max) {
  const out = [];
  for (let e = Math.round(Math.log10(min)); e <= Math.round(Math.log10(max)); e++) out.push(10 ** e);
  return out;
}

/** A log-axis tick: 1e-3 … 10 as 0.001 … 10. */
function logTick(v) {
  if (v === null) return '';
  const e = Math.round(Math.log10(v));
  if (Math.abs(v - 10 ** e) > 1e-9 * v) return '';
  return e < 0 ? v.toFixed(-e) : String(v);
}

/** Displacement of detector `det` along axis `k` from its start (mm) per sample. */
function displacement(samples, det, k) {
  if (!samples.length) return [];
  const first = samples[0];
  return samples.map((s) => 1000 * (s[1 + 3 * det + k] - first[1 + 3 * det + k]));
}

/** Removes the charts of `box` (its series changed). */
function clear(box, keep) {
  for (const [key, c] of charts) {
    if (key.startsWith(box.id) && !key.startsWith(box.id + keep)) {
      c.u.destroy();
      c.el.remove();
      charts.delete(key);
    }
  }
}

export function drawPlots(view) {
  const { samples, tethered, twin, contract } = view;
  const tEnd = contract.study_duration_s;
  const t = samples.map((s) => s[0]);
  tMax = Math.max(tEnd, t.length ? t[t.length - 1] : tEnd);
  const mode = twin ? 'pair' : 'single';
  const A = (label, colour, dash, short) => ({ label, colour, dash, short });
  const disp = document.getElementById('plot-disp');
  clear(disp, mode);
  ['x', 'y', 'z'].forEach((axis, k) => {
    const series = [A('a', COLOR_A, undefined, 'a'), A('b', COLOR_B, undefined, 'b')];
    const data = [t, displacement(samples, 0, k), displacement(samples, 1, k)];
    if (twin) {
      series.push(A('a untethered', COLOR_A, DASH), A('b untethered', COLOR_B, DASH));
      const n = t.length;
      data.push(displacement(twin.samples, 0, k).slice(0, n), displacement(twin.samples, 1, k).slice(0, n));
    }
    const u = chart(disp, `${mode}${axis}`, series, `D${axis} (mm)`, { auto: true }, k === 2 ? 't (s)' : undefined);
    u.setData(data);
  });
  // Tethered minus untethered, per axis (compare mode).
  const delta = document.getElementById('plot-delta');
  if (twin) {
    const n = Math.min(samples.length, twin.samples.length);
    ['X', 'Y', 'Z'].forEach((axis, k) => {
      const d = (det) => {
        const a = displacement(samples, det, k), b = displacement(twin.samples, det, k);
        return a.slice(0, n).map((v, i) => v - b[i]);
      };
      const u = chart(delta, axis, [A('a', COLOR_A, undefined, 'a'), A('b', COLOR_B, [2, 3], 'b')],
        `Δ${axis} (mm)`, { auto: true }, k === 2 ? 't (s)' : undefined);
      u.setData([t.slice(0, n), d(0), d(1)]);
    });
  }
  // Connection force, on a log axis from FORCE_FLOOR_N to the decade above the peak.
  const force = document.getElementById('plot-force');
  let peak = 0, peakT = 0;
  for (const s of samples) if (s[9] > peak) { peak = s[9]; peakT = s[0]; }
  forceTop = 10 ** Math.max(0, Math.ceil(Math.log10(Math.max(peak, 1))));
  const fkey = tethered ? 'f' : 'none';
  clear(force, fkey);
  const u = chart(force, fkey, [A('a', COLOR_A, undefined, 'a'), A('b', COLOR_B, [2, 3], 'b')],
    tethered ? 'force (N)' : 'no tether', { distr: 3, log: 10, range: () => [FORCE_FLOOR_N, forceTop] }, 't (s)');
  const floor = (v) => Math.max(FORCE_FLOOR_N, v);
  u.setData([t, samples.map((s) => floor(s[7])), samples.map((s) => floor(s[8]))]);
  document.getElementById('force-peak').textContent = tethered && peak > 0
    ? `: peak ${peak.toFixed(2)} N at ${peakT.toFixed(2)} s` : '';
}
