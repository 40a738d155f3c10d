// Benchmark (not a test): the page's real-time factor and frame rate over the first
// 10 s after load, landing included, for each live preset in compare mode, and for
// the default page (the full-scale recording of comparison 1, played from its call
// to action, at 1280×720), alternating, `ROUNDS` rounds (default 3); prints every
// round and the medians (frames drawn: the page's own count of redrawn views;
// callbacks: requestAnimationFrame's). At SPEED 1 (the default) the page holds real
// time when it can; at 4 the factor is the headroom. Usage: node tests/browser/page_speed.mjs URL [ROUNDS [SPEED]],
// with www/ served at URL (as tests/browser/run.sh serves it).
import { chromium } from 'playwright-core';
import { overTenSeconds } from './measure.mjs';

const [url, roundsArg, speedArg] = process.argv.slice(2);
const rounds = Number(roundsArg || 3);
const speed = Number(speedArg || 1);
const presets = ['calibrated', 'reduced', 'recording'];
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
const seen = Object.fromEntries(presets.map((p) => [p, []]));
for (let r = 0; r < rounds; r += 1) {
  for (const preset of presets) {
    const recording = preset === 'recording';
    const p = page; // one page at a time: another left open would share the cores
    await p.setViewportSize(recording ? { width: 1280, height: 720 } : { width: 1400, height: 900 });
    await p.goto(recording ? `${url}?speed=${speed}` : `${url}?preset=${preset}&compare=1&speed=${speed}`, { waitUntil: 'load' });
    await p.waitForFunction(() => window.tetherdem && window.tetherdem.ready, null, { timeout: 30_000 });
    await p.evaluate(() => window.tetherdem.ready);
    if (recording && await p.locator('#cta').isVisible()) await p.locator('#cta').click();
    const m = await overTenSeconds(p);
    seen[preset].push(m);
    console.log(`round ${r + 1} ${preset}: ${m.grains} grains, real-time factor ${m.rtf.toFixed(3)}, ${m.pageFps.toFixed(1)} frames drawn a second (${m.fps.toFixed(1)} callbacks)`);
  }
}
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
for (const p of presets) {
  console.log(`median ${p} at ${speed}×: real-time factor ${median(seen[p].map((m) => m.rtf)).toFixed(3)}, ${median(seen[p].map((m) => m.pageFps)).toFixed(1)} frames drawn a second (${median(seen[p].map((m) => m.fps)).toFixed(1)} callbacks)`);
}
await browser.close();
