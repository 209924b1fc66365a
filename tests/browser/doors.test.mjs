// The browser build's doors, driven as a person would: play and pause move
// (or hold) the time cursor, a click on the error plot seeks, the file picker
// and a drop on the canvas open files, Copy link fills the clipboard, and the
// stored state is restored without a fragment — or, when it is unreadable, of
// another schema or refused, the defaults are shown with a notice; lessons
// open from their links (one fetches its sample model file).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import {
  DIST_DIR,
  REPO_ROOT,
  collectErrors,
  decodePng,
  dropFiles,
  imageStats,
  launchBrowser,
  newAppPage,
  reach,
  readState,
  screenPos,
  startServer,
  waitForApp,
} from './util.mjs';

const STATE_KEY = 'clpt-lab/state/v1';

async function readView(page) {
  return JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));
}

/** Waits until `pred(view, state)` holds (polling the hook), or fails with the last values. */
async function waitFor(page, pred, what, timeout = 10_000) {
  const end = Date.now() + timeout;
  let view;
  let state;
  while (Date.now() < end) {
    // Both in one evaluation: no frame runs between them, so they describe the same moment.
    const [v, st] = await page.evaluate(() => [window.wasmBindings.clpt_view(), window.wasmBindings.clpt_state()]);
    [view, state] = [JSON.parse(v), JSON.parse(st)];
    if (pred(view, state)) return { view, state };
    await page.waitForTimeout(100);
  }
  throw new Error(`timed out waiting for ${what}: view ${JSON.stringify(view)}`);
}

async function withApp(fn, { hash = '#dev', contextOptions = {}, init, route } = {}) {
  const server = await startServer(DIST_DIR);
  let browser;
  try {
    browser = await launchBrowser();
    const { context, page } = await newAppPage(browser, contextOptions);
    if (init) await context.addInitScript(init.script, init.arg);
    if (route) await context.route(route.url, route.handler);
    const errors = collectErrors(page);
    await page.goto(`${server.url}/index.html${hash}`, { waitUntil: 'load' });
    await waitForApp(page);
    await fn({ page, context, server, errors });
  } finally {
    if (browser) await browser.close();
    await server.close();
  }
}

/** Asks for an 8 x 8 map of starts 3 km about the start and waits until the map worker computed it with values. */
async function assertMapInWorker(page, state) {
  const [x, y] = state.start;
  const cells = 8;
  const asked = await page.evaluate(
    ([n, e]) => window.wasmBindings.clpt_start_map(n, n, e),
    [cells, [x - 3000, x + 3000, y - 3000, y + 3000]],
  );
  assert.ok(asked, 'the map was asked for');
  const { view } = await waitFor(
    page,
    (v) => (v.map && v.map.computed === cells * cells) || v.map_error || v.map_worker_error,
    'the map',
    120_000,
  );
  assert.equal(view.map_error, null);
  assert.equal(view.map_worker_error, null);
  assert.equal(view.map.in_worker, true, 'the worker computed the map');
  assert.ok(view.map.with_value > 0, `cells with a value: ${JSON.stringify(view.map)}`);
}

test('the coastline arrives as its own file and is used', { timeout: 120_000 }, async () => {
  await withApp(async ({ page, server, errors }) => {
    const { view } = await waitFor(page, (v) => v.land === '1:10m', 'the 1:10m coastline');
    assert.equal(view.notice, null);
    assert.ok(server.log.some((e) => e.url.endsWith('/coast/land-10m.bin') && e.status === 200), 'fetched beside the wasm');
    const wasm = fs.statSync(path.join(DIST_DIR, 'clpt_lab_bg.wasm')).size;
    const coast = fs.statSync(path.join(DIST_DIR, 'coast', 'land-10m.bin')).size;
    assert.ok(coast > 500_000 && wasm > 0, `the coastline (${coast} bytes) is a separate file`);
    assert.deepEqual(errors.list, [], errors.summary());
  });
});

