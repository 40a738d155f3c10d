// tetherdem browser demo, page thread: loads the pre-settled bed, starts the
// simulation thread (sim-worker.js, the wasm core), and draws the views, the live
// plots and the readouts from the frames it sends.

const $ = (id) => document.getElementById(id);
const STRIDE = 5; // floats per grain in the frame buffer: x, y, z, radius, speed
const LIMITS = { vx: [0, 400], vy: [-300, 0] };
const DEFAULTS = { vx: 300, vy: -100, tether: true, speed: 1 };
const SPEEDS = [0.25, 0.5, 1, 2, 4];
const COLOR_A = '#4ea1ff';
const COLOR_B = '#ff6b6b';

let worker;          // the simulation thread
let asked = 0;       // the run last asked for (increments on every restart)
let running = true;
let settings = { ...DEFAULTS };
let samples = [];    // [t, ax, ay, az, bx, by, bz, fa, fb] per 0.05 s
let groove = [1.4, 1.1, 0.15];
let grainCount = 0;
let latest = null;   // the last frame of the current run
let csvWaiter = null;
const perf = { frames: 0, window: [], shown: 0, rtf: NaN, fps: NaN };

function showMessage(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = !text;
}

/** Reads the settings from the URL; invalid values are clamped or refused, with a message. */
function settingsFromUrl() {
  const q = new URLSearchParams(location.search);
  const s = { ...DEFAULTS };
  const notes = [];
  const num = (key, [lo, hi], unit) => {
    if (!q.has(key)) return;
    const text = q.get(key).trim();
    const v = text === '' ? NaN : Number(text); // Number('') would be 0
    if (!Number.isFinite(v)) {
      notes.push(`${key}=${q.get(key)} is not a number; using ${s[key]} ${unit}.`);
    } else if (v < lo || v > hi) {
      const c = Math.min(hi, Math.max(lo, v));
      notes.push(`${key}=${v} ${unit} is outside ${lo} to ${hi} ${unit}; clamped to ${c} ${unit}.`);
      s[key] = c;
    } else {
      s[key] = v;
    }
  };
  num('vx', LIMITS.vx, 'mm/s');
  num('vy', LIMITS.vy, 'mm/s');
  if (q.has('tether')) {
    const t = q.get('tether');
    if (t === '1' || t === 'true') s.tether = true;
    else if (t === '0' || t === 'false') s.tether = false;
    else notes.push(`tether=${t} is not 0 or 1; keeping the tether on.`);
  }
  if (q.has('speed')) {
    const v = Number(q.get('speed'));
    if (SPEEDS.includes(v)) s.speed = v;
    else notes.push(`speed=${q.get('speed')} is not one of ${SPEEDS.join(', ')}; using 1×.`);
  }
  return { s, notes };
}

function writeUrl() {
  const q = new URLSearchParams({ vx: settings.vx, vy: settings.vy, tether: settings.tether ? 1 : 0, speed: settings.speed });
  history.replaceState(null, '', `${location.pathname}?${q}`);
}

function syncControls() {
  $('vx').value = settings.vx;
  $('vy').value = settings.vy;
  $('tethered').checked = settings.tether;
  $('speed').value = String(settings.speed);
  $('vx-out').textContent = `${settings.vx} mm/s`;
  $('vy-out').textContent = `${String(settings.vy).replace('-', '−')} mm/s`;
}

/** Restarts the run with the current settings from the same bed. */
function restart() {
  asked += 1;
  worker.postMessage({ type: 'params', id: asked, params: { vx_mm_s: settings.vx, vy_mm_s: settings.vy, tethered: settings.tether } });
  writeUrl();
}

async function loadBed() {
  const res = await fetch('bed.csv');
  if (!res.ok) throw new Error(`bed.csv: HTTP ${res.status}`);
  const lines = (await res.text()).trim().split('\n').slice(1);
  const out = new Float64Array(lines.length * 10);
  lines.forEach((line, i) => {
    const v = line.split(',').map(Number);
    for (let k = 0; k < 10; k++) out[i * 10 + k] = k < v.length ? v[k] : 0;
  });
  return out;
}

/** The bed's saved contact histories (5 numbers each), or an empty array. */
async function loadContacts() {
  const res = await fetch('bed.contacts.csv');
  if (!res.ok) return new Float64Array(0);
  const lines = (await res.text()).trim().split('\n').slice(1).filter((l) => l.length);
  const out = new Float64Array(lines.length * 5);
  lines.forEach((line, i) => {
    const v = line.split(',').map(Number);
    for (let k = 0; k < 5; k++) out[i * 5 + k] = v[k];
  });
  return out;
}

// ---------------------------------------------------------------- colours

/** A perceptual blue → teal → yellow ramp for t in [0, 1]. */
function ramp(t) {
  const c = [[40, 30, 110], [30, 110, 160], [40, 170, 140], [160, 210, 80], [250, 230, 80]];
  const x = Math.min(0.9999, Math.max(0, t)) * (c.length - 1);
  const i = Math.floor(x), f = x - i;
  const m = (a, b) => Math.round(a + (b - a) * f);
  return [m(c[i][0], c[i + 1][0]), m(c[i][1], c[i + 1][1]), m(c[i][2], c[i + 1][2])];
}

