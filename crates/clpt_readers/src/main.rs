//! The browser's second wasm module, the file readers (`web/readers.js` loads
//! it when the first NetCDF or glider file is opened; docs/netcdf.md, "NetCDF
//! in the browser"; docs/glider-files.md, "In the browser"). Its exports
//! become `globalThis.clptReaders`, which the app's wasm calls
//! (`src/shell/readers.rs`). On the desktop it does nothing: the app reads
//! files itself.

#[cfg(target_arch = "wasm32")]
mod exports {
    use wasm_bindgen::prelude::*;

    /// Opens a NetCDF-3 or NetCDF-4 file (its bytes are copied into this module).
    #[wasm_bindgen]
    pub fn open(bytes: Vec<u8>) -> Result<String, JsError> {
        clpt_readers::open(bytes).map_err(|e| JsError::new(&e))
    }

    /// Reads stored values of an open file; start and count are whole numbers.
    #[wasm_bindgen]
    pub fn read(handle: u32, name: &str, start: Vec<f64>, count: Vec<f64>) -> Result<Vec<f64>, JsError> {
        let whole = |v: Vec<f64>| -> Result<Vec<u64>, JsError> {
            v.into_iter()
                .map(|x| {
                    (x >= 0.0 && x.fract() == 0.0 && x < 9.0e15)
                        .then_some(x as u64)
                        .ok_or_else(|| JsError::new(&format!("{x} is not an index")))
                })
                .collect()
        };
        clpt_readers::read(handle, name, &whole(start)?, &whole(count)?).map_err(|e| JsError::new(&e))
    }

    /// Forgets an open file.
    #[wasm_bindgen]
    pub fn close(handle: u32) {
        clpt_readers::close(handle);
    }

    /// Decodes a glider data file with the sensor lists given (their crcs and texts, in the same order).
    #[wasm_bindgen(js_name = gliderDecode)]
    pub fn glider_decode(name: &str, bytes: &[u8], crcs: Vec<String>, lists: Vec<String>) -> Result<u32, JsError> {
        let lists: Vec<(String, String)> = crcs.into_iter().zip(lists).collect();
        clpt_readers::glider_decode(name, bytes, &lists).map_err(|e| JsError::new(&e))
    }

    /// Joins decoded glider files into a deployment (JSON).
    #[wasm_bindgen(js_name = gliderMerge)]
    pub fn glider_merge(handles: Vec<u32>, skipped: Vec<String>) -> Result<String, JsError> {
        clpt_readers::glider_merge(&handles, &skipped).map_err(|e| JsError::new(&e))
    }

    /// Forgets a decoded glider file.
    #[wasm_bindgen(js_name = gliderClose)]
    pub fn glider_close(handle: u32) {
        clpt_readers::glider_close(handle);
    }
}

fn main() {}
