// Times the app's frames while it plays, in headless Chromium (a measurement,
// not a test: `node --test` does not run it). Run after `trunk build --release`:
//
//   node tests/browser/frame-timing.mjs
//
// Prints the median and largest interval between frames that advanced the time
// cursor over 1.5 s of playing, right after start-up and 2 s and 5 s later.

import { DIST_DIR, launchBrowser, newAppPage, startServer, waitForApp } from './util.mjs';

const server = await startServer(DIST_DIR);
const browser = await launchBrowser();
try {
  const { page } = await newAppPage(browser);
  await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
  await waitForApp(page);
  for (const wait of [0, 2000, 5000]) {
    await page.waitForTimeout(wait);
    const r = await page.evaluate(async () => {
      const b = window.wasmBindings;
      b.clpt_play(true);
      const t0 = performance.now();
      let last = JSON.parse(b.clpt_view()).time_s;
      const times = [];
      while (performance.now() - t0 < 1500) {
        await new Promise((res) => requestAnimationFrame(res));
        const t = JSON.parse(b.clpt_view()).time_s;
        if (t !== last) {
          last = t;
          times.push(performance.now());
        }
      }
      b.clpt_play(false);
      const gaps = times.slice(1).map((t, i) => t - times[i]).sort((x, y) => x - y);
      return { frames: times.length, median_ms: gaps[Math.floor(gaps.length / 2)], max_ms: gaps[gaps.length - 1] };
    });
    console.log(`frame_timing after_ms=${wait} frames=${r.frames} median_ms=${r.median_ms?.toFixed(0)} max_ms=${r.max_ms?.toFixed(0)}`);
  }
} finally {
  await browser.close();
  await server.close();
}
