// The ensemble workload (docs/benchmark.md) run in the browser build, on one
// thread, CLPT_BENCH_RUNS times (default 5) in one page: prints its throughput
// (measured, not asserted) and checks that every run of the wasm32 engine ends
// vehicle 0 where the native engine does (to 1e-6 m).
//
// Needs the native `clpt` binary (CLPT_BIN, default target/debug/clpt, which
// `cargo test --workspace` builds).

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import {
  DIST_DIR,
  REPO_ROOT,
  collectErrors,
  frameTraceSummary,
  launchBrowser,
  newAppPage,
  startServer,
  traceAppFrames,
  traceMainThread,
  waitForApp,
  withApp,
} from './util.mjs';

const CLPT_BIN = process.env.CLPT_BIN || path.join(REPO_ROOT, 'target', 'debug', 'clpt');
const VEHICLES = Number(process.env.CLPT_BENCH_VEHICLES || 10000);
const RUNS = Math.max(1, Number(process.env.CLPT_BENCH_RUNS || 5));

test('wasm ensemble matches native and reports its throughput', { timeout: 300_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN} — run cargo test --workspace or set CLPT_BIN`);
  const native = JSON.parse(
    execFileSync(CLPT_BIN, ['bench', 'ensemble', '--vehicles', String(VEHICLES), '--threads', '1'], { encoding: 'utf8' }),
  );
  await withApp(async (page, browser) => {
    // The first run starts in V8's baseline tier (the kernel moves to the
    // optimising tier between chunks, once compiled); the later runs show the
    // kernel's own speed. Both are printed; every run is checked. Chrome
    // traces the runs: each is one task of the page's main thread, whose
    // thread clock gives the speed over the time the thread ran on a core.
    const { result: runs, events } = await traceMainThread(browser, page, ['toplevel'], async () => {
      const out = [];
      for (let r = 0; r < RUNS; r++) {
        out.push(JSON.parse(await page.evaluate((n) => window.wasmBindings.clpt_bench_ensemble(n), VEHICLES)));
      }
      return out;
    });
    const speeds = runs.map((w) => w.vehicle_steps_per_s);
    const warm = speeds.slice(1).sort((a, b) => a - b);
    const median = warm.length ? warm[Math.floor(warm.length / 2)] : speeds[0];
    console.log(
      `wasm_vehicle_steps_per_s=${Math.round(median)} (median of runs 2-${RUNS}) first_run=${Math.round(speeds[0])} ` +
        `runs=[${speeds.map((v) => (v / 1e6).toFixed(1)).join(', ')}] M/s vehicles=${VEHICLES}`,
    );
    // The runs' tasks: the main thread's longest, in order (the app's frames take milliseconds).
    const shortest_us = 0.5e6 * Math.min(...runs.map((w) => w.wall_s));
    const tasks = events
      .filter((e) => e.name === 'ThreadControllerImpl::RunTask' && e.dur >= shortest_us && e.tdur > 0)
      .sort((a, b) => a.ts - b.ts);
    if (tasks.length === RUNS) {
      const by_thread = runs.map((w, i) => (w.vehicle_steps_per_s * w.wall_s) / (tasks[i].tdur / 1e6));
      const warm_thread = by_thread.slice(1).sort((a, b) => a - b);
      console.log(
        `wasm_vehicle_steps_per_s_by_thread_clock=${Math.round(warm_thread[Math.floor(warm_thread.length / 2)])} ` +
          `(median of runs 2-${RUNS}) runs=[${by_thread.map((v) => (v / 1e6).toFixed(1)).join(', ')}] M/s ` +
          `ran_on_a_core=[${runs.map((w, i) => (tasks[i].tdur / 1e6 / w.wall_s).toFixed(2)).join(', ')}] of each run's wall time`,
      );
    } else {
      console.log(`wasm_vehicle_steps_per_s_by_thread_clock unmeasured: ${tasks.length} long tasks traced for ${RUNS} runs`);
    }
    console.log(`native_vehicle_steps_per_s=${Math.round(native.vehicle_steps_per_s)} (debug-profile binary; see README for release figures)`);
    const [nx, ny] = native.final_position_0;
    for (const [r, wasm] of runs.entries()) {
      assert.equal(wasm.vehicles, VEHICLES);
      const [wx, wy] = wasm.final_position_0;
      const gap = Math.hypot(wx - nx, wy - ny);
      assert.ok(gap < 1e-6, `run ${r + 1}: wasm vehicle 0 at (${wx}, ${wy}) m, native at (${nx}, ${ny}) m: ${gap} m apart`);
    }
  });
});

