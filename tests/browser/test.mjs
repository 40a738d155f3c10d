// Browser end-to-end test of the tetherdem web demo: drives the served www/ page in Debian's
// Chromium through playwright-core. Usage: node tests/browser/test.mjs http://127.0.0.1:PORT/
// Prints `ok - name` / `not ok - name: reason` per check (`# figure - name` for a
// measurement, which prints its figures but is not counted as a test), then
// `browser: N passed, M failed`.
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';
import { mkdir, readFile, stat } from 'node:fs/promises';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { overTenSeconds } from './measure.mjs';

const BASE = process.argv[2] || 'http://127.0.0.1:8000/';
const OUT_DIR = join(dirname(fileURLToPath(import.meta.url)), 'out');
const CSV_HEADER = 't_s,a_x_m,a_y_m,a_z_m,b_x_m,b_y_m,b_z_m,force_a_n,force_b_n';
// The comparison of `tetherdem paper --oc 1,2` on the demo's bed, when run.sh made it.
const EXPECTED = process.env.TETHERDEM_PAPER_JSON
  ? JSON.parse(readFileSync(process.env.TETHERDEM_PAPER_JSON, 'utf8'))
  : null;
/** The final state hash of `tetherdem paper`'s run of OC `oc` beside that comparison. */
const paperHash = (oc) => JSON.parse(readFileSync(
  join(dirname(process.env.TETHERDEM_PAPER_JSON), 'runs', `oc${oc}-seed1`, 'manifest.json'), 'utf8')).state_hash;
const WHOLE_RUN_LIMIT_MS = 480_000; // the whole script must end within 8 minutes (the 20 s study run takes up to 2.5)

let passed = 0;
let failed = 0;
let browser = null;
const consoleErrors = []; // console messages of type "error", from every page
const pageErrors = []; // uncaught exceptions ("pageerror"), from every page
const badRequests = []; // failed requests and HTTP errors, printed only to help debugging

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Rejects with a clear message when `promise` takes longer than `ms`. */
function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what}: timed out after ${ms} ms`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

/** Runs one named check, bounded by `ms`, and counts it as passed or failed. */
async function check(name, ms, fn) {
  try {
    await withTimeout(Promise.resolve().then(fn), ms, name);
    passed += 1;
    console.log(`ok - ${name}`);
  } catch (err) {
    failed += 1;
    const reason = String((err && err.message) || err).split('\n')[0];
    console.log(`not ok - ${name}: ${reason}`);
  }
}

/**
 * Runs one named measurement, bounded by `ms`: it prints its figures but is not a
 * test, so it does not count as passed; one that cannot measure counts as failed.
 */
async function figure(name, ms, fn) {
  try {
    await withTimeout(Promise.resolve().then(fn), ms, name);
    console.log(`# figure - ${name}`);
  } catch (err) {
    failed += 1;
    const reason = String((err && err.message) || err).split('\n')[0];
    console.log(`not ok - ${name}: ${reason}`);
  }
}

function assert(condition, message) {
  if (!condition) throw new Error(message);
}

/** Collects errors of `page` (labelled for the report) into the shared lists. */
function watch(page, label) {
  page.on('console', (msg) => {
    if (msg.type() !== 'error') return;
    const where = msg.location() && msg.location().url;
    // Chromium asks for /favicon.ico on its own; a page without one is not an error of the page.
    if (where && /\/favicon\.ico(\?|$)/.test(where)) return;
    consoleErrors.push(`[${label}] ${msg.text()}${where ? ` (${where})` : ''}`);
  });
  page.on('pageerror', (err) => pageErrors.push(`[${label}] ${err.message}`));
  page.on('requestfailed', (req) =>
    badRequests.push(`[${label}] ${req.url()}: ${req.failure() ? req.failure().errorText : 'failed'}`));
  page.on('response', (res) => {
    if (res.status() >= 400) badRequests.push(`[${label}] ${res.url()}: HTTP ${res.status()}`);
  });
  page.setDefaultTimeout(10_000);
  page.setDefaultNavigationTimeout(20_000);
}

/** window.tetherdem.state() of `page` (awaited in case it returns a Promise). */
function state(page) {
  return page.evaluate(async () => await window.tetherdem.state());
}

/** Polls state() until `pred(state)` holds; returns that state, or throws after `ms`. */
async function waitForState(page, pred, ms, what) {
  const deadline = Date.now() + ms;
  let last;
  for (;;) {
    last = await state(page);
    if (pred(last)) return last;
    if (Date.now() > deadline) {
      throw new Error(`${what} not reached within ${ms} ms; last state ${JSON.stringify(last)}`);
    }
    await sleep(50);
  }
}

/** Waits until window.tetherdem exists and its `ready` Promise resolves (at most `ms`). */
async function waitReady(page, ms = 15_000) {
  const start = Date.now();
  await page.waitForFunction(() => window.tetherdem && window.tetherdem.ready, null, { timeout: ms });
  const left = Math.max(1, ms - (Date.now() - start));
  await withTimeout(page.evaluate(async () => { await window.tetherdem.ready; return true; }), left,
    'window.tetherdem.ready');
}

/** URL of the page with the given query string ("" for none). */
function pageUrl(query) {
  const u = new URL(BASE);
  u.search = query;
  return u.toString();
}

/** Pixel statistics of a canvas; for a WebGL canvas, read through a 2d copy. */
function canvasStats(page, selector) {
  return page.evaluate((sel) => {
    const c = document.querySelector(sel);
    if (!c) return { error: `no element ${sel}` };
    if (!(c instanceof HTMLCanvasElement)) return { error: `${sel} is not a canvas` };
    if (!c.width || !c.height) return { error: `${sel} has size ${c.width}x${c.height}` };
    let ctx = c.getContext('2d');
    let via = '2d';
    if (!ctx) { // the canvas holds another kind of context: copy its picture into a 2d canvas
      const copy = document.createElement('canvas');
      copy.width = c.width;
      copy.height = c.height;
      ctx = copy.getContext('2d');
      ctx.drawImage(c, 0, 0);
      via = 'drawImage copy';
    }
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const [r0, g0, b0, a0] = [d[0], d[1], d[2], d[3]];
    const colours = new Set();
    let differing = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] !== r0 || d[i + 1] !== g0 || d[i + 2] !== b0 || d[i + 3] !== a0) differing += 1;
      if (colours.size <= 1000) colours.add(((d[i] << 24) | (d[i + 1] << 16) | (d[i + 2] << 8) | d[i + 3]) >>> 0);
    }
    return { width: c.width, height: c.height, differingFraction: differing / (d.length / 4),
      colours: colours.size, via };
  }, selector);
}

/** The value at dotted path `k` ("max_dev_mm.x") of `o`. */
const pick = (o, k) => k.split('.').reduce((a, p) => a[p], o);

/** The events.csv of `tetherdem paper`'s run of OC `oc` beside the comparison, as rows. */
function readEvents(oc) {
  const text = readFileSync(join(dirname(process.env.TETHERDEM_PAPER_JSON), 'runs', `oc${oc}-seed1`, 'events.csv'), 'utf8');
  const [head, ...rows] = text.trim().split('\n');
  const keys = head.split(',');
  return rows.map((r) => {
    const o = Object.fromEntries(r.split(',').map((v, i) => [keys[i], v]));
    o.t_start_s = Number(o.t_start_s);
    return o;
  });
}

/** A hash of a canvas's pixels. */
function canvasHash(page, selector) {
  return page.evaluate((sel) => {
    const c = document.querySelector(sel);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let h = 2166136261;
    for (let i = 0; i < d.length; i += 7) h = Math.imul(h ^ d[i], 16777619) >>> 0;
    return `${c.width}x${c.height}:${h}`;
  }, selector);
}

/** Sets the range input `selector` to `value` with the keyboard (Home, then ArrowRight steps). */
async function setRangeByKeyboard(page, selector, value) {
  const slider = page.locator(selector);
  const { min, step } = await slider.evaluate((el) => ({ min: Number(el.min || 0), step: Number(el.step || 1) }));
  await slider.focus();
  await page.keyboard.press('Home');
  const presses = Math.round((value - min) / step);
  for (let i = 0; i < presses; i += 1) await page.keyboard.press('ArrowRight');
  if (Number(await slider.inputValue()) !== value) {
    // Keyboard did not land on the value (different step?): set it directly, with input + change.
    await slider.fill(String(value));
  }
}

