//! File readers in the browser. The app's wasm leaves the NetCDF reader
//! (NetCDF-3 and NetCDF-4/HDF5) and the glider readers out of a first
//! visit's download; the first time such a file is opened, [`ensure_loaded`]
//! fetches the second module (`crates/clpt_readers`, loaded by
//! `web/readers.js` into `globalThis.clptReaders`), and [`install`] has given
//! `clpt_ocean` an opener and `clpt_glider` a decoder that hand files to it.
//! A NetCDF file's bytes are copied into that module once per open; its
//! stored values come back hyperslab by hyperslab, and `clpt_ocean` decodes
//! them as it decodes a file it reads itself (docs/netcdf.md, "NetCDF in the
//! browser"). A glider file is decoded and kept there; the deployment of the
//! files kept comes back as JSON (docs/glider-files.md, "In the browser").
//! The same runs in the map worker, which loads its own copy of the module.

use clpt_ocean::outside::{OutsideDataset, variables_from_wire};
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = clptReaders, js_name = open, catch)]
    fn readers_open(bytes: &[u8]) -> Result<String, JsValue>;
    #[wasm_bindgen(js_namespace = clptReaders, js_name = read, catch)]
    fn readers_read(handle: u32, name: &str, start: Vec<f64>, count: Vec<f64>) -> Result<Vec<f64>, JsValue>;
    #[wasm_bindgen(js_namespace = clptReaders, js_name = close, catch)]
    fn readers_close(handle: u32) -> Result<(), JsValue>;
    #[wasm_bindgen(js_name = clptLoadReaders, catch)]
    fn load_readers() -> Result<js_sys::Promise, JsValue>;
    #[wasm_bindgen(js_namespace = clptReaders, js_name = gliderDecode, catch)]
    fn readers_glider_decode(name: &str, bytes: &[u8], crcs: Vec<String>, lists: Vec<String>) -> Result<u32, JsValue>;
    #[wasm_bindgen(js_namespace = clptReaders, js_name = gliderMerge, catch)]
    fn readers_glider_merge(handles: Vec<u32>, skipped: Vec<String>) -> Result<String, JsValue>;
    #[wasm_bindgen(js_namespace = clptReaders, js_name = gliderClose, catch)]
    fn readers_glider_close(handle: u32) -> Result<(), JsValue>;
}

/// A thrown JS value as one line.
fn message(e: &JsValue) -> String {
    e.dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| e.as_string())
        .unwrap_or_else(|| format!("{e:?}"))
}

/// The module's error, or that it is not loaded.
fn refusal(e: &JsValue, what: &str) -> String {
    let m = message(e);
    if m.contains("clptReaders") {
        format!("the {what} reader is not loaded")
    } else {
        m
    }
}

/// Fetches and starts the readers module (once; later calls return at once).
pub async fn ensure_loaded() -> Result<(), String> {
    let promise = load_readers().map_err(|e| format!("the NetCDF reader is not available here: {}", message(&e)))?;
    wasm_bindgen_futures::JsFuture::from(promise)
        .await
        .map(|_| ())
        .map_err(|e| {
            format!(
                "the NetCDF reader could not be loaded ({}): are you offline?",
                message(&e)
            )
        })
}

/// The stored values of one open file in the readers module.
struct Stored {
    handle: u32,
}

impl clpt_ocean::ArrayReader for Stored {
    fn read(&self, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, String> {
        let f = |v: &[u64]| v.iter().map(|&x| x as f64).collect();
        readers_read(self.handle, name, f(start), f(count)).map_err(|e| message(&e))
    }
}

impl Drop for Stored {
    fn drop(&mut self) {
        let _ = readers_close(self.handle);
    }
}

fn open(bytes: &[u8]) -> Result<OutsideDataset, String> {
    let answer = readers_open(bytes).map_err(|e| refusal(&e, "NetCDF"))?;
    let (handle, wire) = answer
        .split_once(' ')
        .and_then(|(h, w)| Some((h.parse().ok()?, w)))
        .ok_or("the NetCDF reader's answer has no handle")?;
    let stored = Stored { handle };
    let (format, variables) = variables_from_wire(wire)?;
    Ok(OutsideDataset {
        format,
        variables,
        reader: Box::new(stored),
    })
}

/// The glider decoder of the readers module.
struct Gliders;

impl clpt_glider::outside::Decoder for Gliders {
    fn decode(&self, name: &str, bytes: &[u8], lists: &[(String, String)]) -> Result<u32, String> {
        let (crcs, texts) = lists.iter().cloned().unzip();
        readers_glider_decode(name, bytes, crcs, texts).map_err(|e| refusal(&e, "glider file"))
    }

    fn merge(&self, handles: &[u32], skipped: &[String]) -> Result<clpt_glider::Deployment, String> {
        let json = readers_glider_merge(handles.to_vec(), skipped.to_vec()).map_err(|e| refusal(&e, "glider file"))?;
        serde_json::from_str(&json).map_err(|e| format!("the glider reader's answer is not readable: {e}"))
    }

    fn close(&self, handle: u32) {
        let _ = readers_glider_close(handle);
    }
}

/// Gives `clpt_ocean` the opener of NetCDF files and `clpt_glider` the
/// decoder of glider files (once per wasm instance).
pub fn install() {
    clpt_ocean::outside::set_opener(Box::new(open));
    clpt_glider::outside::set_decoder(Box::new(Gliders));
}
