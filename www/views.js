// tetherdem browser demo: the two views of the bed (top and oblique), drawn from a
// frame of the simulation thread. `view` holds what they need besides the frame:
// { contract, groove, samples, shade }.

export const COLOR_A = '#4ea1ff';
export const COLOR_B = '#ff6b6b';

/** A perceptual blue → teal → yellow ramp for t in [0, 1]. */
function ramp(t) {
  const c = [[40, 30, 110], [30, 110, 160], [40, 170, 140], [160, 210, 80], [250, 230, 80]];
  const x = Math.min(0.9999, Math.max(0, t)) * (c.length - 1);
  const i = Math.floor(x), f = x - i;
  const m = (a, b) => Math.round(a + (b - a) * f);
  return [m(c[i][0], c[i + 1][0]), m(c[i][1], c[i + 1][1]), m(c[i][2], c[i + 1][2])];
}

/** Shading value in [0, 1] of a grain: its height in the bed, or its speed. */
function shadeValue(view, y, speed) {
  return view.shade === 'speed' ? Math.sqrt(speed / 0.1) : y / (view.groove[2] * 1.15);
}

function rgb([r, g, b], light = 1) {
  return `rgb(${Math.round(Math.min(255, r * light))},${Math.round(Math.min(255, g * light))},${Math.round(Math.min(255, b * light))})`;
}

// Grains are drawn from pre-rendered sprites, one per colour bucket, pixel radius and
// style: far cheaper than a path per grain on a software canvas.
const BUCKETS = 32;
const sprites = new Map();
function sprite(t, radiusPx, shaded) {
  const bucket = Math.max(0, Math.min(BUCKETS - 1, Math.floor(t * BUCKETS)));
  const r = Math.max(1, Math.round(radiusPx * 2) / 2);
  const key = `${bucket}:${r}:${shaded}`;
  let c = sprites.get(key);
  if (!c) {
    c = document.createElement('canvas');
    c.width = c.height = Math.ceil(2 * r) + 2;
    const g = c.getContext('2d');
    const col = ramp((bucket + 0.5) / BUCKETS);
    const m = c.width / 2;
    if (shaded) {
      const grad = g.createRadialGradient(m - r * 0.35, m - r * 0.35, r * 0.1, m, m, r);
      grad.addColorStop(0, rgb(col, 1.35));
      grad.addColorStop(0.6, rgb(col, 0.9));
      grad.addColorStop(1, rgb(col, 0.45));
      g.fillStyle = grad;
    } else {
      g.fillStyle = rgb(col);
    }
    g.beginPath();
    g.arc(m, m, r, 0, 2 * Math.PI);
    g.fill();
    sprites.set(key, c);
  }
  return c;
}

function drawGrain(g, x, y, t, radiusPx, shaded) {
  const sp = sprite(t, radiusPx, shaded);
  g.drawImage(sp, Math.round(x - sp.width / 2), Math.round(y - sp.height / 2));
}

export function drawTop(cv, view, frame, det, tether) {
  const g = cv.getContext('2d');
  const { groove, samples, contract } = view;
  const STRIDE = contract.frame_stride, L = contract.detectors;
  const [lx, wz] = groove;
  const pad = 30;
  const s = Math.min((cv.width - 2 * pad) / lx, (cv.height - 2 * pad) / wz);
  const ox = (cv.width - s * lx) / 2, oz = (cv.height - s * wz) / 2;
  const P = (x, z) => [ox + x * s, oz + z * s];
  g.fillStyle = '#0b0f14';
  g.fillRect(0, 0, cv.width, cv.height);
  g.fillStyle = '#151c24';
  g.fillRect(ox, oz, lx * s, wz * s);
  // Grains, lowest first so the surface shows.
  const n = frame.length / STRIDE;
  const order = [...Array(n).keys()].sort((a, b) => frame[a * STRIDE + 1] - frame[b * STRIDE + 1]);
  for (const i of order) {
    const o = i * STRIDE;
    const [x, z] = P(frame[o], frame[o + 2]);
    drawGrain(g, x, z, shadeValue(view, frame[o + 1], frame[o + 4]), frame[o + 3] * s * 0.95, false);
  }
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
    g.fillStyle = '#fff';
    g.font = 'bold 13px system-ui';
    g.fillText(k ? 'b' : 'a', x - 4, z + 4);
  }
  // Axes.
  g.fillStyle = '#9aa7b4';
  g.font = '12px system-ui';
  g.fillText(`x → (0 to ${lx} m)`, ox, cv.height - 8);
  g.save();
  g.translate(12, oz + 4);
  g.rotate(Math.PI / 2);
  g.fillText(`z → (0 to ${wz} m)`, 0, 0);
  g.restore();
}

