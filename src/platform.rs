//! What differs between the browser and the desktop: where a scenario link
//! comes from and goes to.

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
