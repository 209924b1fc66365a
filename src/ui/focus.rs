//! Where the keyboard focus is: a ring drawn around the focused control when
//! the focus was moved with the keyboard (as a browser's `:focus-visible`),
//! so a person who tabs through the app always sees where they are. egui
//! itself only draws a focused control in its "active" look, which for many
//! controls (sliders, checkboxes, headers) is hard to tell from the rest.

use egui::{Color32, Id, LayerId, Order, Rect, Stroke, StrokeKind};

/// The ring's colour: light and dark themes (≥ 3:1 against the panels, WCAG 1.4.11).
pub const RING: [Color32; 2] = [Color32::from_rgb(0, 84, 190), Color32::from_rgb(120, 185, 255)];
/// The ring's width, points.
pub const RING_WIDTH: f32 = 2.0;
/// How far the ring stands outside the control, points.
pub const RING_GAP: f32 = 2.0;

/// Whether the focus came from the keyboard, and where the ring was drawn.
#[derive(Debug, Default, Clone)]
pub struct FocusView {
    /// The last focus move was a key (Tab, Shift+Tab, arrows), not a pointer.
    pub keyboard: bool,
    /// The ring drawn this frame, points (None: none drawn).
    pub ring: Option<Rect>,
    /// The control focused at the end of the last frame.
    last_focused: Option<Id>,
    /// A control the keyboard just focused that its panel clips: scrolled into view next frame.
    scroll_pending: Option<Id>,
}

/// Scrolls the control the keyboard focused last frame into view, if its
/// panel hid part of it (call before the panels draw): an AccessKit
/// "scroll into view" request, which the control's scroll area carries out
/// as it draws it.
pub fn scroll_focus_into_view(ctx: &egui::Context, view: &mut FocusView) {
    if let Some(id) = view.scroll_pending.take() {
        ctx.input_mut(|i| {
            i.events
                .push(egui::Event::AccessKitActionRequest(egui::accesskit::ActionRequest {
                    action: egui::accesskit::Action::ScrollIntoView,
                    target_tree: egui::accesskit::TreeId::ROOT,
                    target_node: id.accesskit_id(),
                    data: None,
                }));
        });
        ctx.request_repaint();
    }
}

/// Draws the ring around the focused control, above everything, when the
/// focus was reached by keyboard; a pointer press hides it until the next key.
pub fn focus_ring_ui(ctx: &egui::Context, view: &mut FocusView) {
    ctx.input(|i| {
        for event in &i.events {
            match event {
                egui::Event::Key {
                    key:
                        egui::Key::Tab
                        | egui::Key::ArrowUp
                        | egui::Key::ArrowDown
                        | egui::Key::ArrowLeft
                        | egui::Key::ArrowRight,
                    pressed: true,
                    ..
                } => view.keyboard = true,
                egui::Event::PointerButton { pressed: true, .. } => view.keyboard = false,
                _ => {}
            }
        }
    });
    view.ring = None;
    let focused = ctx.memory(|m| m.focused());
    let newly = focused != view.last_focused;
    view.last_focused = focused;
    if !view.keyboard {
        return;
    }
    let Some(id) = focused else {
        return;
    };
    let Some(response) = ctx.read_response(id) else {
        return;
    };
    // The visible part of the control (a scrolled panel clips it).
    let shown = response.rect.intersect(response.interact_rect.expand(1.0));
    if newly && shown.area() + 1.0 < response.rect.area() {
        view.scroll_pending = Some(id);
    }
    if !shown.is_positive() {
        return;
    }
    let ring = shown.expand(RING_GAP + RING_WIDTH);
    let colour = crate::ui::theme::themed(RING, ctx.global_style().visuals.dark_mode);
    ctx.layer_painter(LayerId::new(Order::Foreground, Id::unique("focus_ring")))
        .rect_stroke(
            shown.expand(RING_GAP),
            3.0,
            Stroke::new(RING_WIDTH, colour),
            StrokeKind::Outside,
        );
    view.ring = Some(ring);
}
