// Shared helpers for the CLPT Lab headless-browser tests.
//
//   startServer(dir)      tiny static HTTP server on 127.0.0.1 (free port)
//   launchBrowser()       /usr/bin/chromium via playwright-core, headless
//   newAppPage(browser)   a page with the standard 1280x720 viewport
//   collectErrors(page)   records console errors, page errors, failed responses
//   waitForApp(page)      waits for the first frame + the JS test hook
//   dragMouse(page, p, d) press, move in steps, release, settle
//   reach(page, name)     scrolls the controls until a landmark is on screen
//   dropFiles(page, files) drops files (paths or { name, bytes }) on the canvas
//   traceMainThread(b, page, categories, fn)  the page's main-thread trace events while fn runs
//   traceAppFrames(b, page, fn)  the app's frames' wall and thread times while fn runs
//   decodePng(buf)        minimal PNG decoder (8-bit, non-interlaced)
//   imageStats(img)       distinct colours / dominant colour share
//
// Environment:
//   CLPT_DIST      directory to serve (default <repo>/dist)
//   CLPT_CHROMIUM  browser executable (default /usr/bin/chromium)

import fs from 'node:fs';
import fsp from 'node:fs/promises';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import zlib from 'node:zlib';

import { chromium } from 'playwright-core';

export const REPO_ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const DIST_DIR = path.resolve(process.env.CLPT_DIST || path.join(REPO_ROOT, 'dist'));
export const ARTIFACT_DIR = path.join(REPO_ROOT, 'target', 'browser');
export const CHROMIUM_PATH = process.env.CLPT_CHROMIUM || '/usr/bin/chromium';
export const VIEWPORT = { width: 1280, height: 720 };

// Flags for this machine's closed network (without the networking flags Chromium
// floods it with refused connections). playwright-core adds --headless,
// --no-sandbox (chromiumSandbox defaults to false), --enable-unsafe-swiftshader
// and a fresh temporary --user-data-dir itself; it refuses a --user-data-dir
// in `args` (use launchPersistentContext for that). Repeating a flag it already
// passes is harmless.
export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

// ------------------------------------------------------------------ server

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.htm': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json; charset=utf-8',
  '.webmanifest': 'application/manifest+json; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.jpeg': 'image/jpeg',
  '.gif': 'image/gif',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
  '.webp': 'image/webp',
  '.txt': 'text/plain; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
  '.ttf': 'font/ttf',
  '.otf': 'font/otf',
  '.woff': 'font/woff',
  '.woff2': 'font/woff2',
};

export function mimeType(file) {
  return MIME[path.extname(file).toLowerCase()] || 'application/octet-stream';
}

/**
 * Serve `dir` on 127.0.0.1 on a free port.
 * Returns { url, port, log, close() }; `log` lists every request as
 * { method, url, status } so a test can also assert "no 4xx/5xx at all",
 * which catches requests Playwright does not report (e.g. favicon fetches
 * made by the browser process).
 */
