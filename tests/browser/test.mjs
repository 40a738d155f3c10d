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
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
    const page = await context.newPage();
    watch(page, 'main');

    // a. The page loads, without console errors or uncaught exceptions so far.
    await check('page loads without errors', 25_000, async () => {
      const res = await page.goto(pageUrl(''), { waitUntil: 'load' });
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
      const shown = (await page.locator('#m-dev').innerText()).trim();
      assert(/mm$/.test(shown), `#m-dev shows "${shown}"`);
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
    await check('tethered toggle removes and restores the tether', 15_000, async () => {
      const c0 = await state(page);
      await page.locator('#compare').click();
      const s0 = await waitForState(page, (s) => s.run_id > c0.run_id && s.core && s.core.compare === false, 3_000,
        'a single run, with a new run_id');
      await page.locator('#tethered').click();
      const s1 = await waitForState(page,
        (s) => s.tethered === false && s.run_id > s0.run_id && s.core && s.core.tethered === false, 3_000,
        'the core run is untethered, with a new run_id');
      assert(s1.tether_nodes === 0, `tether_nodes ${s1.tether_nodes} when untethered (want 0)`);
      await page.locator('#tethered').click();
      const s2 = await waitForState(page,
        (s) => s.tethered === true && s.run_id > s1.run_id && s.core && s.core.tethered === true, 3_000,
        'the core run is tethered again, with a new run_id');
      assert(s2.tether_nodes > 0, `tether_nodes ${s2.tether_nodes} when tethered (want > 0)`);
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
    //     "keep running" goes on.
    await check('the run ends at the study\'s duration with a summary, and can go on', 170_000, async () => {
      // The main page pauses meanwhile, so the two do not share the cores.
      await page.locator('#play').click();
      const p3 = await context.newPage();
      watch(p3, 'end');
      try {
        await p3.goto(pageUrl('?speed=4'), { waitUntil: 'load' });
        await waitReady(p3, 15_000);
        const end = await waitForState(p3, (s) => s.ended === true, 150_000, 'ended');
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
        }
        // The metrics are those of `tetherdem paper` on the same bed and conditions
        // (OC 1 and 2, reduced scale, seed 1).
        if (EXPECTED) {
          const want = EXPECTED.comparisons.find((c) => c.id === 1);
          const got = end.metrics;
          for (const [k, v] of [['max_dev_mm.x', 0], ['max_dev_mm.y', 0], ['max_dev_mm.z', 0],
            ['final_dx_pct.a', 0], ['z_spread_ratio.b', 0], ['peak_connection_force_n', 0]]) {
            void v;
            const pick = (o) => k.split('.').reduce((a, p) => a[p], o);
            const [g, w] = [pick(got), pick(want)];
            // The paper's merge reads its runs' CSVs (positions to 1e-9 m, forces to 7
            // digits), so they agree to about 1e-8; allow 1e-6.
            assert(Math.abs(g - w) <= 1e-6 * Math.max(1, Math.abs(w)), `${k}: demo ${g}, paper ${w}`);
          }
        }
        await p3.locator('#summary').waitFor({ state: 'visible', timeout: 3_000 });
        const text = await p3.locator('#summary-metrics').innerText();
        assert(/max deviation/.test(text) && /N/.test(text), `summary "${text}"`);
        await sleep(500);
        const still = await state(p3);
        assert(still.time_s === end.time_s, `time moved past the end to ${still.time_s}`);
        await p3.locator('#keep').click();
        await waitForState(p3, (s) => s.time_s > 20, 10_000, 'time past 20 s after keep running');
      } finally {
        await p3.close().catch(() => {});
        await page.locator('#play').click();
      }
    });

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

    // g4. Keyboard shortcuts outside the controls, and Reset all.
    await check('keyboard: space pauses and plays, ? shows the help; reset all restores the defaults', 20_000, async () => {
      await page.locator('h1').click(); // focus outside the form controls
      const s0 = await state(page);
      await page.keyboard.press(' ');
      await waitForState(page, (s) => s.running === !s0.running, 2_000, 'space toggles running');
      await page.keyboard.press(' ');
      await waitForState(page, (s) => s.running === s0.running, 2_000, 'space toggles it back');
      await page.keyboard.press('?');
      await page.locator('#help').waitFor({ state: 'visible', timeout: 2_000 });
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

    // i2. Layout: at 1280×720 both views and the three plots are on the first screen
    //     (no scrolling); on a 390×844 phone a view comes first, within the first
    //     screen, and nothing is wider than the screen. A screenshot of each is saved.
    await page.locator('#play').click(); // the main page waits meanwhile
    for (const [w, h, dpr, name] of [[1280, 720, 1, 'desktop-1280x720'], [390, 844, 3, 'phone-390x844']]) {
      await check(`layout at ${w}×${h}: ${w > 900 ? 'views and plots on one screen' : 'a view first, no sideways scrolling'}`, 30_000, async () => {
        const ctx = await browser.newContext({ viewport: { width: w, height: h }, deviceScaleFactor: dpr });
        const pl = await ctx.newPage();
        watch(pl, name);
        try {
          await pl.goto(pageUrl(''), { waitUntil: 'load' });
          await waitReady(pl, 15_000);
          await waitForState(pl, (s) => s.time_s > 1 && s.samples > 10, 20_000, 't > 1 s');
          const boxes = await pl.evaluate(() => {
            const r = (sel) => { const b = document.querySelector(sel).getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; };
            return {
              views: ['#top-view', '#oblique-view'].map(r), plots: ['#plot-disp', '#plot-delta', '#plot-force'].map(r),
              scroll: [document.documentElement.scrollWidth, document.documentElement.scrollHeight],
              canvas: [document.querySelector('#top-view').width, document.querySelector('#top-view').clientWidth],
            };
          });
          const inside = ([l, t, r, b]) => l >= 0 && t >= 0 && r <= w + 0.5 && b <= h + 0.5 && r - l > 100 && b - t > 100;
          if (w > 900) {
            for (const b of [...boxes.views, ...boxes.plots]) assert(inside(b), `box ${b.map(Math.round)} is not within ${w}×${h}: ${JSON.stringify(boxes)}`);
          } else {
            assert(inside(boxes.views[0]), `the top view ${boxes.views[0].map(Math.round)} is not on the first screen`);
            assert(boxes.scroll[0] <= w, `page is ${boxes.scroll[0]} px wide`);
          }
          // Canvases follow the device pixel ratio (the page caps it at 2 and the
          // views' pixel count; on this phone that still leaves at least 1.5).
          const want = dpr >= 2 ? 1.5 : 1;
          assert(boxes.canvas[0] >= Math.floor(boxes.canvas[1] * want), `canvas ${boxes.canvas[0]} px for ${boxes.canvas[1]} CSS px at ratio ${dpr} (want ≥ ${want}×)`);
          await mkdir(OUT_DIR, { recursive: true });
          await pl.screenshot({ path: join(OUT_DIR, `${name}.png`), timeout: 15_000 });
        } finally {
          await ctx.close().catch(() => {});
        }
      });
    }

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
      const m = await measure(page, '');
      console.log(`demo_realtime_factor=${m.rtf.toFixed(3)} fps=${m.fps.toFixed(1)}`);
      console.log(`# page-reported realtime_factor=${m.pageRtf} fps=${m.pageFps} (over ${m.wall.toFixed(2)} s)`);
      assert(Number.isFinite(m.rtf) && Number.isFinite(m.fps), `not numbers: ${JSON.stringify(m)}`);
    });
    // Compare mode (the default) at 4×, with sleeping on and off, and a single run.
    for (const [query, what] of [['speed=4', 'compare mode, sleeping on'], ['speed=4&sleep=0', 'compare mode, sleeping off'],
      ['speed=4&compare=0', 'single tethered run, sleeping on']]) {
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
  const m = await page.evaluate(async () => {
    const start = performance.now();
    const t0 = (await window.tetherdem.state()).time_s;
    let frames = 0;
    await new Promise((resolve) => {
      const tick = () => {
        frames += 1;
        if (performance.now() - start < 10_000) requestAnimationFrame(tick);
        else resolve();
      };
      requestAnimationFrame(tick);
    });
    const s1 = await window.tetherdem.state();
    const wall = (performance.now() - start) / 1000;
    return { dt: s1.time_s - t0, wall, frames, pageRtf: s1.realtime_factor, pageFps: s1.fps };
  });
  return { ...m, rtf: m.dt / m.wall, fps: m.frames / m.wall };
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