/** `clpt map`'s CSV rows (comment and header dropped), each split at the commas. */
function csvRows(text) {
  return text
    .split('\n')
    .filter((l) => l && !l.startsWith('#'))
    .slice(1)
    .map((l) => l.split(','));
}

/**
 * The map of `scenarioPath` over `extent` (m) at `cells` x `cells`, error at
 * arrival, computed natively by `clpt map` and in the page by the wasm
 * engine; checks that it ran on the kernel and that every cell matches (the
 * same cells empty, values to 1e-6 m). Returns the wasm's wall time (s), the
 * cells with a value and the largest gap (m).
 */
async function mapMatchesNative(page, scenarioPath, extent, cells) {
  const nativeCsv = execFileSync(
    CLPT_BIN,
    ['map', scenarioPath, `--extent=${extent.join(',')}`, '--cells', `${cells}x${cells}`, '--threads', '2'],
    { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] },
  );
  const scenario = fs.readFileSync(scenarioPath, 'utf8');
  const wasm = JSON.parse(
    await page.evaluate(([s, n, e]) => window.wasmBindings.clpt_bench_map(s, n, n, e), [scenario, cells, extent]),
  );
  assert.equal(wasm.error, undefined, `clpt_bench_map: ${wasm.error}`);
  assert.equal(wasm.cells, cells * cells);
  assert.ok(wasm.on_kernel, 'the map runs on the vectorised kernel');
  const [w, n] = [csvRows(wasm.csv), csvRows(nativeCsv)];
  assert.equal(w.length, cells * cells);
  assert.equal(n.length, cells * cells);
  let worst = 0;
  let valued = 0;
  for (let i = 0; i < w.length; i++) {
    assert.deepEqual([Number(w[i][0]), Number(w[i][1])], [Number(n[i][0]), Number(n[i][1])], `cell ${i}: centre`);
    assert.equal(w[i][2] === '', n[i][2] === '', `cell ${i}: wasm '${w[i][2]}', native '${n[i][2]}'`);
    if (w[i][2] !== '') {
      valued += 1;
      worst = Math.max(worst, Math.abs(Number(w[i][2]) - Number(n[i][2])));
    }
  }
  assert.ok(valued > 0, 'some cells have a value');
  assert.ok(worst < 1e-6, `a cell differs from native by ${worst} m`);
  return { wall_s: wasm.wall_s, valued, worst };
}

