// tetherdem browser demo: the two views of the bed (top and oblique), drawn from a
// frame of the simulation thread at the device's pixel ratio, the grains, detectors
// and tether through the software rasterizer (raster.js). `view` holds what they
// need besides the frame: { contract, groove, samples, twin, shade }.

import { Raster } from './raster.js';

// Detector a light blue, b dark red: told apart by lightness too (colour-vision
// deficiencies), and away from the grains' blue-teal-yellow ramp.
export const COLOR_A = '#8cc8ff';
export const COLOR_B = '#e0523a';

/** CSS sizes of the observed canvases, kept by a ResizeObserver: reading them in
 * the draw path would force a layout every frame. */
const sizes = new WeakMap();
const MAX_PIXELS = 400_000;
const observer = new ResizeObserver((entries) => {
  for (const e of entries) sizes.set(e.target, [e.contentRect.width, e.contentRect.height]);
});

/**
 * Sizes the backing store of canvas `cv` to its CSS size × the device pixel ratio;
 * returns its context, scaled so that drawing is in CSS pixels, and that size.
 */
export function fit(cv) {
  if (!sizes.has(cv)) {
    observer.observe(cv);
    sizes.set(cv, [cv.clientWidth, cv.clientHeight]);
  }
  const [cw, ch] = sizes.get(cv);
  const w = Math.max(1, cw), h = Math.max(1, ch);
  // The device pixel ratio, but at most 2 and at most MAX_PIXELS in all: the views
  // are drawn pixel by pixel, and a 3× phone or a large screen would cost many times
  // the pixels for little to see.
  const dpr = Math.min(2, window.devicePixelRatio || 1, Math.sqrt(MAX_PIXELS / (w * h)));
  const W = Math.round(w * dpr), H = Math.round(h * dpr);
  if (cv.width !== W || cv.height !== H) { cv.width = W; cv.height = H; }
  const g = cv.getContext('2d');
  g.setTransform(W / w, 0, 0, H / h, 0, 0);
  return { g, w, h, dpr };
}

/** A perceptual blue → teal → yellow ramp for t in [0, 1]. */
function ramp(t) {
  const c = [[40, 30, 110], [30, 110, 160], [40, 170, 140], [160, 210, 80], [250, 230, 80]];
  const x = Math.min(0.9999, Math.max(0, t)) * (c.length - 1);
  const i = Math.floor(x), f = x - i;
  const m = (a, b) => Math.round(a + (b - a) * f);
  return [m(c[i][0], c[i + 1][0]), m(c[i][1], c[i + 1][1]), m(c[i][2], c[i + 1][2])];
}

/** The shading's top: grains above 1.15 × the bed depth (m), or faster than 0.1 m/s. */
const HEIGHT_TOP = 1.15, SPEED_TOP_M_S = 0.1;

/** Shading value in [0, 1] of a grain: its height in the bed, or its speed (square root). */
function shadeValue(view, y, speed) {
  return view.shade === 'speed' ? Math.sqrt(speed / SPEED_TOP_M_S) : y / (view.groove[2] * HEIGHT_TOP);
}

/**
 * Fills the colour bar element `bar` (`.bar-title`, `.bar-gradient`, `.bar-ticks`)
 * for shading `shade` of a bed of depth `depth` (m): the ramp the grains are drawn
 * with, and its values.
 */
export function showColourBar(bar, shade, depth) {
  const stops = [];
  for (let i = 0; i <= 8; i++) stops.push(`${rgb(ramp(i / 8))} ${(100 * i) / 8}%`);
  bar.querySelector('.bar-gradient').style.background = `linear-gradient(to right, ${stops.join(', ')})`;
  let ticks;
  if (shade === 'speed') {
    // Square-root scale: the value at fraction f is f² × the top.
    const top = SPEED_TOP_M_S * 1000;
    ticks = [0, 0.25, 0.5, 0.75, 1].map((f) => [f, `${Math.round(f * f * top)}`]);
    ticks[ticks.length - 1][1] = `≥${top} mm/s`;
  } else {
    const top = depth * HEIGHT_TOP;
    ticks = [0, 0.5, 1].map((f) => [f, (f * top).toFixed(2)]);
    ticks[0][1] = '0';
    ticks[ticks.length - 1][1] = `≥${top.toFixed(2)} m`;
  }
  bar.querySelector('.bar-title').textContent = shade === 'speed' ? 'grain speed' : 'grain height';
  bar.querySelector('.bar-ticks').replaceChildren(...ticks.map(([f, label]) => {
    const t = document.createElement('span');
    t.textContent = label;
    t.style.left = `${100 * f}%`;
    return t;
  }));
}

function rgb([r, g, b]) {
  return `rgb(${r},${g},${b})`;
}

