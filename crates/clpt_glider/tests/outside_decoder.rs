//! Glider files decoded by an outside decoder (what the browser build does:
//! its second wasm module decodes and joins them, the caches go with each
//! file as text, the deployment comes back as JSON) read exactly as here —
//! every file of tests/data alone, each folder's files together (a Slocum
//! deployment with its caches), and a bad file among good ones.

use clpt_glider::outside::{Decoder, set_decoder};
use clpt_glider::{DecodedFile, Deployment, GliderError, SensorCache};
use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, AtomicUsize, Ordering::SeqCst};

/// The second module's side, in this process.
#[derive(Default)]
struct InProcess {
    files: Mutex<HashMap<u32, DecodedFile>>,
    next: AtomicU32,
    merges: AtomicUsize,
}

impl Decoder for &'static InProcess {
    fn decode(&self, name: &str, bytes: &[u8], lists: &[(String, String)]) -> Result<u32, String> {
        let decoded = clpt_glider::decode_for_outside(name, bytes, lists)?;
        let handle = self.next.fetch_add(1, SeqCst);
        self.files.lock().unwrap().insert(handle, decoded);
        Ok(handle)
    }

    fn merge(&self, handles: &[u32], skipped: &[String]) -> Result<Deployment, String> {
        self.merges.fetch_add(1, SeqCst);
        let files = self.files.lock().unwrap();
        let decoded = handles.iter().map(|h| files[h].clone()).collect();
        let d = clpt_glider::merge_for_outside(decoded, skipped)?;
        // Across the module boundary as JSON.
        serde_json::from_str(&serde_json::to_string(&d).map_err(|e| e.to_string())?).map_err(|e| e.to_string())
    }

    fn close(&self, handle: u32) {
        self.files.lock().unwrap().remove(&handle);
    }
}

fn files_of(dir: &str) -> Vec<(String, Vec<u8>)> {
    let dir = format!("{}/tests/data/{dir}", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && !p.extension().is_some_and(|x| x == "md" || x == "py" || x == "json"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// Everything read: each file alone, each folder together, a bad file among good ones.
fn read_everything(caches: &SensorCache) -> Vec<String> {
    let show = |r: Result<Deployment, GliderError>| match r {
        Ok(d) => format!("{d:?}"),
        Err(e) => format!("error: {e}"),
    };
    let mut out = Vec::new();
    for dir in ["slocum", "text", "ngdac", "made"] {
        let files = files_of(dir);
        for (name, bytes) in &files {
            out.push(show(clpt_glider::read_files_with(
                [(name.as_str(), bytes.as_slice())],
                caches,
            )));
        }
        out.push(show(clpt_glider::read_files_with(
            files.iter().map(|(n, b)| (n.as_str(), b.as_slice())),
            caches,
        )));
    }
    let ngdac = files_of("ngdac");
    let with_bad = [("empty.sbd", &[][..]), (ngdac[0].0.as_str(), ngdac[0].1.as_slice())];
    out.push(show(clpt_glider::read_files_with(with_bad, caches)));
    out
}

#[test]
fn every_glider_file_reads_the_same_through_the_outside_decoder() {
    let mut caches = SensorCache::new();
    for (name, bytes) in files_of("slocum/cache") {
        caches.add(&name, &bytes).unwrap();
    }
    assert!(caches.lists().len() >= 15);
    let here = read_everything(&caches);
    let decoder: &'static InProcess = Box::leak(Box::default());
    assert!(set_decoder(Box::new(decoder)));
    let there = read_everything(&caches);

    let read = here.iter().filter(|r| !r.starts_with("error: ")).count();
    let refused = here.len() - read;
    assert!(
        read >= 30 && refused >= 3,
        "{read} read, {refused} refused of {}",
        here.len()
    );
    for (i, (a, b)) in here.iter().zip(&there).enumerate() {
        assert_eq!(a, b, "reading {i}");
    }
    // They went outside: every decoded file was joined there and forgotten when dropped.
    assert!(decoder.merges.load(SeqCst) >= read);
    assert!(decoder.next.load(SeqCst) as usize >= read);
    assert!(decoder.files.lock().unwrap().is_empty(), "every handle was closed");
}
