// A pilot's workflow in the browser build: drop an ocean-model file and a
// glider deployment (the NGDAC test files) on the page together, make the file
// the model flow, and the run is the deployment's — from the first fix the
// model covers, at the speed of its dives, surfacing when the glider did. The
// files do not say where the glider was going, so nothing is compared until
// the goal is typed; then the flow error at the glider, its harmonic fit and
// *Compare predictions at the fixes* show, and every number the app shows
// equals what `clpt field --glider … --model …` (and `clpt glider
// flow-error`, `clpt harmonics fit`) print on the same files.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { REPO_ROOT, dropFiles, reach, readState, screenPos, withApp } from './util.mjs';

const CLI = path.join(REPO_ROOT, 'target', 'debug', 'clpt');
const NGDAC = path.join(REPO_ROOT, 'crates', 'clpt_glider', 'tests', 'data', 'ngdac');
const MODEL = path.join(REPO_ROOT, 'crates', 'clpt_ocean', 'tests', 'data', 'cmems-like-uovo.nc');
const GOAL = ['33.6', '-78.6'];

const view = async (page) => JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));

async function until(page, pred, what, timeoutMs = 60_000) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const v = await view(page);
    const s = await readState(page);
    if (pred(v, s)) return { v, s };
    await page.waitForTimeout(50);
  }
  throw new Error(`timed out waiting for ${what}: ${JSON.stringify(await view(page))}`);
}

function cliJson(args) {
  return JSON.parse(execFileSync(CLI, args, { encoding: 'utf8' }));
}