/** The ramp in BUCKETS steps, as [r, g, b]: one lookup per grain. */
const BUCKETS = 64;
const RAMP = Array.from({ length: BUCKETS }, (_, i) => ramp((i + 0.5) / BUCKETS));
const colourOf = (t) => RAMP[Math.max(0, Math.min(BUCKETS - 1, Math.floor(t * BUCKETS)))];

/** '#rrggbb' as [r, g, b]. */
const hexRgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
const RGB_A = hexRgb(COLOR_A), RGB_B = hexRgb(COLOR_B), RGB_TETHER = [236, 236, 236];

const topRaster = new Raster(), obliqueRaster = new Raster();

export function drawTop(cv, view, frame, det, tether) {
  const { g, w: W, h: H, dpr } = fit(cv);
  const { groove, samples, contract } = view;
  const STRIDE = contract.frame_stride, L = contract.detectors;
  const [lx, wz] = groove;
  const pad = 30;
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
  // Tracks with a mark every contract.mark_interval_s.
  const mark = contract.mark_interval_s, half = 0.5 * contract.output_interval_s;
  for (const [k, col] of [[0, COLOR_A], [1, COLOR_B]]) {
    g.strokeStyle = col;
    g.lineWidth = 2;
    g.beginPath();
    samples.forEach((sm, j) => {
      const [x, z] = P(sm[1 + 3 * k], sm[3 + 3 * k]);
      if (j === 0) g.moveTo(x, z); else g.lineTo(x, z);
    });
    g.stroke();
    g.fillStyle = col;
    g.font = '11px system-ui';
    for (const sm of samples) {
      const r = sm[0] / mark;
      if (Math.abs(r - Math.round(r)) * mark < half) {
        const [x, z] = P(sm[1 + 3 * k], sm[3 + 3 * k]);
        g.beginPath();
        g.arc(x, z, 4, 0, 2 * Math.PI);
        g.fill();
        if (sm[0] > 0) g.fillText(`${Math.round(sm[0])} s`, x + 6, z - 6);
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
      g.beginPath();
      view.twin.samples.forEach((sm, j) => {
        const [x, z] = P(sm[1 + 3 * k], sm[3 + 3 * k]);
        if (j === 0) g.moveTo(x, z); else g.lineTo(x, z);
      });
      g.stroke();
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
  if (tether.length) {
    g.strokeStyle = '#f5f5f5';
    g.lineWidth = 2;
    g.beginPath();
    for (let j = 0; j < tether.length; j += 3) {
      const [x, z] = P(tether[j], tether[j + 2]);
      if (j === 0) g.moveTo(x, z); else g.lineTo(x, z);
    }
    g.stroke();
  }
  for (const [k, col] of [[0, COLOR_A], [1, COLOR_B]]) {
    const [x, z] = P(det[L.centre + 3 * k], det[L.centre + 3 * k + 2]);
    g.fillStyle = col + 'cc';
    g.strokeStyle = '#fff';
    g.lineWidth = 1.5;
    g.beginPath();
    g.arc(x, z, det[L.radius + k] * s, 0, 2 * Math.PI);
    g.fill();
    g.stroke();
    label(g, k, x, z);
  }
  offView(g, W, H, view, det, (x, y, z) => P(x, z));
}

/** Detector `k`'s letter at (x, y) CSS px, dark on a light detector, light on a dark one. */
function label(g, k, x, y) {
  g.fillStyle = k ? '#fff' : '#0b0f14';
  g.font = 'bold 13px system-ui';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  g.fillText(k ? 'b' : 'a', x, y + 1);
  g.textAlign = 'left';
  g.textBaseline = 'alphabetic';
}

/**
 * A detector that has left the view (a high hop) is marked at the edge with an
 * arrow and its height; `S(x, y, z)` maps a position to CSS px.
 */
function offView(g, W, H, view, det, S) {
  const L = view.contract.detectors;
  for (let k = 0; k < 2; k++) {
    const c = L.centre + 3 * k;
    const [x, y] = S(det[c], det[c + 1], det[c + 2]);
    if (x >= 0 && x <= W && y >= 0 && y <= H) continue;
    const ex = Math.min(W - 14, Math.max(14, x)), ey = Math.min(H - 14, Math.max(14, y));
    g.fillStyle = k ? COLOR_B : COLOR_A;
    g.beginPath();
    const ang = Math.atan2(y - ey, x - ex);
    g.moveTo(ex + 10 * Math.cos(ang), ey + 10 * Math.sin(ang));
    g.lineTo(ex + 7 * Math.cos(ang + 2.4), ey + 7 * Math.sin(ang + 2.4));
    g.lineTo(ex + 7 * Math.cos(ang - 2.4), ey + 7 * Math.sin(ang - 2.4));
    g.fill();
    g.font = '11px system-ui';
    g.textAlign = ex > W / 2 ? 'right' : 'left';
    g.fillText(`${k ? 'b' : 'a'} off view, y ${det[c + 1].toFixed(2)} m`, ex + (ex > W / 2 ? -12 : 12), ey + (ey > H / 2 ? -6 : 12));
    g.textAlign = 'left';
  }
}

export function drawOblique(cv, view, frame, det, tether) {
  const { g, w: W, h: H, dpr } = fit(cv);
  const { groove, contract } = view;
  const STRIDE = contract.frame_stride, L = contract.detectors;
  const [lx, wz] = groove;
  // Camera: azimuth about Y, then elevation; orthographic.
  const az = -0.65, el = 0.5;
  const ca = Math.cos(az), sa = Math.sin(az), ce = Math.cos(el), se = Math.sin(el);
  const cx = lx / 2, cz = wz / 2;
  const proj = (x, y, z) => {
    const X = x - cx, Z = z - cz;
    const u = ca * X - sa * Z;
    const w = sa * X + ca * Z;
    return [u, y * ce - w * se, w * ce + y * se]; // screen x, screen y (up), nearness to the viewer
  };
  const span = Math.hypot(lx, wz);
  const s = Math.max(1e-3, Math.min(W / (span * 1.05), H / (span * 0.75)));
  const ox = W / 2, oy = H * 0.62;
  const S = ([u, v]) => [ox + u * s, oy - v * s];
  // Groove floor and wall edges, then grains, detectors and tether with a depth test.
  obliqueRaster.begin(cv.width, cv.height, `${W}x${H}@${dpr}:${lx}:${wz}`, (b) => {
    b.scale(dpr, dpr);
    b.fillStyle = '#0b0f14';
    b.fillRect(0, 0, W, H);
    const corners = [[0, 0], [lx, 0], [lx, wz], [0, wz]];
    b.fillStyle = '#151c24';
    b.beginPath();
    corners.forEach(([x, z], i) => { const [p, q] = S(proj(x, 0, z)); if (i) b.lineTo(p, q); else b.moveTo(p, q); });
    b.closePath();
    b.fill();
    b.strokeStyle = '#35506b';
    b.lineWidth = 1;
    for (const [x, z] of corners) {
      const [p, q] = S(proj(x, 0, z)), [p2, q2] = S(proj(x, groove[2] * 1.6, z));
      b.beginPath(); b.moveTo(p, q); b.lineTo(p2, q2); b.stroke();
    }
  });
  const k = s * dpr;
  const dev = (x, y, z) => {
    const [u, v, w] = proj(x, y, z);
    return [(ox + u * s) * dpr, (oy - v * s) * dpr, w * k];
  };
  for (let o = 0; o < frame.length; o += STRIDE) {
    const [a, b, d] = dev(frame[o], frame[o + 1], frame[o + 2]);
    obliqueRaster.sphere(a, b, frame[o + 3] * k, d, colourOf(shadeValue(view, frame[o + 1], frame[o + 4])));
  }
  const centres = [0, 1].map((i) => dev(det[L.centre + 3 * i], det[L.centre + 3 * i + 1], det[L.centre + 3 * i + 2]));
  centres.forEach(([a, b, d], i) => obliqueRaster.sphere(a, b, det[L.radius + i] * k, d, i ? RGB_B : RGB_A));
  for (let j = 0; j + 3 < tether.length; j += 3) {
    const [a0, b0, d0] = dev(tether[j], tether[j + 1], tether[j + 2]);
    const [a1, b1, d1] = dev(tether[j + 3], tether[j + 4], tether[j + 5]);
    obliqueRaster.capsule(a0, b0, d0, a1, b1, d1, 1.4 * dpr, RGB_TETHER);
  }
  obliqueRaster.end(g);
  centres.forEach(([a, b], i) => label(g, i, a / dpr, b / dpr));
  // The untethered twin's detectors, translucent and outlined dashed.
  const td = view.twin ? view.twin.detectors : [];
  for (let i = 0; i < 2 && td.length; i++) {
    const c = L.centre + 3 * i;
    const [a, b] = S(proj(td[c], td[c + 1], td[c + 2]));
    g.save();
    g.globalAlpha = 0.35;
    g.fillStyle = i ? COLOR_B : COLOR_A;
    g.beginPath();
    g.arc(a, b, td[L.radius + i] * s, 0, 2 * Math.PI);
    g.fill();
    g.globalAlpha = 0.9;
    g.setLineDash([5, 4]);
    g.strokeStyle = '#fff';
    g.stroke();
    g.restore();
  }
  g.fillStyle = '#9aa7b4';
  g.font = '12px system-ui';
  g.fillText(view.twin ? 'x forward →   solid: tethered, ghost: untethered' : 'x forward →', 10, H - 10);
  offView(g, W, H, view, det, (x, y, z) => S(proj(x, y, z)));
}