export async function startServer(dir = DIST_DIR, { gzip = false } = {}) {
  const root = path.resolve(dir);
  const log = [];
  // With `gzip`, bodies go out gzip-compressed to a client that accepts it, as a real host serves them.
  const compressed = new Map();
  const server = http.createServer(async (req, res) => {
    const entry = { method: req.method, url: req.url, status: 0 };
    log.push(entry);
    const send = (status, headers, body) => {
      entry.status = status;
      res.writeHead(status, { 'Cache-Control': 'no-cache', ...headers });
      res.end(req.method === 'HEAD' ? undefined : body);
    };
    try {
      if (req.method !== 'GET' && req.method !== 'HEAD') {
        return send(405, { 'Content-Type': 'text/plain', Allow: 'GET, HEAD' }, 'method not allowed\n');
      }
      let rel;
      try {
        rel = decodeURIComponent(new URL(req.url, 'http://localhost').pathname);
      } catch {
        return send(400, { 'Content-Type': 'text/plain' }, 'bad request\n');
      }
      let file = path.resolve(root, '.' + rel);
      if (file !== root && !file.startsWith(root + path.sep)) {
        return send(403, { 'Content-Type': 'text/plain' }, 'forbidden\n');
      }
      let stat = await fsp.stat(file).catch(() => null);
      if (stat && stat.isDirectory()) {
        file = path.join(file, 'index.html');
        stat = await fsp.stat(file).catch(() => null);
      }
      if (!stat || !stat.isFile()) {
        return send(404, { 'Content-Type': 'text/plain' }, `not found: ${rel}\n`);
      }
      const body = await fsp.readFile(file);
      if (gzip && /\bgzip\b/.test(req.headers['accept-encoding'] || '')) {
        if (!compressed.has(file)) compressed.set(file, zlib.gzipSync(body, { level: 9 }));
        const gz = compressed.get(file);
        entry.bytes = gz.length;
        return send(
          200,
          { 'Content-Type': mimeType(file), 'Content-Encoding': 'gzip', 'Content-Length': gz.length, Vary: 'Accept-Encoding' },
          gz,
        );
      }
      entry.bytes = body.length;
      send(200, { 'Content-Type': mimeType(file), 'Content-Length': body.length }, body);
    } catch (err) {
      send(500, { 'Content-Type': 'text/plain' }, `error: ${err}\n`);
    }
  });
  await new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, '127.0.0.1', resolve);
  });
  const { port } = server.address();
  return {
    port,
    url: `http://127.0.0.1:${port}`,
    log,
    failures: () => log.filter((e) => e.status >= 400),
    close: () =>
      new Promise((resolve) => {
        server.close(() => resolve());
        server.closeAllConnections?.();
      }),
  };
}

// ------------------------------------------------------------------ browser

/** Launch headless Chromium. Extra playwright launch options may be passed. */
export async function launchBrowser(options = {}) {
  if (!fs.existsSync(CHROMIUM_PATH)) {
    throw new Error(
      `Chromium not found at ${CHROMIUM_PATH} (apt-get install chromium, or set CLPT_CHROMIUM)`,
    );
  }
  const { args = [], ...rest } = options;
  return chromium.launch({
    executablePath: CHROMIUM_PATH,
    headless: true,
    args: [...CHROMIUM_ARGS, ...args],
    ...rest,
  });
}

/** The trace categories that hold the page's animation-frame callbacks. */
const FRAME_TRACE_CATEGORIES = ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'toplevel'];

/**
 * Runs `fn()` while Chrome traces `page` with `categories`; returns
 * `{ result, events }`: what `fn` returned, and the trace's complete events
 * (`ph: 'X'`, each with `ts`, `dur` and the thread clock's `tdur`, in µs) on
 * the page's main thread.
 */
export async function traceMainThread(browser, page, categories, fn) {
  await browser.startTracing(page, { categories });
  let result;
  let trace;
  try {
    result = await fn();
  } finally {
    trace = await browser.stopTracing();
  }
  const all = JSON.parse(trace.toString()).traceEvents;
  const main = all.find((e) => e.name === 'thread_name' && e.args?.name === 'CrRendererMain');
  const events = all.filter((e) => e.ph === 'X' && e.pid === main?.pid && e.tid === main?.tid);
  return { result, events };
}

/**
 * Runs `fn()` while Chrome traces `page`; returns `{ result, frames }`, where
 * `frames` lists the app's animation-frame callbacks on the page's main
 * thread (those that call into the app's wasm-bindgen glue: eframe's frames)
 * in order, each as `{ wall_ms, thread_ms }`: its wall time, and the time
 * the thread ran on a core during it (the trace's thread clock, `tdur`). A
 * frame with a wall time much above its thread time waited for a core.
 */
export async function traceAppFrames(browser, page, fn) {
  const { result, events } = await traceMainThread(browser, page, FRAME_TRACE_CATEGORIES, fn);
  const calls = events.filter(
    (e) => e.name === 'FunctionCall' && (e.args?.data?.url || '').endsWith('/clpt_lab.js'),
  );
  const frames = events
    .filter((e) => e.name === 'FireAnimationFrame')
    .filter((f) => calls.some((c) => c.ts >= f.ts && c.ts <= f.ts + f.dur))
    .sort((a, b) => a.ts - b.ts)
    .map((f) => ({ wall_ms: f.dur / 1000, thread_ms: (f.tdur ?? NaN) / 1000 }));
  return { result, frames };
}

