//! The test hook: what the app publishes for browser tests (and anyone
//! scripting the page) — the current scenario as JSON and the screen
//! positions (CSS pixels) of the map's markers. The web binary exports these
//! as `window.wasmBindings.clpt_state()` and `clpt_screen_pos(name)`. The
//! scenario is serialised only when it changes, not every frame.

use crate::ui::map::MarkerScreen;
use std::cell::{Cell, RefCell};

/// What the app published last.
#[derive(Debug, Clone, Default)]
struct Published {
    scenario_json: String,
    revision: Option<u64>,
    markers: MarkerScreen,
    last_error: Option<String>,
}

thread_local! {
    static PUBLISHED: RefCell<Published> = RefCell::new(Published::default());
    static PLAY_REQUEST: Cell<Option<bool>> = const { Cell::new(None) };
}

/// Asks the app to start (`true`) or stop the animation on its next frame.
pub fn request_play(playing: bool) {
    PLAY_REQUEST.with(|c| c.set(Some(playing)));
}

/// The pending play request, if any (taken by the app).
pub fn take_play_request() -> Option<bool> {
    PLAY_REQUEST.with(Cell::take)
}

/// Publishes a frame: the markers and the message every frame, the scenario
/// (from `scenario_json`, called only then) when `revision` changed.
pub fn publish(
    revision: u64,
    scenario_json: impl FnOnce() -> String,
    markers: MarkerScreen,
    last_error: Option<&String>,
) {
    PUBLISHED.with(|cell| {
        let mut p = cell.borrow_mut();
        if p.revision != Some(revision) {
            p.scenario_json = scenario_json();
            p.revision = Some(revision);
        }
        p.markers = markers;
        if p.last_error.as_ref() != last_error {
            p.last_error = last_error.cloned();
        }
    });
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
        let m = cell.borrow().markers;
        match name {
            "goal" => m.goal,
            "start" => m.start,
            "transect_end" => m.transect_end,
            _ => None,
        }
    })
}