test('play advances the time cursor, pause holds it, a click on the plot seeks', { timeout: 120_000 }, async () => {
  await withApp(async ({ page, errors }) => {
    const v0 = await readView(page);
    assert.equal(v0.playing, false);
    await page.evaluate(() => window.wasmBindings.clpt_play(true));
    const { view: v1 } = await waitFor(page, (v) => v.playing && v.time_s > v0.time_s + 1800, 'the cursor to advance');
    await page.evaluate(() => window.wasmBindings.clpt_play(false));
    const { view: v2 } = await waitFor(page, (v) => !v.playing, 'pause');
    await page.waitForTimeout(600);
    const v3 = await readView(page);
    assert.equal(v3.time_s, v2.time_s, 'paused: the cursor holds');
    assert.ok(v1.time_s > v0.time_s);

    // The Play button toggles the same state.
    const play = await screenPos(page, 'play');
    await page.mouse.click(play[0], play[1]);
    await waitFor(page, (v) => v.playing, 'Play to start the animation');
    await page.mouse.click(play[0], play[1]);
    await waitFor(page, (v) => !v.playing, 'Pause to stop it');

    // A click on the |e| plot seeks to the time under the pointer.
    const t0 = await screenPos(page, 'plot_t0');
    const t1 = await screenPos(page, 'plot_t_end');
    const duration = v0.run.duration_s;
    const secondsPerPx = duration / (t1[0] - t0[0]);
    for (const share of [0.25, 0.75]) {
      await page.mouse.click(t0[0] + share * (t1[0] - t0[0]), t0[1] - 30);
      const { view } = await waitFor(
        page,
        (v) => Math.abs(v.time_s - share * duration) <= 2 * secondsPerPx,
        `a seek to ${share} of the run`,
      );
      assert.equal(view.playing, false);
    }
    assert.deepEqual(errors.list, [], errors.summary());
  });
});

test('a picked file and a dropped file are opened', { timeout: 120_000 }, async () => {
  await withApp(async ({ page, errors }) => {
    // The coastline arriving changes the controls' layout: let it land first.
    await waitFor(page, (v) => v.land === '1:10m', 'the 1:10m coastline');
    // Scroll the controls until the Open button is on screen, as a person would.
    // A control is published even when it is scrolled out of view: scroll until it is inside the window.
    const onScreen = (pos) => pos && pos[1] > 40 && pos[1] < 680;
    for (let i = 0; i < 60 && !onScreen(await screenPos(page, 'open_file')); i++) {
      await page.mouse.move(150, 400);
      await page.mouse.wheel(0, 300);
      await page.waitForTimeout(60);
    }
    // Let the scroll settle before clicking where the button is.
    let open = await screenPos(page, 'open_file');
    for (let last = null; open && JSON.stringify(open) !== JSON.stringify(last); ) {
      last = open;
      await page.waitForTimeout(200);
      open = await screenPos(page, 'open_file');
    }
    assert.ok(onScreen(open), `the Open file… button is reachable (at ${JSON.stringify(open)})`);
    await page.waitForTimeout(600);
    const scenario = JSON.parse(fs.readFileSync(path.join(REPO_ROOT, 'assets', 'scenario-simulation-1.json'), 'utf8'));
    scenario.duration_s = 43200;
    scenario.goal = [321, -123];
    // The glider track dropped below is in lat/lon: the scenario needs an origin.
    scenario.origin = { lat_deg: 33.4, lon_deg: -78.55 }; // the presets' origin, in Long Bay
    // A click that lands while the layout moves misses: read the button again and retry.
    let chooser = null;
    for (let attempt = 0; attempt < 4 && !chooser; attempt++) {
      open = (await screenPos(page, 'open_file')) || open;
      [chooser] = await Promise.all([
        page.waitForEvent('filechooser', { timeout: 6000 }).catch(() => null),
        page.mouse.click(open[0], open[1]),
      ]);
    }
    assert.ok(chooser, 'a click on Open file… opens the file chooser');
    await chooser.setFiles({ name: 'mine.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scenario)) });
    // The view and the state are read one after the other: wait until both show the new scenario.
    const { view, state } = await waitFor(
      page,
      (v, s) => s.duration_s === 43200 && v.source === 'mine.json',
      'the picked scenario to load',
    );
    assert.deepEqual(state.goal, [321, -123]);
    assert.equal(view.source, 'mine.json');

    // A glider track dropped on the canvas is compared with the run.
    const track = fs.readFileSync(path.join(REPO_ROOT, 'assets', 'glider-track.csv'), 'utf8');
    const transfer = await page.evaluateHandle((text) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], 'glider-track.csv', { type: 'text/csv' }));
      return dt;
    }, track);
    await page.dispatchEvent('#clpt_canvas', 'drop', { dataTransfer: transfer });
    const { view: dropped } = await waitFor(page, (v) => /glider-track\.csv: \d+ fixes/.test(v.notice || ''), 'the drop');
    assert.equal(dropped.last_error, null);
    assert.deepEqual(errors.list, [], errors.summary());
  });
});