/**
 * One line on `frames` (from `traceAppFrames`): the largest wall and thread
 * times (with the largest thread time's frame number, from 1), and for each
 * frame above `limit_ms` of wall or thread time its number and wall / thread ms.
 */
export function frameTraceSummary(frames, limit_ms = 16) {
  const max = (key) => Math.max(...frames.map((f) => f[key])).toFixed(1);
  const numbered = frames.map((f, i) => ({ ...f, n: i + 1 }));
  const largest = [...numbered].sort((a, b) => b.thread_ms - a.thread_ms)[0];
  const long = numbered
    .filter((f) => f.wall_ms > limit_ms || f.thread_ms > limit_ms)
    .sort((a, b) => b.thread_ms - a.thread_ms)
    .map((f) => `#${f.n}:${f.wall_ms.toFixed(1)}/${f.thread_ms.toFixed(1)}`);
  return (
    `frames=${frames.length} largest_wall_ms=${max('wall_ms')} largest_thread_ms=${max('thread_ms')} ` +
    `(frame #${largest?.n}) above_${limit_ms}_ms_wall_or_thread=[${long.join(', ')}]`
  );
}

/** A fresh context + page with the standard viewport (1280x720, DPR 1). */
export async function newAppPage(browser, contextOptions = {}) {
  const context = await browser.newContext({
    viewport: VIEWPORT,
    deviceScaleFactor: 1,
    ...contextOptions,
  });
  const page = await context.newPage();
  return { context, page };
}

/**
 * Record everything that should fail a test: console messages of type
 * "error", uncaught page errors, responses with status >= 400, failed
 * requests (other than aborted ones) and renderer crashes.
 * Returns { list, ignore(regex), summary() }; `list` holds strings.
 */
export function collectErrors(page, { ignore = [] } = {}) {
  const list = [];
  const ignored = [...ignore];
  const push = (msg) => {
    if (!ignored.some((re) => re.test(msg))) list.push(msg);
  };
  page.on('console', (msg) => {
    if (msg.type() === 'error') {
      const loc = msg.location();
      const where = loc && loc.url ? ` (${loc.url}:${loc.lineNumber})` : '';
      push(`console.error: ${msg.text()}${where}`);
    }
  });
  page.on('pageerror', (err) => push(`pageerror: ${err && err.stack ? err.stack : err}`));
  page.on('response', (res) => {
    if (res.status() >= 400) push(`HTTP ${res.status()} ${res.request().method()} ${res.url()}`);
  });
  page.on('requestfailed', (req) => {
    const failure = req.failure();
    const text = failure ? failure.errorText : 'unknown';
    if (text.includes('ERR_ABORTED')) return; // navigation/preload cancellations
    push(`request failed: ${req.method()} ${req.url()} (${text})`);
  });
  page.on('crash', () => push('renderer crashed'));
  return {
    list,
    ignore: (re) => ignored.push(re),
    summary: () => (list.length ? list.map((e) => `  - ${e}`).join('\n') : '  (none)'),
  };
}

/**
 * Wait until the app has drawn its first frame and the JS test hook works:
 * `#loading_text` is gone AND window.wasmBindings.clpt_screen_pos('goal')
 * returns two finite numbers. Fails early with the text of #panic_message
 * if the app panicked. Returns { firstFrameMs, readyMs, goal }, in ms from
 * navigation start (performance.now()): firstFrameMs when the app's first
 * frame was on screen (the start of the animation frame after the one it
 * first drew in, so that frame's drawing and compositing are done),
 * readyMs when this poll found the hook answering (later: the page may draw
 * more frames before a poll gets its turn).
 */
