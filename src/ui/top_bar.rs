//! The top bar: title, theme switch, play/pause, the time scrubber, the play
//! rate, *Copy link* and the presentation switch; on a narrow window, the
//! Map/Controls switch.

use super::theme;
use super::units::{S_PER_H, hours};
use crate::model::action::{Action, Actions};
use crate::model::{Model, PLAY_RATE_H_PER_S};

/// Draws the top bar. `narrow_controls` is the phone layout's Map/Controls choice.
pub fn top_bar_ui(
    ui: &mut egui::Ui,
    model: &Model,
    narrow_controls: Option<&mut bool>,
    presentation: &mut bool,
    landmarks: &mut super::Landmarks,
    actions: &mut Actions,
) {
    let clock = model.clock();
    ui.horizontal_wrapped(|ui| {
        ui.heading("CLPT Lab");
        ui.label("glider position error from ocean-model error");
        ui.separator();
        let dark = ui.visuals().dark_mode;
        let label = if dark { "Light theme" } else { "Dark theme" };
        if ui
            .button(label)
            .on_hover_text("Switch between light and dark colours")
            .clicked()
        {
            ui.ctx()
                .set_theme(if dark { egui::Theme::Light } else { egui::Theme::Dark });
        }
        let present = ui
            .selectable_label(*presentation, "Present")
            .on_hover_text("Presentation mode (key P): the controls hidden, text and markers larger for a projector");
        landmarks.mark("present", present.rect);
        if present.clicked() {
            *presentation = !*presentation;
        }
        ui.separator();
        let play = if clock.playing { "Pause" } else { "Play" };
        let play = ui.button(play);
        landmarks.mark("play", play.rect);
        if play.clicked() {
            actions.push(Action::SetPlaying(!clock.playing));
        }
        if ui.ctx().content_rect().width() < theme::NARROW_WIDTH_PX {
            ui.spacing_mut().slider_width = theme::NARROW_SLIDER_WIDTH;
        }
        let mut t_h = hours(clock.time_s);
        let max_h = hours(model.scenario().duration_s);
        let slider = egui::Slider::new(&mut t_h, 0.0..=max_h)
            .text("time (h)")
            .fixed_decimals(2);
        let slider = ui.add(slider);
        landmarks.mark("time_slider", slider.rect);
        if slider.changed() {
            actions.push(Action::SetTime(t_h * S_PER_H));
        }
        let mut rate = clock.rate_h_per_s;
        if ui
            .add(
                egui::Slider::new(&mut rate, PLAY_RATE_H_PER_S)
                    .logarithmic(true)
                    .text("h per s"),
            )
            .changed()
        {
            actions.push(Action::SetPlayRate(rate));
        }
        ui.separator();
        let copy = ui
            .button("Copy link")
            .on_hover_text("Copy a link that carries this whole scenario");
        landmarks.mark("copy_link", copy.rect);
        if copy.clicked() {
            actions.push(Action::CopyLink);
        }
    });
    if let Some(controls) = narrow_controls {
        // Phone-width windows show the controls or the map, one at a time.
        ui.horizontal(|ui| {
            ui.selectable_value(controls, false, "Map");
            ui.selectable_value(controls, true, "Controls");
        });
    }
}
