// tetherdem browser demo: the live plots (displacement of both detectors, tether
// connection force) against time, with 1-2-5 axis ranges.

import { COLOR_A, COLOR_B } from './views.js';

/** The range [lo, hi] widened to whole multiples of a 1-2-5 step, and that step. */
function niceRange(lo, hi) {
  if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
  const raw = (hi - lo) / 4;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  return [Math.floor(lo / step) * step, Math.ceil(hi / step) * step, step];
}

/** A tick value with just the decimals its step needs. */
function tickLabel(v, step) {
  return v.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
}

/**
 * One panel: `series` ({values, colour, dash}) against `t` (s) in `box`, time from 0
 * to at least `tEnd` (s), the value axis shared by every series.
 */
function drawSeries(g, box, t, series, yLabel, fromZero = false, tEnd = 5) {
  const [x0, y0, w, h] = box;
  const tMax = Math.max(tEnd, t.length ? t[t.length - 1] : tEnd);
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const v of s.values) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
  if (fromZero) lo = 0;
  let step;
  [lo, hi, step] = niceRange(lo, hi);
  if (fromZero) lo = Math.max(lo, 0); // an all-zero series still starts at 0
  const X = (v) => x0 + (v / tMax) * w, Y = (v) => y0 + h - ((v - lo) / (hi - lo)) * h;
  g.strokeStyle = '#35506b';
  g.lineWidth = 1;
  g.strokeRect(x0, y0, w, h);
  g.fillStyle = '#9aa7b4';
  g.font = '11px system-ui';
  g.fillText(yLabel, x0 + 4, y0 + 12);
  g.textAlign = 'right';
  g.fillText(tickLabel(hi, step), x0 - 4, y0 + 10);
  g.fillText(tickLabel(lo, step), x0 - 4, y0 + h);
  g.textAlign = 'left';
  if (lo < 0 && hi > 0) {
    g.strokeStyle = '#26384a';
    g.beginPath(); g.moveTo(x0, Y(0)); g.lineTo(x0 + w, Y(0)); g.stroke();
    g.fillStyle = '#6b7886';
    g.textAlign = 'right';
    g.fillText('0', x0 - 4, Y(0) + 4);
    g.textAlign = 'left';
  }
  for (const s of series) {
    g.strokeStyle = s.colour;
    g.lineWidth = 1.6;
    g.setLineDash(s.dash || []);
    g.beginPath();
    s.values.forEach((v, i) => (i ? g.lineTo(X(t[i]), Y(v)) : g.moveTo(X(t[i]), Y(v))));
    g.stroke();
  }
  g.setLineDash([]);
  // Time ticks every 5 s.
  g.fillStyle = '#6b7886';
  g.textAlign = 'center';
  for (let s = 5; s < tMax; s += 5) g.fillText(String(s), X(s), y0 + h + 11);
  g.textAlign = 'left';
  return tMax;
}

/** Displacement of detector `det` along axis `k` from its start (mm) per sample. */
function displacement(samples, det, k) {
  const first = samples[0];
  return samples.map((s) => 1000 * (s[1 + 3 * det + k] - first[1 + 3 * det + k]));
}

export function drawPlots(view) {
  const { samples, tethered, twin, contract } = view;
  const tEnd = contract.study_duration_s;
  const t = samples.map((s) => s[0]);
  const d = document.getElementById('plot-disp'), gd = d.getContext('2d');
  gd.fillStyle = '#0b0f14';
  gd.fillRect(0, 0, d.width, d.height);
  const panelH = (d.height - 56) / 3;
  const DASH = [5, 4];
  let tMax = tEnd;
  ['x', 'y', 'z'].forEach((axis, k) => {
    const series = [];
    if (samples.length) {
      series.push({ values: displacement(samples, 0, k), colour: COLOR_A }, { values: displacement(samples, 1, k), colour: COLOR_B });
    }
    if (twin && twin.samples.length) {
      series.push({ values: displacement(twin.samples, 0, k), colour: COLOR_A, dash: DASH },
        { values: displacement(twin.samples, 1, k), colour: COLOR_B, dash: DASH });
    }
    tMax = drawSeries(gd, [52, 8 + k * (panelH + 8), d.width - 64, panelH], t, series, `D${axis} (mm)`, false, tEnd);
  });
  gd.fillStyle = '#9aa7b4';
  gd.fillText(`t (s), 0 to ${tMax.toFixed(0)}${twin ? '; tethered solid, untethered dashed' : ''}`, 52, d.height - 6);
  const f = document.getElementById('plot-force'), gf = f.getContext('2d');
  gf.fillStyle = '#0b0f14';
  gf.fillRect(0, 0, f.width, f.height);
  tMax = drawSeries(gf, [52, 8, f.width - 64, f.height - 48], t,
    [{ values: samples.map((s) => s[7]), colour: COLOR_A }, { values: samples.map((s) => s[8]), colour: COLOR_B, dash: [3, 3] }],
    tethered ? 'connection force (N), a solid, b dotted' : 'connection force (N): no tether', true, tEnd);
  gf.fillStyle = '#9aa7b4';
  gf.fillText(`t (s), 0 to ${tMax.toFixed(0)}`, 52, f.height - 6);
  // Tethered minus untethered, per axis (compare mode).
  const c = document.getElementById('plot-delta');
  if (!twin || !c) return;
  const gc = c.getContext('2d');
  gc.fillStyle = '#0b0f14';
  gc.fillRect(0, 0, c.width, c.height);
  const n = Math.min(samples.length, twin.samples.length);
  const tt = t.slice(0, n);
  const ph = (c.height - 56) / 3;
  ['X', 'Y', 'Z'].forEach((axis, k) => {
    const delta = (det) => {
      const a = displacement(samples, det, k), b = displacement(twin.samples, det, k);
      return a.slice(0, n).map((v, i) => v - b[i]);
    };
    const series = n ? [{ values: delta(0), colour: COLOR_A }, { values: delta(1), colour: COLOR_B, dash: [3, 3] }] : [];
    drawSeries(gc, [52, 8 + k * (ph + 8), c.width - 64, ph], tt, series, `Δ${axis} (mm), a solid, b dotted`, false, tEnd);
  });
  gc.fillStyle = '#9aa7b4';
  gc.fillText(`t (s), 0 to ${tMax.toFixed(0)}`, 52, c.height - 6);
}
