//! What differs between the browser and the desktop: where a scenario link
//! comes from and goes to, where the state is kept, how files come in and go
//! out, the clipboard — and carrying out the model's [`Effect`]s.

use crate::model::action::{Action, Effect};

/// A platform outcome as the action that reports it.
pub fn report(outcome: Result<String, String>) -> Action {
    outcome.map_or_else(Action::Refuse, Action::Notify)
}

/// The scenario fragment the app was opened with, if any (web: the URL's
/// `#…`; desktop: a first command-line argument that is a link or a fragment).
pub fn initial_fragment() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        let hash = web_sys::window()?.location().hash().ok()?;
        let f = hash.trim_start_matches('#').to_string();
        (!f.is_empty()).then_some(f)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let arg = std::env::args().nth(1)?;
        arg.rsplit_once('#')
            .map(|(_, f)| f.to_string())
            .or_else(|| arg.starts_with("s1.").then_some(arg))
    }
}

/// Writes the fragment into the address bar (web) without adding a history entry.
pub fn set_fragment(fragment: &str) {
    #[cfg(target_arch = "wasm32")]
    if let Some(w) = web_sys::window() {
        // Keep `#dev` pages (tests, development) as they are.
        if w.location().hash().is_ok_and(|h| h == "#dev") {
            return;
        }
        if let Ok(history) = w.history() {
            let _ = history.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&format!("#{fragment}")));
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = fragment;
}

/// The link to share for a fragment: the page's address on the web, the
/// bare fragment on the desktop (paste it into the web app's address, or
/// give it to `cargo run --release -- '<fragment>'`).
pub fn share_link(fragment: &str) -> String {
    #[cfg(target_arch = "wasm32")]
    if let Some(w) = web_sys::window() {
        let loc = w.location();
        if let (Ok(origin), Ok(path)) = (loc.origin(), loc.pathname()) {
            return format!("{origin}{path}#{fragment}");
        }
    }
    format!("#{fragment}")
}

/// Where the app keeps its state between runs: this `localStorage` key on the
/// web, a file under `$XDG_DATA_HOME` (or `~/.local/share`) on the desktop.
#[cfg(target_arch = "wasm32")]
const STATE_KEY: &str = "clpt-lab/state/v1";

#[cfg(not(target_arch = "wasm32"))]
fn state_path() -> Option<std::path::PathBuf> {
    let base = std::env::var_os("XDG_DATA_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".local/share")))?;
    Some(base.join("clpt-lab").join("state-v1.json"))
}

/// The stored state, if any.
pub fn load_state() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()?.local_storage().ok()??.get_item(STATE_KEY).ok()?
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::fs::read_to_string(state_path()?).ok()
    }
}

/// Stores the state (failures are logged, not fatal: the app keeps working).
pub fn save_state(text: &str) {
    #[cfg(target_arch = "wasm32")]
    {
        let stored = web_sys::window()
            .and_then(|w| w.local_storage().ok().flatten())
            .map(|s| s.set_item(STATE_KEY, text).is_ok());
        if stored != Some(true) {
            log::warn!("CLPT Lab: could not save its state in localStorage");
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let Some(path) = state_path() else { return };
        let result = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&path, text));
        if let Err(e) = result {
            log::warn!("CLPT Lab: could not save its state to {}: {e}", path.display());
        }
    }
}

/// Files the user picked (web) or dropped, or samples fetched, waiting for
/// the app: name and bytes, or why they could not be read.
#[cfg(target_arch = "wasm32")]
mod picked {
    use std::cell::RefCell;
    thread_local! {
        pub static FILES: RefCell<Vec<super::PickedFile>> = const { RefCell::new(Vec::new()) };
    }
}

/// A file's name and its bytes, or why they could not be read.
pub type PickedFile = (String, Result<Vec<u8>, String>);

/// Reads a browser file (or why it could not be read) into the queue of
/// [`take_picked_files`], then asks for a frame (nothing else would wake the app).
/// A NetCDF or glider file waits for the file readers, fetched the first
/// time ([`super::readers`], [`crate::model::import::needs_file_readers`]).
#[cfg(target_arch = "wasm32")]
pub fn queue_file(
    name: String,
    bytes: impl std::future::Future<Output = Result<Vec<u8>, String>> + 'static,
    ctx: egui::Context,
) {
    wasm_bindgen_futures::spawn_local(async move {
        let bytes = match bytes.await {
            Ok(b) if crate::model::import::needs_file_readers(&name, &b) => {
                super::readers::ensure_loaded().await.map(|()| b)
            }
            other => other,
        };
        picked::FILES.with(|f| f.borrow_mut().push((name, bytes)));
        ctx.request_repaint();
    });
}

