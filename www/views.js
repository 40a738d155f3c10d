// tetherdem browser demo: the two views of the bed (top and oblique), drawn from a
// frame of the simulation thread at the device's pixel ratio, the grains, detectors
// and tether through the software rasterizer (raster.js). `view` holds what they
// need besides the frame: { contract, groove, samples, twin, shade, marks, now }.
// The tracks fade after TRACK_WINDOW_S; the run's marked moments (touchdown, hop
// tops, wall contacts, the tether jerking taut, the peak force) are drawn where they
// happened. The oblique camera follows the detectors and can be turned and zoomed.

import { Raster } from './raster.js';

// Detector a light blue, b dark red: told apart by lightness too (colour-vision
// deficiencies), and away from the grains' blue-teal-yellow ramp.
export const COLOR_A = '#8cc8ff';
export const COLOR_B = '#f26b52';
/** The tether's rods where they touch grains, and the soil's force on the tether. */
export const COLOR_SOIL = '#e05cff';
/** Track older than this before the time shown is drawn faint (s). */
export const TRACK_WINDOW_S = 5;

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
    ticks = [0, 0.5, 1].map((f) => [f, `${Math.round(f * f * top)}`]);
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
const RGB_A = hexRgb(COLOR_A), RGB_B = hexRgb(COLOR_B), RGB_TETHER = [236, 236, 236], RGB_SOIL = hexRgb(COLOR_SOIL);

const topRaster = new Raster(), obliqueRaster = new Raster();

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
        if (t > 0 && t >= recent) g.fillText(`${Math.round(t)} s`, x + 5, z - 5);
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
  drawMarks(g, view, (p) => P(p[0], p[2]));
  offView(g, W, H, view, det, (x, y, z) => P(x, z));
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

/** The glyph and short label of each kind of mark. */
export const MARK_STYLE = {
  touchdown: { glyph: 'down', label: 'land' },
  hop_top: { glyph: 'up', label: 'top' },
  wall: { glyph: 'square', label: 'wall' },
  taut: { glyph: 'diamond', label: 'taut' },
  peak_force: { glyph: 'diamond', label: 'peak' },
  tether_soil: { glyph: 'square', label: 'soil' },
};

/** The colour of a mark: its detector's, white for the tether's, the soil's colour for the tether's first touch of the soil. */
export function markColour(m) {
  if (m.kind === 'tether_soil') return COLOR_SOIL;
  return m.detector === 0 ? COLOR_A : m.detector === 1 ? COLOR_B : '#f5f5f5';
}

/** One mark's glyph at (x, y) CSS px, of size r (px). */
export function glyph(g, kind, x, y, r) {
  g.beginPath();
  if (kind === 'down') { g.moveTo(x - r, y - r); g.lineTo(x + r, y - r); g.lineTo(x, y + r * 0.7); }
  else if (kind === 'up') { g.moveTo(x - r, y + r * 0.7); g.lineTo(x + r, y + r * 0.7); g.lineTo(x, y - r); }
  else if (kind === 'square') g.rect(x - r * 0.8, y - r * 0.8, 1.6 * r, 1.6 * r);
  else { g.moveTo(x, y - r); g.lineTo(x + r, y); g.lineTo(x, y + r); g.lineTo(x - r, y); }
  g.closePath();
  g.fill();
  g.stroke();
}

/**
 * The run's marks (view.marks, and the twin's, view.twinMarks, fainter) at their
 * positions through `S` (a position in m → CSS px), with a label for the wall
 * contacts and the peak force.
 */
function drawMarks(g, view, S) {
  g.save();
  g.lineWidth = 1;
  g.font = '10px system-ui';
  for (const [list, alpha] of [[view.twinMarks || [], 0.5], [view.marks || [], 1]]) {
    for (const m of list) {
      const st = MARK_STYLE[m.kind];
      if (!st) continue;
      const [x, y] = S(m.pos_m);
      g.globalAlpha = alpha;
      g.fillStyle = markColour(m);
      g.strokeStyle = '#0b0f14';
      glyph(g, st.glyph, x, y - 9, 4);
      // Labels for the run's own wall hits and its peak (the twin's glyphs only).
      if (alpha === 1 && (m.kind === 'wall' || m.kind === 'peak_force')) {
        g.fillStyle = '#e6edf3';
        g.fillText(m.kind === 'wall' ? 'wall' : `peak ${m.value.toFixed(1)} N`, x + 6, y - 12);
      }
    }
  }
  g.restore();
}

