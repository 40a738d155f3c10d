// The README's screenshots of the page (not a test): the default page, the
// full-scale recording of comparison 1 scrubbed to 8 s, at 1280×720 and on a
// 390×844 phone screen (device scale 2 on the phone, as a phone draws it).
// Usage: node tests/browser/screenshots.mjs URL [OUT_DIR], with www/ served at URL
// (as tests/browser/run.sh serves it); writes OUT_DIR/screenshot.png and
// OUT_DIR/screenshot-phone.png (default OUT_DIR: core/docs).
import { chromium } from 'playwright-core';
import { join } from 'node:path';

const [url, outDir = 'core/docs'] = process.argv.slice(2);
if (!url) {
  console.error('usage: node tests/browser/screenshots.mjs URL [OUT_DIR]');
  process.exit(2);
}
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run'],
});
const shots = [
  { file: 'screenshot.png', viewport: { width: 1280, height: 720 }, deviceScaleFactor: 1, isMobile: false },
  { file: 'screenshot-phone.png', viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, isMobile: true },
];
for (const s of shots) {
  const context = await browser.newContext({ viewport: s.viewport, deviceScaleFactor: s.deviceScaleFactor, isMobile: s.isMobile, hasTouch: s.isMobile });
  const page = await context.newPage();
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.tetherdem && window.tetherdem.ready, null, { timeout: 60_000 });
  await page.evaluate(() => window.tetherdem.ready);
  // Scrubbed to 8 s: the landing and the first metres of both tracks.
  await page.evaluate(() => {
    const tl = document.getElementById('timeline');
    tl.value = '8';
    tl.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForFunction(async () => Math.abs((await window.tetherdem.state()).shown_time_s - 8) < 0.05, null, { timeout: 10_000 });
  await page.waitForTimeout(500);
  const path = join(outDir, s.file);
  await page.screenshot({ path });
  console.log(`${path}: ${s.viewport.width}×${s.viewport.height}`);
  await context.close();
}
await browser.close();
