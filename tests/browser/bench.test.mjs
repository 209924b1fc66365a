// The ensemble workload (docs/benchmark.md) run in the browser build, on one
// thread: prints its throughput (measured, not asserted) and checks that the
// wasm32 engine ends vehicle 0 where the native engine does (to 1e-6 m).
//
// Needs the native `clpt` binary (CLPT_BIN, default target/debug/clpt, which
// `cargo test --workspace` builds).

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { DIST_DIR, REPO_ROOT, collectErrors, launchBrowser, newAppPage, startServer, waitForApp } from './util.mjs';

const CLPT_BIN = process.env.CLPT_BIN || path.join(REPO_ROOT, 'target', 'debug', 'clpt');
const VEHICLES = Number(process.env.CLPT_BENCH_VEHICLES || 10000);

test('wasm ensemble matches native and reports its throughput', { timeout: 300_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN} — run cargo test --workspace or set CLPT_BIN`);
  const native = JSON.parse(
    execFileSync(CLPT_BIN, ['bench', 'ensemble', '--vehicles', String(VEHICLES), '--threads', '1'], { encoding: 'utf8' }),
  );
  const server = await startServer(DIST_DIR);
  let browser;
  try {
    browser = await launchBrowser();
    const { page } = await newAppPage(browser);
    const errors = collectErrors(page);
    await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
    await waitForApp(page);
    const wasm = JSON.parse(await page.evaluate((n) => window.wasmBindings.clpt_bench_ensemble(n), VEHICLES));
    console.log(`wasm_vehicle_steps_per_s=${Math.round(wasm.vehicle_steps_per_s)} vehicles=${wasm.vehicles} wall_s=${wasm.wall_s.toFixed(3)}`);
    console.log(`native_vehicle_steps_per_s=${Math.round(native.vehicle_steps_per_s)} (debug-profile binary; see README for release figures)`);
    assert.equal(wasm.vehicles, VEHICLES);
    const [wx, wy] = wasm.final_position_0;
    const [nx, ny] = native.final_position_0;
    const gap = Math.hypot(wx - nx, wy - ny);
    assert.ok(gap < 1e-6, `wasm vehicle 0 at (${wx}, ${wy}) m, native at (${nx}, ${ny}) m: ${gap} m apart`);
    assert.deepEqual(errors.list, [], errors.summary());
  } finally {
    if (browser) await browser.close();
    await server.close();
  }
});
