// CLPT Lab's map worker (src/state/map_worker.rs): a module Web Worker that runs
// the app's own wasm and computes predictability maps off the page's main
// thread. The page's first message is its compiled wasm module ({ module });
// then it posts { json, bytes? } requests, and the worker posts JSON answers,
// one per tick of about 25 ms of work, looking at new requests between ticks
// (a newer map replaces the one being computed).
//
// The file names assume Trunk.toml `filehash = false` and data-bin="clpt_lab".

import init, { clpt_worker_receive, clpt_worker_tick } from './clpt_lab.js';

const broken = (what, e) => self.postMessage(JSON.stringify({ kind: 'broken', error: `the map worker ${what}: ${e}` }));

// A zero-delay turn of the event loop: requests that came meanwhile run first.
const next = new MessageChannel();
let working = false;
next.port1.onmessage = () => {
  let answer;
  try {
    answer = clpt_worker_tick();
  } catch (e) {
    broken('stopped', e);
    working = false;
    return;
  }
  if (answer === undefined) {
    working = false;
    return;
  }
  self.postMessage(answer);
  next.port2.postMessage(null);
};

// The wasm, instantiated from the page's module (or, without one, fetched
// beside this script); its start (the app's main) finds no window here and returns.
let ready = null;

self.onmessage = async (event) => {
  if (ready === null) {
    const module_or_path = event.data.module ?? new URL('clpt_lab_bg.wasm', import.meta.url);
    ready = init({ module_or_path }).then(
      () => true,
      (e) => {
        broken('could not load the wasm', e);
        return false;
      },
    );
  }
  if (!(await ready) || event.data.module !== undefined) return;
  try {
    const refusal = clpt_worker_receive(event.data.json, event.data.bytes);
    if (refusal !== undefined) self.postMessage(refusal);
  } catch (e) {
    broken('stopped', e);
    return;
  }
  if (!working) {
    working = true;
    next.port2.postMessage(null);
  }
};
