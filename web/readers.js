// CLPT Lab's second wasm module: the file readers (NetCDF, glider files;
// crates/clpt_readers), which the app's wasm leaves out of a first visit's
// download. The page and the map worker load it the first time such a
// file is opened (`globalThis.clptLoadReaders()`); its exports become
// `globalThis.clptReaders`, which the app's wasm calls (src/shell/readers.rs).
// The service worker caches it when it is first fetched.
//
// The file names assume Trunk.toml `filehash = false` and data-bin="clpt_readers".

import init, { open, read, close, gliderDecode, gliderMerge, gliderClose } from './clpt_readers.js';

let ready = null;

export function load() {
  ready ??= init({ module_or_path: new URL('clpt_readers_bg.wasm', import.meta.url) }).then(
    () => {
      globalThis.clptReaders = { open, read, close, gliderDecode, gliderMerge, gliderClose };
    },
    (e) => {
      ready = null;
      throw e;
    },
  );
  return ready;
}