/** Shading value in [0, 1] of a grain: its height in the bed, or its speed. */
function shadeValue(y, speed) {
  return settings.shade === 'speed' ? Math.sqrt(speed / 0.1) : y / (groove[2] * 1.15);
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

// ---------------------------------------------------------------- views

function drawTop(frame, det, tether) {
  const cv = $('top-view'), g = cv.getContext('2d');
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
    drawGrain(g, x, z, shadeValue(frame[o + 1], frame[o + 4]), frame[o + 3] * s * 0.95, false);
  }
  // Tracks with a mark every 5 s.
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
      const r = sm[0] / 5;
      if (Math.abs(r - Math.round(r)) * 5 < 0.024) {
        const [x, z] = P(sm[1 + 3 * k], sm[3 + 3 * k]);
        g.beginPath();
        g.arc(x, z, 4, 0, 2 * Math.PI);
        g.fill();
        if (sm[0] > 0) g.fillText(`${Math.round(sm[0])} s`, x + 6, z - 6);
      }
    }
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
    const [x, z] = P(det[3 * k], det[3 * k + 2]);
    g.fillStyle = col + 'cc';
    g.strokeStyle = '#fff';
    g.lineWidth = 1.5;
    g.beginPath();
    g.arc(x, z, det[14 + k] * s, 0, 2 * Math.PI);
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