export async function waitForApp(page, { timeout = 30_000, probe = 'goal' } = {}) {
  let handle;
  try {
    handle = await page.waitForFunction(
      (probeName) => {
        const panic = document.getElementById('panic_message');
        if (panic && panic.classList.contains('shown')) {
          return { panic: panic.textContent || '(empty panic message)' };
        }
        const loading = document.getElementById('loading_text');
        if (loading && loading.isConnected && getComputedStyle(loading).display !== 'none') {
          return false;
        }
        const b = window.wasmBindings;
        if (!b || typeof b.clpt_screen_pos !== 'function') return false;
        let pos;
        try {
          pos = b.clpt_screen_pos(probeName);
        } catch {
          return false;
        }
        if (pos == null || !(Array.isArray(pos) || ArrayBuffer.isView(pos))) return false;
        const arr = Array.from(pos, Number);
        if (arr.length !== 2 || !arr.every(Number.isFinite)) return false;
        // When the first frame was on screen (the app notes the animation frame after the one it
        // first drew in). A build without that export fails here rather than report a later time.
        if (typeof b.clpt_first_frame_ms !== 'function') return { missing: 'clpt_first_frame_ms' };
        const shown = b.clpt_first_frame_ms();
        if (shown == null) return false;
        return { firstFrameMs: shown, readyMs: performance.now(), pos: arr };
      },
      probe,
      { timeout, polling: 50 },
    );
  } catch (err) {
    const state = await page
      .evaluate(() => ({
        loadingText: !!document.getElementById('loading_text'),
        hasBindings: !!window.wasmBindings,
        panic: document.getElementById('panic_message')?.textContent || '',
      }))
      .catch((e) => ({ evaluateFailed: String(e) }));
    throw new Error(
      `app did not become ready within ${timeout} ms: ${err.message}\npage state: ${JSON.stringify(state)}`,
    );
  }
  const value = await handle.jsonValue();
  await handle.dispose();
  if (value.panic) throw new Error(`app panicked:\n${value.panic}`);
  if (value.missing) throw new Error(`the build has no window.wasmBindings.${value.missing}() (src/web_exports.rs)`);
  return {
    firstFrameMs: Math.round(value.firstFrameMs),
    readyMs: Math.round(value.readyMs),
    [probe]: value.pos,
    pos: value.pos,
  };
}

/** JSON.parse(window.wasmBindings.clpt_state()) */
/** Press at (x, y), move by (dx, dy) in `steps` pointer moves, release, and let the app settle. */
export async function dragMouse(page, [x, y], [dx, dy], steps = 6) {
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(x + (dx * i) / steps, y + (dy * i) / steps);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
  await page.waitForTimeout(300);
}

export async function readState(page) {
  const text = await page.evaluate(() => window.wasmBindings.clpt_state());
  return JSON.parse(text);
}

/** Screen position (CSS px) of a named app element, via the JS hook. */
export async function screenPos(page, name) {
  const pos = await page.evaluate(
    (n) => {
      const p = window.wasmBindings.clpt_screen_pos(n);
      return p == null ? null : Array.from(p, Number);
    },
    name,
  );
  return pos;
}

/** Drops files on the canvas together, as a person would: `files` are paths, or `{ name, bytes }`. */
export async function dropFiles(page, files, type = 'application/octet-stream') {
  const list = files.map((f) =>
    typeof f === 'string'
      ? { name: path.basename(f), b64: fs.readFileSync(f).toString('base64') }
      : { name: f.name, b64: Buffer.from(f.bytes).toString('base64') },
  );
  const transfer = await page.evaluateHandle(
    ([items, mime]) => {
      const dt = new DataTransfer();
      for (const { name, b64 } of items) {
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        dt.items.add(new File([bytes], name, { type: mime }));
      }
      return dt;
    },
    [list, type],
  );
  await page.dispatchEvent('#clpt_canvas', 'drop', { dataTransfer: transfer });
}

/** Scrolls the controls until the landmark `name` is on screen and still; returns its position. */
export async function reach(page, name) {
  const onScreen = (pos) => pos && pos[1] > 40 && pos[1] < 680;
  for (let i = 0; i < 80 && !onScreen(await screenPos(page, name)); i++) {
    await page.mouse.move(150, 400);
    const pos = await screenPos(page, name);
    await page.mouse.wheel(0, pos && pos[1] < 40 ? -300 : 300);
    await page.waitForTimeout(60);
  }
  let pos = await screenPos(page, name);
  for (let last = null; pos && JSON.stringify(pos) !== JSON.stringify(last); ) {
    last = pos;
    await page.waitForTimeout(300);
    pos = await screenPos(page, name);
  }
  if (!onScreen(pos)) throw new Error(`${name} is not reachable (at ${JSON.stringify(pos)})`);
  return pos;
}

