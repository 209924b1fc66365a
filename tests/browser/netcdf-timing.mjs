// Times a NetCDF model file in the browser build (a measurement, not a test:
// `node --test` does not run it). Drops FILE on the canvas as a person would,
// then presses "Use as the model flow", and prints how long each took:
//
//   python3 crates/clpt_ocean/scripts/make_bench_file.py /tmp/bench.nc
//   trunk build --release && node tests/browser/netcdf-timing.mjs /tmp/bench.nc
//
// open_ms: the drop until the app shows what the file holds (read, header
// parsed, inspected); use_ms: the click until the scenario runs on the file's
// surface layer (read, decompressed, subset, projected, simulated).

import fs from 'node:fs';
import path from 'node:path';

import {
  DIST_DIR,
  launchBrowser,
  newAppPage,
  readState,
  servedFileTransfer,
  startServer,
  useModelFlowButton,
  waitForApp,
} from './util.mjs';

const file = process.argv[2];
if (!file || !fs.existsSync(file)) {
  console.error('usage: node tests/browser/netcdf-timing.mjs FILE.nc');
  process.exit(2);
}
const name = path.basename(file);
const bytes = fs.statSync(file);
const view = async (page) => JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));

async function until(page, pred, what, timeoutMs = 120_000) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const v = await view(page);
    if (pred(v, await readState(page))) return Date.now();
    await page.waitForTimeout(20);
  }
  throw new Error(`timed out waiting for ${what}`);
}

const server = await startServer(DIST_DIR);
const browser = await launchBrowser();
try {
  const { page } = await newAppPage(browser);
  await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
  await waitForApp(page);
  await until(page, (v) => v.land === '1:10m', 'the coastline');
  // The clock starts at the drop.
  const transfer = await servedFileTransfer(page, file);
  const t0 = Date.now();
  await page.dispatchEvent('#clpt_canvas', 'drop', { dataTransfer: transfer });
  const opened = await until(page, (v) => v.ocean_file === name || v.last_error, 'the file to open');
  const afterOpen = await view(page);
  if (afterOpen.last_error) throw new Error(afterOpen.last_error);
  const button = await useModelFlowButton(page);
  if (!button) throw new Error('the "Use as the model flow" button is not on screen');
  const t1 = Date.now();
  await page.mouse.click(button[0], button[1]);
  const used = await until(page, (v, s) => s.model_flow?.kind === 'netcdf' || v.last_error, 'the model flow').catch(
    async (e) => {
      await page.screenshot({ path: 'target/browser/netcdf-timing.png' });
      console.error(`button at ${JSON.stringify(button)}; view ${JSON.stringify(await view(page))}`);
      throw e;
    },
  );
  const afterUse = await view(page);
  if (afterUse.last_error) throw new Error(afterUse.last_error);
  console.log(
    `netcdf_timing file=${name} bytes=${bytes.size} open_ms=${opened - t0} use_ms=${used - t1} samples=${afterUse.run.samples}`,
  );
} finally {
  await browser.close();
  await server.close();
}
