// Links, persistence and offline use in the browser build: a link with a
// scenario fragment loads that scenario; a reload without the fragment keeps
// it (localStorage); a damaged link shows the defaults and says why; after
// the first visit the app starts with the server gone (service worker), its
// scenario read from localStorage (the address has no fragment then).

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { DIST_DIR, REPO_ROOT, collectErrors, launchBrowser, newAppPage, readState, startServer, waitForApp } from './util.mjs';

const CLPT_BIN = process.env.CLPT_BIN || path.join(REPO_ROOT, 'target', 'debug', 'clpt');

test('a link carries the scenario, which persists and works offline', { timeout: 240_000 }, async () => {
  assert.ok(fs.existsSync(CLPT_BIN), `no native clpt at ${CLPT_BIN}`);
  const scenario = JSON.parse(fs.readFileSync(path.join(REPO_ROOT, 'assets', 'scenario-simulation-1.json'), 'utf8'));
  scenario.goal = [1234.5, -678.25];
  scenario.speed = 0.31;
  const fragment = execFileSync(CLPT_BIN, ['link', '-'], { input: JSON.stringify(scenario), encoding: 'utf8' }).trim();

  let server = await startServer(DIST_DIR);
  const base = server.url;
  let browser;
  try {
    browser = await launchBrowser();
    const { context, page } = await newAppPage(browser);
    const errors = collectErrors(page);

    await page.goto(`${base}/index.html#${fragment}`, { waitUntil: 'load' });
    await waitForApp(page);
    let state = await readState(page);
    assert.deepEqual(state.goal, scenario.goal, 'the link scenario is loaded');
    assert.equal(state.speed, 0.31);
    assert.equal(state.last_error, null);
    await page.waitForTimeout(1500); // the state is saved at most once a second

    // Reload without the fragment: the scenario persists.
    await page.goto(`${base}/index.html`, { waitUntil: 'load' });
    await waitForApp(page);
    state = await readState(page);
    assert.deepEqual(state.goal, scenario.goal, 'the scenario survived the reload');

    // A damaged link: the app says so and shows the defaults.
    const damaged = await context.newPage();
    await damaged.goto(`${base}/index.html#s1.${fragment.slice(3, 20)}`, { waitUntil: 'load' });
    await waitForApp(damaged);
    const dstate = await readState(damaged);
    assert.match(dstate.last_error || '', /link/, `damaged link reported: ${JSON.stringify(dstate.last_error)}`);
    assert.notDeepEqual(dstate.goal, scenario.goal);
    await damaged.close();

    // Offline: the service worker serves the app with the server gone.
    await page.waitForFunction(() => navigator.serviceWorker && navigator.serviceWorker.controller !== null, null, {
      timeout: 20_000,
    }).catch(async () => {
      await page.reload({ waitUntil: 'load' });
      await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 20_000 });
    });
    await server.close();
    server = null;
    errors.ignore(/ERR_CONNECTION_REFUSED|Failed to load resource/);
    // Without the fragment the app writes into the address, so the scenario
    // can only come from localStorage.
    await page.goto(`${base}/index.html`, { waitUntil: 'load' });
    await waitForApp(page);
    state = await readState(page);
    assert.deepEqual(state.goal, scenario.goal, 'offline start with the saved scenario');
    assert.deepEqual(errors.list, [], errors.summary());
  } finally {
    if (browser) await browser.close();
    if (server) await server.close();
  }
});