export async function ensureArtifactDir() {
  await fsp.mkdir(ARTIFACT_DIR, { recursive: true });
  return ARTIFACT_DIR;
}

// ------------------------------------------------------------------ PNG

const PNG_SIGNATURE = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
const CHANNELS = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 };

/**
 * Decode an 8-bit, non-interlaced PNG (greyscale, grey+alpha, RGB, RGBA or
 * palette) into { width, height, data } with `data` RGBA8 (Uint8Array).
 * Handles filter types 0-4 (None, Sub, Up, Average, Paeth).
 */
export function decodePng(buf) {
  buf = Buffer.isBuffer(buf) ? buf : Buffer.from(buf);
  if (buf.length < 8 || !buf.subarray(0, 8).equals(PNG_SIGNATURE)) throw new Error('not a PNG');
  let pos = 8;
  let ihdr = null;
  let palette = null;
  let trns = null;
  const idat = [];
  while (pos + 8 <= buf.length) {
    const len = buf.readUInt32BE(pos);
    const type = buf.toString('latin1', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (data.length !== len) throw new Error(`truncated PNG chunk ${type}`);
    pos += 12 + len;
    if (type === 'IHDR') {
      ihdr = {
        width: data.readUInt32BE(0),
        height: data.readUInt32BE(4),
        bitDepth: data[8],
        colorType: data[9],
        interlace: data[12],
      };
    } else if (type === 'PLTE') palette = data;
    else if (type === 'tRNS') trns = data;
    else if (type === 'IDAT') idat.push(data);
    else if (type === 'IEND') break;
  }
  if (!ihdr) throw new Error('PNG without IHDR');
  const { width, height, bitDepth, colorType, interlace } = ihdr;
  if (bitDepth !== 8) throw new Error(`unsupported PNG bit depth ${bitDepth}`);
  if (interlace !== 0) throw new Error('interlaced PNG not supported');
  const ch = CHANNELS[colorType];
  if (!ch) throw new Error(`unsupported PNG colour type ${colorType}`);
  if (colorType === 3 && !palette) throw new Error('palette PNG without PLTE');

  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * ch;
  if (raw.length < height * (stride + 1)) throw new Error('PNG image data too short');
  const pix = new Uint8Array(height * stride);
  const bpp = ch; // bytes per pixel (8-bit samples)
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = y * (stride + 1) + 1;
    const dst = y * stride;
    const prev = dst - stride;
    for (let x = 0; x < stride; x++) {
      const cur = raw[src + x];
      const a = x >= bpp ? pix[dst + x - bpp] : 0;
      const b = y > 0 ? pix[prev + x] : 0;
      const c = x >= bpp && y > 0 ? pix[prev + x - bpp] : 0;
      let v;
      switch (filter) {
        case 0: v = cur; break;
        case 1: v = cur + a; break;
        case 2: v = cur + b; break;
        case 3: v = cur + ((a + b) >> 1); break;
        case 4: {
          const p = a + b - c;
          const pa = Math.abs(p - a);
          const pb = Math.abs(p - b);
          const pc = Math.abs(p - c);
          v = cur + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
          break;
        }
        default:
          throw new Error(`bad PNG filter type ${filter} in row ${y}`);
      }
      pix[dst + x] = v & 0xff;
    }
  }

  const out = new Uint8Array(width * height * 4);
  for (let i = 0, n = width * height; i < n; i++) {
    const o = i * 4;
    const s = i * ch;
    switch (colorType) {
      case 0:
        out[o] = out[o + 1] = out[o + 2] = pix[s];
        out[o + 3] = 255;
        break;
      case 4:
        out[o] = out[o + 1] = out[o + 2] = pix[s];
        out[o + 3] = pix[s + 1];
        break;
      case 2:
        out[o] = pix[s]; out[o + 1] = pix[s + 1]; out[o + 2] = pix[s + 2];
        out[o + 3] = 255;
        break;
      case 6:
        out[o] = pix[s]; out[o + 1] = pix[s + 1]; out[o + 2] = pix[s + 2]; out[o + 3] = pix[s + 3];
        break;
      case 3: {
        const idx = pix[s];
        out[o] = palette[idx * 3]; out[o + 1] = palette[idx * 3 + 1]; out[o + 2] = palette[idx * 3 + 2];
        out[o + 3] = trns && idx < trns.length ? trns[idx] : 255;
        break;
      }
    }
  }
  return { width, height, data: out };
}

