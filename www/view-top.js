// tetherdem browser demo: the top view of the bed: the grains seen from above through
// the software rasterizer (raster.js), the detectors' tracks, fading after
// TRACK_WINDOW_S, with a dot every mark interval, the untethered twin as a ghost, the
// tether, the detectors and the run's marks.

import { Raster } from './raster.js';
import { state } from './state.js';
import { COLOR_A, COLOR_B, COLOR_SOIL, TRACK_WINDOW_S, colourOf, drawMarks, fit, label, offView, placeLabel, shadeValue } from './views.js';

const topRaster = new Raster();

/** Draws the top view on canvas `cv`: grains `frame`, detectors `det`, tether nodes `tether` (rods `touching` grains). */
export function drawTop(cv, view, frame, det, tether, touching = []) {
  const { g, w: W, h: H, dpr } = fit(cv);
  const { groove, samples, contract, F } = view;
  const STRIDE = contract.frame_stride, L = contract.detectors;
  const [lx, wz] = groove;
  const pad = W < 260 ? 18 : 30;
  const s = Math.max(1e-3, Math.min((W - 2 * pad) / lx, (H - 2 * pad) / wz));
  const ox = (W - s * lx) / 2, oz = (H - s * wz) / 2;
  const P = (x, z) => [ox + x * s, oz + z * s];
  // The groove and its axes, then the grains seen from above (higher ones in front).
  topRaster.begin(cv.width, cv.height, `${W}x${H}@${dpr}:${lx}:${wz}`, (b) => {
    b.scale(dpr, dpr);
    b.fillStyle = '#0b0f14';
    b.fillRect(0, 0, W, H);
    b.fillStyle = '#151c24';
    b.fillRect(ox, oz, lx * s, wz * s);
    b.fillStyle = '#9aa7b4';
    b.font = '12px system-ui';
    b.fillText(`x → (0 to ${lx} m)`, ox, H - 8);
    b.translate(12, oz + 4);
    b.rotate(Math.PI / 2);
    b.fillText(`z → (0 to ${wz} m)`, 0, 0);
  });
  const k = s * dpr;
  for (let o = 0; o < frame.length; o += STRIDE) {
    topRaster.sphere(ox * dpr + frame[o] * k, oz * dpr + frame[o + 2] * k, frame[o + 3] * k * 0.95,
      frame[o + 1] * k, colourOf(shadeValue(view, frame[o + 1], frame[o + 4])), false);
  }
  topRaster.end(g);
  // Tracks, faint before the last TRACK_WINDOW_S, with a dot every mark_interval_s.
  const mark = contract.mark_interval_s, half = 0.5 * contract.output_interval_s;
  const recent = (view.now ?? Infinity) - TRACK_WINDOW_S;
  // The labels' boxes, kept apart and inside the view (CSS px), the axis captions'
  // first (the x caption on its baseline, the z caption turned down the left edge).
  g.font = '12px system-ui';
  const used = [
    [ox, H - 8 - 12, ox + g.measureText(`x → (0 to ${lx} m)`).width, H - 8],
    [10, oz + 4, 26, oz + 4 + g.measureText(`z → (0 to ${wz} m)`).width],
  ];
  for (const [k, col] of [[0, COLOR_A], [1, COLOR_B]]) {
    g.strokeStyle = col;
    g.lineWidth = 2;
    track(g, F, samples, k, P, recent, 0.3);
    g.fillStyle = col;
    g.font = '11px system-ui';
    for (const sm of samples) {
      const t = sm[F.t_s];
      const r = t / mark;
      if (Math.abs(r - Math.round(r)) * mark < half) {
        const [x, z] = P(sm[F.pos(k, 0)], sm[F.pos(k, 2)]);
        g.globalAlpha = t < recent ? 0.4 : 1;
        g.beginPath();
        g.arc(x, z, 3, 0, 2 * Math.PI);
        g.fill();
        if (t > 0 && t >= recent) {
          const text = `${Math.round(t)} s`;
          const [lx, ly] = placeLabel(used, x + 5, z - 5, g.measureText(text).width, 10, W, H);
          g.fillText(text, lx, ly);
        }
        g.globalAlpha = 1;
      }
    }
  }
  // The untethered twin as a ghost: dashed tracks, translucent detectors.
  if (view.twin) {
    const td = view.twin.detectors;
    g.save();
    g.setLineDash([6, 5]);
    for (const [k, col] of [[0, COLOR_A], [1, COLOR_B]]) {
      g.strokeStyle = col;
      g.globalAlpha = 0.8;
      g.lineWidth = 1.5;
      track(g, F, view.twin.samples, k, P, recent, 0.25);
      g.globalAlpha = 0.8;
      if (td.length) {
        const [x, z] = P(td[L.centre + 3 * k], td[L.centre + 3 * k + 2]);
        g.globalAlpha = 0.35;
        g.fillStyle = col;
        g.beginPath();
        g.arc(x, z, td[L.radius + k] * s, 0, 2 * Math.PI);
        g.fill();
        g.globalAlpha = 0.9;
        g.strokeStyle = '#fff';
        g.stroke();
      }
    }
    g.restore();
  }
  // Tether and detectors.
  // Rods touching grains are drawn thicker, in the soil's colour.
  for (let j = 0; j + 3 < tether.length; j += 3) {
    const [x0, z0] = P(tether[j], tether[j + 2]);
    const [x1, z1] = P(tether[j + 3], tether[j + 5]);
    const onSoil = touching[j / 3] > 0;
    g.strokeStyle = onSoil ? COLOR_SOIL : '#f5f5f5';
    g.lineWidth = onSoil ? 4 : 2;
    g.beginPath();
    g.moveTo(x0, z0);
    g.lineTo(x1, z1);
    g.stroke();
  }
  for (const [k, col] of [[0, COLOR_A], [1, COLOR_B]]) {
    const [x, z] = P(det[L.centre + 3 * k], det[L.centre + 3 * k + 2]);
    g.fillStyle = col;
    g.strokeStyle = '#fff';
    g.lineWidth = 1.5;
    g.beginPath();
    g.arc(x, z, det[L.radius + k] * s, 0, 2 * Math.PI);
    g.fill();
    g.stroke();
    label(g, k, x, z);
  }
  drawMarks(g, view, (p) => P(p[0], p[2]), used);
  offView(g, W, H, view, det, (x, y, z) => P(x, z), used);
  state.labelBoxes.top = { w: W, h: H, boxes: used };
}

/**
 * Detector `k`'s track in `samples` (fields `F`) through `P` (x, z → CSS px): the
 * part before time `recent` (s) at `faint` alpha, the rest at the context's. Keeps
 * its dash.
 */
function track(g, F, samples, k, P, recent, faint) {
  const alpha = g.globalAlpha;
  let split = samples.findIndex((sm) => sm[F.t_s] >= recent);
  if (split < 0) split = samples.length;
  for (const [from, to, a] of [[0, Math.min(samples.length, split + 1), faint], [split, samples.length, 1]]) {
    if (to - from < 2) continue;
    g.globalAlpha = alpha * a;
    g.beginPath();
    for (let j = from; j < to; j++) {
      const sm = samples[j];
      const [x, z] = P(sm[F.pos(k, 0)], sm[F.pos(k, 2)]);
      if (j === from) g.moveTo(x, z); else g.lineTo(x, z);
    }
    g.stroke();
  }
  g.globalAlpha = alpha;
}
