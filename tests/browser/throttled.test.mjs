// The first frame over a slow network: the release build served
// gzip-compressed (as a real host serves it), the network throttled to
// 10 Mbit/s down and up with 40 ms latency (Chrome DevTools protocol,
// `Network.emulateNetworkConditions`), each load in a fresh context (nothing
// cached). Prints the median of THROTTLED_LOADS loads and the bytes sent,
// and checks the median against THROTTLED_BUDGET_MS.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { DIST_DIR, launchBrowser, newAppPage, startServer, waitForApp } from './util.mjs';

const THROTTLED_LOADS = 3;
/** What the test run enforces today (README); the readers' issue asks 2.0 s. */
const THROTTLED_BUDGET_MS = 3500;
const NETWORK = {
  offline: false,
  latency: 40,
  downloadThroughput: (10e6 / 8),
  uploadThroughput: (10e6 / 8),
};

test('the first frame with the network at 10 Mbit/s and 40 ms', { timeout: 180_000 }, async () => {
  assert.ok(fs.existsSync(path.join(DIST_DIR, 'index.html')), `no ${DIST_DIR}/index.html: run trunk build --release`);
  const server = await startServer(DIST_DIR, { gzip: true });
  const browser = await launchBrowser();
  try {
    const shown = [];
    for (let i = 0; i < THROTTLED_LOADS; i++) {
      const { page, context } = await newAppPage(browser);
      const cdp = await context.newCDPSession(page);
      await cdp.send('Network.enable');
      await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
      await cdp.send('Network.emulateNetworkConditions', NETWORK);
      const before = server.log.length;
      await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
      const { firstFrameMs } = await waitForApp(page, { timeout: 60_000 });
      shown.push(firstFrameMs);
      const sent = server.log.slice(before).filter((e) => e.status === 200);
      const wasm = sent.filter((e) => e.url.endsWith('.wasm'));
      assert.ok(wasm.length >= 1, 'the wasm was fetched');
      const bytes = sent.reduce((sum, e) => sum + (e.bytes || 0), 0);
      console.log(
        `throttled load ${i + 1}: first frame ${firstFrameMs} ms; ${sent.length} responses, ${bytes} bytes gzip ` +
          `(wasm ${wasm.reduce((s, e) => s + e.bytes, 0)} bytes)`,
      );
      await context.close();
    }
    const median = [...shown].sort((a, b) => a - b)[Math.floor(shown.length / 2)];
    console.log(`throttled_first_frame_ms=${median} (median of ${shown.join(', ')} ms; 10 Mbit/s, 40 ms)`);
    assert.ok(median <= THROTTLED_BUDGET_MS, `throttled first frame ${median} ms exceeds ${THROTTLED_BUDGET_MS} ms`);
  } finally {
    await browser.close();
    await server.close();
  }
});