test('Copy link puts a link that carries the scenario on the clipboard', { timeout: 120_000 }, async () => {
  const contextOptions = { permissions: ['clipboard-read', 'clipboard-write'] };
  await withApp(
    async ({ page, server, errors }) => {
      const copy = await screenPos(page, 'copy_link');
      await page.mouse.click(copy[0], copy[1]);
      await waitFor(page, (v) => v.notice === 'Link copied to the clipboard.', 'the notice');
      const link = await page.evaluate(() => navigator.clipboard.readText());
      assert.ok(link.startsWith(`${server.url}/index.html#s1.`), link);
      const scenario = JSON.parse(Buffer.from(link.split('#s1.')[1], 'base64url').toString('utf8'));
      const { last_error: _, ...shown } = await readState(page);
      assert.deepEqual(scenario, shown);
      assert.deepEqual(errors.list, [], errors.summary());
    },
    { contextOptions },
  );
});

/** An init script that puts `text` in the app's localStorage key before the app starts. */
const seed = (text) => ({
  script: ([key, value]) => localStorage.setItem(key, value),
  arg: [STATE_KEY, text],
});

test('stored state is restored without a fragment, and bad state gives the defaults with a notice', { timeout: 180_000 }, async () => {
  const scenario = JSON.parse(fs.readFileSync(path.join(REPO_ROOT, 'assets', 'scenario-simulation-1.json'), 'utf8'));
  scenario.goal = [2500, 1500];
  const stored = (version, s, preset = 'simulation-1') =>
    JSON.stringify({ version, scenario: s, preset, time_s: 7200, dark_mode: false });
  // Restored: the stored scenario, time and source.
  await withApp(
    async ({ page }) => {
      const state = await readState(page);
      const view = await readView(page);
      assert.deepEqual(state.goal, [2500, 1500]);
      assert.equal(view.time_s, 7200);
      assert.equal(view.source, 'simulation-1');
      assert.equal(view.notice, null);
    },
    { init: seed(stored(1, scenario)) },
  );
  const refused = { ...scenario, start: scenario.goal };
  for (const [text, says] of [
    ['{not json', /could not be read/],
    [stored(99, scenario), /schema 99 ignored/],
    [stored(1, refused), /refused/],
  ]) {
    await withApp(
      async ({ page }) => {
        const state = await readState(page);
        const view = await readView(page);
        assert.deepEqual(state.goal, [0, 0], 'the defaults');
        assert.match(view.notice || '', says);
        assert.equal(view.last_error, null);
      },
      { init: seed(text) },
    );
  }
});

test('a lesson opens from its link', { timeout: 120_000 }, async () => {
  await withApp(
    async ({ page, errors }) => {
      const { view, state } = await waitFor(page, (v) => v.source === 'lesson/cross-track', 'the lesson');
      assert.equal(view.last_error, null);
      assert.deepEqual(state.bias, { kind: 'constant', velocity: [0, 0.05] });
      assert.equal(view.time_s, 0, 'a lesson starts at t = 0');
      assert.deepEqual(errors.list, [], errors.summary());
    },
    { hash: '#lesson/cross-track' },
  );
});

