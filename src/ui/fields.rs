//! Numeric input fields that refuse bad values with a message naming the
//! field and its allowed range, instead of clamping silently. The text
//! buffers are view state: they live here, not in the model.

use super::units::fmt_value;
use clpt_engine::base::validate::Range;
use std::collections::{HashMap, HashSet};

/// Text buffers of the fields being edited, by field id.
#[derive(Default)]
pub struct FieldBuffers {
    editing: HashMap<String, String>,
    /// Fields that had keyboard focus last frame: losing it commits them.
    focused: HashSet<String>,
}

/// What a field produced this frame.
pub enum FieldOutcome {
    /// Nothing committed.
    Idle,
    /// A valid value was committed.
    Value(f64),
    /// The typed text was refused; the message names the field and the range.
    Refused(String),
}

/// Parses `text` as a finite number in `range`; `label` goes into the message.
pub fn parse_in_range(text: &str, label: &str, range: &Range) -> Result<f64, String> {
    let t = text.trim();
    let v: f64 = t
        .parse()
        .map_err(|_| format!("{label}: {t:?} is not a number; enter a value in {}", range.describe()))?;
    if !range.contains(v) {
        return Err(format!("{label}: {t} is out of range; allowed {}", range.describe()));
    }
    Ok(v)
}

impl FieldBuffers {
    /// Forgets every buffer (after the scenario changed from elsewhere).
    pub fn clear(&mut self) {
        self.editing.clear();
        self.focused.clear();
    }

    /// A labelled numeric field showing `value` in `range`'s unit. The value is
    /// committed on Enter or when the field loses focus.
    pub fn number_ui(&mut self, ui: &mut egui::Ui, id: &str, label: &str, value: f64, range: &Range) -> FieldOutcome {
        let mut outcome = FieldOutcome::Idle;
        ui.horizontal(|ui| {
            let name = ui.label(label);
            let buf = self.editing.entry(id.to_string()).or_insert_with(|| fmt_value(value));
            let resp = ui
                .add(
                    egui::TextEdit::singleline(buf)
                        .desired_width(super::theme::FIELD_WIDTH)
                        .id_salt(id),
                )
                .labelled_by(name.id);
            ui.label(range.unit);
            let resp = resp.on_hover_text(format!("{label}: allowed {}", range.describe()));
            if resp.has_focus() {
                self.focused.insert(id.to_string());
            } else if self.focused.remove(id) {
                // Focus left the field (Enter, Tab or a click elsewhere): commit.
                outcome = match parse_in_range(buf, label, range) {
                    Ok(v) => FieldOutcome::Value(v),
                    Err(e) => FieldOutcome::Refused(e),
                };
                self.editing.remove(id);
            } else {
                *buf = fmt_value(value);
            }
        });
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_refuses_with_field_and_range() {
        let speed = Range::closed(0.01, 2.0, "m/s");
        assert_eq!(parse_in_range(" 0.3 ", "speed", &speed), Ok(0.3));
        let e = parse_in_range("abc", "speed", &speed).unwrap_err();
        assert!(e.contains("speed") && e.contains("[0.01, 2] m/s"), "{e}");
        let e = parse_in_range("5", "speed", &speed).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let unit = Range::closed(-1.0, 1e9, "m");
        assert!(parse_in_range("NaN", "x", &unit).is_err());
        assert!(parse_in_range("inf", "x", &unit).is_err());
        let open = Range::open_min(0.0, 1.0, "m");
        assert!(parse_in_range("0", "x", &open).is_err());
    }
}
