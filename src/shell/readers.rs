//! NetCDF in the browser. The app's wasm leaves the NetCDF reader (NetCDF-3
//! and NetCDF-4/HDF5) out of a first visit's download; the first time a
//! NetCDF file is opened, [`ensure_loaded`] fetches the second module
//! (`crates/clpt_readers`, loaded by `web/readers.js` into
//! `globalThis.clptReaders`), and [`install`] has given `clpt_ocean` an
//! opener that hands such files to it. The file's bytes are copied into that
//! module once per open; its stored values come back hyperslab by hyperslab,
//! and `clpt_ocean` decodes them as it decodes a file it reads itself
//! (docs/netcdf.md, "NetCDF in the browser"). The same runs in the map
//! worker, which loads its own copy of the module.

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
}

/// A thrown JS value as one line.
fn message(e: &JsValue) -> String {
    e.dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| e.as_string())
        .unwrap_or_else(|| format!("{e:?}"))
}

pub use clpt_ocean::outside::is_netcdf;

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
    let answer = readers_open(bytes).map_err(|e| {
        let m = message(&e);
        if m.contains("clptReaders") {
            "the NetCDF reader is not loaded".to_string()
        } else {
            m
        }
    })?;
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

/// Gives `clpt_ocean` the opener of NetCDF files (once per wasm instance).
pub fn install() {
    clpt_ocean::outside::set_opener(Box::new(open));
}
