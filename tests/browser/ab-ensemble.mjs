// A/B probe (not a test): the ensemble workload (docs/benchmark.md, N = 10^4)
// in two or more web builds, alternately, three pages each; prints each page's
// five runs and the median of runs 2-5 per page, in M vehicle-steps/s.
//   node ab-ensemble.mjs /tmp/dist-a /tmp/dist-b    (copies of `trunk build --release`'s dist)
import { launchBrowser, newAppPage, startServer, waitForApp } from './util.mjs';
const dists = process.argv.slice(2);
const rounds = 3;
const out = Object.fromEntries(dists.map((d) => [d, []]));
for (let r = 0; r < rounds; r++) {
  for (const d of dists) {
    const server = await startServer(d);
    const browser = await launchBrowser();
    const { page } = await newAppPage(browser);
    await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
    await waitForApp(page);
    const speeds = [];
    for (let i = 0; i < 5; i++) {
      const w = JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_bench_ensemble(10000)));
      speeds.push(w.vehicle_steps_per_s / 1e6);
    }
    await browser.close();
    await server.close();
    const warm = speeds.slice(1).sort((a, b) => a - b);
    out[d].push(warm[2]);
    console.log(d, speeds.map((v) => v.toFixed(1)).join(' '));
  }
}
for (const d of dists) console.log(d, 'medians', out[d].map((v) => v.toFixed(1)).join(' '));