const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: app ${a} vs CLI ${b}`);

test('a pilot drops a model file and a deployment; the app shows what clpt field prints', { timeout: 180_000 }, async () => {
  assert.ok(fs.existsSync(CLI), `${CLI} is built by cargo test --workspace`);
  await withApp(async (page) => {
    await until(page, (v) => v.land === '1:10m', 'the coastline');
    const fetched = [];
    page.on('response', (r) => fetched.push([new URL(r.url()).pathname, r.status()]));
    const names = fs.readdirSync(NGDAC).filter((n) => n.endsWith('.nc')).sort();
    await dropFiles(page, [MODEL, ...names.map((n) => path.join(NGDAC, n))], 'application/x-netcdf');
    const { v: opened } = await until(page, (v) => v.ocean_file === 'cmems-like-uovo.nc' && v.glider?.files === 6, 'the files to open');
    // Each glider file is decoded once, though the deployment is read again as each one arrives.
    assert.equal(opened.stages.glider_decodes, 6, JSON.stringify(opened.stages));
    // The NetCDF reader module the first visit left out is fetched once for the seven files.
    assert.deepEqual(
      fetched.filter(([p]) => p.endsWith('/clpt_readers_bg.wasm')),
      [['/clpt_readers_bg.wasm', 200]],
      'the NetCDF reader module, fetched once',
    );

    // The model file becomes F_M and the run stays the deployment's.
    const button = await reach(page, 'use_model_flow');
    await page.mouse.click(button[0], button[1]);
    let { v, s } = await until(
      page,
      (v, s) => (s.model_flow?.kind === 'netcdf' && v.glider?.run) || v.last_error,
      'the model flow',
    );
    assert.equal(v.last_error, null);
    const run = v.glider.run;
    assert.equal(s.start_time, run.start_time);
    assert.deepEqual(s.start, [0, 0]);
    assert.equal(s.model_flow.start_time, run.start_time, 'the model file is timed from the start fix');
    assert.ok(Array.isArray(s.surfacing_times_s) && s.surfacing_times_s.length === run.surfacings);
    // NGDAC files do not say where the glider was going: the app asks, and compares nothing yet.
    assert.equal(run.goal_from, null);
    assert.match(v.glider.not_this_run, /do not say where it was going/);
    assert.equal(v.glider.track_bias_m_s, null);

    // The goal typed, as a pilot would.
    for (const [name, text] of [['deployment_goal_lat', GOAL[0]], ['deployment_goal_lon', GOAL[1]]]) {
      const field = await reach(page, name);
      await page.mouse.click(field[0], field[1]);
      await page.keyboard.type(text);
    }
    const set = await reach(page, 'set_deployment_goal');
    await page.mouse.click(set[0], set[1]);
    ({ v, s } = await until(page, (v) => v.glider?.run?.goal_from === 'given by you' || v.last_error, 'the goal'));
    assert.equal(v.last_error, null);
    assert.equal(v.glider.not_this_run, null);
    assert.ok(v.glider.track_bias_m_s, 'the fixes are compared');

    const fit = await reach(page, 'fit_glider_flow_error');
    await page.mouse.click(fit[0], fit[1]);
    await until(page, (v) => v.glider?.fit || v.last_error, 'the harmonic fit');
    const compare = await reach(page, 'compare_at_fixes');
    await page.mouse.click(compare[0], compare[1]);
    ({ v, s } = await until(page, (v) => v.glider?.fix_comparison || v.last_error, 'the comparison'));
    assert.equal(v.last_error, null);
    const app = v.glider;
    assert.equal(app.fix_comparison.error, undefined, JSON.stringify(app.fix_comparison));

    // The same files through the CLI.
    const hours = s.duration_s / 3600;
    const field = cliJson([
      'field', '--glider', NGDAC, '--model', MODEL, '--layer', s.model_flow.layer,
      '--start', run.start_time, '--hours', String(hours), '--goal', GOAL.join(','),
    ]);
    assert.equal(field.start_time, run.start_time);
    close(s.speed, field.speed_m_s, 1e-12, 'speed, m/s');
    assert.deepEqual(s.surfacing_times_s, field.scenario.surfacing_times_s);
    close(s.goal[0], field.goal.x_m, 1e-6, 'goal east, m');
    close(s.goal[1], field.goal.y_m, 1e-6, 'goal north, m');
    assert.deepEqual(app.fix_comparison.fix_times_s, field.fix_times_s);
    app.fix_comparison.observed_error_m.forEach((e, i) => {
      close(e[0], field.observed_error_m[i][0], 1e-6, `observed east at fix ${i}`);
      close(e[1], field.observed_error_m[i][1], 1e-6, `observed north at fix ${i}`);
    });
    for (const p of app.fix_comparison.predictions) {
      const c = field.predictions[p.name];
      if (p.error) {
        assert.equal(p.error, c.error, p.name);
      } else if (c.rms_m === null) {
        assert.equal(p.rms_m, null, p.name);
      } else {
        close(p.rms_m, c.rms_m, 1e-6, `${p.name} RMS, m`);
        assert.equal(p.fixes_used, c.fixes_used, p.name);
      }
    }
    const fe = cliJson([
      'glider', 'flow-error', NGDAC, '--model', MODEL, '--layer', s.model_flow.layer,
      '--start', run.start_time, '--format', 'json',
    ]);
    assert.equal(app.flow_error.samples, fe.samples.length);
    close(app.flow_error.mean_m_s[0], fe.mean_m_s[0], 1e-12, 'mean flow error east, m/s');
    close(app.flow_error.mean_m_s[1], fe.mean_m_s[1], 1e-12, 'mean flow error north, m/s');
    close(app.flow_error.rms_m_s, fe.rms_m_s, 1e-12, 'RMS flow error, m/s');
    const csv = execFileSync(CLI, [
      'glider', 'flow-error', NGDAC, '--model', MODEL, '--layer', s.model_flow.layer, '--start', run.start_time,
    ], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] });
    const cliFit = JSON.parse(execFileSync(CLI, ['harmonics', 'fit', '-'], { input: csv, encoding: 'utf8' }));
    assert.equal(app.fit.samples, cliFit.samples);
    close(app.fit.mean[0], cliFit.mean[0], 1e-9, 'fit mean east, m/s');
    close(app.fit.mean[1], cliFit.mean[1], 1e-9, 'fit mean north, m/s');
    assert.deepEqual(app.fit.constituents, cliFit.constituents.map((c) => c.name));
    console.log(
      `pilot_workflow start_fix=${run.start_fix + 1} start=${run.start_time} hours=${hours.toFixed(2)} ` +
        `speed_m_s=${s.speed.toFixed(4)} surfacings=${run.surfacings} fixes=${field.fix_times_s.length} ` +
        `rms_m=${app.fix_comparison.predictions.map((p) => `${p.name}:${p.rms_m === null || p.rms_m === undefined ? p.error : p.rms_m.toFixed(0)}`).join(',')}`,
    );
  });
});
