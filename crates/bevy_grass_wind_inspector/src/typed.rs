//! Numbers typed into the panel's boxes (a slider's value box, a layer's fields).
//!
//! A typed value is taken when it is committed (Enter, or the box losing focus), and only
//! when it is a number inside the control's range (a whole number where the control
//! counts). Anything else (text, NaN, ∞, a value out of range) is refused: the value is
//! kept as it was, and the panel shows a message naming what was typed and the range.

use std::ops::RangeInclusive;

use bevy_egui::egui;
use bevy_egui::egui::emath::Numeric;

/// Where the panel keeps the last refusal's message.
fn message_id() -> egui::Id {
    egui::Id::new("bevy_grass_wind_inspector::typed::refused")
}

/// Reads `text` typed into the box of the control `what`, whose range is `range`.
fn check(what: &str, text: &str, range: &RangeInclusive<f64>, whole: bool) -> Result<f64, String> {
    // As egui's own parser: spaces are ignored, and its minus sign (−) is a minus.
    let plain: String = text
        .chars()
        .filter(|c| !c.is_whitespace())
        .map(|c| if c == '−' { '-' } else { c })
        .collect();
    let (lo, hi) = (*range.start(), *range.end());
    let kind = if whole { "a whole number" } else { "a number" };
    match plain.parse::<f64>() {
        Ok(v) if v.is_finite() && range.contains(&v) && (!whole || v.fract() == 0.0) => Ok(v),
        _ => Err(format!(
            "{what} {text:?} refused: must be {kind} from {lo} to {hi}; kept as it was"
        )),
    }
}

/// A parser for a box of the control `what`: it takes what [`check`] takes, and
/// otherwise leaves the refusal's message for [`show_refusal`].
pub(crate) fn parser(
    ctx: &egui::Context,
    what: &'static str,
    range: RangeInclusive<f64>,
    whole: bool,
) -> impl Fn(&str) -> Option<f64> + 'static {
    let ctx = ctx.clone();
    move |text| match check(what, text, &range, whole) {
        Ok(v) => {
            ctx.data_mut(|d| d.remove::<String>(message_id()));
            Some(v)
        }
        Err(message) => {
            ctx.data_mut(|d| d.insert_temp(message_id(), message));
            ctx.request_repaint();
            None
        }
    }
}

/// A slider labelled `text` whose typed values are checked by [`parser`] and taken only
/// when committed.
pub(crate) fn slider<'a, N: Numeric>(
    ui: &egui::Ui,
    value: &'a mut N,
    range: RangeInclusive<N>,
    text: &'static str,
) -> egui::Slider<'a> {
    let checked = parser(
        ui.ctx(),
        text,
        range.start().to_f64()..=range.end().to_f64(),
        N::INTEGRAL,
    );
    egui::Slider::new(value, range)
        .text(text)
        .update_while_editing(false)
        .custom_parser(checked)
}

/// A number box for the control `what`, checked as a [`slider`]'s is.
pub(crate) fn drag_value<'a>(
    ui: &egui::Ui,
    value: &'a mut f64,
    range: RangeInclusive<f64>,
    what: &'static str,
) -> egui::DragValue<'a> {
    let checked = parser(ui.ctx(), what, range.clone(), false);
    egui::DragValue::new(value)
        .range(range)
        .update_while_editing(false)
        .custom_parser(checked)
}

/// Shows the last refusal's message, if any, with a button that dismisses it.
pub(crate) fn show_refusal(ui: &mut egui::Ui) {
    let Some(message) = ui.data(|d| d.get_temp::<String>(message_id())) else {
        return;
    };
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(ui.visuals().warn_fg_color, format!("⚠ {message}"));
        if ui
            .small_button("ok")
            .on_hover_text("Dismiss this message.")
            .clicked()
        {
            ui.data_mut(|d| d.remove::<String>(message_id()));
        }
    });
}
