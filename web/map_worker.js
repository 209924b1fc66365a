// CLPT Lab's map worker (src/state/map_worker.rs): a module Web Worker that runs
// the app's own wasm and computes predictability maps off the page's main
// thread. The page's first message is its compiled wasm module ({ module });
// then it posts { json, bytes? } requests, and the worker posts JSON answers,
// one per tick of about 25 ms of work, looking at new requests between ticks
// (a newer map replaces the one being computed).
//
// A NetCDF model file needs the readers module (web/readers.js, the NetCDF
// reader the app's wasm leaves out): it is loaded here before such a file is
// passed on, and messages are handled one after another in their order.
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

self.clptLoadReaders = () => import('./readers.js').then((m) => m.load());

// clpt_ocean::outside::is_netcdf's check, here in JavaScript: calling the wasm's would copy the whole
// file into its memory once more just to look at a few bytes.
const HDF5 = [0x89, 0x48, 0x44, 0x46, 0x0d, 0x0a, 0x1a, 0x0a];
const isNetcdf = (b) => {
  if (!b) return false;
  if (b.length >= 4 && b[0] === 0x43 && b[1] === 0x44 && b[2] === 0x46 && [1, 2, 5].includes(b[3])) return true;
  for (let o = 0; o + 8 <= b.length; o += 512) {
    if (HDF5.every((x, i) => b[o + i] === x)) return true;
  }
  return false;
};

let queue = Promise.resolve();
self.onmessage = (event) => {
  queue = queue.then(() => handle(event));
};

async function handle(event) {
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
  if (isNetcdf(event.data.bytes)) {
    // A failure shows when the file is read (the map's error names it).
    await self.clptLoadReaders().catch(() => {});
  }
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
}