/// Opens the browser's file picker (web); the files arrive through
/// [`take_picked_files`]. On the desktop the app uses a path field and drag
/// and drop instead.
fn pick_file(ctx: &egui::Context) {
    #[cfg(target_arch = "wasm32")]
    {
        use wasm_bindgen::JsCast as _;
        let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
            return;
        };
        let Some(input) = doc
            .create_element("input")
            .ok()
            .and_then(|e| e.dyn_into::<web_sys::HtmlInputElement>().ok())
        else {
            return;
        };
        input.set_type("file");
        input.set_multiple(true);
        input.set_accept(concat!(
            ".json,.csv,.nc,.nc4,.dba,.sbd,.tbd,.dbd,.ebd,.mbd,.nbd,.scd,.tcd,.dcd,.ecd,.mcd,.ncd,.cac,.ccc,",
            "application/json,text/csv,application/x-netcdf"
        ));
        let (chosen, ctx) = (input.clone(), ctx.clone());
        let on_change = wasm_bindgen::closure::Closure::once_into_js(move || {
            let Some(files) = chosen.files() else { return };
            for file in (0..files.length()).filter_map(|i| files.get(i)) {
                let name = file.name();
                let read = async move {
                    let buf = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
                        .await
                        .map_err(|_| "the browser could not read the file".to_string())?;
                    Ok(js_sys::Uint8Array::new(&buf).to_vec())
                };
                queue_file(name, read, ctx.clone());
            }
        });
        input.set_onchange(Some(on_change.unchecked_ref()));
        input.click();
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = ctx;
}

/// The files picked, dropped or fetched since the last call, each with its
/// bytes or why it could not be read (web; always empty on the desktop).
pub fn take_picked_files() -> Vec<PickedFile> {
    #[cfg(target_arch = "wasm32")]
    {
        picked::FILES.with(|f| std::mem::take(&mut *f.borrow_mut()))
    }
    #[cfg(not(target_arch = "wasm32"))]
    Vec::new()
}

/// Saves `bytes` as `name`: a download on the web, a file in `dir` on the
/// desktop. Returns where it went.
pub fn save_file(dir: &std::path::Path, name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
    #[cfg(target_arch = "wasm32")]
    {
        use wasm_bindgen::JsCast as _;
        let _ = dir;
        let fail = |what: &str| format!("could not download {name}: {what}");
        let array = js_sys::Uint8Array::from(bytes);
        let parts = js_sys::Array::of1(&array);
        let opts = web_sys::BlobPropertyBag::new();
        opts.set_type(mime);
        let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts).map_err(|_| fail("blob"))?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|_| fail("object URL"))?;
        let doc = web_sys::window()
            .and_then(|w| w.document())
            .ok_or_else(|| fail("no document"))?;
        let a = doc
            .create_element("a")
            .ok()
            .and_then(|e| e.dyn_into::<web_sys::HtmlAnchorElement>().ok())
            .ok_or_else(|| fail("no anchor"))?;
        a.set_href(&url);
        a.set_download(name);
        a.click();
        let _ = web_sys::Url::revoke_object_url(&url);
        Ok(format!("downloaded {name}"))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = mime;
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("could not write {}: {e}", path.display()))?;
        Ok(format!("saved {}", path.display()))
    }
}

/// Reads a file the user named (desktop); the message names the path.
#[cfg(not(target_arch = "wasm32"))]
pub fn read_file(path: &str) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{path}: {e}"))
}

/// Reads a file the user named: the browser has no paths (it uses the picker).
#[cfg(target_arch = "wasm32")]
pub fn read_file(path: &str) -> Result<Vec<u8>, String> {
    Err(format!(
        "{path}: the browser opens files with the picker or a drop, not by path"
    ))
}

/// A screenshot delivered by the integration, waiting to be saved as PNG.
type ScreenshotSlot = std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>;

/// Encodes an image as PNG, its pixels straight (not premultiplied) sRGBA
/// as PNG stores them. The `image` crate is eframe's own (it encodes images
/// copied to the clipboard), so the browser build carries no second encoder.
pub fn encode_png(image: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
    let img =
        image::RgbaImage::from_raw(w as u32, h as u32, rgba).ok_or_else(|| "screenshot: bad image size".to_string())?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("screenshot: {e}"))?;
    Ok(png)
}

/// The coastline asset the app draws and strands vehicles on: Natural Earth
/// 1:10m land (`docs/coast.md`), a file beside the app, never inside the wasm.
pub const LAND_ASSET: &str = "coast/land-10m.bin";

