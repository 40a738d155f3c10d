// The core's speed as wasm in headless Chromium, the page's engine (Node's V8 is older
// and ranks wasm-opt levels differently): steps the bench bed as `tetherdem bench`
// and `web/bench.mjs` do, with the wasm of the page at each URL (one or more, taken
// in turn every round), and prints particle steps per wall-clock second (a page has
// no CPU clock: run it with nothing else on the machine) and the median of each.
// Usage: node tests/browser/wasm_speed.mjs BED.csv ROUNDS URL [URL ...]
//   e.g. node tests/browser/wasm_speed.mjs target/bench/bed.csv 5 http://127.0.0.1:8765/
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';

const [bedPath, roundsArg, ...urls] = process.argv.slice(2);
const rounds = Number(roundsArg);
if (!bedPath || !(rounds >= 1) || urls.length === 0) {
  console.error('usage: node tests/browser/wasm_speed.mjs BED.csv ROUNDS URL [URL ...]');
  process.exit(2);
}
const bed = readFileSync(bedPath, 'utf8');
// The bench bed's box and step, as core/bench/throughput.sh gives them.
const [side, steps, gravity, dt] = [0.42, 2000, 9.81, 5e-5];
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu'],
});
const rates = new Map(urls.map((u) => [u, []]));
try {
  for (let r = 1; r <= rounds; r++) {
    for (const url of urls) {
      const page = await browser.newPage();
      await page.goto(url, { waitUntil: 'domcontentloaded' });
      const rate = await page.evaluate(async ({ bed, side, steps, gravity, dt }) => {
        const core = await import(new URL('pkg/tetherdem_web.js', document.baseURI).href);
        await core.default();
        const t0 = performance.now();
        const n = core.bench_steps(bed, side, steps, gravity, dt);
        return (n * steps) / ((performance.now() - t0) / 1000);
      }, { bed, side, steps, gravity, dt });
      rates.get(url).push(rate);
      console.log(`round ${r} ${url}: ${rate.toExponential(4)} particle steps per second`);
      await page.close();
    }
  }
} finally {
  await browser.close();
}
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
for (const [url, xs] of rates) console.log(`median ${url}: ${median(xs).toExponential(4)} over ${xs.length} rounds`);