function drawOblique(frame, det, tether) {
  const cv = $('oblique-view'), g = cv.getContext('2d');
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
    const p = proj(det[3 * k], det[3 * k + 1], det[3 * k + 2]);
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
  const tetherDepth = tether.length ? proj(tether[15], tether[16], tether[17])[2] : 0;
  for (const [depth, kind, i, p] of items) {
    if (!tetherDrawn && depth > tetherDepth) drawTether();
    const [a, b] = S(p);
    if (kind === 0) {
      const o = i * STRIDE;
      drawGrain(g, a, b, shadeValue(frame[o + 1], frame[o + 4]), frame[o + 3] * s, true);
    } else {
      const r = det[14 + i] * s;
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
  g.fillStyle = '#9aa7b4';
  g.font = '12px system-ui';
  g.fillText('x forward →', 10, cv.height - 10);
}

// ---------------------------------------------------------------- plots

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

function drawSeries(g, box, t, series, yLabel, fromZero = false) {
  const [x0, y0, w, h] = box;
  const tMax = Math.max(5, t.length ? t[t.length - 1] : 5);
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
    g.beginPath();
    s.values.forEach((v, i) => (i ? g.lineTo(X(t[i]), Y(v)) : g.moveTo(X(t[i]), Y(v))));
    g.stroke();
  }
  return tMax;
}

function drawPlots() {
  const t = samples.map((s) => s[0]);
  const d = $('plot-disp'), gd = d.getContext('2d');
  gd.fillStyle = '#0b0f14';
  gd.fillRect(0, 0, d.width, d.height);
  const first = samples[0];
  const panelH = (d.height - 50) / 3;
  let tMax = 5;
  ['x', 'y', 'z'].forEach((axis, k) => {
    const disp = (det) => samples.map((s) => 1000 * (s[1 + 3 * det + k] - first[1 + 3 * det + k]));
    tMax = drawSeries(gd, [52, 8 + k * (panelH + 6), d.width - 64, panelH], t,
      [{ values: first ? disp(0) : [], colour: COLOR_A }, { values: first ? disp(1) : [], colour: COLOR_B }],
      `D${axis} (mm)`);
  });
  gd.fillStyle = '#9aa7b4';
  gd.fillText(`t (s), 0 to ${tMax.toFixed(1)}`, 52, d.height - 8);
  const f = $('plot-force'), gf = f.getContext('2d');
  gf.fillStyle = '#0b0f14';
  gf.fillRect(0, 0, f.width, f.height);
  tMax = drawSeries(gf, [52, 8, f.width - 64, f.height - 44], t,
    [{ values: samples.map((s) => s[7]), colour: COLOR_A }, { values: samples.map((s) => s[8]), colour: COLOR_B }],
    settings.tether ? 'connection force (N)' : 'connection force (N): no tether', true);
  gf.fillStyle = '#9aa7b4';
  gf.fillText(`t (s), 0 to ${tMax.toFixed(1)}`, 52, f.height - 8);
}

// ---------------------------------------------------------------- loop

/** A frame from the simulation thread: keep it if it belongs to the current run. */
function onFrame(m) {
  if (m.runId !== asked) return;
  if (!latest || latest.runId !== m.runId) {
    samples = [];
    perf.window = []; // rates restart with the run
  }
  for (let i = 0; i < m.samples.length; i += 9) samples.push(Array.from(m.samples.subarray(i, i + 9)));
  if (m.failed && !(latest && latest.failed)) {
    showMessage(`The run stopped: ${m.failed}. Its data up to then can still be downloaded; change a setting or press Reset.`);
  }
  latest = m;
}

function tick(now) {
  worker.postMessage({ type: 'frame' });
  if (latest) {
    drawTop(latest.frame, latest.detectors, latest.tether);
    drawOblique(latest.frame, latest.detectors, latest.tether);
    drawPlots();
    perf.frames += 1;
    // Rates over the last 3 s of wall time (a 1 s window jitters with the worker's
    // stepping chunks), shown twice a second.
    perf.window.push([now, latest.time, perf.frames]);
    while (perf.window.length > 2 && now - perf.window[0][0] > 3000) perf.window.shift();
    if (now - perf.shown >= 500 && now - perf.window[0][0] >= 900) {
      const [w0, s0, f0] = perf.window[0];
      const elapsed = (now - w0) / 1000;
      perf.rtf = running ? (latest.time - s0) / elapsed : 0;
      perf.fps = (perf.frames - f0) / elapsed;
      perf.shown = now;
      $('rtf').textContent = `×${perf.rtf.toFixed(2)}`;
      $('fps').textContent = `${perf.fps.toFixed(0)} fps`;
    }
    $('time').textContent = `${latest.time.toFixed(2)} s`;
    const lastSample = samples[samples.length - 1];
    $('force').textContent = settings.tether && lastSample ? `${lastSample[7].toFixed(3)} / ${lastSample[8].toFixed(3)} N` : 'no tether';
  }
  requestAnimationFrame(tick);
}

function bindControls() {
  const onSlider = (key, id) => {
    $(id).addEventListener('input', () => {
      settings[key] = Number($(id).value);
      syncControls();
      restart();
    });
  };
  onSlider('vx', 'vx');
  onSlider('vy', 'vy');
  $('tethered').addEventListener('change', () => { settings.tether = $('tethered').checked; restart(); });
  $('speed').addEventListener('change', () => {
    settings.speed = Number($('speed').value);
    worker.postMessage({ type: 'speed', value: settings.speed });
    writeUrl();
  });
  $('shade').addEventListener('change', () => {
    settings.shade = $('shade').value;
    $('legend-shade').textContent = `grains coloured by ${settings.shade}`;
  });
  $('play').addEventListener('click', () => {
    running = !running;
    worker.postMessage({ type: 'running', value: running });
    $('play').textContent = running ? 'Pause' : 'Play';
    $('play').setAttribute('aria-pressed', String(running));
    perf.window = [];
  });
  $('reset').addEventListener('click', () => {
    asked += 1;
    worker.postMessage({ type: 'reset', id: asked });
    showMessage('');
  });
  $('download').addEventListener('click', async () => {
    const text = await new Promise((resolve) => { csvWaiter = resolve; worker.postMessage({ type: 'csv' }); });
    const blob = new Blob([text], { type: 'text/csv' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `tetherdem_vx${settings.vx}_vy${settings.vy}_${settings.tether ? 'tethered' : 'untethered'}.csv`;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  });
}

async function main() {
  const { s, notes } = settingsFromUrl();
  settings = { ...s, shade: 'height' };
  syncControls();
  if (notes.length) showMessage(notes.join(' '));
  const bed = await loadBed();
  const contacts = await loadContacts();
  worker = new Worker(new URL('./sim-worker.js', import.meta.url), { type: 'module' });
  const started = new Promise((resolve, reject) => {
    worker.onmessage = (ev) => {
      const m = ev.data;
      if (m.type === 'frame') onFrame(m);
      else if (m.type === 'csv' && csvWaiter) { csvWaiter(m.text); csvWaiter = null; }
      else if (m.type === 'error') { showMessage(m.message); reject(new Error(m.message)); }
      else if (m.type === 'ready') {
        groove = m.groove;
        grainCount = m.grains;
        $('grains').textContent = `${m.grains}`;
        resolve();
      }
    };
    worker.onerror = (e) => reject(new Error(e.message));
  });
  asked = 1;
  worker.postMessage({ type: 'init', id: asked, bed, contacts, params: { vx_mm_s: settings.vx, vy_mm_s: settings.vy, tethered: settings.tether } }, [bed.buffer, contacts.buffer]);
  worker.postMessage({ type: 'speed', value: settings.speed });
  await started;
  writeUrl();
  bindControls();
  // Ready once the first frame of the run is in.
  await new Promise((resolve) => {
    const wait = () => (latest ? resolve() : (worker.postMessage({ type: 'frame' }), setTimeout(wait, 20)));
    wait();
  });
  requestAnimationFrame(tick);
}

const ready = main();
window.tetherdem = {
  ready: ready.then(() => true),
  state: () => ({
    vx_mm_s: settings.vx,
    vy_mm_s: settings.vy,
    tethered: settings.tether,
    time_s: latest ? latest.time : 0,
    running,
    grains: grainCount,
    tether_nodes: latest ? latest.tether.length / 3 : 0,
    realtime_factor: perf.rtf,
    fps: perf.fps,
    run_id: latest ? latest.runId : 0,
    // The parameters the core run in the worker actually has (not the page's controls).
    core: latest ? latest.params : null,
    failed: latest ? latest.failed : null,
  }),
};
ready.catch((e) => showMessage(`The demo could not start: ${e}`));
