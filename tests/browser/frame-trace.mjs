// Where the app's long frames go, in headless Chromium (a measurement, not a
// test: `node --test` does not run it). Run after `trunk build --release`:
//
//   node tests/browser/frame-trace.mjs [seconds]
//
// Traces the app while it plays, then while it computes the map section's
// largest map (64 x 64) in its worker, and prints for its frames (eframe's
// animation-frame callbacks) the wall time against the time the main thread
// ran on a core (`traceAppFrames`): a frame whose wall time is far above its
// thread time waited for a core, which is the host, not the app's work.

import { DIST_DIR, frameTraceSummary, launchBrowser, newAppPage, startServer, traceAppFrames, waitForApp } from './util.mjs';

const seconds = Number(process.argv[2] || 3);
const server = await startServer(DIST_DIR);
const browser = await launchBrowser();
try {
  const { page } = await newAppPage(browser);
  await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
  await waitForApp(page);
  await page.waitForTimeout(2000);
  const playing = await traceAppFrames(browser, page, () =>
    page.evaluate(async (s) => {
      const b = window.wasmBindings;
      b.clpt_play(true);
      const t0 = performance.now();
      while (performance.now() - t0 < 1000 * s) await new Promise((res) => requestAnimationFrame(res));
      b.clpt_play(false);
    }, seconds),
  );
  console.log(`playing: ${frameTraceSummary(playing.frames)}`);
  const mapping = await traceAppFrames(browser, page, () =>
    page.evaluate(async () => {
      const b = window.wasmBindings;
      const goal = JSON.parse(b.clpt_state()).goal;
      const extent = [goal[0] - 35000, goal[0] + 5000, goal[1] - 10000, goal[1] + 20000];
      if (!b.clpt_start_map(64, 64, extent)) return NaN;
      const t0 = performance.now();
      while (performance.now() - t0 < 120_000) {
        await new Promise((res) => requestAnimationFrame(res));
        const map = JSON.parse(b.clpt_view()).map;
        if (map && map.computed === map.cells) break;
      }
      return (performance.now() - t0) / 1000;
    }),
  );
  console.log(`mapping (${mapping.result.toFixed(2)} s): ${frameTraceSummary(mapping.frames)}`);
} finally {
  await browser.close();
  await server.close();
}