test('a sample file that cannot be fetched is named in an error, and the app keeps its scenario', { timeout: 120_000 }, async () => {
  await withApp(
    async ({ page, errors }) => {
      const { view } = await waitFor(
        page,
        (v) => v.last_error !== null,
        'the refused sample',
        30_000,
      );
      assert.match(view.last_error, /cmems-like-uovo\.nc/);
      assert.match(view.last_error, /HTTP 404/);
      assert.notEqual(view.source, 'lesson/model-file', 'the lesson waits for its file');
      assert.deepEqual(
        errors.list.filter((e) => !e.includes('samples/cmems-like-uovo.nc')),
        [],
        errors.summary(),
      );
    },
    {
      hash: '#lesson/model-file',
      route: { url: '**/samples/cmems-like-uovo.nc', handler: (r) => r.fulfill({ status: 404, body: 'gone' }) },
    },
  );
});

test('a NetCDF file whose reader module cannot be fetched is refused by name, and the app keeps its scenario', { timeout: 120_000 }, async () => {
  await withApp(
    async ({ page, errors }) => {
      const before = await readState(page);
      const { view } = await waitFor(page, (v) => v.last_error !== null, 'the refused sample', 30_000);
      assert.match(view.last_error, /^cmems-like-uovo\.nc: the NetCDF reader could not be loaded/);
      assert.match(view.last_error, /offline\?/);
      assert.notEqual(view.source, 'lesson/model-file', 'the lesson waits for its file');
      assert.deepEqual((await readState(page)).goal, before.goal);
      assert.deepEqual(
        errors.list.filter((e) => !/clpt_readers/.test(e)),
        [],
        errors.summary(),
      );
    },
    {
      hash: '#lesson/model-file',
      route: { url: '**/clpt_readers_bg.wasm', handler: (r) => r.fulfill({ status: 404, body: 'gone' }) },
    },
  );
});

test('Save PNG downloads the window as a PNG of its size', { timeout: 120_000 }, async () => {
  await withApp(async ({ page, errors }) => {
    await waitFor(page, (v) => v.land === '1:10m', 'the 1:10m coastline');
    let download = null;
    for (let attempt = 0; attempt < 4 && !download; attempt++) {
      const button = await reach(page, 'save_png');
      [download] = await Promise.all([
        page.waitForEvent('download', { timeout: 8000 }).catch(() => null),
        page.mouse.click(button[0], button[1]),
      ]);
    }
    assert.ok(download, 'a click on Save PNG downloads');
    assert.equal(download.suggestedFilename(), 'clpt-lab.png');
    const img = decodePng(fs.readFileSync(await download.path()));
    const dpr = await page.evaluate(() => window.devicePixelRatio);
    assert.deepEqual([img.width, img.height], [Math.round(1280 * dpr), Math.round(720 * dpr)]);
    const stats = imageStats(img);
    assert.ok(stats.distinctColours > 50 && stats.dominantShare < 0.95, JSON.stringify(stats));
    const { view } = await waitFor(page, (v) => /downloaded clpt-lab\.png/.test(v.notice || ''), 'the report');
    assert.equal(view.last_error, null);
    assert.deepEqual(errors.list, [], errors.summary());
  });
});

