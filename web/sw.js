// CLPT Lab service worker: cache-first app shell, so the app works offline
// after the first visit.
//
// Everything in the shell (index.html, JS loader, wasm) is served from ONE
// versioned cache snapshot. That matters because Trunk writes SRI `integrity`
// hashes into index.html: mixing a fresh index.html with a stale cached wasm/js
// would fail the integrity check. To ship an update, bump CACHE_VERSION (any
// byte change to this file makes the browser install the new worker, which
// fills a new cache and deletes the old ones). During development open the
// app with `#dev` (index.html then skips registering this worker) or
// force-reload.
//
// File names assume Trunk.toml `filehash = false` and `data-bin="clpt_lab"`.

const CACHE_VERSION = 'clpt-lab-v7';
const CACHE_PREFIX = 'clpt-lab-';

const APP_SHELL = [
  './',
  './index.html',
  './clpt_lab.js',
  './clpt_lab_bg.wasm',
  // The predictability map's worker (it imports clpt_lab.js).
  './map_worker.js',
  // The loader of the NetCDF reader; the reader's own wasm (clpt_readers_bg.wasm,
  // clpt_readers.js) is cached when a NetCDF file first fetches it (below).
  './readers.js',
  './manifest.json',
  './favicon.ico',
  './icons/icon-192.png',
  './icons/icon-512.png',
  './icons/icon-maskable-512.png',
  // The coastline the app fetches after it starts (docs/coast.md).
  './coast/land-10m.bin',
  // The first font the start awaits, and the full fonts the app fetches after it starts (src/shell/fonts.rs).
  './first_font/Ubuntu-Light.ttf',
  './fonts/Ubuntu-Light.ttf',
  './fonts/Hack-Regular.ttf',
  // The sample model file a lesson fetches (assets/samples/README.md).
  './samples/cmems-like-uovo.nc',
];

self.addEventListener('install', (event) => {
  event.waitUntil(
    caches
      .open(CACHE_VERSION)
      // `cache: 'reload'` bypasses the HTTP cache so the snapshot is consistent.
      .then((cache) => cache.addAll(APP_SHELL.map((url) => new Request(url, { cache: 'reload' }))))
      .then(() => self.skipWaiting()),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) =>
        Promise.all(
          keys
            .filter((key) => key.startsWith(CACHE_PREFIX) && key !== CACHE_VERSION)
            .map((key) => caches.delete(key)),
        ),
      )
      .then(() => self.clients.claim()),
  );
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET') return;
  const url = new URL(request.url);
  if (url.origin !== self.location.origin) return;

  event.respondWith(
    (async () => {
      const cache = await caches.open(CACHE_VERSION);
      // Navigations (/, /index.html, /index.html?x) all map to the cached page.
      const cached =
        request.mode === 'navigate'
          ? (await cache.match(request, { ignoreSearch: true })) || (await cache.match('./index.html'))
          : await cache.match(request);
      if (cached) return cached;

      // Not in the shell (e.g. wasm-bindgen snippets): fetch and cache at runtime.
      const response = await fetch(request);
      if (response.ok && response.type === 'basic') {
        cache.put(request, response.clone()).catch(() => {});
      }
      return response;
    })(),
  );
});
