// A phone-width window (390x844 CSS px) showing the transect preset, loaded
// from a link: the map fills the width, the transect end can be dragged and
// the scenario follows, and the page raises no errors while the animation plays.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { DIST_DIR, REPO_ROOT, collectErrors, dragMouse, launchBrowser, newAppPage, readState, screenPos, startServer, waitForApp } from './util.mjs';

const CLPT_BIN = process.env.CLPT_BIN || path.join(REPO_ROOT, 'target', 'debug', 'clpt');
const PHONE = { width: 390, height: 844 };

test('phone width: the transect end drags and the scenario follows', { timeout: 180_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN}`);
  const scenario = JSON.parse(execFileSync(CLPT_BIN, ['preset', 'transect'], { encoding: 'utf8' }));
  const fragment = execFileSync(CLPT_BIN, ['link', '-'], { input: JSON.stringify(scenario), encoding: 'utf8' }).trim();
  const server = await startServer(DIST_DIR);
  let browser;
  try {
    browser = await launchBrowser();
    const { page } = await newAppPage(browser, { viewport: PHONE });
    const errors = collectErrors(page);
    await page.goto(`${server.url}/index.html#${fragment}`, { waitUntil: 'load' });
    await waitForApp(page);
    await page.waitForTimeout(300);

    const before = await readState(page);
    assert.deepEqual(before.transect_end, scenario.transect_end, 'the link loaded the transect');
    const markers = {};
    for (const name of ['goal', 'start', 'transect_end']) {
      markers[name] = await screenPos(page, name);
      const [x, y] = markers[name];
      assert.ok(x > 0 && x < PHONE.width && y > 0 && y < PHONE.height, `${name} at ${x}, ${y} is on screen`);
    }
    // The map spans the narrow window (no side panel squeezes it).
    assert.ok(markers.goal[0] - markers.transect_end[0] > 100, `map too narrow: ${JSON.stringify(markers)}`);

    const [ex, ey] = markers.transect_end;
    const [dx, dy] = [-20, -25];
    await dragMouse(page, [ex, ey], [dx, dy], 5);
    const after = await readState(page);
    assert.ok(after.transect_end[0] < before.transect_end[0] - 100, `end east ${before.transect_end[0]} → ${after.transect_end[0]}`);
    assert.ok(after.transect_end[1] > before.transect_end[1] + 100, `end north ${before.transect_end[1]} → ${after.transect_end[1]}`);
    assert.deepEqual(after.goal, before.goal, 'the goal stays');
    assert.deepEqual(after.start, before.start, 'the start stays');
    assert.equal(after.last_error, null);

    await page.evaluate(() => window.wasmBindings.clpt_play(true));
    await page.waitForTimeout(2000);
    await page.evaluate(() => window.wasmBindings.clpt_play(false));
    assert.deepEqual(errors.list, [], errors.summary());
  } finally {
    if (browser) await browser.close();
    await server.close();
  }
});