async function main() {
  const watchdog = setTimeout(async () => {
    failed += 1;
    console.log(`not ok - whole run: exceeded ${WHOLE_RUN_LIMIT_MS} ms`);
    report();
    if (browser) await withTimeout(browser.close(), 5_000, 'close').catch(() => {});
    process.exit(1);
  }, WHOLE_RUN_LIMIT_MS);

  try {
    browser = await withTimeout(chromium.launch({
      executablePath: '/usr/bin/chromium',
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
      timeout: 30_000,
    }), 35_000, 'chromium.launch');
  } catch (err) {
    failed += 1;
    console.log(`not ok - launch chromium: ${String(err.message || err).split('\n')[0]}`);
    clearTimeout(watchdog);
    report();
    return;
  }

  try {
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true,
      permissions: ['clipboard-read', 'clipboard-write'] });
    const page = await context.newPage();
    watch(page, 'main');

    // a. The page loads, without console errors or uncaught exceptions so far. The
    //    live run (`live=1`; the page opens on the full-scale recording by default,
    //    checked below).
    await check('page loads without errors', 25_000, async () => {
      const res = await page.goto(pageUrl('?live=1'), { waitUntil: 'load' });
      assert(res && res.ok(), `HTTP ${res ? res.status() : 'no response'}`);
      assert(consoleErrors.length === 0, `console errors: ${consoleErrors.join(' | ')}`);
      assert(pageErrors.length === 0, `page errors: ${pageErrors.join(' | ')}`);
    });

    // b. window.tetherdem.ready resolves.
    await check('window.tetherdem.ready resolves within 15 s', 16_000, () => waitReady(page, 15_000));

    // c. Both views draw something (polled: the first frames may come a little after ready).
    for (const selector of ['#top-view', '#oblique-view']) {
      await check(`canvas ${selector} is not blank`, 12_000, async () => {
        const deadline = Date.now() + 8_000;
        for (;;) {
          const s = await canvasStats(page, selector);
          if (s.error) throw new Error(s.error);
          const good = s.differingFraction >= 0.02 && s.colours > 20;
          if (good) return;
          if (Date.now() > deadline) {
            throw new Error(`${s.width}x${s.height} (${s.via}): ${(100 * s.differingFraction).toFixed(2)}% ` +
              `pixels differ from the top-left one (need >= 2%), ${s.colours} colours (need > 20)`);
          }
          await sleep(250);
        }
      });
    }

    // d. Moving the Vx slider restarts the run with the new Vx and records it in the URL.
    await check('Vx slider restarts the run with Vx = 150 mm/s', 15_000, async () => {
      const before = await state(page);
      await setRangeByKeyboard(page, '#vx', 150);
      const after = await waitForState(page,
        (s) => s.vx_mm_s === 150 && s.run_id > before.run_id && s.core && s.core.vx_mm_s === 150, 3_000,
        'the core run in the worker has vx_mm_s === 150, with a new run_id');
      assert(after.time_s < 2, `time_s ${after.time_s} after the restart (want < 2)`);
      const deadline = Date.now() + 2_000;
      let search = '';
      for (;;) {
        search = await page.evaluate(() => window.location.search);
        if (new URLSearchParams(search).get('vx') === '150') break;
        if (Date.now() > deadline) throw new Error(`URL query is "${search}" (want vx=150)`);
        await sleep(100);
      }
    });

    // e0. Compare mode is on by default: the tethered run and its untethered twin
    //     both advance, and the study's metrics of the pair come out.
    await check('compare mode: both runs advance, with live metrics', 15_000, async () => {
      const s0 = await waitForState(page, (s) => s.compare === true && s.samples > 2 && s.twin_samples > 2, 8_000,
        'compare mode with samples of both runs');
      const s1 = await waitForState(page, (s) => s.twin_samples > s0.twin_samples && s.samples > s0.samples, 6_000,
        'both runs recording more samples');
      assert(s1.metrics && Number.isFinite(s1.metrics.max_dev_mm.x), `metrics ${JSON.stringify(s1.metrics)}`);
      assert(s1.state_hash && s1.twin_state_hash && s1.state_hash !== s1.twin_state_hash,
        `hashes ${s1.state_hash} / ${s1.twin_state_hash}`);
      // In lockstep: the pair shown is at the same simulated time.
      assert(s1.time_s === s1.twin_time_s, `tethered at t = ${s1.time_s} s, untethered at ${s1.twin_time_s} s`);
      const shown = (await page.locator('#metrics').innerText()).trim();
      assert(/max dev/.test(shown) && /\d+\.\d/.test(shown), `#metrics shows "${shown}"`);
      // The panel's table keeps a place for the column to the wall, so that it does not jump when it comes.
      const head = await page.locator('#metrics tr').first().locator('th').allInnerTexts();
      assert(head.length === 3 && /to wall/.test(head[2]), `#metrics columns before any wall: ${JSON.stringify(head)}`);
    });

    // e1. A study preset sets both speeds and restarts.
    await check('preset Vx 200 sets Vx = 200, Vy = -100 mm/s', 10_000, async () => {
      const s0 = await state(page);
      await page.locator('.presets button[data-vx="200"]').click();
      await waitForState(page, (s) => s.run_id > s0.run_id && s.core && s.core.vx_mm_s === 200 && s.core.vy_mm_s === -100,
        3_000, 'the core run has vx 200 and vy -100');
    });

    // e2. Hidden, the simulation takes no steps; shown again, it goes on.
    await check('a hidden page takes no steps', 12_000, async () => {
      const setHidden = (hidden) => page.evaluate((h) => {
        Object.defineProperty(document, 'hidden', { value: h, configurable: true });
        document.dispatchEvent(new Event('visibilitychange'));
      }, hidden);
      await setHidden(true);
      await sleep(400);
      const t0 = await page.evaluate(() => window.tetherdem.state().time_s);
      await sleep(1_000);
      // The page itself draws nothing while hidden; ask the worker directly via a state read.
      const t1 = await page.evaluate(() => window.tetherdem.state().time_s);
      await setHidden(false);
      assert(t1 === t0, `time_s moved from ${t0} to ${t1} while hidden`);
      const t2 = await waitForState(page, (s) => s.time_s > t1, 5_000, 'time advancing once shown');
      assert(t2.hidden === false, 'still marked hidden');
    });

    // e. Single-run mode: the tethered checkbox removes and brings back the tether,
    //    each time as a new run.
    await check('tethered toggle removes and restores the tether (and the force plot)', 15_000, async () => {
      const c0 = await state(page);
      // In compare mode the toggle shows the compared run's tether, dimmed and disabled.
      const box = await page.evaluate(() => ({ checked: document.querySelector('#tethered').checked, disabled: document.querySelector('#tethered').disabled,
        dimmed: document.querySelector('#tethered-row').classList.contains('dimmed') }));
      assert(box.checked && box.disabled && box.dimmed, `compare mode's tether box ${JSON.stringify(box)}`);
      await page.locator('#compare').click();
      const s0 = await waitForState(page, (s) => s.run_id > c0.run_id && s.core && s.core.compare === false, 3_000,
        'a single run, with a new run_id');
      await page.locator('#tethered').click();
      const s1 = await waitForState(page,
        (s) => s.tethered === false && s.run_id > s0.run_id && s.core && s.core.tethered === false, 3_000,
        'the core run is untethered, with a new run_id');
      assert(s1.tether_nodes === 0, `tether_nodes ${s1.tether_nodes} when untethered (want 0)`);
      // (the plots are in the panel, which may be closed: the figure's own hidden flag)
      const forceHidden = () => page.locator('#force-figure').evaluate((el) => el.hidden);
      assert(await forceHidden(), 'an untethered single run shows an empty force plot');
      await page.locator('#tethered').click();
      const s2 = await waitForState(page,
        (s) => s.tethered === true && s.run_id > s1.run_id && s.core && s.core.tethered === true, 3_000,
        'the core run is tethered again, with a new run_id');
      assert(s2.tether_nodes > 0, `tether_nodes ${s2.tether_nodes} when tethered (want > 0)`);
      assert(!(await forceHidden()), 'a tethered run hides its force plot');
    });

    // f. Reset starts the run over from t = 0.
    await check('reset restarts from t = 0', 18_000, async () => {
      await sleep(1_500);
      const s0 = await waitForState(page, (s) => s.time_s > 0.2, 10_000, 'time_s > 0.2');
      await page.locator('#reset').click();
      const s1 = await waitForState(page, (s) => s.run_id > s0.run_id, 3_000, 'a new run_id after reset');
      assert(s1.time_s < 0.3, `time_s ${s1.time_s} just after reset (want < 0.3)`);
    });

    // g. Play/pause stops and resumes the simulation clock.
    await check('play/pause stops and resumes the simulation', 12_000, async () => {
      await page.locator('#play').click();
      const paused = await waitForState(page, (s) => s.running === false && s.worker_running === false, 3_000,
        'running false, in the simulation thread too');
      await sleep(500);
      const later = await state(page);
      assert(later.time_s === paused.time_s, `time_s moved from ${paused.time_s} to ${later.time_s} while paused`);
      await page.locator('#play').click();
      await waitForState(page, (s) => s.running === true, 3_000, 'running true');
      await waitForState(page, (s) => s.time_s > later.time_s, 5_000, 'time_s advancing after resume');
    });

    // g2. The study's 20 s: the run stops there with a summary of the metrics, and
    //     "keep running" goes on. On that finished run: its marks against the native
    //     run's events, the metrics to the first wall contact and the n/m ratio,
    //     scrubbing, and a resize while it is held at the end.
    await page.locator('#play').click(); // the main page pauses meanwhile, so the two do not share the cores
    const p3 = await context.newPage();
    watch(p3, 'end');
    let end = null;
    await check('the run ends at the study\'s duration with a summary', 170_000, async () => {
      await p3.goto(pageUrl('?live=1&speed=4'), { waitUntil: 'load' });
      await waitReady(p3, 15_000);
      end = await waitForState(p3, (s) => s.ended === true, 150_000, 'ended');
      // Stopped at the study's step count, round(20 s / dt), as `tetherdem paper`:
      // within half a step (dt ≈ 3.5e-4 s) of 20 s.
      assert(Math.abs(end.time_s - 20) < 2e-4, `ended at t = ${end.time_s} s (want 20)`);
      assert(end.twin_time_s === end.time_s, `the untethered run ended at ${end.twin_time_s} s`);
      // Bit-identical to the native runs: the two threads' final states are those
      // of `tetherdem paper`'s OC 2 (tethered) and OC 1 (untethered) on the same bed.
      assert(end.state_hash_steps === end.steps && end.twin_state_hash_steps === end.steps,
        `hashes of steps ${end.state_hash_steps} / ${end.twin_state_hash_steps}, not of the end (${end.steps})`);
      if (EXPECTED) {
        assert(end.state_hash === paperHash(2), `tethered state ${end.state_hash}, paper's OC 2 ${paperHash(2)}`);
        assert(end.twin_state_hash === paperHash(1), `untethered state ${end.twin_state_hash}, paper's OC 1 ${paperHash(1)}`);
        // The metrics are those of `tetherdem paper` on the same bed and conditions
        // (OC 1 and 2, calibrated preset, seed 1).
        const want = EXPECTED.comparisons.find((c) => c.id === 1);
        for (const k of ['max_dev_mm.x', 'max_dev_mm.y', 'max_dev_mm.z', 'final_dx_pct.a', 'z_spread_ratio.b', 'peak_connection_force_n']) {
          const [g, w] = [pick(end.metrics, k), pick(want, k)];
          // The paper's merge reads its runs' CSVs (positions to 1e-9 m, forces to 7
          // digits), so they agree to about 1e-8; allow 1e-6.
          assert(Math.abs(g - w) <= 1e-6 * Math.max(1, Math.abs(w)), `${k}: demo ${g}, paper ${w}`);
        }
      }
      await p3.locator('#summary').waitFor({ state: 'visible', timeout: 3_000 });
      const text = await p3.locator('#summary-metrics').innerText();
      assert(/max deviation/.test(text) && /\(N\)/.test(text), `summary "${text}"`);
      const explained = await p3.locator('#summary-explain').innerText();
      assert(/largest gap/.test(explained) && /largest pull/.test(explained), `explanations "${explained}"`);
      await sleep(500);
      const still = await state(p3);
      assert(still.time_s === end.time_s, `time moved past the end to ${still.time_s}`);
      // The play button says what it does at the end: replay from t = 0.
      const [label, aria] = [await p3.locator('#play').innerText(), await p3.locator('#play').getAttribute('aria-label')];
      assert(label === 'Replay' && /from t = 0/.test(aria), `play button at the end: "${label}" (${aria})`);
    });

    // g2a. The marks of the run are the native runs' events: touchdown, wall hits.
    await check('event marks of the default run: touchdowns and wall hits as the native run recorded them', 10_000, async () => {
      assert(end, 'the run did not end');
      if (!EXPECTED) return;
      for (const [oc, list, label] of [[2, end.marks, 'tethered'], [1, end.twin_marks, 'untethered']]) {
        const ev = readEvents(oc);
        for (const k of [0, 1]) {
          const first = ev.find((e) => e.event === 'bed' && e.detector === 'ab'[k]);
          const got = list.find((m) => m.kind === 'touchdown' && m.detector === k);
          assert(got && Math.abs(got.t_s - first.t_start_s) < 2e-6, `${label} ${'ab'[k]} touchdown ${got && got.t_s}, native ${first.t_start_s}`);
          const walls = ev.filter((e) => e.event === 'wall' && e.detector === 'ab'[k] && e.wall !== 'floor');
          const marked = list.filter((m) => m.kind === 'wall' && m.detector === k);
          assert(walls.length > 0 ? marked.length > 0 : marked.length === 0, `${label} ${'ab'[k]}: ${marked.length} wall marks for ${walls.length} contacts`);
          for (const m of marked) {
            assert(walls.some((w) => w.wall === m.wall && Math.abs(w.t_start_s - m.t_s) < 2e-6),
              `${label} ${'ab'[k]} wall mark ${m.wall} at ${m.t_s} is not a native contact`);
          }
        }
        const peak = list.find((m) => m.kind === 'peak_force');
        if (label === 'tethered') {
          const want = EXPECTED.comparisons.find((c) => c.id === 1).peak_connection_force_n;
          assert(peak && Math.abs(peak.value - want) <= 1e-6 * want, `peak mark ${peak && peak.value} N, paper ${want}`);
        }
      }
      const caption = await p3.locator('#narration').innerText();
      assert(/ at \d+\.\d\d s/.test(caption), `caption "${caption}"`);
    });

    // g2b. Metrics up to the first wall contact, and a ratio over almost no
    //      displacement shown as not meaningful where it is.
    await check('metrics to the first wall contact equal the paper\'s, and the n/m ratio is explained', 10_000, async () => {
      assert(end, 'the run did not end');
      const c = end.comparison;
      if (EXPECTED) {
        const want = EXPECTED.comparisons.find((x) => x.id === 1);
        assert(Math.abs(c.first_wall_s - want.first_wall_contact_s[0]) < 1e-9, `first wall ${c.first_wall_s}, paper ${want.first_wall_contact_s[0]}`);
        for (const k of ['max_dev_mm.x', 'max_dev_mm.z', 'z_spread_ratio.b', 'peak_connection_force_n']) {
          const [first, rest] = [k.split('.')[0], k.split('.').slice(1)];
          const w = rest.length ? want[`${first}_before_wall`][rest[0]] : want[`${first}_before_wall`];
          const g = pick(c.before_wall, k);
          assert(Math.abs(g - w) <= 1e-6 * Math.max(1, Math.abs(w)), `${k} before the wall: demo ${g}, paper ${w}`);
        }
        assert(c.findings.final_dx_meaningful.b === want.final_dx_pct_meaningful.b[0], `final ΔX b meaningful ${c.findings.final_dx_meaningful.b}`);
      }
      // A ratio over less than a grain's displacement is "n/m", with its reason; the
      // summary shows one exactly where the page's findings say so.
      // Both columns: the whole run's findings and those to the first wall.
      const nmCount = [c.findings, c.findings_before_wall].filter(Boolean)
        .flatMap((f) => ['a', 'b'].flatMap((k) => [f.final_dx_meaningful[k], f.z_spread_meaningful[k]]))
        .filter((ok) => !ok).length;
      const nms = await p3.locator('#summary-metrics .nm').count();
      assert(nms === nmCount, `${nms} n/m cells for ${nmCount} ratios not meaningful`);
      if (nms > 0) {
        const nm = await p3.locator('#summary-metrics .nm').first().getAttribute('title');
        assert(nm && /not meaningful/.test(nm) && /grain/.test(nm), `n/m reason "${nm}"`);
      }
      const wallAt = c.first_wall_s.toFixed(2);
      const head = await p3.locator('#summary-metrics tr').first().innerText();
      assert(/whole run/.test(head) && head.includes(`to wall (${wallAt} s)`), `columns "${head}" (first wall ${wallAt} s)`);
      // The views' labels (marks, track times, off-view notes, legend) neither overlap nor leave the view.
      const boxes = (await state(p3)).label_boxes;
      let labels = 0;
      for (const [name, v] of Object.entries(boxes)) {
        if (!v) continue;
        labels += v.boxes.length;
        v.boxes.forEach(([x0, y0, x1, y1], i) => {
          assert(x0 >= 0 && y0 >= 0 && x1 <= v.w && y1 <= v.h, `${name} view: label ${i} at [${[x0, y0, x1, y1].map((q) => q.toFixed(0))}] leaves the ${v.w}×${v.h} view`);
          v.boxes.slice(0, i).forEach(([a0, b0, a1, b1], j) => {
            assert(!(x0 < a1 && x1 > a0 && y0 < b1 && y1 > b0), `${name} view: labels ${j} and ${i} overlap`);
          });
        });
      }
      assert(labels >= 3, `only ${labels} labels drawn: ${JSON.stringify(boxes)}`);
      const panelHead = await p3.locator('#metrics tr').first().locator('th').allInnerTexts();
      assert(panelHead.length === 3 && panelHead[2] === `to wall (${wallAt} s)`, `panel columns after the wall: ${JSON.stringify(panelHead)}`);
      const flag = await p3.locator('#summary-wall').innerText();
      assert(/front wall/.test(flag) && flag.includes(`${wallAt} s`), `wall flag "${flag}"`);
      // Live, what comes after the small groove's wall is flagged as the walls', and
      // the key numbers under the scene are those up to it.
      assert(/Live groove/.test(flag) && /not the study's/.test(flag), `live wall flag "${flag}"`);
      const keys = await p3.locator('#key-numbers').innerText();
      const before = c.before_wall.peak_connection_force_n.toFixed(2);
      assert(keys.includes(`groove's wall at ${wallAt} s`) && /not the study's/.test(keys) && keys.includes(`peak pull ${before} N`),
        `key numbers "${keys}" (peak to the wall ${before} N)`);
    });

    // g2c. The finished run scrubbed back: views, caption and timeline at that time.
    await check('scrubbing a finished run shows the state at the scrubbed time', 15_000, async () => {
      assert(end, 'the run did not end');
      await p3.locator('#summary-close').click();
      const before = await canvasHash(p3, '#top-view');
      await p3.locator('#timeline').fill('3');
      const s = await waitForState(p3, (x) => x.scrub_s !== null && Math.abs(x.shown_time_s - 3) < 1e-9, 3_000, 'shown at 3 s');
      assert(s.time_s === end.time_s, `the run moved to ${s.time_s}`);
      await sleep(300);
      const after = await canvasHash(p3, '#top-view');
      assert(after !== before, 'the top view did not change when scrubbed');
      const out = await p3.locator('#timeline-out').innerText();
      assert(/^3\.00 s \(run at 20\.00\)/.test(out), `timeline says "${out}"`);
      // The caption narrates the latest mark before 3 s.
      // (of the marks that read right: hops under a few mm are not narrated)
      const latest = [...s.readable_marks, ...s.readable_twin_marks].filter((m) => m.t_s <= 3 && m.kind !== 'peak_force').sort((a, b) => a.t_s - b.t_s).pop();
      const caption = await p3.locator('#narration').innerText();
      assert(latest && caption.includes(latest.t_s.toFixed(2)), `caption "${caption}", latest mark ${JSON.stringify(latest)}`);
      // The metrics at 3 s: no wall yet.
      const flag = await p3.locator('#wall-flag').innerText();
      assert(/No wall contact/.test(flag), `wall flag at 3 s "${flag}"`);
      // The run in words follows the scrubbed time, and follows it again.
      const words = () => p3.locator('#run-text').textContent();
      assert(/t = 3\.00 of 20 s \(scrubbed\)/.test(await words()), `run in words "${(await words()).slice(0, 120)}"`);
      await p3.locator('#timeline').fill('20');
      await waitForState(p3, (x) => Math.abs(x.shown_time_s - end.time_s) < 0.051, 3_000, 'shown at the end');
      await p3.waitForFunction(() => /t = 20\.00 of 20 s/.test(document.querySelector('#run-text').textContent), null, { timeout: 3_000 })
        .catch(async () => { throw new Error(`run in words still "${(await words()).slice(0, 120)}"`); });
    });

    // g2d. Resizing while held at the end redraws at the new size (no stretched image).
    await check('resize while held at the end redraws the views and plots at their new size', 15_000, async () => {
      assert(end, 'the run did not end');
      for (const [w, h] of [[900, 700], [1400, 900]]) {
        await p3.setViewportSize({ width: w, height: h });
        await sleep(600);
        const sizes = await p3.evaluate(() => {
          const ratio = Math.min(2, window.devicePixelRatio || 1);
          const views = [...document.querySelectorAll('#top-view, #oblique-view')].map((c) => [c.width, c.height, c.clientWidth, c.clientHeight]);
          const charts = [...document.querySelectorAll('.chart')].filter((el) => el.offsetParent).map((el) => {
            const c = el.querySelector('canvas');
            return [c.clientWidth, c.clientHeight, el.clientWidth, el.clientHeight];
          });
          return { ratio, views, charts, cap: window.tetherdem.state().view_max_pixels };
        });
        for (const [cw, ch, w0, h0] of sizes.views) {
          // The backing store keeps the box's aspect (the pixel ratio may be capped).
          // At least 1× unless the views' pixel cap (the software rasterizer's) holds it lower.
          const least = Math.min(w0, Math.sqrt((sizes.cap * w0) / h0));
          assert(Math.abs(cw / ch - w0 / h0) < 0.02 && cw >= least * 0.99 && cw * ch <= sizes.cap * 1.01, `view canvas ${cw}×${ch} in a ${w0}×${h0} box (cap ${sizes.cap} pixels)`);
        }
        for (const [cw, ch, w0, h0] of sizes.charts) {
          assert(Math.abs(cw - w0) <= 2 && Math.abs(ch - h0) <= 2, `plot ${cw}×${ch} in a ${w0}×${h0} box`);
        }
      }
    });

    await check('keep running goes on past the study\'s end', 15_000, async () => {
      assert(end, 'the run did not end');
      await p3.locator('#summary').evaluate((d) => d.show());
      await p3.locator('#keep').click();
      await waitForState(p3, (s) => s.time_s > 20, 10_000, 'time past 20 s after keep running');
      const label = await p3.locator('#play').innerText();
      assert(label === 'Pause', `play button past the end: "${label}"`);
    });
    await p3.close().catch(() => {});
    await page.locator('#play').click();

    // g3. Every corner of the sliders' ranges runs (compare mode, both runs), past the
    //     landing.
    await check('the corners of the Vx and Vy ranges run past the landing', 120_000, async () => {
      await page.locator('#play').click(); // the main page waits meanwhile
      try {
        for (const [vx, vy] of [[0, 0], [400, 0], [0, -300], [400, -300]]) {
          const pc = await context.newPage();
          watch(pc, `corner ${vx},${vy}`);
          try {
            await pc.goto(pageUrl(`?vx=${vx}&vy=${vy}&speed=4`), { waitUntil: 'load' });
            await waitReady(pc, 15_000);
            // At Vy = 0 they fall the 5 mm gap in about 1 s.
            const s = await waitForState(pc, (x) => x.time_s > 1.5 || x.failed, 25_000, 't > 1.5 s');
            assert(!s.failed, `Vx ${vx}, Vy ${vy}: ${s.failed}`);
          } finally {
            await pc.close().catch(() => {});
          }
        }
      } finally {
        await page.locator('#play').click();
      }
    });

    // g4. Keyboard shortcuts, and Reset all.
    await check('keyboard: space pauses and plays, ? opens the modal help with the focus; reset all restores the defaults', 20_000, async () => {
      await page.locator('h1').click(); // focus outside the form controls
      const s0 = await state(page);
      await page.keyboard.press(' ');
      await waitForState(page, (s) => s.running === !s0.running, 2_000, 'space toggles running');
      await page.keyboard.press(' ');
      await waitForState(page, (s) => s.running === s0.running, 2_000, 'space toggles it back');
      await page.keyboard.press('?');
      await page.locator('#help').waitFor({ state: 'visible', timeout: 2_000 });
      const modal = await page.evaluate(() => ({
        modal: document.querySelector('#help').matches(':modal'), focus: document.activeElement && document.activeElement.id,
      }));
      assert(modal.modal && modal.focus === 'help-close', `help modal ${modal.modal}, focus on #${modal.focus}`);
      await page.keyboard.press('Escape');
      await page.locator('#help').waitFor({ state: 'hidden', timeout: 2_000 });
      await setRangeByKeyboard(page, '#vx', 100);
      await waitForState(page, (s) => s.core && s.core.vx_mm_s === 100, 3_000, 'vx 100');
      const before = await state(page);
      await page.locator('#reset-all').click();
      const after = await waitForState(page,
        (s) => s.run_id > before.run_id && s.core && s.core.vx_mm_s === 300 && s.core.vy_mm_s === -100 && s.core.compare === true,
        3_000, 'the defaults (vx 300, vy -100, compare) in a new run');
      assert(after.running, 'running after reset all');
    });

    // g5. Shortcuts after a click: Space on a focused button pauses (it does not
    //     click the button again), c works on a focused checkbox, and a slider moved
    //     by three key presses restarts the run once.
    await check('shortcuts after a click: Space on a preset button pauses, c on a checkbox, three arrow presses restart once', 20_000, async () => {
      const s0 = await state(page);
      await page.locator('.presets button[data-vx="200"]').click();
      const s1 = await waitForState(page, (s) => s.run_id > s0.run_id && s.core && s.core.vx_mm_s === 200 && s.running, 3_000, 'preset 200 running');
      await page.keyboard.press(' '); // the preset button has the focus
      const s2 = await waitForState(page, (s) => s.running === false, 2_000, 'space pauses');
      await sleep(400);
      assert((await state(page)).run_id === s1.run_id, 'space restarted the run (clicked the preset again)');
      await page.keyboard.press(' ');
      await waitForState(page, (s) => s.running === true && s.run_id === s2.run_id, 2_000, 'space plays');
      await page.locator('#compare').click(); // compare off, and the box has the focus
      const s3 = await waitForState(page, (s) => s.core && s.core.compare === false, 3_000, 'compare off');
      await page.keyboard.press('c');
      const s4 = await waitForState(page, (s) => s.core && s.core.compare === true && s.run_id > s3.run_id, 3_000, 'c turns compare on from the checkbox');
      await page.locator('#vy').focus();
      for (let i = 0; i < 3; i++) { await page.keyboard.press('ArrowLeft'); await sleep(60); }
      await sleep(1_500);
      const s5 = await state(page);
      assert(s5.run_id === s4.run_id + 1, `three arrow presses made ${s5.run_id - s4.run_id} restarts (want 1)`);
      assert(s5.core && s5.core.vy_mm_s === -130, `vy ${s5.core && s5.core.vy_mm_s} (want -130)`);
      await page.locator('.presets button[data-vx="300"]').click();
    });

    // h. Settings from the URL, with an out-of-range Vx clamped and reported to the user.
    await check('URL settings vx=999&vy=-50&tether=0 (clamped, with a message)', 25_000, async () => {
      const p2 = await context.newPage();
      watch(p2, 'url-settings');
      try {
        await p2.goto(pageUrl('?vx=999&vy=-50&tether=0'), { waitUntil: 'load' });
        await waitReady(p2, 15_000);
        const s = await state(p2);
        assert(s.vx_mm_s === 400, `vx_mm_s ${s.vx_mm_s} (want 400, clamped)`);
        assert(s.vy_mm_s === -50, `vy_mm_s ${s.vy_mm_s} (want -50)`);
        assert(s.tethered === false, `tethered ${s.tethered} (want false)`);
        const message = p2.locator('#message');
        await message.waitFor({ state: 'visible', timeout: 3_000 });
        const text = (await message.innerText()).trim();
        assert(text.length > 0, '#message is visible but empty');
      } finally {
        await p2.close().catch(() => {});
      }
    });

    // The tether's geometry from the URL: at the lowest points it meets the soil
    // within the first second; its rods on the soil are drawn in the soil's colour,
    // its first touch is a mark, and the force plot traces the soil's force on it.
    await check('URL geometry=lowest: the tether meets the soil, drawn, marked and plotted', 40_000, async () => {
      const p2 = await context.newPage();
      watch(p2, 'geometry');
      try {
        await p2.goto(pageUrl('?geometry=lowest&compare=0&tether=1&speed=4'), { waitUntil: 'load' });
        await waitReady(p2, 15_000);
        assert((await p2.locator('#geometry').inputValue()) === 'lowest', 'the Tether control does not show lowest');
        const s = await waitForState(p2, (x) => x.marks.some((m) => m.kind === 'tether_soil'), 30_000,
          'a first-touch mark');
        assert(s.tether_geometry === 'lowest', `the run's geometry is ${s.tether_geometry}`);
        assert(s.tether_touching.length === s.tether_nodes - 1, `${s.tether_touching.length} rod flags for ${s.tether_nodes} nodes`);
        const touch = s.marks.find((m) => m.kind === 'tether_soil');
        assert(touch.t_s < 1, `first touch at ${touch.t_s} s`);
        const series = await p2.evaluate(() => [...document.querySelectorAll('#plot-force .chart')].length);
        assert(series >= 1, 'no force plot');
        await p2.goto(pageUrl('?geometry=sideways'), { waitUntil: 'load' });
        await waitReady(p2, 15_000);
        const text = (await p2.locator('#message').innerText()).trim();
        assert(text.includes('geometry=sideways'), `message: ${text}`);
        const d = await state(p2);
        assert(d.tether_geometry === 'equator', `fell back to ${d.tether_geometry}`);
      } finally {
        await p2.close().catch(() => {});
      }
    });

    // h2. Numbers in the URL are plain decimals, rounded to the sliders' step.
    await check('URL vx=0x10 is refused, vy=-123.456 is rounded to -120 (with a message)', 25_000, async () => {
      const p4 = await context.newPage();
      watch(p4, 'url-strict');
      try {
        await p4.goto(pageUrl('?vx=0x10&vy=-123.456'), { waitUntil: 'load' });
        await waitReady(p4, 15_000);
        const s = await state(p4);
        assert(s.vx_mm_s === 300, `vx_mm_s ${s.vx_mm_s} (want the default 300)`);
        assert(s.vy_mm_s === -120, `vy_mm_s ${s.vy_mm_s} (want -120)`);
        const slider = await p4.locator('#vy').inputValue();
        assert(slider === '-120', `the slider shows ${slider}`);
        const text = (await p4.locator('#message').innerText()).trim();
        assert(/not a decimal/.test(text) && /rounded/.test(text), `message "${text}"`);
      } finally {
        await p4.close().catch(() => {});
      }
    });

    // i. The download button saves the force/position history as CSV.
    await check('download gives the CSV with the expected header', 15_000, async () => {
      const [download] = await Promise.all([
        page.waitForEvent('download', { timeout: 10_000 }),
        page.locator('#download').click(),
      ]);
      const file = await download.path();
      assert(file, `download failed: ${await download.failure()}`);
      const text = (await readFile(file, 'utf8')).replace(/^\uFEFF/, '');
      const first = text.split(/\r?\n/, 1)[0];
      assert(first.startsWith(CSV_HEADER), `first line "${first.slice(0, 200)}" (want it to start with ${CSV_HEADER})`);
    });

    // i1. The plots read out the values under the cursor, and Save PNG gives one
    //     picture of the views and plots; Copy link copies the page's address.
    await check('hover values on the plots, PNG export, and copy link', 15_000, async () => {
      // The plots live in the panel, opened on demand.
      if ((await page.locator('#panel-toggle').getAttribute('aria-expanded')) !== 'true') await page.locator('#panel-toggle').click();
      await page.locator('#plot-disp .chart').first().waitFor({ state: 'visible', timeout: 2_000 });
      const box = await page.locator('#plot-disp .chart').first().boundingBox();
      await page.mouse.move(box.x + box.width * 0.6, box.y + box.height * 0.5);
      const hover = page.locator('#plot-disp .hover').first();
      await hover.waitFor({ state: 'visible', timeout: 2_000 });
      const text = await hover.innerText();
      assert(/^t \d+\.\d\d s · a -?\d/.test(text) && /mm$/.test(text), `hover "${text}"`);
      const [download] = await Promise.all([
        page.waitForEvent('download', { timeout: 10_000 }),
        page.locator('#save-png').click(),
      ]);
      assert(/^tetherdem_vx\d+_vy-?\d+_t\d+\.\d\ds\.png$/.test(download.suggestedFilename()), `file ${download.suggestedFilename()}`);
      const file = await download.path();
      const bytes = await readFile(file);
      assert(bytes.length > 20_000 && bytes.subarray(1, 4).toString() === 'PNG', `a ${bytes.length}-byte file, not a PNG picture`);
      await page.locator('#copy-link').click();
      await page.waitForFunction(() => /Copied|failed/.test(document.querySelector('#copy-link').textContent), null, { timeout: 2_000 });
      const copied = await page.locator('#copy-link').innerText();
      assert(copied === 'Copied', `copy link says "${copied}"`);
    });

    // i2. Layout, on the page a first-time visitor opens (no settings: the
    //     full-scale recording, paused on its call to action): the scene first. At
    //     1280×720 and 1920×1080 the oblique view takes at least half of the page,
    //     the top view and every control are on the same screen (no scrolling, the
    //     controls column included), and the plots and metrics are in a panel that
    //     opens on demand (by keyboard too, recorded in the address) within the
    //     screen; on a 390×844 phone the scene (at least a third of the screen), its
    //     headline, badge and key numbers and the play button are on the first
    //     screen, the scene stays in sight while the controls are used, and nothing is
    //     wider than the screen. The colour bar's ticks do not overlap. A screenshot
    //     of each, before and after the panel opens, is saved.
    await page.locator('#play').click(); // the main page waits meanwhile
    for (const [w, h, dpr, name] of [[1280, 720, 1, 'desktop-1280x720'], [1920, 1080, 1, 'desktop-1920x1080'], [390, 844, 3, 'phone-390x844']]) {
      await check(`layout at ${w}×${h}: ${w > 900 ? 'the scene takes half the page, the controls on one screen, the plots in a panel on demand' : 'the scene, its headline and key numbers on the first screen and in sight over the controls, no sideways scrolling'}`, 40_000, async () => {
        const ctx = await browser.newContext({ viewport: { width: w, height: h }, deviceScaleFactor: dpr });
        const pl = await ctx.newPage();
        watch(pl, name);
        try {
          await pl.goto(pageUrl(''), { waitUntil: 'load' });
          await waitReady(pl, 20_000);
          await pl.locator('#cta').click();
          await waitForState(pl, (s) => s.time_s > 1 && s.samples > 10, 20_000, 't > 1 s');
          const measureBoxes = () => pl.evaluate(() => {
            const r = (sel) => { const b = document.querySelector(sel).getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; };
            const c = document.querySelector('.controls');
            return {
              scene: r('#oblique-view'), top: r('#top-view'), words: ['#headline', '#badge', '#key-numbers', '#play'].map(r),
              plots: ['#plot-disp', '#plot-delta', '#plot-force'].map(r), panel: !document.querySelector('#data-panel').hidden,
              scroll: [document.documentElement.scrollWidth, document.documentElement.scrollHeight],
              controls: [c.scrollHeight, c.clientHeight],
              canvas: [document.querySelector('#top-view').width, document.querySelector('#top-view').clientWidth],
              ticks: [...document.querySelectorAll('.bar-ticks span')].map((e) => { const b = e.getBoundingClientRect(); return [b.left, b.right]; }),
            };
          });
          const boxes = await measureBoxes();
          const inside = ([l, t, r, b], min = 100) => l >= 0 && t >= 0 && r <= w + 0.5 && b <= h + 0.5 && r - l > min && b - t > min;
          const [sl, st, sr, sb] = boxes.scene;
          const share = ((sr - sl) * (sb - st)) / (w * h);
          console.log(`# ${name}: the scene is ${Math.round(sr - sl)}×${Math.round(sb - st)} px, ${(100 * share).toFixed(1)}% of the page`);
          assert(!boxes.panel, 'the panel of plots is open on a first visit');
          for (const b of boxes.words) assert(inside(b, 10), `headline, badge, key numbers or play ${b.map(Math.round)} not on the first ${w}×${h} screen`);
          assert(boxes.scroll[0] <= w, `page is ${boxes.scroll[0]} px wide`);
          await mkdir(OUT_DIR, { recursive: true });
          await pl.screenshot({ path: join(OUT_DIR, `${name}.png`), timeout: 15_000 });
          if (w > 900) {
            assert(share >= 0.5, `the scene is ${(100 * share).toFixed(1)}% of the page (want ≥ 50%)`);
            for (const b of [boxes.scene, boxes.top]) assert(inside(b), `box ${b.map(Math.round)} is not within ${w}×${h}: ${JSON.stringify(boxes)}`);
            assert(boxes.scroll[1] <= h, `the page is ${boxes.scroll[1]} px tall at ${h}`);
            assert(boxes.controls[0] <= boxes.controls[1] + 1, `the controls need scrolling: ${boxes.controls[0]} px in ${boxes.controls[1]}`);
            // The panel opens on demand, from the keyboard, and is in the address.
            await pl.locator('#panel-toggle').focus();
            await pl.keyboard.press('Enter');
            await pl.locator('#data-panel').waitFor({ state: 'visible', timeout: 2_000 });
            await sleep(400);
            const open = await measureBoxes();
            assert((await pl.locator('#panel-toggle').getAttribute('aria-expanded')) === 'true', 'aria-expanded is not true');
            assert(new URL(pl.url()).searchParams.get('panel') === '1', `address ${pl.url()} (want panel=1)`);
            for (const b of open.plots) assert(inside(b), `plot ${b.map(Math.round)} is not within ${w}×${h} with the panel open`);
            assert(open.scroll[1] <= h, `the page is ${open.scroll[1]} px tall at ${h} with the panel open`);
            await pl.screenshot({ path: join(OUT_DIR, `${name}-panel.png`), timeout: 15_000 });
            await pl.keyboard.press('Enter');
            await pl.locator('#data-panel').waitFor({ state: 'hidden', timeout: 2_000 });
          } else {
            assert(share >= 0.33, `the scene is ${(100 * share).toFixed(1)}% of the phone's screen (want ≥ 33%)`);
            assert(inside(boxes.scene), `the scene ${boxes.scene.map(Math.round)} is not on the first screen`);
            // Scrolled down to the last controls, the scene is still in sight above them.
            await pl.locator('#shade').scrollIntoViewIfNeeded();
            await pl.evaluate(() => window.scrollBy(0, document.querySelector('#shade').getBoundingClientRect().top - window.innerHeight * 0.75));
            const seen = await pl.evaluate(() => {
              const v = document.querySelector('#oblique-view').getBoundingClientRect();
              const p = document.querySelector('#shade').getBoundingClientRect();
              return { view: [v.top, v.bottom], slider: [p.top, p.bottom], scrollY: window.scrollY, h: window.innerHeight };
            });
            assert(seen.scrollY > 0, 'the page did not scroll');
            assert(seen.view[0] >= -1 && seen.view[1] <= seen.h && seen.slider[0] >= seen.view[1],
              `with the controls in view, the scene is at ${seen.view.map(Math.round)} and the slider at ${seen.slider.map(Math.round)} of ${seen.h}`);
          }
          for (let i = 1; i < boxes.ticks.length; i++) {
            assert(boxes.ticks[i][0] >= boxes.ticks[i - 1][1], `colour-bar ticks overlap: ${JSON.stringify(boxes.ticks)}`);
          }
          // Canvases follow the device pixel ratio (the page caps it at 2 and the
          // views' pixel count; on this phone that still leaves at least 1.5).
          const want = dpr >= 2 ? 1.5 : 1;
          assert(boxes.canvas[0] >= Math.floor(boxes.canvas[1] * want), `canvas ${boxes.canvas[0]} px for ${boxes.canvas[1]} CSS px at ratio ${dpr} (want ≥ ${want}×)`);
        } finally {
          await ctx.close().catch(() => {});
        }
      });
    }

    // i3. WCAG AA contrast, computed from the page's styles: every visible text
    //     against the background it sits on (4.5:1, or 3:1 for large text), the
    //     controls' borders against the panel (3:1), and the named colours drawn on
    //     the canvases (detector b's red, the letters on the detectors).
    await check('contrast: text 4.5:1 (AA) and control borders 3:1 against their backgrounds', 10_000, async () => {
      const r = await page.evaluate(() => {
        const parse = (c) => { const m = c.match(/[\d.]+/g).map(Number); return { rgb: m.slice(0, 3), a: m.length > 3 ? m[3] : 1 }; };
        const lum = ([r, g, b]) => [r, g, b].map((v) => { v /= 255; return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4; })
          .reduce((s, v, i) => s + v * [0.2126, 0.7152, 0.0722][i], 0);
        const ratio = (x, y) => { const [a, b] = [lum(x), lum(y)].sort((p, q) => q - p); return (a + 0.05) / (b + 0.05); };
        const bgOf = (el) => {
          for (let e = el; e; e = e.parentElement) {
            const c = parse(getComputedStyle(e).backgroundColor);
            if (c.a >= 0.99) return c.rgb;
          }
          return parse(getComputedStyle(document.body).backgroundColor).rgb;
        };
        const bad = [];
        let checked = 0;
        for (const el of document.querySelectorAll('body *')) {
          if (!el.offsetParent && getComputedStyle(el).position !== 'fixed') continue;
          const own = [...el.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim());
          if (!own) continue;
          const st = getComputedStyle(el);
          const fg = parse(st.color).rgb;
          const size = parseFloat(st.fontSize), bold = Number(st.fontWeight) >= 700;
          const need = size >= 24 || (bold && size >= 18.66) ? 3 : 4.5;
          const cr = ratio(fg, bgOf(el));
          checked += 1;
          if (cr < need) bad.push(`${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ''} "${el.textContent.trim().slice(0, 24)}" ${cr.toFixed(2)}:1`);
        }
        const root = getComputedStyle(document.documentElement);
        const probe = (css) => { const i = document.createElement('i'); i.style.color = css; document.body.append(i); const c = parse(getComputedStyle(i).color).rgb; i.remove(); return c; };
        const panel = probe(root.getPropertyValue('--panel')), b = probe(root.getPropertyValue('--b'));
        const named = {
          'b red on the panel': ratio(b, panel), 'letter on the b disc': ratio(probe('#0b0f14'), b),
          'button border on the panel': ratio(parse(getComputedStyle(document.querySelector('#play')).borderTopColor).rgb, panel),
          'doi link on the panel': ratio(parse(getComputedStyle(document.querySelector('.about a')).color).rgb, panel),
        };
        return { bad, checked, named };
      });
      assert(r.checked > 30, `only ${r.checked} text elements checked`);
      assert(r.bad.length === 0, `below AA: ${r.bad.join('; ')}`);
      for (const [k, v] of Object.entries(r.named)) {
        const need = /border/.test(k) ? 3 : 4.5;
        assert(v >= need, `${k}: ${v.toFixed(2)}:1 (want ≥ ${need})`);
      }
    });

    await page.locator('#play').click();

    // j. A full-page screenshot for people to look at.
    await figure('full-page screenshot saved to tests/browser/out/demo.png', 20_000, async () => {
      await mkdir(OUT_DIR, { recursive: true });
      const path = join(OUT_DIR, 'demo.png');
      await page.screenshot({ path, fullPage: true, timeout: 15_000 });
      assert((await stat(path)).size > 0, 'empty screenshot file');
    });

    // k. Benchmark of the default page: simulated seconds per wall second, and frames per second.
    //    Counted inside the page over 10 s of wall time; fails only when no numbers come out.
    //    At 1× the page holds the run to the wall clock, so 1.0 means it keeps up; the
    //    second measurement at 4× shows the headroom (how fast the core can go here).
    await figure('performance measurement (10 s)', 35_000, async () => {
      const m = await measure(page, 'live=1');
      console.log(`demo_realtime_factor=${m.rtf.toFixed(3)} fps=${m.fps.toFixed(1)}`);
      console.log(`# page-reported realtime_factor=${m.pageRtf} fps=${m.pageFps} (over ${m.wall.toFixed(2)} s)`);
      assert(Number.isFinite(m.rtf) && Number.isFinite(m.fps), `not numbers: ${JSON.stringify(m)}`);
    });
    // Compare mode (the default) at 4×, with sleeping on and off, and a single run.
    for (const [query, what] of [['live=1&speed=4', 'compare mode, sleeping on'], ['live=1&speed=4&sleep=0', 'compare mode, sleeping off'],
      ['live=1&speed=4&compare=0', 'single tethered run, sleeping on']]) {
      await figure(`headroom measurement at 4×, ${what} (10 s)`, 35_000, async () => {
        const m = await measure(page, query);
        console.log(`# headroom at ${query} (${what}): realtime_factor=${m.rtf.toFixed(3)} fps=${m.pageFps.toFixed(1)} (frames drawn)`);
        assert(Number.isFinite(m.rtf) && Number.isFinite(m.fps), `not numbers: ${JSON.stringify(m)}`);
      });
    }
    // A speed the machine cannot keep up with is marked, with the factor it reaches
    // (and one it keeps up with is not): the page after the last measurement, at 4×.
    await check('a speed this machine cannot reach is marked as such', 5_000, async () => {
      const seen = await page.evaluate(() => ({
        rtf: window.tetherdem.state().realtime_factor,
        warn: document.querySelector('#rtf').classList.contains('warn'),
        option: document.querySelector('#speed').selectedOptions[0].textContent,
      }));
      const short = seen.rtf < 0.9 * 4;
      assert(seen.warn === short, `real-time factor ${seen.rtf} at 4×, marked: ${seen.warn}`);
      if (short) assert(/here/.test(seen.option) && seen.option.includes(seen.rtf.toFixed(2).slice(0, 3)), `speed list says "${seen.option}"`);
    });

    // The measuring page is done: left running at 4×, it would take the cores from
    // the pages after it.
    await page.goto('about:blank').catch(() => {});

    // i. The study replay: a recording of the same two native runs (run.sh records
    //    them with `paper --record` and serves them as replay-test/), played in the
    //    page's views and plots, scrubbed, ending with the paper's metrics; the live
    //    page says which preset it runs.
    await check('study replay: the recorded runs play, scrub, and end with the paper\'s metrics; the mode switch', 60_000, async () => {
      const pr = await context.newPage();
      watch(pr, 'replay');
      // The committed recordings (www/replay/index.json).
      const { recordings } = JSON.parse(readFileSync(new URL('../../www/replay/index.json', import.meta.url), 'utf8'));
      await pr.goto(pageUrl('?replay=replay-test/replay_c1.bin&speed=4'), { waitUntil: 'load' });
      await waitReady(pr, 15_000);
      const first = await state(pr);
      assert(first.mode === 'replay' && first.replay && /comparison 1/.test(first.replay.label), `mode ${first.mode}, replay ${JSON.stringify(first.replay)}`);
      assert(/recording of a [\d,]+-grain native run/.test(first.source_note) && /not live/.test(first.source_note), `note "${first.source_note}"`);
      assert(first.replay.grains > 1000, `the recording has ${first.replay.grains} grains`);
      // The rods' grain contacts come from the recording (version 2), one count per rod.
      assert(first.tether_nodes > 1 && first.tether_touching.length === first.tether_nodes - 1,
        `${first.tether_touching.length} recorded rod counts for ${first.tether_nodes} nodes`);
      assert(first.vx_mm_s === 300 && first.vy_mm_s === -100, `the controls show ${first.vx_mm_s} / ${first.vy_mm_s} mm/s`);
      // A recording shows no live-only controls.
      assert(await pr.locator('#vx').isHidden() && await pr.locator('#preset').isHidden(), 'the live-only controls are shown in a replay');
      // The Study buttons open the other comparisons' recordings: only those listed.
      const listed = recordings.map((r) => r.file);
      for (const k of [1, 2, 3]) {
        const off = await pr.locator(`.presets button[data-comparison="${k}"]`).isDisabled();
        assert(off === !listed.includes(`replay/replay_c${k}.bin`), `comparison ${k}'s button disabled: ${off}, listed: ${listed}`);
      }
      console.log(`# replay: ${first.replay.bytes} bytes, loaded and read in ${first.replay.load_ms.toFixed(0)} ms`);
      const done = await waitForState(pr, (s) => s.ended === true, 25_000, 'the replay\'s end');
      assert(Math.abs(done.time_s - 20) < 1e-3, `ended at ${done.time_s} s`);
      if (EXPECTED) {
        const want = EXPECTED.comparisons.find((c) => c.id === 1);
        for (const k of ['max_dev_mm.x', 'max_dev_mm.y', 'max_dev_mm.z', 'final_dx_pct.a', 'z_spread_ratio.b', 'peak_connection_force_n']) {
          const [g, w] = [pick(done.metrics, k), pick(want, k)];
          assert(Math.abs(g - w) <= 1e-9 * Math.max(1, Math.abs(w)), `${k}: replay ${g}, paper ${w}`);
        }
        assert(Math.abs(done.comparison.first_wall_s - want.first_wall_contact_s[0]) < 1e-9, `first wall ${done.comparison.first_wall_s}`);
      }
      assert(done.marks.length > 0 && done.marks.some((m) => m.kind === 'touchdown'), `${done.marks.length} marks`);
      // Scrubbed back to 5 s: the views and the timeline show that time.
      const before = await canvasHash(pr, '#top-view');
      await pr.evaluate(() => {
        const tl = document.getElementById('timeline');
        tl.value = '5';
        tl.dispatchEvent(new Event('input', { bubbles: true }));
      });
      const back = await waitForState(pr, (s) => s.scrub_s !== null && Math.abs(s.time_s - 5) < 0.11 && Math.abs(s.shown_time_s - 5) < 0.11, 5_000, 'scrubbed to 5 s');
      await sleep(300);
      assert(await canvasHash(pr, '#top-view') !== before, 'the top view did not change when scrubbed');
      assert(back.running === false, 'scrubbing pauses');
      // The way back to the live demo (the end-of-study card closed first: it lies
      // over the stage).
      await pr.keyboard.press('Escape');
      await pr.locator('#summary').waitFor({ state: 'hidden', timeout: 3_000 });
      // "Try it live" switches to the live preset at the recording's speeds, labelled
      // an approximation, with the figures it misses beside its numbers.
      await pr.locator('#source-switch').click();
      await waitReady(pr, 15_000);
      const live = await state(pr);
      assert(live.vx_mm_s === 300 && live.vy_mm_s === -100 && /live=1/.test(pr.url()), `live at ${live.vx_mm_s} / ${live.vy_mm_s}: ${pr.url()}`);
      assert(/^Live · approximation/.test(live.badge) && /peak force \(1\.50 N/.test(live.approx_note) && /hop height/.test(live.approx_note),
        `badge "${live.badge}", note "${live.approx_note}"`);
      // The source note and its links are in the panel.
      await pr.locator('#panel-toggle').click();
      assert(live.mode === 'live' && /^Live: the calibrated preset/.test(live.source_note) && /calibration report/.test(live.source_note), `live note "${live.source_note}"`);
      assert(live.core && live.core.preset === 'calibrated', `the threads run ${JSON.stringify(live.core)}`);
      const report = await pr.getByRole('link', { name: 'the calibration report' }).getAttribute('href');
      const served = await pr.evaluate(async (href) => (await fetch(href)).status, report);
      assert(served === 200, `the report link ${report} answers ${served}`);
      // The report is a page (UTF-8, its tables and figures rendered), and every
      // report it links to is served too.
      const doc = await pr.evaluate(async (href) => {
        const r = await fetch(href);
        const text = await r.text();
        const links = [...text.matchAll(/href="([^"#:]+\.(?:html|svg))"/g)].map((m) => new URL(m[1], new URL(href, location.href)).href);
        const status = await Promise.all(links.map(async (l) => [l, (await fetch(l)).status]));
        return { type: r.headers.get('content-type'), text, status };
      }, report);
      assert(/text\/html/.test(doc.type) && doc.text.includes('<meta charset="utf-8">') && doc.text.includes('<table') && doc.text.includes('±') && !doc.text.includes('Â±'), `the report ${report} is ${doc.type}: ${doc.text.slice(0, 120)}`);
      const dead = doc.status.filter(([, st]) => st !== 200);
      assert(doc.status.length > 2 && dead.length === 0, `the report's links: ${JSON.stringify(dead)} of ${doc.status.length}`);
      // The old preset stays selectable: the bed selector reloads the page on it.
      await Promise.all([
        pr.waitForNavigation({ timeout: 10_000 }),
        pr.locator('#preset').selectOption('reduced'),
      ]);
      await waitReady(pr, 15_000);
      const old = await state(pr);
      assert(/preset=reduced/.test(pr.url()), `address ${pr.url()}`);
      assert(/^Live: the reduced preset \(1,613 grains of 50 mm\)/.test(old.source_note), `note "${old.source_note}"`);
      assert(old.core && old.core.preset === 'reduced' && old.grains === 1613, `the threads run ${JSON.stringify(old.core)} on ${old.grains} grains`);
      // The live page offers each committed full-scale recording under the caption.
      for (const [n, r] of recordings.entries()) {
        if (n > 0) {
          await pr.goto(pageUrl('?preset=reduced&panel=1'), { waitUntil: 'load' });
          await waitReady(pr, 15_000);
        }
        await pr.getByRole('link', { name: r.title }).click();
        await waitReady(pr, 20_000);
        const full = await state(pr);
        assert(full.mode === 'replay' && full.replay.grains === 162249, `${r.file}: mode ${full.mode}, ${full.replay && full.replay.grains} grains`);
        assert(/recording of a 162,249-grain native run/.test(full.source_note), `note "${full.source_note}"`);
        console.log(`# ${r.file}: ${full.replay.bytes} bytes, ${full.replay.drawn} grains drawn, loaded and read in ${full.replay.load_ms.toFixed(0)} ms`);
      }
      await pr.close();
    });

    // The faithful story by default: with no settings the page opens on the
    // full-scale recording of comparison 1, labelled as such, paused on its call to
    // action; no live-only control shows; the tether toggle switches between its
    // recorded runs and the Vx buttons between the recorded comparisons; "Try it
    // live" switches to the live preset with its approximation label.
    await check('the default page is the full-scale recording, labelled, with one call to action; its toggles and Try it live', 60_000, async () => {
      const pd = await context.newPage();
      watch(pd, 'default');
      try {
        await pd.goto(pageUrl(''), { waitUntil: 'load' });
        await waitReady(pd, 20_000);
        const s0 = await state(pd);
        assert(s0.mode === 'replay' && s0.replay.grains === 162249 && /comparison 1/.test(s0.replay.label), `mode ${s0.mode}, ${JSON.stringify(s0.replay)}`);
        assert(s0.badge === 'Recording · full scale (162,249 grains)', `badge "${s0.badge}"`);
        assert(s0.approx_note === '', `an approximation note on the recording: "${s0.approx_note}"`);
        assert(s0.running === false && await pd.locator('#cta').isVisible(), `running ${s0.running}, the call to action not shown`);
        assert(/land on asteroid soil/.test(await pd.locator('#headline').innerText()), 'no headline');
        for (const id of ['#vx', '#vy', '#preset', '#geometry']) assert(await pd.locator(id).isHidden(), `${id} is shown on a recording`);
        await pd.locator('#cta').click();
        await waitForState(pd, (s) => s.running && s.time_s > 0.3, 10_000, 'playing after the call to action');
        assert(await pd.locator('#cta').isHidden(), 'the call to action stays after it was used');
        // Scrubbing a recording reaches any of its drawn steps, ahead of what has
        // played too: at 15 s (0.3 s played), with the samples and marks up to there, and it plays on from there.
        const scrub = (t) => pd.evaluate((v) => {
          const tl = document.getElementById('timeline');
          tl.value = String(v);
          tl.dispatchEvent(new Event('input', { bubbles: true }));
        }, t);
        const { frame_spacing_s: sp, step_s: step } = s0.replay;
        assert(sp > 0.09 && sp < 0.11 && Math.abs(step - sp / 4) < 1e-12, `frames every ${sp} s, drawn every ${step} s`);
        const topBefore = await canvasHash(pd, '#top-view');
        await scrub(15);
        const ahead = await waitForState(pd, (s) => Math.abs(s.scrub_s - 15) < step && s.time_s > 15 - 2 * step && s.shown_time_s > 15 - 2 * step, 5_000, 'scrubbed ahead to 15 s');
        assert(ahead.running === false && ahead.shown_time_s <= 15 + step && ahead.samples > 250 && ahead.marks.length > 0
          && ahead.marks.every((m) => m.t_s <= ahead.shown_time_s + 1e-9), `at 15 s: shown ${ahead.shown_time_s}, ${ahead.samples} samples, ${ahead.marks.length} marks`);
        await sleep(300);
        assert(await canvasHash(pd, '#top-view') !== topBefore, 'the top view did not change when scrubbed ahead');
        console.log(`# scrubbed ahead to ${ahead.shown_time_s.toFixed(3)} s of a recording played to 0.3 s: ${ahead.samples} samples, ${ahead.marks.length} marks`);
        // Quick scrubs (a drag) end where the last one asked, not at a seek still in flight.
        await pd.evaluate(() => {
          const tl = document.getElementById('timeline');
          for (const v of ['12', '12.5', '13']) {
            tl.value = v;
            tl.dispatchEvent(new Event('input', { bubbles: true }));
          }
        });
        await sleep(500);
        const dragged = await waitForState(pd, (s) => Math.abs(s.time_s - 13) < step && Math.abs(s.shown_time_s - 13) < step && Math.abs(s.scrub_s - 13) < step, 5_000, 'the last of three quick scrubs');
        assert(dragged.time_s <= 13 + step, `after three quick scrubs: at ${dragged.time_s} s, shown ${dragged.shown_time_s} s`);
        // Linear interpolation between recorded frames (50 and 51): the step drawn
        // half way between them puts each detector's centre at the mean of theirs.
        const at = async (t, what) => { await scrub(t); return waitForState(pd, (s) => Math.abs(s.scrub_s - t) < 0.5 * step && Math.abs(s.time_s - t) < 1e-3 * step && Math.abs(s.shown_time_s - t) < 1e-3 * step, 5_000, what); };
        const [fa, fm, fb] = [await at(50 * sp + 1e-9, 'recorded frame 50'), await at(50.5 * sp + 1e-9, 'half way to frame 51'), await at(51 * sp + 1e-9, 'recorded frame 51')];
        const worst = Math.max(...[0, 1, 2, 3, 4, 5].map((i) => Math.abs(fm.detectors[i] - 0.5 * (fa.detectors[i] + fb.detectors[i]))));
        const moved = Math.hypot(fb.detectors[0] - fa.detectors[0], fb.detectors[1] - fa.detectors[1], fb.detectors[2] - fa.detectors[2]);
        console.log(`# interpolated replay step at ${fm.shown_time_s.toFixed(4)} s: centres ${worst.toExponential(2)} m from the recorded frames' mean (a moved ${(moved * 1e3).toFixed(2)} mm between them)`);
        assert(moved > 1e-4 && worst < 1e-9, `half-way centres ${worst} m from the mean; a moved ${moved} m`);
        // Play goes on from the time scrubbed to.
        await pd.locator('#play').click();
        const on = await waitForState(pd, (s) => s.running && s.time_s > fb.shown_time_s + 0.2, 10_000, 'playing on from frame 51');
        assert(on.scrub_s === null && on.time_s < fb.shown_time_s + 3 && on.samples < 200, `played on to ${on.time_s} s (${on.samples} samples) from ${fb.shown_time_s} s`);
        // Single run: the tether toggle plays the recorded untethered run, then the tethered one.
        await pd.locator('#compare').click();
        const s1 = await waitForState(pd, (s) => s.core && s.core.compare === false, 3_000, 'a single recorded run');
        await pd.locator('#tethered').click();
        const s2 = await waitForState(pd, (s) => s.run_id > s1.run_id && s.core && s.core.tethered === false && s.tethered === false, 3_000, 'the recorded untethered run');
        assert(s2.mode === 'replay', `mode ${s2.mode}`);
        await pd.locator('#tethered').click();
        await waitForState(pd, (s) => s.core && s.core.tethered === true && s.tether_nodes > 0, 3_000, 'the recorded tethered run');
        await pd.locator('#compare').click();
        await waitForState(pd, (s) => s.core && s.core.compare === true, 3_000, 'compare again');
        // A Vx button opens that comparison's recording.
        await Promise.all([pd.waitForNavigation({ timeout: 10_000 }), pd.locator('.presets button[data-vx="200"]').click()]);
        await waitReady(pd, 20_000);
        const s3 = await state(pd);
        assert(s3.mode === 'replay' && /comparison 2/.test(s3.replay.label) && s3.vx_mm_s === 200, `after Vx 200: ${s3.mode}, ${s3.replay && s3.replay.label}, vx ${s3.vx_mm_s}`);
        assert(s3.running, 'a recording chosen by its button does not play');
        // Try it live: the live preset at these speeds, labelled an approximation,
        // with the full bed's figures it misses beside its numbers.
        await Promise.all([pd.waitForNavigation({ timeout: 10_000 }), pd.locator('#source-switch').click()]);
        await waitReady(pd, 20_000);
        const s4 = await waitForState(pd, (s) => s.time_s > 0.2, 15_000, 'the live run going');
        assert(s4.mode === 'live' && s4.vx_mm_s === 200 && /^Live · approximation \([\d,]+ grains\)$/.test(s4.badge), `live: ${s4.mode}, vx ${s4.vx_mm_s}, badge "${s4.badge}"`);
        assert(/approximation/i.test(s4.approx_note) && /peak force \(1\.04 N at Vx 200\)/.test(s4.approx_note) && /hop height/.test(s4.approx_note)
          && await pd.locator('#approx').isVisible(), `approximation note "${s4.approx_note}"`);
        assert(/Watch the recording/.test(await pd.locator('#source-switch').innerText()), 'no way back to the recording');
      } finally {
        await pd.close().catch(() => {});
      }
    });

    // The default recording's frame rate at 1280×720 (a figure: this machine is
    // shared), 10 s played from its call to action.
    await figure('the full-scale recording\'s frame rate at 1280×720 (10 s)', 40_000, async () => {
      const c = await browser.newContext({ viewport: { width: 1280, height: 720 } });
      try {
        const pf = await c.newPage();
        await pf.goto(pageUrl(''), { waitUntil: 'load' });
        await waitReady(pf, 20_000);
        await pf.locator('#cta').click();
        const m = await overTenSeconds(pf);
        console.log(`replay_fps_1280x720=${m.pageFps.toFixed(1)} (frames drawn; ${m.fps.toFixed(1)} animation callbacks) realtime_factor=${m.rtf.toFixed(3)}`);
        assert(Number.isFinite(m.pageFps) && m.dt > 0, `not a measurement: ${JSON.stringify(m)}`);
      } finally {
        await c.close().catch(() => {});
      }
    });

    // Where the default recording is not served, the page runs live, and says so.
    await check('without a recording the default page falls back to live with a message', 30_000, async () => {
      const pf = await context.newPage(); // not watched: its 404 is the point
      try {
        await pf.route('**/replay/index.json', (r) => r.fulfill({ status: 404, body: 'none' }));
        await pf.goto(pageUrl(''), { waitUntil: 'load' });
        await waitReady(pf, 20_000);
        const s = await state(pf);
        const text = await pf.locator('#message').innerText();
        assert(s.mode === 'live' && /^Live · approximation/.test(s.badge), `mode ${s.mode}, badge "${s.badge}"`);
        assert(/No full-scale recording/.test(text) && /live approximation/.test(text), `message "${text}"`);
      } finally {
        await pf.close().catch(() => {});
      }
    });

    // Captions and marks that read right, on the full-scale recording played to its
    // end: no hop under HOP_MIN (3 mm) is marked or narrated, marks of a kind closer
    // than 0.3 s are drawn as one, and every hop caption is a rise in mm.
    await check('hops under 3 mm are neither marked nor narrated, and close marks are drawn as one', 60_000, async () => {
      const ph = await context.newPage();
      watch(ph, 'marks');
      try {
        await ph.goto(pageUrl('?replay=replay/replay_c1.bin&speed=4'), { waitUntil: 'load' });
        await waitReady(ph, 20_000);
        const captions = new Set();
        const deadline = Date.now() + 40_000;
        let s;
        for (;;) {
          s = await state(ph);
          captions.add(s.narration);
          if (s.ended || Date.now() > deadline) break;
          await sleep(100);
        }
        assert(s.ended, `the recording did not end (t = ${s.time_s})`);
        const raw = s.marks.filter((m) => m.kind === 'hop_top');
        const shown = s.readable_marks.filter((m) => m.kind === 'hop_top');
        console.log(`# hop marks of comparison 1's tethered run: ${raw.length} recorded, ${shown.length} of 3 mm or more; ${s.readable_marks.length} marks, ${s.plot_marks.length} drawn on the plots`);
        assert(raw.length > shown.length, `${raw.length} hop marks, ${shown.length} kept: none left out`);
        assert(shown.every((m) => m.rise_m >= 0.003), `kept hops under 3 mm: ${JSON.stringify(shown.filter((m) => m.rise_m < 0.003))}`);
        // The kept ones are recorded hops (same time and detector).
        assert(shown.every((m) => raw.some((r) => r.t_s === m.t_s && r.detector === m.detector)), 'a kept hop is not a recorded one');
        // The walls and touchdowns are all kept.
        for (const kind of ['touchdown', 'wall']) {
          const n = s.marks.filter((m) => m.kind === kind).length;
          assert(s.readable_marks.filter((m) => m.kind === kind).length === n, `${kind} marks left out`);
        }
        const byKind = {};
        for (const m of s.plot_marks) {
          const prev = byKind[m.kind];
          assert(prev === undefined || m.t_s - prev >= 0.3 - 1e-9, `${m.kind} marks drawn ${(m.t_s - prev).toFixed(3)} s apart`);
          byKind[m.kind] = m.t_s;
        }
        assert(s.plot_marks.length < s.readable_marks.length, `${s.plot_marks.length} marks drawn of ${s.readable_marks.length}: no cluster merged`);
        for (const c of captions) {
          const hop = c.match(/hopped (-?\d+) mm up/);
          assert(!/topped a hop/.test(c) && (!hop || Number(hop[1]) >= 3), `caption "${c}"`);
        }
      } finally {
        await ph.close().catch(() => {});
      }
    });

    // A recording that is not there: a message that names it, and the way back.
    await check('a missing recording says so and links back to the live demo', 20_000, async () => {
      const pb = await context.newPage(); // not watched: its 404 is the point
      await pb.goto(pageUrl('?replay=replay/nonexistent.bin'), { waitUntil: 'load' });
      await pb.locator('#message').waitFor({ state: 'visible', timeout: 15_000 });
      const text = await pb.locator('#message').innerText();
      assert(/could not start/.test(text) && /nonexistent\.bin/.test(text) && /404/.test(text), `message "${text}"`);
      const back = await pb.getByRole('link', { name: 'Open the live demo instead' }).getAttribute('href');
      assert(back && !back.includes('replay'), `the way back: ${back}`);
      await pb.close();
    });

    // a (end). No console errors and no uncaught exceptions over the whole run.
    await check('no console errors or page errors during the run', 1_000, () => {
      assert(consoleErrors.length === 0, `${consoleErrors.length} console error(s)`);
      assert(pageErrors.length === 0, `${pageErrors.length} page error(s)`);
    });
  } catch (err) {
    failed += 1;
    console.log(`not ok - test harness: ${String((err && err.message) || err).split('\n')[0]}`);
  } finally {
    clearTimeout(watchdog);
    await withTimeout(browser.close(), 10_000, 'browser.close').catch(() => {});
  }
  report();
}

/** Loads the page with `query`, then counts simulated time and frames over 10 s of wall time. */
async function measure(page, query) {
  await page.goto(pageUrl(query), { waitUntil: 'load' });
  await waitReady(page, 15_000);
  return overTenSeconds(page);
}

/** Prints debugging help when something failed, then the closing line. */
let reported = false;
function report() {
  if (reported) return;
  reported = true;
  if (failed > 0) {
    for (const e of consoleErrors) console.log(`# console error: ${e}`);
    for (const e of pageErrors) console.log(`# page error: ${e}`);
    for (const e of badRequests) console.log(`# request: ${e}`);
  }
  console.log(`browser: ${passed} passed, ${failed} failed`);
}

await main();
process.exit(failed > 0 ? 1 : 0);
