//! CLPT Lab entry points: a native window (`cargo run --release`) or, on
//! wasm32, the web app started by Trunk's loader (its test hook exports are
//! in `web_exports`).

#![cfg_attr(not(debug_assertions), windows_subsystem = "windows")]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    env_logger::init();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("CLPT Lab")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([360.0, 480.0]),
        ..Default::default()
    };
    eframe::run_native(
        "CLPT Lab",
        options,
        Box::new(|cc| Ok(Box::new(clpt_lab::ClptApp::with_persistence(cc)))),
    )
}

#[cfg(target_arch = "wasm32")]
mod web_exports;

#[cfg(target_arch = "wasm32")]
fn main() {
    web::start();
}

#[cfg(target_arch = "wasm32")]
mod web {
    use wasm_bindgen::JsCast as _;

    /// Shows a panic in the page instead of leaving a frozen canvas.
    fn install_panic_message() {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let doc = web_sys::window().and_then(|w| w.document());
            if let Some(el) = doc.and_then(|d| d.get_element_by_id("panic_message")) {
                el.set_text_content(Some(&format!(
                    "CLPT Lab stopped because of an internal error. Reload the page to start again.\n\n{info}"
                )));
                let _ = el.class_list().add_1("shown");
            }
            previous(info);
        }));
    }

    /// Creates the canvas's WebGL2 context without multisampling, depth or
    /// stencil buffers before eframe asks for it (a canvas hands every later
    /// `getContext("webgl2")` the context it made first). egui anti-aliases
    /// its own edges and draws no 3-D, so the browser's default 4× MSAA
    /// backbuffer only costs fill and resolve: on a software renderer
    /// (headless Chromium's SwiftShader) the first frame went from a median
    /// of ~1.9 s to ~1.45 s without it (README, first-frame figures). If
    /// WebGL2 is missing this does nothing and eframe falls back as it would.
    fn request_plain_webgl2(canvas: &web_sys::HtmlCanvasElement) {
        let attributes = web_sys::WebGlContextAttributes::new();
        attributes.set_antialias(false);
        attributes.set_depth(false);
        attributes.set_stencil(false);
        if let Err(e) = canvas.get_context_with_context_options("webgl2", &attributes) {
            log::warn!("CLPT Lab: WebGL2 context request failed: {e:?}");
        }
    }

    pub fn start() {
        install_panic_message();
        clpt_lab::shell::readers::install();
        eframe::WebLogger::init(log::LevelFilter::Warn).ok();
        wasm_bindgen_futures::spawn_local(async {
            let Some(document) = web_sys::window().and_then(|w| w.document()) else {
                return;
            };
            let Some(canvas) = document
                .get_element_by_id("clpt_canvas")
                .and_then(|c| c.dyn_into::<web_sys::HtmlCanvasElement>().ok())
            else {
                log::error!("CLPT Lab: no <canvas id=\"clpt_canvas\"> in the page");
                return;
            };
            request_plain_webgl2(&canvas);
            if let Err(e) = clpt_lab::shell::fonts::fetch_first_font().await {
                if let Some(loading) = document.get_element_by_id("loading_text") {
                    loading.set_text_content(Some(&format!(
                        "CLPT Lab could not load its font ({e}): are you offline? Reload to try again."
                    )));
                }
                log::error!("CLPT Lab could not load its font: {e}");
                return;
            }
            let result = eframe::WebRunner::new()
                .start(
                    canvas,
                    eframe::WebOptions::default(),
                    Box::new(|cc| Ok(Box::new(clpt_lab::ClptApp::with_persistence(cc)))),
                )
                .await;
            if let Some(loading) = document.get_element_by_id("loading_text") {
                match result {
                    Ok(()) => loading.remove(),
                    Err(e) => {
                        loading.set_inner_html(
                            "<p>CLPT Lab could not start (WebGL may be unavailable). See the developer console.</p>",
                        );
                        log::error!("CLPT Lab failed to start: {e:?}");
                    }
                }
            }
        });
    }
}