/** Colour statistics of a decoded image: distinct RGBA colours and the share of the most common one. */
export function imageStats(img) {
  const counts = new Map();
  const { data } = img;
  const n = img.width * img.height;
  for (let i = 0; i < n; i++) {
    const o = i * 4;
    const key = ((data[o] << 24) | (data[o + 1] << 16) | (data[o + 2] << 8) | data[o + 3]) >>> 0;
    counts.set(key, (counts.get(key) || 0) + 1);
  }
  let topKey = 0;
  let topCount = 0;
  for (const [k, c] of counts) {
    if (c > topCount) {
      topCount = c;
      topKey = k;
    }
  }
  const hex = topKey.toString(16).padStart(8, '0');
  return {
    pixels: n,
    distinctColours: counts.size,
    dominantColour: `#${hex}`,
    dominantShare: n ? topCount / n : 0,
  };
}

/**
 * A DataTransfer holding the file at `file` as the page fetched it from the
 * test server (a 100 MB file does not pass through the DevTools protocol as
 * base64): dispatch it as a `drop` on `#clpt_canvas` to drop it as a person would.
 */
export async function servedFileTransfer(page, file) {
  const name = path.basename(file);
  const served = path.join(DIST_DIR, 'served-files');
  fs.mkdirSync(served, { recursive: true });
  fs.copyFileSync(file, path.join(served, name));
  try {
    return await page.evaluateHandle(async ([url, n]) => {
      const raw = new Uint8Array(await (await fetch(url)).arrayBuffer());
      const dt = new DataTransfer();
      dt.items.add(new File([raw], n, { type: 'application/x-netcdf' }));
      return dt;
    }, [`served-files/${name}`, name]);
  } finally {
    fs.rmSync(served, { recursive: true, force: true });
  }
}

/**
 * Scrolls the controls until the "Use as the model flow" button is on screen
 * and holds still, and returns its position (null if it never shows).
 */
export async function useModelFlowButton(page) {
  const onScreen = (pos) => pos && pos[1] > 40 && pos[1] < 680;
  for (let i = 0; i < 80 && !onScreen(await screenPos(page, 'use_model_flow')); i++) {
    await page.mouse.move(150, 400);
    await page.mouse.wheel(0, 300);
    await page.waitForTimeout(60);
  }
  // Let the scroll settle: the button's place must hold still before the click.
  let button = await screenPos(page, 'use_model_flow');
  for (let last = null; button && JSON.stringify(button) !== JSON.stringify(last); ) {
    last = button;
    await page.waitForTimeout(300);
    button = await screenPos(page, 'use_model_flow');
  }
  return button;
}

/**
 * Serves the build (or `dist`), opens the app in headless Chromium, runs
 * `body(page)`, then checks the page raised no errors (but those `ignore` matches).
 */
export async function withApp(body, { dist = DIST_DIR, ignore = [] } = {}) {
  const server = await startServer(dist);
  let browser;
  try {
    browser = await launchBrowser();
    const { page } = await newAppPage(browser);
    const errors = collectErrors(page, { ignore });
    await page.goto(`${server.url}/index.html#dev`, { waitUntil: 'load' });
    await waitForApp(page);
    await body(page, browser);
    if (errors.list.length) throw new Error(errors.summary());
  } finally {
    if (browser) await browser.close();
    await server.close();
  }
}