export function drawOblique(cv, view, frame, det, tether) {
  const g = cv.getContext('2d');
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
  const s = Math.min(cv.width / (span * 1.05), cv.height / (span * 0.75));
  const ox = cv.width / 2, oy = cv.height * 0.62;
  const S = ([u, v]) => [ox + u * s, oy - v * s];
  g.fillStyle = '#0b0f14';
  g.fillRect(0, 0, cv.width, cv.height);
  // Groove floor and walls outline.
  const corners = [[0, 0], [lx, 0], [lx, wz], [0, wz]];
  g.fillStyle = '#151c24';
  g.beginPath();
  corners.forEach(([x, z], i) => { const [a, b] = S(proj(x, 0, z)); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
  g.closePath();
  g.fill();
  g.strokeStyle = '#35506b';
  g.lineWidth = 1;
  for (const [x, z] of corners) {
    const [a, b] = S(proj(x, 0, z)), [c, d] = S(proj(x, groove[2] * 1.6, z));
    g.beginPath(); g.moveTo(a, b); g.lineTo(c, d); g.stroke();
  }
  // Everything sorted by nearness, far first (painter's algorithm).
  const items = [];
  const n = frame.length / STRIDE;
  for (let i = 0; i < n; i++) {
    const o = i * STRIDE;
    const p = proj(frame[o], frame[o + 1], frame[o + 2]);
    items.push([p[2], 0, i, p]);
  }
  for (let k = 0; k < 2; k++) {
    const c = L.centre + 3 * k;
    const p = proj(det[c], det[c + 1], det[c + 2]);
    items.push([p[2], 1, k, p]);
  }
  items.sort((a, b) => a[0] - b[0]);
  const tetherPts = [];
  for (let j = 0; j < tether.length; j += 3) tetherPts.push(S(proj(tether[j], tether[j + 1], tether[j + 2])));
  let tetherDrawn = false;
  const drawTether = () => {
    if (tetherDrawn || !tetherPts.length) return;
    tetherDrawn = true;
    g.strokeStyle = '#f5f5f5';
    g.lineWidth = 2.5;
    g.beginPath();
    tetherPts.forEach(([a, b], j) => (j ? g.lineTo(a, b) : g.moveTo(a, b)));
    g.stroke();
  };
  // The tether is drawn at the depth of its middle node.
  const mid = 3 * Math.floor(tether.length / 6);
  const tetherDepth = tether.length ? proj(tether[mid], tether[mid + 1], tether[mid + 2])[2] : 0;
  for (const [depth, kind, i, p] of items) {
    if (!tetherDrawn && depth > tetherDepth) drawTether();
    const [a, b] = S(p);
    if (kind === 0) {
      const o = i * STRIDE;
      drawGrain(g, a, b, shadeValue(view, frame[o + 1], frame[o + 4]), frame[o + 3] * s, true);
    } else {
      const r = det[L.radius + i] * s;
      const grad = g.createRadialGradient(a - r * 0.35, b - r * 0.35, r * 0.1, a, b, r);
      grad.addColorStop(0, '#ffffff');
      grad.addColorStop(0.35, i ? COLOR_B : COLOR_A);
      grad.addColorStop(1, '#10161d');
      g.fillStyle = grad;
      g.beginPath();
      g.arc(a, b, r, 0, 2 * Math.PI);
      g.fill();
      g.fillStyle = '#fff';
      g.font = 'bold 13px system-ui';
      g.fillText(i ? 'b' : 'a', a - 4, b + 4);
    }
  }
  drawTether();
  // The untethered twin's detectors, translucent and outlined dashed.
  const td = view.twin ? view.twin.detectors : [];
  for (let k = 0; k < 2 && td.length; k++) {
    const c = L.centre + 3 * k;
    const [a, b] = S(proj(td[c], td[c + 1], td[c + 2]));
    g.save();
    g.globalAlpha = 0.35;
    g.fillStyle = k ? COLOR_B : COLOR_A;
    g.beginPath();
    g.arc(a, b, td[L.radius + k] * s, 0, 2 * Math.PI);
    g.fill();
    g.globalAlpha = 0.9;
    g.setLineDash([5, 4]);
    g.strokeStyle = '#fff';
    g.stroke();
    g.restore();
  }
  g.fillStyle = '#9aa7b4';
  g.font = '12px system-ui';
  g.fillText(view.twin ? 'x forward →   solid: tethered, ghost: untethered' : 'x forward →', 10, cv.height - 10);
}
