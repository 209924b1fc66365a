//! Glider files decoded by a decoder outside this build. The browser app
//! leaves the glider readers (NGDAC NetCDF, ERDDAP CSV, Slocum `.dba` and
//! binary) out of the wasm a first visit loads: they are in its second wasm
//! module (`crates/clpt_readers`), fetched when a file is first opened
//! (docs/glider-files.md, "In the browser"). That module keeps each decoded
//! file under a handle and merges them by handle into a [`Deployment`]; this
//! crate's [`crate::decode_file`] and [`crate::merge_decoded`] hand files to
//! it once one is set. The sensor-list caches stay on the caller's side and
//! go with each decode as text.

use crate::record::Deployment;
use std::sync::OnceLock;

/// A decoder outside this build; errors are one line that names the file.
pub trait Decoder: Send + Sync {
    /// Decodes one data file with the sensor lists given (`(crc, list text)`);
    /// the handle it is kept under.
    fn decode(&self, name: &str, bytes: &[u8], lists: &[(String, String)]) -> Result<u32, String>;
    /// Joins decoded files as [`crate::merge_decoded`] does; `skipped` are the
    /// files that could not be decoded (their errors, one line each).
    fn merge(&self, handles: &[u32], skipped: &[String]) -> Result<Deployment, String>;
    /// Forgets a decoded file.
    fn close(&self, handle: u32);
}

static DECODER: OnceLock<Box<dyn Decoder>> = OnceLock::new();

/// Sets the decoder of glider files, used from then on instead of this
/// crate's own (which a build without the `reader` feature lacks); once per
/// process, false if one was set already.
pub fn set_decoder(decoder: Box<dyn Decoder>) -> bool {
    DECODER.set(decoder).is_ok()
}

/// The decoder set by [`set_decoder`], if any.
pub(crate) fn decoder() -> Option<&'static dyn Decoder> {
    DECODER.get().map(|b| b.as_ref())
}

/// A file decoded outside, forgotten there when the last copy here is dropped.
#[derive(Debug)]
pub(crate) struct Handle(pub(crate) u32);

impl Drop for Handle {
    fn drop(&mut self) {
        if let Some(d) = decoder() {
            d.close(self.0);
        }
    }
}