// The README's 128 x 128 predictability map of Simulation I (starts varied,
// |e| at the virtual glider's arrival) computed in the browser on one thread:
// prints its time (measured, not asserted) and checks every cell against the
// native `clpt map` of the same scenario file (to 1e-6 m, the same cells empty).
test('wasm predictability map matches clpt map and reports its time', { timeout: 300_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN} — run cargo test --workspace or set CLPT_BIN`);
  const scenarioPath = path.join(REPO_ROOT, 'assets', 'scenario-simulation-1.json');
  const cells = Number(process.env.CLPT_BENCH_MAP_CELLS || 128);
  await withApp(async (page) => {
    const r = await mapMatchesNative(page, scenarioPath, [-40000, 0, -5000, 25000], cells);
    console.log(`wasm_map_wall_s=${r.wall_s.toFixed(3)} cells=${cells * cells} on_kernel=true (1 thread)`);
    console.log(`wasm_map_cells_with_value=${r.valued} max_gap_to_native_m=${r.worst.toExponential(2)}`);
  });
});

// The same for a gridded model flow (Simulation I's flow plus a bump that is
// not bilinear, on a 4 km / 30 min grid, written inline in the scenario): the
// wasm kernel's gathers and bilinear weights against native ones.
test('wasm map on a gridded flow matches clpt map', { timeout: 300_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN} — run cargo test --workspace or set CLPT_BIN`);
  const base = JSON.parse(fs.readFileSync(path.join(REPO_ROOT, 'assets', 'scenario-simulation-1.json'), 'utf8'));
  const range = (a, b, step) => Array.from({ length: Math.round((b - a) / step) + 1 }, (_, i) => a + i * step);
  const [xs, ys, ts] = [range(-60000, 20000, 4000), range(-25000, 45000, 4000), range(0, base.duration_s, 1800)];
  const [u0, v0] = base.model_flow.velocity;
  const field = (sign, mean) =>
    ts.map((t) =>
      ys.map((y) => xs.map((x) => mean + sign * 0.03 * Math.sin(x / 9000 + t / 20000) * Math.cos(y / 7000))),
    );
  base.model_flow = { kind: 'gridded', x_m: xs, y_m: ys, t_s: ts, u: field(1, u0), v: field(-1, v0), outside: 'clamp' };
  const dir = fs.mkdtempSync(path.join(REPO_ROOT, 'target', 'gridded-map-'));
  const scenarioPath = path.join(dir, 'gridded.json');
  fs.writeFileSync(scenarioPath, JSON.stringify(base));
  try {
    await withApp(async (page) => {
      const r = await mapMatchesNative(page, scenarioPath, [-40000, 0, -5000, 25000], 48);
      console.log(
        `wasm_gridded_map_wall_s=${r.wall_s.toFixed(3)} cells=${48 * 48} with_value=${r.valued} max_gap_to_native_m=${r.worst.toExponential(2)} (1 thread)`,
      );
    });
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

// The app's own map, as its map section computes it: in the map worker (a
// Web Worker running the app's wasm), its values merged a frame at a time.
// Prints the main thread's time of the frames while it computes, the time of
// the merges in them, and of frames while the app plays without a map for
// comparison (eframe's measure: the app's logic, layout, tessellation and
// WebGL calls; measured, not asserted), the same frames' wall and thread
// times from Chrome's trace (a frame whose wall time is far above its thread
// time waited for a core), and checks that the worker computed the map, that
// it filled in over several frames and ends complete.
test('the app computes a map in its worker and reports the frames time', { timeout: 300_000 }, async () => {
  await withApp(async (page, browser) => {
    const playing = await traceAppFrames(browser, page, () =>
      page.evaluate(async () => {
        const b = window.wasmBindings;
        b.clpt_play(true);
        b.clpt_frame_cpu_ms(); // forget the frames before
        const p0 = performance.now();
        while (performance.now() - p0 < 2000) await new Promise((res) => requestAnimationFrame(res));
        b.clpt_play(false);
        return Array.from(b.clpt_frame_cpu_ms());
      }),
    );
    const traced = await traceAppFrames(browser, page, () => page.evaluate(async () => {
      const b = window.wasmBindings;
      const frame = () => new Promise((res) => requestAnimationFrame(res));
      const goal = JSON.parse(b.clpt_state()).goal;
      // The map section's largest map (64 cells per side) about the goal.
      const extent = [goal[0] - 35000, goal[0] + 5000, goal[1] - 10000, goal[1] + 20000];
      if (!b.clpt_start_map(64, 64, extent)) return { refused: 'extent' };
      b.clpt_frame_cpu_ms(); // forget the frames before
      const t0 = performance.now();
      const progress = [];
      const slices_ms = [];
      let map = null;
      while (performance.now() - t0 < 120_000) {
        await frame();
        const view = JSON.parse(b.clpt_view());
        if (view.map_error) return { refused: view.map_error };
        if (map && view.map && view.map.computed !== map.computed && view.map.last_slice_ms != null) {
          slices_ms.push(view.map.last_slice_ms);
        }
        map = view.map;
        if (map) progress.push(map.computed);
        if (map && map.computed === map.cells) break;
      }
      const wall_s = (performance.now() - t0) / 1000;
      const worker_error = JSON.parse(b.clpt_view()).map_worker_error;
      return { map, progress, wall_s, frames_ms: Array.from(b.clpt_frame_cpu_ms()), slices_ms, worker_error };
    }));
    const r = { ...traced.result, playing_ms: playing.result };
    assert.equal(r.refused, undefined, `map refused: ${r.refused}`);
    assert.ok(r.map, 'the app has a map');
    assert.equal(r.map.computed, r.map.cells, 'the map is complete');
    assert.equal(r.map.cells, 64 * 64);
    assert.ok(r.map.on_kernel, 'the app runs its map on the kernel');
    assert.equal(r.worker_error, null, 'the map worker reported no error');
    assert.ok(r.map.in_worker, 'the map worker computed the map');
    assert.ok(r.map.with_value > 0, 'some cells have a value');
    // Progressive: it filled in over several frames, never going back.
    const distinct = new Set(r.progress).size;
    assert.ok(distinct >= 3, `the map filled in over only ${distinct} frames`);
    assert.ok(r.progress.every((c, i) => i === 0 || c >= r.progress[i - 1]), 'progress went back');
    const stats = (list) => {
      const ms = list.slice().sort((a, b) => a - b);
      const at = (q) => ms[Math.min(ms.length - 1, Math.floor(q * ms.length))].toFixed(1);
      return `median=${at(0.5)} p95=${at(0.95)} max=${at(1)} frames=${ms.length}`;
    };
    assert.ok(r.frames_ms.length > 10, `${r.frames_ms.length} frames timed`);
    assert.ok(r.playing_ms.length > 3, `${r.playing_ms.length} frames timed while playing`);
    assert.ok(r.slices_ms.length >= 2, `${r.slices_ms.length} merges timed`);
    console.log(
      `app_frame_cpu_ms_while_mapping ${stats(r.frames_ms)} map_wall_s=${r.wall_s.toFixed(2)} ` +
        `cells=${r.map.cells} with_value=${r.map.with_value} in_worker=${r.map.in_worker}; ` +
        `the merges of its values ${stats(r.slices_ms)}; while_playing ${stats(r.playing_ms)}`,
    );
    // The same frames in Chrome's trace: wall time against the main thread's own (thread clock).
    assert.ok(traced.frames.length >= r.frames_ms.length / 2, `${traced.frames.length} frames traced`);
    console.log(
      `app_frame_trace_while_mapping ${frameTraceSummary(traced.frames)}; while_playing ${frameTraceSummary(playing.frames)}`,
    );
  });
});

/**
 * In the app on `page`: a 24 x 24 map of starts about the goal and a
 * 200-member Monte Carlo cloud, computed at once; returns the view when both
 * are done (or after 120 s).
 */
async function mapAndCloud(page) {
  return page.evaluate(async () => {
    const b = window.wasmBindings;
    const frame = () => new Promise((res) => requestAnimationFrame(res));
    const goal = JSON.parse(b.clpt_state()).goal;
    const extent = [goal[0] - 35000, goal[0] + 5000, goal[1] - 10000, goal[1] + 20000];
    if (!b.clpt_start_map(24, 24, extent)) return { refused: 'extent' };
    b.clpt_set_members(200);
    const done = (v) => v.map && v.map.computed === v.map.cells && v.ensemble && v.ensemble.done === v.ensemble.total;
    const t0 = performance.now();
    let view = JSON.parse(b.clpt_view());
    while (performance.now() - t0 < 120_000 && !done(view)) {
      await frame();
      view = JSON.parse(b.clpt_view());
    }
    return view;
  });
}

// The map worker and the frames compute the same map and cloud: the app with
// its worker, and the app whose worker cannot start (its script is missing
// here), which says so and computes both between frames.
test('the worker and the frames compute the same map and cloud', { timeout: 300_000 }, async () => {
  let inWorker;
  await withApp(async (page) => {
    inWorker = await mapAndCloud(page);
  });
  const dist = fs.mkdtempSync(path.join(REPO_ROOT, 'target', 'no-worker-'));
  let inFrames;
  try {
    fs.cpSync(DIST_DIR, dist, { recursive: true });
    fs.rmSync(path.join(dist, 'map_worker.js'));
    await withApp(
      async (page) => {
        inFrames = await mapAndCloud(page);
      },
      { dist, ignore: [/map_worker\.js/] },
    );
  } finally {
    fs.rmSync(dist, { recursive: true, force: true });
  }
  for (const [name, v] of [
    ['with the worker', inWorker],
    ['without it', inFrames],
  ]) {
    assert.equal(v.refused, undefined, name);
    assert.equal(v.map_error, null, name);
    assert.equal(v.map.computed, 24 * 24, `${name}: the map is complete`);
    assert.ok(v.map.with_value > 0, `${name}: some cells have a value`);
    assert.equal(v.ensemble.done, 200, `${name}: the cloud is complete`);
    assert.equal(v.ensemble.error, null, name);
  }
  assert.equal(inWorker.map_worker_error, null);
  assert.ok(inWorker.map.in_worker && inWorker.ensemble.in_worker, 'the worker computed both');
  assert.ok(!inFrames.map.in_worker && !inFrames.ensemble.in_worker, 'the frames computed both');
  assert.match(String(inFrames.map_worker_error), /map worker/, 'the app says why');
  // The same numbers: the sums of the values and of the members' positions, bit for bit.
  assert.equal(inWorker.map.with_value, inFrames.map.with_value);
  assert.equal(inWorker.map.values_sum_m, inFrames.map.values_sum_m);
  assert.deepEqual(inWorker.ensemble.last_sum_m, inFrames.ensemble.last_sum_m);
});