/// The coastline on its way: its bytes (decoded when taken), or why they could not be read.
type LandSlot = std::sync::Arc<std::sync::Mutex<Option<Result<Vec<u8>, String>>>>;

/// What carries out effects: where the desktop saves files, the screenshot
/// and the coastline on their way.
pub struct Platform {
    /// Where the desktop writes saved files (the current directory by default;
    /// the browser downloads instead).
    pub save_dir: std::path::PathBuf,
    screenshot: ScreenshotSlot,
    land: LandSlot,
}

impl Default for Platform {
    fn default() -> Self {
        Self {
            save_dir: std::env::current_dir().unwrap_or_default(),
            screenshot: ScreenshotSlot::default(),
            land: LandSlot::default(),
        }
    }
}

/// The directory of the app's assets on the desktop: `$CLPT_ASSETS`, else
/// `assets/` in the current directory, beside the executable or two levels
/// above it (`target/release`), else the source tree's.
#[cfg(not(target_arch = "wasm32"))]
fn asset_dir() -> Option<std::path::PathBuf> {
    use std::path::PathBuf;
    let exe_dir = std::env::current_exe().ok().and_then(|e| e.parent().map(PathBuf::from));
    let candidates = [
        std::env::var_os("CLPT_ASSETS").map(PathBuf::from),
        std::env::current_dir().ok().map(|d| d.join("assets")),
        exe_dir.as_ref().map(|d| d.join("assets")),
        exe_dir.as_ref().map(|d| d.join("../../assets")),
        Some(PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets"))),
    ];
    candidates.into_iter().flatten().find(|d| d.join(LAND_ASSET).is_file())
}

/// Starts the app's map worker: a Web Worker in the browser, a thread on the desktop.
pub fn spawn_map_worker(
    wake: crate::state::map_worker::Wake,
) -> Result<Box<dyn crate::state::map_worker::MapWorker>, String> {
    #[cfg(target_arch = "wasm32")]
    return crate::state::map_worker::web::WebWorker::spawn(wake);
    #[cfg(not(target_arch = "wasm32"))]
    crate::state::map_worker::ThreadWorker::spawn(wake)
}

/// Fetches a file beside the page (web); the error names it.
#[cfg(target_arch = "wasm32")]
pub async fn fetch_bytes(path: &str) -> Result<Vec<u8>, String> {
    use wasm_bindgen::JsCast as _;
    let fetched = async {
        let window = web_sys::window().ok_or("no window")?;
        let response = wasm_bindgen_futures::JsFuture::from(window.fetch_with_str(path))
            .await
            .map_err(|_| "the request failed")?
            .dyn_into::<web_sys::Response>()
            .map_err(|_| "not a response")?;
        if !response.ok() {
            return Err(format!("HTTP {}", response.status()));
        }
        let buf = wasm_bindgen_futures::JsFuture::from(response.array_buffer().map_err(|_| "no body")?)
            .await
            .map_err(|_| "the body could not be read")?;
        Ok::<_, String>(js_sys::Uint8Array::new(&buf).to_vec())
    };
    fetched.await.map_err(|e| format!("{path}: {e}"))
}

/// Decodes the coastline asset's bytes.
fn decode_land(bytes: Vec<u8>) -> Result<crate::state::land_asset::LandAsset, String> {
    crate::state::land_asset::LandAsset::decode(bytes).map_err(|e| format!("{LAND_ASSET}: {e}"))
}

impl Platform {
    /// Starts loading the coastline: a fetch beside the page on the web (it
    /// arrives a few frames later), a file read on the desktop.
    pub fn start_land_load(&self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            let result = asset_dir()
                .ok_or_else(|| format!("{LAND_ASSET} not found (set CLPT_ASSETS to the assets directory)"))
                .and_then(|d| std::fs::read(d.join(LAND_ASSET)).map_err(|e| format!("{LAND_ASSET}: {e}")));
            if let Ok(mut slot) = self.land.lock() {
                *slot = Some(result);
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let (slot, ctx) = (self.land.clone(), ctx.clone());
            wasm_bindgen_futures::spawn_local(async move {
                let result = fetch_bytes(LAND_ASSET).await;
                if let Ok(mut s) = slot.lock() {
                    *s = Some(result);
                }
                ctx.request_repaint();
            });
        }
    }

    /// Fetches a sample model file (`assets/samples/<name>`): on the desktop
    /// it is read now and comes back as the import; on the web it is fetched
    /// beside the page and arrives with the picked files a few frames later.
    pub fn fetch_sample(&self, name: &str, ctx: &egui::Context) -> Option<Action> {
        let path = format!("samples/{name}");
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            Some(
                match asset_dir()
                    .ok_or_else(|| format!("{path} not found (set CLPT_ASSETS to the assets directory)"))
                    .and_then(|d| std::fs::read(d.join(&path)).map_err(|e| format!("{path}: {e}")))
                {
                    Ok(bytes) => Action::Import {
                        name: name.to_string(),
                        bytes,
                    },
                    Err(e) => Action::Refuse(format!("the sample file {e}")),
                },
            )
        }
        #[cfg(target_arch = "wasm32")]
        {
            use wasm_bindgen::JsCast as _;
            let fetched = async move {
                let failed = |why: &str| format!("the sample file could not be fetched from {path} ({why})");
                let window = web_sys::window().ok_or_else(|| failed("no window"))?;
                let response = wasm_bindgen_futures::JsFuture::from(window.fetch_with_str(&path))
                    .await
                    .map_err(|_| failed("the request failed: offline?"))?
                    .dyn_into::<web_sys::Response>()
                    .map_err(|_| failed("no response"))?;
                if !response.ok() {
                    return Err(failed(&format!("HTTP {}", response.status())));
                }
                let body = response.array_buffer().map_err(|_| failed("no body"))?;
                let buf = wasm_bindgen_futures::JsFuture::from(body)
                    .await
                    .map_err(|_| failed("the download broke off"))?;
                Ok(js_sys::Uint8Array::new(&buf).to_vec())
            };
            queue_file(name.to_string(), fetched, ctx.clone());
            None
        }
    }

    /// The coastline, once it has arrived (taken once), decoded now.
    pub fn take_land(&self) -> Option<Result<crate::state::land_asset::LandAsset, String>> {
        let bytes = self.land.lock().ok().and_then(|mut slot| slot.take())?;
        Some(bytes.and_then(decode_land))
    }

    /// Carries out an effect. Returns what comes back to the model, if
    /// anything: a notice or a failure to report, or the bytes of a file that was read.
    pub fn execute(&self, effect: Effect, ctx: &egui::Context) -> Option<Action> {
        match effect {
            Effect::SetFragment(f) => {
                set_fragment(&f);
                None
            }
            Effect::Save { name, mime, bytes } => Some(report(save_file(&self.save_dir, name, mime, &bytes))),
            Effect::PickFile => {
                pick_file(ctx);
                None
            }
            Effect::ReadFile(path) => Some(match read_file(&path) {
                Ok(bytes) => Action::Import { name: path, bytes },
                Err(e) => Action::Refuse(e),
            }),
            Effect::CopyLink(f) => {
                ctx.copy_text(share_link(&f));
                None
            }
            Effect::Screenshot => {
                let slot = self.screenshot.clone();
                let repaint = ctx.clone();
                ctx.request_screenshot(move |image| {
                    if let Ok(mut s) = slot.lock() {
                        *s = Some(image);
                    }
                    repaint.request_repaint();
                });
                None
            }
        }
    }

    /// Saves a screenshot that arrived since the last call as `clpt-lab.png`,
    /// returning the report.
    pub fn save_screenshot(&self) -> Option<Action> {
        let image = self.screenshot.lock().ok().and_then(|mut slot| slot.take())?;
        let saved = encode_png(&image).and_then(|png| save_file(&self.save_dir, "clpt-lab.png", "image/png", &png));
        Some(report(saved))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The PNG holds straight sRGBA, as egui's premultiplied pixels mean them.
    #[test]
    fn a_png_holds_the_pixels_unmultiplied() {
        let colors = [
            egui::Color32::from_rgba_unmultiplied(200, 100, 50, 255),
            egui::Color32::from_rgba_unmultiplied(200, 100, 50, 128),
            egui::Color32::from_rgba_unmultiplied(0, 255, 0, 64),
            egui::Color32::TRANSPARENT,
            egui::Color32::WHITE,
            egui::Color32::from_rgb(11, 26, 51),
        ];
        let image = egui::ColorImage::new([3, 2], colors.to_vec());
        let png = encode_png(&image).unwrap();
        let back = image::load_from_memory(&png).unwrap().to_rgba8();
        assert_eq!(back.dimensions(), (3, 2));
        for (i, c) in colors.iter().enumerate() {
            let p = back.get_pixel((i % 3) as u32, (i / 3) as u32).0;
            assert_eq!(p, c.to_srgba_unmultiplied(), "pixel {i}");
        }
        // A half-transparent pixel is not stored premultiplied.
        assert!(back.get_pixel(1, 0).0[0] > 190);
    }
}
