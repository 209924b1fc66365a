// Dragging the goal in the browser build with a 100 MB NetCDF-4 model file as
// F_M, against the default scenario in the same page: each frame's wall and
// main-thread time (Chrome's trace) is printed (measured, not asserted), and
// the test checks what must hold whatever the machine: the drag moves the
// goal, the file is read once when it is used and never while dragging inside
// its load window, and the page raises no errors (`withApp`).
//
// The file is made by crates/clpt_ocean/scripts/make_bench_file.py (360 hourly
// times); scripts/test-all.sh makes it and sets CLPT_BENCH_NC. Without it the
// test is skipped with the command to make it.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import {
  frameTraceSummary,
  readState,
  screenPos,
  servedFileTransfer,
  traceAppFrames,
  useModelFlowButton,
  withApp,
} from './util.mjs';

const FILE = process.env.CLPT_BENCH_NC || '';
const view = async (page) => JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));

async function until(page, pred, what, timeoutMs = 180_000) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const v = await view(page);
    if (pred(v, await readState(page))) return v;
    await page.waitForTimeout(25);
  }
  throw new Error(`timed out waiting for ${what}: ${JSON.stringify(await view(page))}`);
}

/** Drags the goal `steps` frames along a small circle (inside the file's load window), tracing the frames. */
async function dragGoal(browser, page, steps = 60) {
  const goal = await screenPos(page, 'goal');
  assert.ok(goal, 'the goal is on screen');
  const before = await readState(page);
  const { frames } = await traceAppFrames(browser, page, async () => {
    await page.mouse.move(goal[0], goal[1]);
    await page.mouse.down();
    for (let i = 1; i <= steps; i++) {
      const a = (2 * Math.PI * i) / steps;
      await page.mouse.move(goal[0] + 30 * Math.sin(a), goal[1] + 20 * (1 - Math.cos(a)));
      await page.waitForTimeout(20);
    }
    await page.mouse.up();
    await page.waitForTimeout(200);
  });
  const after = await readState(page);
  assert.notDeepEqual(after.goal, before.goal, 'the drag moved the goal');
  return frames;
}

function stats(frames) {
  const pick = (key) => frames.map((f) => f[key]).filter(Number.isFinite).sort((a, b) => a - b);
  const median = (v) => v[Math.floor(v.length / 2)];
  const wall = pick('wall_ms');
  const thread = pick('thread_ms');
  return {
    frames: frames.length,
    median_wall_ms: median(wall),
    largest_wall_ms: wall[wall.length - 1],
    median_thread_ms: median(thread),
    largest_thread_ms: thread[thread.length - 1],
  };
}

test('dragging the goal on a 100 MB model file reads it once and reports the frames', { timeout: 600_000, skip: !FILE && 'CLPT_BENCH_NC is not set: python3 crates/clpt_ocean/scripts/make_bench_file.py FILE.nc 360' }, async () => {
  assert.ok(fs.existsSync(FILE), `CLPT_BENCH_NC=${FILE} does not exist`);
  await withApp(async (page, browser) => {
    await until(page, (v) => v.land === '1:10m', 'the coastline');

    const defaultFrames = await dragGoal(browser, page);

    const name = path.basename(FILE);
    const transfer = await servedFileTransfer(page, FILE);
    await page.dispatchEvent('#clpt_canvas', 'drop', { dataTransfer: transfer });
    const opened = await until(page, (v) => v.ocean_file === name || v.last_error, 'the file to open');
    assert.equal(opened.last_error, null, 'the file opens');
    const button = await useModelFlowButton(page);
    assert.ok(button, 'the "Use as the model flow" button is on screen');
    await page.mouse.click(button[0], button[1]);
    const used = await until(page, (v, s) => s.model_flow?.kind === 'netcdf' || v.last_error, 'the model flow');
    assert.equal(used.last_error, null, 'the file is the model flow');
    // Back to the map, its goal on screen.
    await page.mouse.move(800, 300);
    await page.waitForTimeout(500);

    const readsBefore = (await view(page)).stages;
    assert.ok(readsBefore.resolves >= 1, 'the file was read to use it');
    const fileFrames = await dragGoal(browser, page);
    const readsAfter = (await view(page)).stages;
    assert.equal(readsAfter.resolves, readsBefore.resolves, 'no read of the file while dragging inside its load window');
    assert.ok(readsAfter.simulations > readsBefore.simulations, 'the drag re-ran the scenario');

    const d = stats(defaultFrames);
    const f = stats(fileFrames);
    console.log(
      `drag_frames default ${JSON.stringify(d)} model_file ${JSON.stringify(f)} ` +
        `median_ratio_thread=${(f.median_thread_ms / d.median_thread_ms).toFixed(2)} ` +
        `largest_ratio_thread=${(f.largest_thread_ms / d.largest_thread_ms).toFixed(2)} ` +
        `median_ratio_wall=${(f.median_wall_ms / d.median_wall_ms).toFixed(2)} ` +
        `largest_ratio_wall=${(f.largest_wall_ms / d.largest_wall_ms).toFixed(2)} ` +
        `file_bytes=${fs.statSync(FILE).size} reads=${readsAfter.resolves}`,
    );
    console.log(`drag_trace default ${frameTraceSummary(defaultFrames)}`);
    console.log(`drag_trace model_file ${frameTraceSummary(fileFrames)}`);
  });
});
