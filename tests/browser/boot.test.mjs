// Boot test for the CLPT Lab web build.
//
// Serves the Trunk output (CLPT_DIST, default <repo>/dist) on 127.0.0.1,
// opens index.html#dev (#dev: no service worker) in headless Chromium and
// checks that the app starts cleanly, exposes its JS test hook and draws.
//
// Run (after `trunk build --release`):
//   node --test tests/browser/            (or: node tests/browser/boot.test.mjs)
// Env: CLPT_DIST=<dir>  CLPT_CHROMIUM=/usr/bin/chromium

import assert from 'node:assert/strict';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import path from 'node:path';
import { test } from 'node:test';

import {
  ARTIFACT_DIR,
  DIST_DIR,
  collectErrors,
  decodePng,
  ensureArtifactDir,
  imageStats,
  launchBrowser,
  newAppPage,
  readState,
  startServer,
  waitForApp,
} from './util.mjs';

const READY_TIMEOUT_MS = 30_000;
/** The first-frame budget (README), checked against the median of FIRST_FRAME_LOADS loads. */
const FIRST_FRAME_BUDGET_MS = 2000;
const FIRST_FRAME_LOADS = 5;
const MIN_DISTINCT_COLOURS = 50;
const MAX_DOMINANT_SHARE = 0.95;

test('web build boots, exposes the JS hook and draws', { timeout: 120_000 }, async () => {
  assert.ok(
    fs.existsSync(path.join(DIST_DIR, 'index.html')),
    `no ${path.join(DIST_DIR, 'index.html')} — run \`trunk build --release\` first or set CLPT_DIST`,
  );

  const server = await startServer(DIST_DIR);
  let browser;
  let errors;
  try {
    browser = await launchBrowser();
    const { page } = await newAppPage(browser);
    errors = collectErrors(page);

    await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
    const first = await waitForApp(page, { timeout: READY_TIMEOUT_MS });
    console.log(`goal_screen_pos=${JSON.stringify(first.goal)}`);
    // The first frame of a few more loads, each in a fresh context (nothing cached).
    const loads = [first];
    for (let i = 1; i < FIRST_FRAME_LOADS; i++) {
      const fresh = await newAppPage(browser);
      await fresh.page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
      loads.push(await waitForApp(fresh.page, { timeout: READY_TIMEOUT_MS }));
      await fresh.context.close();
    }
    const medianOf = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
    const shown = loads.map((l) => l.firstFrameMs);
    const ready = loads.map((l) => l.readyMs);
    const median = medianOf(shown);
    console.log(`first_frame_ms=${median} (median of ${shown.join(', ')} ms)`);
    console.log(`hook_ready_ms=${medianOf(ready)} (median of ${ready.join(', ')} ms)`);
    assert.ok(median <= FIRST_FRAME_BUDGET_MS, `first frame ${median} ms exceeds the budget of ${FIRST_FRAME_BUDGET_MS} ms`);
    // The NetCDF reader (NetCDF-3 and NetCDF-4) is a second module, fetched only when such a file is opened.
    assert.ok(
      fs.existsSync(path.join(DIST_DIR, 'clpt_readers_bg.wasm')),
      'the build has the NetCDF reader module beside the app',
    );
    assert.deepEqual(
      server.log.filter((e) => /clpt_readers|readers\.js/.test(e.url)).map((e) => e.url),
      [],
      'a first visit does not fetch the NetCDF reader',
    );
    // The first font is a file beside the wasm (fetched once per load: the page's preload is what the start awaits).
    const fontFetches = server.log.filter((e) => e.url.endsWith('/first_font/Ubuntu-Light.ttf') && e.status === 200);
    assert.equal(fontFetches.length, loads.length, 'the first font is fetched once per load, as its own file');

    // The test hook's state.
    const state = await readState(page);
    for (const key of ['goal', 'start', 'speed', 'model_flow', 'bias']) {
      assert.ok(Object.hasOwn(state, key), `clpt_state() lacks key "${key}": ${JSON.stringify(state)}`);
    }

    // Let a few more frames run so late errors (and the favicon request) show up.
    await page.waitForTimeout(500);

    // Every <link href> in the document (icons, manifest, preloads) must resolve.
    const hrefs = await page.evaluate(() =>
      [...document.querySelectorAll('link[href]')].map((l) => l.href),
    );
    for (const href of [...new Set([...hrefs, `${server.url}/favicon.ico`])]) {
      if (!href.startsWith(server.url)) continue;
      const res = await fetch(href);
      await res.arrayBuffer();
      assert.ok(res.status < 400, `linked resource ${href} answered HTTP ${res.status}`);
    }

    // The canvas is drawn: the screenshot is not (nearly) a single colour.
    await ensureArtifactDir();
    const shotPath = path.join(ARTIFACT_DIR, 'boot.png');
    const png = await page.screenshot({ type: 'png' });
    await fsp.writeFile(shotPath, png);
    const img = decodePng(png);
    const stats = imageStats(img);
    console.log(
      `screenshot=${shotPath} ${img.width}x${img.height} distinct_colours=${stats.distinctColours} ` +
        `dominant=${stats.dominantColour} dominant_share=${stats.dominantShare.toFixed(3)}`,
    );
    assert.ok(
      stats.distinctColours >= MIN_DISTINCT_COLOURS,
      `screenshot has only ${stats.distinctColours} distinct colours (< ${MIN_DISTINCT_COLOURS}) — canvas not drawn?`,
    );
    assert.ok(
      stats.dominantShare < MAX_DOMINANT_SHARE,
      `${(stats.dominantShare * 100).toFixed(1)} % of the screenshot is ${stats.dominantColour} — canvas not drawn?`,
    );

    const panic = await page.evaluate(() => {
      const el = document.getElementById('panic_message');
      return el && el.classList.contains('shown') ? el.textContent : null;
    });
    assert.equal(panic, null, `app panicked: ${panic}`);

    const served = server.failures().map((e) => `server: HTTP ${e.status} ${e.method} ${e.url}`);
    const all = [...errors.list, ...served];
    if (all.length) console.log(`errors:\n${all.map((e) => `  - ${e}`).join('\n')}`);
    assert.equal(all.length, 0, `browser/server reported ${all.length} error(s):\n${all.join('\n')}`);
  } catch (err) {
    // Whatever failed, show what the browser and the server saw.
    const seen = [
      ...(errors ? errors.list : []),
      ...server.failures().map((e) => `server: HTTP ${e.status} ${e.method} ${e.url}`),
    ];
    if (seen.length && !String(err.message).includes('error(s):')) {
      err.message += `\nerrors seen:\n${seen.map((e) => `  - ${e}`).join('\n')}`;
    }
    throw err;
  } finally {
    if (browser) await browser.close().catch(() => {});
    await server.close();
  }
});
