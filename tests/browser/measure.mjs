// The page's speed over 10 s of wall time, measured in the page: simulated time
// advanced, frames drawn (requestAnimationFrame callbacks) and the page's own
// figures. Shared by the browser test and the page_speed.mjs benchmark.

/** Counts simulated time and frames on `page` (loaded and ready) over 10 s of wall time. */
export async function overTenSeconds(page) {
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
    return { dt: s1.time_s - t0, wall, frames, pageRtf: s1.realtime_factor, pageFps: s1.fps, grains: s1.grains };
  });
  return { ...m, rtf: m.dt / m.wall, fps: m.frames / m.wall };
}
