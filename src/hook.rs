//! The test hook: what the app publishes each frame for browser tests (and
//! anyone scripting the page) — the current scenario as JSON and the screen
//! positions (CSS pixels) of the map's markers. The web binary exports these
//! as `window.wasmBindings.clpt_state()` and `clpt_screen_pos(name)`.

use std::cell::RefCell;

/// The published state.
#[derive(Debug, Clone, Default)]
pub struct Published {
    /// The current (last good) scenario, as scenario JSON.
    pub scenario_json: String,
    /// Screen position of the goal marker, CSS px.
    pub goal_px: Option<[f32; 2]>,
    /// Screen position of the start marker, CSS px.
    pub start_px: Option<[f32; 2]>,
    /// Screen position of the transect-end marker, CSS px (transects only).
    pub transect_end_px: Option<[f32; 2]>,
    /// The message shown for the last refused input, if any.
    pub last_error: Option<String>,
}

thread_local! {
    static PUBLISHED: RefCell<Published> = RefCell::new(Published::default());
    static PLAY_REQUEST: std::cell::Cell<Option<bool>> = const { std::cell::Cell::new(None) };
}

/// Asks the app to start (`true`) or stop the animation on its next frame.
pub fn request_play(playing: bool) {
    PLAY_REQUEST.with(|c| c.set(Some(playing)));
}

/// The pending play request, if any (taken by the app).
pub fn take_play_request() -> Option<bool> {
    PLAY_REQUEST.with(|c| c.take())
}

/// Replaces the published state (called once per frame by the app).
pub fn publish(p: Published) {
    PUBLISHED.with(|cell| *cell.borrow_mut() = p);
}

/// The scenario JSON as last published, with the last error message.
pub fn state_json() -> String {
    PUBLISHED.with(|cell| {
        let p = cell.borrow();
        match serde_json::from_str::<serde_json::Value>(&p.scenario_json) {
            Ok(mut v) => {
                v["last_error"] = serde_json::json!(p.last_error);
                v.to_string()
            }
            Err(_) => "null".to_string(),
        }
    })
}

/// Screen position (CSS px) of marker `"goal"`, `"start"` or `"transect_end"`, once drawn.
pub fn screen_pos(name: &str) -> Option<[f32; 2]> {
    PUBLISHED.with(|cell| {
        let p = cell.borrow();
        match name {
            "goal" => p.goal_px,
            "start" => p.start_px,
            "transect_end" => p.transect_end_px,
            _ => None,
        }
    })
}