/** Detector `k`'s letter at (x, y) CSS px, dark on the detector's light colour. */
function label(g, k, x, y) {
  g.fillStyle = '#0b0f14';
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
  const used = []; // label boxes drawn: [x0, y0, x1, y1]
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
    const text = `${k ? 'b' : 'a'} off view, y ${det[c + 1].toFixed(2)} m`;
    const tw = g.measureText(text).width;
    const right = ex > W / 2;
    const lx = right ? ex - 12 - tw : ex + 12;
    let ly = ey + (ey > H / 2 ? -6 : 12);
    // Below (or above, near the bottom) a label it would overlap.
    for (const b of used) {
      if (lx < b[2] && lx + tw > b[0] && ly - 11 < b[3] && ly + 2 > b[1]) ly = ey > H / 2 ? b[1] - 4 : b[3] + 13;
    }
    used.push([lx, ly - 11, lx + tw, ly + 2]);
    g.fillText(text, lx, ly);
  }
}

/**
 * The oblique view's camera: azimuth about Y and elevation (rad), zoom over the fit
 * of the whole groove, and whether it follows the detectors.
 */
export const camera = { az: -0.65, el: 0.5, zoom: 1, follow: true };
const CAMERA_HOME = { ...camera };

/**
 * Lets the visitor turn (drag) and zoom (wheel) the oblique view on canvas `cv`,
 * and reset it (double-click); `redraw()` is called after each change.
 */
export function bindCamera(cv, redraw) {
  let drag = null;
  cv.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, az: camera.az, el: camera.el };
    cv.setPointerCapture(e.pointerId);
    cv.classList.add('dragging');
  });
  cv.addEventListener('pointermove', (e) => {
    if (!drag) return;
    camera.az = drag.az + (e.clientX - drag.x) * 0.01;
    camera.el = Math.min(1.45, Math.max(0.05, drag.el + (e.clientY - drag.y) * 0.01));
    redraw();
  });
  const end = () => { drag = null; cv.classList.remove('dragging'); };
  cv.addEventListener('pointerup', end);
  cv.addEventListener('pointercancel', end);
  cv.addEventListener('wheel', (e) => {
    e.preventDefault();
    camera.zoom = Math.min(6, Math.max(0.5, camera.zoom * Math.exp(-e.deltaY * 0.0015)));
    redraw();
  }, { passive: false });
  cv.addEventListener('dblclick', () => { Object.assign(camera, CAMERA_HOME); redraw(); });
}

export function drawOblique(cv, view, frame, det, tether, touching = []) {
  const { g, w: W, h: H, dpr } = fit(cv);
  const { groove, contract } = view;
  const STRIDE = contract.frame_stride, L = contract.detectors;
  const [lx, wz] = groove;
  // Camera: azimuth about Y, then elevation; orthographic. It looks at the
  // detectors' midpoint (following them over a hop), or at the groove's centre.
  const { az, el } = camera;
  const ca = Math.cos(az), sa = Math.sin(az), ce = Math.cos(el), se = Math.sin(el);
  const c0 = L.centre;
  const follow = camera.follow && det.length > c0 + 5;
  const cx = follow ? 0.5 * (det[c0] + det[c0 + 3]) : lx / 2;
  const cz = follow ? 0.5 * (det[c0 + 2] + det[c0 + 5]) : wz / 2;
  const cy = follow ? Math.max(0, 0.5 * (det[c0 + 1] + det[c0 + 4]) - groove[2]) : 0;
  const proj = (x, y, z) => {
    const X = x - cx, Z = z - cz, Y = y - cy;
    const u = ca * X - sa * Z;
    const w = sa * X + ca * Z;
    return [u, Y * ce - w * se, w * ce + Y * se]; // screen x, screen y (up), nearness to the viewer
  };
  const span = Math.hypot(lx, wz);
  const s = camera.zoom * Math.max(1e-3, Math.min(W / (span * 1.05), H / (span * 0.75)));
  const ox = W / 2, oy = H * (follow ? 0.58 : 0.62);
  const S = ([u, v]) => [ox + u * s, oy - v * s];
  // Groove floor and wall edges, then grains, detectors and tether with a depth test.
  const key = `${W}x${H}@${dpr}:${lx}:${wz}:${az}:${el}:${s}:${cx}:${cy}:${cz}`;
  obliqueRaster.begin(cv.width, cv.height, key, (b) => {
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
    const onSoil = touching[j / 3] > 0;
    obliqueRaster.capsule(a0, b0, d0, a1, b1, d1, (onSoil ? 2.2 : 1.4) * dpr, onSoil ? RGB_SOIL : RGB_TETHER);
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
  drawMarks(g, view, (p) => S(proj(p[0], p[1], p[2])));
  g.fillStyle = '#9aa7b4';
  g.font = '12px system-ui';
  g.fillText(view.twin && W > 360 ? 'x forward →   solid: tethered, ghost: untethered' : 'x forward →', 10, 16);
  offView(g, W, H, view, det, (x, y, z) => S(proj(x, y, z)));
}
