// A pilot's Slocum files in the browser build: the binary files of a
// deployment (flight .sbd and science .tbd of three segments, the full-rate
// .dbd of the first) dropped with the sensor-list caches they name, and a
// segment's LZ4-compressed flight and science files (.dcd, .ecd). The file
// readers are the second wasm module, fetched at the drop; the deployment the
// app shows — every fix time and every depth-averaged current — equals what
// `clpt glider read` prints for the same files.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { REPO_ROOT, dropFiles, withApp } from './util.mjs';

const CLI = path.join(REPO_ROOT, 'target', 'debug', 'clpt');
const SLOCUM = path.join(REPO_ROOT, 'crates', 'clpt_glider', 'tests', 'data', 'slocum');
const CACHE = path.join(SLOCUM, 'cache');

async function until(page, pred, what, timeout = 30_000) {
  const t0 = Date.now();
  for (;;) {
    const v = JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));
    if (pred(v)) return v;
    if (Date.now() - t0 > timeout) throw new Error(`timed out waiting for ${what}: ${JSON.stringify(v).slice(0, 400)}`);
    await page.waitForTimeout(100);
  }
}

/** What `clpt glider read` prints for the files, with the caches folder. */
function cliRead(paths) {
  return JSON.parse(execFileSync(CLI, ['glider', 'read', ...paths, '--cache', CACHE], { encoding: 'utf8' }));
}

function assertSameDeployment(v, cli, what) {
  assert.deepEqual(
    v.glider.fix_times_unix_s,
    cli.fixes.map((f) => f.t_unix_s),
    `${what}: the fix times`,
  );
  assert.deepEqual(
    v.glider.currents,
    cli.currents.map((c) => [c.t_unix_s, c.lat_deg, c.lon_deg, c.u_m_s, c.v_m_s]),
    `${what}: the depth-averaged currents`,
  );
}

test('a Slocum deployment and a compressed segment read in the browser as clpt glider read reads them', { timeout: 180_000 }, async () => {
  assert.ok(fs.existsSync(CLI), `${CLI} is built by cargo test --workspace`);
  const deployment = fs
    .readdirSync(SLOCUM)
    .filter((n) => /^amadeus-2014-204-05-00[0-2]\.(sbd|tbd|dbd)$/.test(n))
    .sort()
    .map((n) => path.join(SLOCUM, n));
  assert.equal(deployment.length, 7);
  const caches = fs.readdirSync(CACHE).filter((n) => n.endsWith('.cac')).map((n) => path.join(CACHE, n));
  await withApp(async (page) => {
    const fetched = [];
    page.on('response', (r) => fetched.push(new URL(r.url()).pathname));
    await dropFiles(page, [...caches, ...deployment]);
    const t0 = Date.now();
    const v = await until(page, (v) => v.glider?.files === 7 || v.last_error, 'the deployment', 120_000);
    console.log(`slocum_deployment_open_ms=${Date.now() - t0} (7 files and 19 caches dropped until the deployment shows)`);
    assert.equal(v.last_error, null);
    const cli = cliRead(deployment);
    assert.ok(cli.fixes.length >= 2 && cli.currents.length >= 1, JSON.stringify(cli).slice(0, 300));
    assertSameDeployment(v, cli, 'amadeus');
    assert.ok(fetched.includes('/clpt_readers_bg.wasm'), 'the file readers were fetched for the drop');
  });
  // A compressed segment (flight .dcd and science .ecd) in a fresh page.
  const compressed = ['01600001.dcd', '01600001.ecd'].map((n) => path.join(SLOCUM, n));
  await withApp(async (page) => {
    await dropFiles(page, [...caches, ...compressed]);
    const v = await until(page, (v) => v.glider?.files >= 1 || v.last_error, 'the compressed segment');
    assert.equal(v.last_error, null);
    assertSameDeployment(v, cliRead(compressed), '01600001');
  });
});
