//! Helpers the root test binaries share: the NGDAC test deployment's files
//! (`tests/model.rs`, `tests/pipeline.rs`, `tests/guides.rs`) and, for the UI
//! tests (`tests/app.rs`, `tests/guides.rs`), a harness rendered as the
//! snapshot images were and the ways a test acts as a person would (an
//! action, a file, a click, typing).
#![allow(dead_code)]

use clpt_lab::{Action, ClptApp};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// The NGDAC test deployment's six profile files (crates/clpt_glider/tests/data/ngdac), by name in order.
pub fn ngdac_files() -> Vec<(String, Vec<u8>)> {
    let dir = format!("{}/crates/clpt_glider/tests/data/ngdac", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".nc"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(format!("{dir}/{n}")).unwrap_or_else(|e| panic!("{n}: {e}"));
            (n, bytes)
        })
        .collect()
}

/// Applies an action to the harness's app the way a frame does.
pub fn act(h: &mut Harness<'static, ClptApp>, action: Action) {
    let ctx = h.ctx.clone();
    h.state_mut().apply(&ctx, [action]);
}

/// Imports a file through the action, returning the message it left (the error, if any).
pub fn import(h: &mut Harness<'static, ClptApp>, name: &str, bytes: &[u8]) -> Option<String> {
    act(
        h,
        Action::Import {
            name: name.into(),
            bytes: bytes.to_vec(),
        },
    );
    h.state().model.messages().error.clone()
}

/// The renderer the snapshot images in tests/snapshots were made with.
pub const SNAPSHOT_ADAPTER: &str = "llvmpipe";

/// The driver version of that renderer (Debian 12's Mesa).
pub const SNAPSHOT_DRIVER: &str = "Mesa 22.3.6";

/// A wgpu renderer chosen as kittest chooses one, and what it is.
pub fn renderer() -> (egui_kittest::wgpu::WgpuTestRenderer, String) {
    let state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let info = state.adapter.get_info();
    let described = format!("{} ({:?}, {})", info.name, info.backend, info.driver_info);
    (
        egui_kittest::wgpu::WgpuTestRenderer::from_render_state(state),
        described,
    )
}

/// Whether this machine renders like the one that made the snapshot images.
/// Elsewhere the images are not compared, with a message saying so — except
/// in CI (`CI` set), whose machine must render like this project's.
pub fn renderer_matches(described: &str) -> bool {
    let matches = described.contains(SNAPSHOT_ADAPTER) && described.contains(SNAPSHOT_DRIVER);
    if !matches {
        let msg = format!(
            "the snapshot images were rendered by {SNAPSHOT_ADAPTER} ({SNAPSHOT_DRIVER}); this machine renders \
             with {described}. Compare by eye and run `UPDATE_SNAPSHOTS=1 cargo test --test app` to adopt its images."
        );
        assert!(std::env::var_os("CI").is_none(), "{msg}");
        eprintln!("snapshots not compared: {msg}");
    }
    matches
}

/// A harness at `size` in `theme`, settled (a few frames so layout and fonts are final).
pub fn harness_sized(size: [f32; 2], theme: egui::Theme) -> Harness<'static, ClptApp> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_theme(theme)
        .renderer(renderer().0)
        .build_eframe(|cc| ClptApp::new(cc));
    h.run_steps(4);
    h
}

/// A fresh directory for files the app saves.
pub fn save_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("clpt-lab-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Scrolls to the button labelled `label` and clicks it.
pub fn click_button(h: &mut Harness<'static, ClptApp>, label: &str) {
    // A scroll computed in a frame whose layout then changes can fall short: scroll again until it is in view.
    let window = h.ctx.content_rect();
    for _ in 0..6 {
        let node = h.get_by_role_and_label(Role::Button, label);
        if window.contains_rect(node.rect()) {
            break;
        }
        node.scroll_to_me();
        h.run_steps(2);
    }
    h.run_steps(4);
    h.get_by_role_and_label(Role::Button, label).click();
    h.run_steps(4);
}

/// Types `text` into the text field next to the label `label` (a plain field, committed as typed).
pub fn set_text(h: &mut Harness<'static, ClptApp>, label: &str, text: &str) {
    let node = h.get_by_role_and_label(Role::TextInput, label);
    node.focus();
    h.run();
    h.key_press(egui::Key::End);
    for _ in 0..12 {
        h.key_press(egui::Key::Backspace);
    }
    h.get_by_role_and_label(Role::TextInput, label).type_text(text);
    h.run();
}

/// Replaces the text of the field labelled `label` and commits it with Enter.
pub fn set_field(h: &mut Harness<'static, ClptApp>, label: &str, text: &str) {
    h.get_by_role_and_label(Role::TextInput, label).scroll_to_me();
    h.run();
    set_text(h, label, text);
    h.key_press(egui::Key::Enter);
    h.run();
}
