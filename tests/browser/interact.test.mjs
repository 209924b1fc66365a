// Interaction in the browser build: drag the goal marker (found through the
// hook's clpt_screen_pos) and see clpt_state() report the new goal; play the
// animation for a few seconds with no console or page errors.

import assert from 'node:assert/strict';
import { test } from 'node:test';

import { DIST_DIR, collectErrors, dragMouse, launchBrowser, newAppPage, readState, screenPos, startServer, waitForApp } from './util.mjs';

test('dragging the goal changes the scenario; playing raises no errors', { timeout: 180_000 }, async () => {
  const server = await startServer(DIST_DIR);
  let browser;
  try {
    browser = await launchBrowser();
    const { page } = await newAppPage(browser);
    const errors = collectErrors(page);
    await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
    await waitForApp(page);
    await page.waitForTimeout(300);

    const before = await readState(page);
    const [gx, gy] = await screenPos(page, 'goal');
    const [sx, sy] = await screenPos(page, 'start');
    // Metres per CSS pixel from the two markers.
    const dPx = Math.hypot(gx - sx, gy - sy);
    const dM = Math.hypot(before.goal[0] - before.start[0], before.goal[1] - before.start[1]);
    const mPerPx = dM / dPx;

    const [dx, dy] = [-60, 40];
    await dragMouse(page, [gx, gy], [dx, dy]);

    const after = await readState(page);
    const moved = [after.goal[0] - before.goal[0], after.goal[1] - before.goal[1]];
    const want = [dx * mPerPx, -dy * mPerPx];
    assert.ok(Math.abs(moved[0] - want[0]) < 0.1 * Math.abs(want[0]) + 50, `goal east moved ${moved[0]} m, want ${want[0]}`);
    assert.ok(Math.abs(moved[1] - want[1]) < 0.1 * Math.abs(want[1]) + 50, `goal north moved ${moved[1]} m, want ${want[1]}`);
    assert.deepEqual(after.start, before.start, 'the start stays');
    const [sx2, sy2] = await screenPos(page, 'start');
    assert.ok(Math.abs(sx2 - sx) < 1.5 && Math.abs(sy2 - sy) < 1.5, 'the map did not pan');
    const [gx2, gy2] = await screenPos(page, 'goal');
    assert.ok(Math.abs(gx2 - (gx + dx)) < 2 && Math.abs(gy2 - (gy + dy)) < 2, 'the goal is under the pointer');

    // Play for a few seconds: the animation runs without errors.
    await page.evaluate(() => window.wasmBindings.clpt_play(true));
    await page.waitForTimeout(3000);
    await page.evaluate(() => window.wasmBindings.clpt_play(false));
    assert.deepEqual(errors.list, [], errors.summary());
  } finally {
    if (browser) await browser.close();
    await server.close();
  }
});
