//! Numeric input fields that refuse bad values with a message naming the
//! field and its allowed range, instead of clamping silently.

use std::collections::HashMap;

/// Text buffers of the fields being edited, by field id.
#[derive(Default)]
pub struct FieldBuffers {
    editing: HashMap<String, String>,
    /// Fields that had keyboard focus last frame: losing it commits them.
    focused: std::collections::HashSet<String>,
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

/// Shortest readable text for a value (no trailing zeros).
pub fn fmt_value(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e7).contains(&a) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:e}")
    }
}

/// Parses `text` as a finite number in `[min, max]`; `label` and `unit` go into the message.
pub fn parse_in_range(text: &str, label: &str, unit: &str, min: f64, max: f64) -> Result<f64, String> {
    let v: f64 = text.trim().parse().map_err(|_| {
        format!(
            "{label}: {:?} is not a number; enter a value in [{}, {}] {unit}",
            text.trim(),
            fmt_value(min),
            fmt_value(max)
        )
    })?;
    if !v.is_finite() || v < min || v > max {
        return Err(format!(
            "{label}: {} is out of range; allowed [{}, {}] {unit}",
            text.trim(),
            fmt_value(min),
            fmt_value(max)
        ));
    }
    Ok(v)
}

impl FieldBuffers {
    /// Forgets every buffer (after the scenario changed from elsewhere).
    pub fn clear(&mut self) {
        self.editing.clear();
        self.focused.clear();
    }

    /// A labelled numeric field. The value is committed on Enter or when the
    /// field loses focus.
    #[allow(clippy::too_many_arguments)]
    pub fn number_ui(
        &mut self,
        ui: &mut egui::Ui,
        id: &str,
        label: &str,
        unit: &str,
        value: f64,
        min: f64,
        max: f64,
    ) -> FieldOutcome {
        let mut outcome = FieldOutcome::Idle;
        ui.horizontal(|ui| {
            let name = ui.label(label);
            let buf = self.editing.entry(id.to_string()).or_insert_with(|| fmt_value(value));
            let resp = ui
                .add(egui::TextEdit::singleline(buf).desired_width(72.0).id_salt(id))
                .labelled_by(name.id);
            ui.label(unit);
            let hint = format!("{label}, {unit}: allowed [{}, {}]", fmt_value(min), fmt_value(max));
            let resp = resp.on_hover_text(hint);
            if resp.has_focus() {
                self.focused.insert(id.to_string());
            } else if self.focused.remove(id) {
                // Focus left the field (Enter, Tab or a click elsewhere): commit.
                outcome = match parse_in_range(buf, label, unit, min, max) {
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
        assert_eq!(parse_in_range(" 0.3 ", "speed", "m/s", 0.01, 2.0), Ok(0.3));
        let e = parse_in_range("abc", "speed", "m/s", 0.01, 2.0).unwrap_err();
        assert!(e.contains("speed") && e.contains("[0.01, 2]"), "{e}");
        let e = parse_in_range("5", "speed", "m/s", 0.01, 2.0).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        assert!(parse_in_range("NaN", "x", "m", -1.0, 1.0).is_err());
        assert!(parse_in_range("inf", "x", "m", -1.0, 1e9).is_err());
    }

    #[test]
    fn values_format_compactly() {
        assert_eq!(fmt_value(0.24), "0.24");
        assert_eq!(fmt_value(-0.0764), "-0.0764");
        assert_eq!(fmt_value(50400.0), "50400");
        assert_eq!(fmt_value(1e-5), "1e-5");
    }
}