test('a NetCDF-3 glider file dropped alone fetches the NetCDF reader module and opens', { timeout: 120_000 }, async () => {
  await withApp(async ({ page, server, errors }) => {
    const file = path.join(REPO_ROOT, 'crates', 'clpt_glider', 'tests', 'data', 'ngdac', 'synthglider-20261201T060000Z.nc');
    const bytes = fs.readFileSync(file);
    assert.equal(bytes.subarray(0, 4).toString('latin1'), 'CDF\x01', 'a NetCDF-3 classic file');
    assert.ok(!server.log.some((e) => /clpt_readers/.test(e.url)), 'not fetched before a file is opened');
    const t0 = Date.now();
    await dropFiles(page, [file], 'application/x-netcdf');
    const { view } = await waitFor(page, (v) => v.glider?.files === 1 || v.last_error, 'the glider file', 30_000);
    console.log(`netcdf3_glider_first_open_ms=${Date.now() - t0} (the drop until the deployment shows, the readers module fetched)`);
    assert.equal(view.last_error, null);
    assert.ok(
      server.log.some((e) => e.url.endsWith('/clpt_readers_bg.wasm') && e.status === 200),
      'the NetCDF reader module was fetched for the NetCDF-3 file',
    );
    assert.deepEqual(errors.list, [], errors.summary());
  });
});

test('a lesson that needs a model file fetches the sample beside the wasm and opens', { timeout: 120_000 }, async () => {
  await withApp(
    async ({ page, server, errors }) => {
      const { view, state } = await waitFor(
        page,
        (v) => v.source === 'lesson/model-file',
        'the lesson with its model file',
        30_000,
      );
      assert.equal(view.last_error, null);
      assert.equal(state.model_flow.kind, 'netcdf');
      assert.equal(state.model_flow.path, 'cmems-like-uovo.nc');
      assert.ok(
        server.log.some((e) => e.url.endsWith('/samples/cmems-like-uovo.nc') && e.status === 200),
        'the sample was fetched as its own file',
      );
      // The sample is NetCDF-4: it fetched the reader module the first visit left out.
      assert.ok(
        server.log.some((e) => e.url.endsWith('/clpt_readers_bg.wasm') && e.status === 200),
        'the NetCDF-4 reader module was fetched for the sample',
      );
      assert.deepEqual(errors.list, [], errors.summary());
    },
    { hash: '#lesson/model-file' },
  );
});

// A lesson on a NetCDF-4 model file with a predictability map open: the map
// worker resolves its own copy of the file through the reader module it loads
// itself, and computes every cell there.
// The lesson's run on its NetCDF-4 sample, then the same analytic field in
// NetCDF-3 (HYCOM layout) dropped and used instead.
test('a NetCDF-3 model file becomes the model flow and a map on it computes in the map worker', { timeout: 180_000 }, async () => {
  await withApp(
    async ({ page, errors }) => {
      await waitFor(page, (v) => v.source === 'lesson/model-file', 'the lesson', 30_000);
      const file = path.join(REPO_ROOT, 'crates', 'clpt_ocean', 'tests', 'data', 'hycom-like-water-uv.nc');
      assert.equal(fs.readFileSync(file).subarray(0, 4).toString('latin1'), 'CDF\x01', 'a NetCDF-3 classic file');
      await dropFiles(page, [file], 'application/x-netcdf');
      const opened = await waitFor(page, (v) => v.ocean_file === 'hycom-like-water-uv.nc' || v.last_error, 'the file', 30_000);
      assert.equal(opened.view.last_error, null);
      const button = await reach(page, 'use_model_flow');
      await page.mouse.click(button[0], button[1]);
      // The lesson's flow is a model file already: wait for this one.
      const { view: used, state } = await waitFor(
        page,
        (v, s) => s.model_flow?.path === 'hycom-like-water-uv.nc' || v.last_error,
        'the model flow',
        30_000,
      );
      assert.equal(used.last_error, null);
      assert.equal(state.model_flow.kind, 'netcdf');
      await assertMapInWorker(page, state);
      assert.deepEqual(errors.list, [], errors.summary());
    },
    { hash: '#lesson/model-file' },
  );
});

test('a map of a lesson on a NetCDF-4 model file computes in the map worker', { timeout: 180_000 }, async () => {
  await withApp(
    async ({ page, errors }) => {
      const { state } = await waitFor(page, (v) => v.source === 'lesson/model-file', 'the lesson', 30_000);
      await assertMapInWorker(page, state);
      assert.deepEqual(errors.list, [], errors.summary());
    },
    { hash: '#lesson/model-file' },
  );
});
