// What assistive technology sees of the browser build: the page's full
// accessibility tree (Chrome DevTools protocol, Accessibility.getFullAXTree)
// holds the app's controls — egui's AccessKit tree mirrored into the page by
// src/shell/a11y.rs — each button, slider, field and checkbox named, with its
// value; and a control activated from that tree (as a screen reader does)
// acts in the app.

import assert from 'node:assert/strict';
import { test } from 'node:test';

import { readState, withApp } from './util.mjs';

const view = async (page) => JSON.parse(await page.evaluate(() => window.wasmBindings.clpt_view()));

async function until(page, pred, what, timeoutMs = 30_000) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const v = await view(page);
    if (pred(v, await readState(page))) return v;
    await page.waitForTimeout(50);
  }
  throw new Error(`timed out waiting for ${what}`);
}

/** The page's accessibility tree: its nodes with a role, name and value. */
async function axNodes(page) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Accessibility.enable');
  const { nodes } = await cdp.send('Accessibility.getFullAXTree');
  await cdp.detach();
  return nodes
    .filter((n) => !n.ignored)
    .map((n) => ({
      role: n.role?.value,
      name: n.name?.value ?? '',
      value: n.value?.value,
    }));
}

const CONTROLS = ['button', 'slider', 'spinbutton', 'textbox', 'checkbox', 'combobox', 'radio'];

test('the accessibility tree names every control with its value, and its buttons act', { timeout: 120_000 }, async () => {
  await withApp(async (page) => {
    await until(page, (v) => v.land === '1:10m', 'the coastline');
    await page.waitForTimeout(300);
    const nodes = await axNodes(page);
    const controls = nodes.filter((n) => CONTROLS.includes(n.role));
    const count = (role) => controls.filter((n) => n.role === role).length;
    console.log(
      `a11y_tree nodes=${nodes.length} controls=${controls.length} ` +
        CONTROLS.map((r) => `${r}=${count(r)}`).join(' '),
    );
    assert.ok(count('button') >= 10, `buttons: ${count('button')}`);
    assert.ok(count('textbox') + count('spinbutton') >= 5, 'fields');
    const unnamed = controls.filter((n) => !n.name.trim());
    assert.deepEqual(unnamed, [], 'every control has a name');
    for (const n of controls.filter((n) => ['slider', 'spinbutton'].includes(n.role))) {
      assert.ok(n.value !== undefined && n.value !== '', `${n.role} "${n.name}" has a value`);
    }
    // The named controls a person starts from, with the scenario's values.
    const s = await readState(page);
    const names = new Set(controls.map((n) => n.name));
    for (const name of ['Play', 'Copy link', 'Present']) assert.ok(names.has(name), `${name} is in the tree`);
    const time = controls.find((n) => n.role === 'slider' && /time \(h\)/.test(n.name));
    assert.ok(time, 'the time slider is in the tree');
    const speed = controls.find((n) => n.role === 'textbox' && n.name === 'speed');
    assert.ok(speed, `the speed field is in the tree: ${JSON.stringify(controls.slice(0, 40))}`);
    assert.equal(Number(speed.value), s.speed, 'the speed field holds the scenario speed');

    // The map reads as text: the markers, and the gliders and their error at the time cursor.
    const map = nodes.find((n) => /^Map: start \(/.test(n.name));
    assert.ok(map, 'the map is described in the tree');
    assert.match(map.name, /goal \(.+\) km; at t = .+ h the virtual glider is at \(.+\) km, the real one at \(.+\) km, \|e\| = \d+ m/);

    // A screen reader activates "Play" in the tree: the app plays.
    assert.equal((await view(page)).playing, false);
    const clicked = await page.evaluate(() => {
      const e = [...document.querySelectorAll('#clpt_a11y [role="button"]')].find(
        (b) => b.getAttribute('aria-label') === 'Play',
      );
      if (!e) return false;
      e.click();
      return true;
    });
    assert.ok(clicked, 'the mirrored Play button exists');
    await until(page, (v) => v.playing === true, 'the app to play after the tree\'s click');
  });
});
