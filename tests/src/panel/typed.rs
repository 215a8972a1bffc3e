//! Values typed into the panel's boxes: nonsense refused with a message and changing
//! nothing, good values taken.

use super::*;

/// Types nonsense (text, NaN, ∞, out of range, nothing) into each slider box of
/// `labels` and checks it is refused with a message and changes nothing.
fn refused_everywhere(h: &mut Harness<'_, Panel>, labels: &[&str]) {
    for &label in labels {
        for typed in ["abc", "NaN", "inf", "-1e9", "1e9", ""] {
            let before = world_state(h);
            type_into(h, |h| slider_box(h, label), typed);
            assert_eq!(world_state(h), before, "typing {typed:?} into {label:?}");
            assert!(
                h.query_by_label_contains(&format!("{label} {typed:?} refused"))
                    .is_some(),
                "no message for {typed:?} in {label:?}"
            );
        }
    }
}

#[test]
fn typed_nonsense_in_any_box_is_refused_with_a_message_and_changes_nothing() {
    let (mut h, _) = harness("typed");
    h.run();
    open(&mut h, "global wind 1");
    open(&mut h, "Blades");
    let sliders = [
        "strength",
        "steady part",
        "wave speed",
        "direction (°)",
        "height",
        "segments",
        "stiffness",
        "speed",
        "wind time (s)",
    ];
    refused_everywhere(&mut h, &sliders);
    // A count takes whole numbers only.
    let before = world_state(&h);
    type_into(&mut h, |h| slider_box(h, "segments"), "2.5");
    assert_eq!(world_state(&h), before);
    assert!(
        h.query_by_label_contains("must be a whole number from 1 to 32")
            .is_some()
    );
    // The message can be dismissed, and a good value is taken.
    h.get_by_label("ok").click();
    h.run();
    assert!(h.query_by_label_contains("refused").is_none());
    type_into(&mut h, |h| slider_box(h, "strength"), "0.5");
    assert_eq!(wind(&h).strength, 0.5);
    // egui writes negative numbers with a minus sign (−); typed back, it is a minus.
    type_into(&mut h, |h| slider_box(h, "steady part"), "−0.25");
    assert_eq!(wind(&h).mean, -0.25);
    type_into(&mut h, |h| slider_box(h, "segments"), "12");
    assert!(world_state(&h).1.iter().all(|b| b.segments == 12));
    assert!(h.query_by_label_contains("refused").is_none());

    // A layer's weight and step, typed: the boxes of the first layer's row, the
    // first number boxes that are not a slider's.
    let layer_box = |h: &Harness<'_, Panel>, column: usize| {
        let rails: Vec<egui::Rect> = h
            .get_all_by_role(accesskit::Role::Slider)
            .map(|n| n.rect())
            .collect();
        h.get_all_by_role(accesskit::Role::SpinButton)
            .filter(|n| {
                let r = n.rect();
                !rails
                    .iter()
                    .any(|rail| (r.center().y - rail.center().y).abs() < 4.0)
            })
            .nth(column)
            .expect("the first layer's boxes")
            .accesskit_node()
            .locate()
    };
    let layer = wind(&h).noise.layers[0];
    for typed in ["abc", "NaN", "inf", "7"] {
        let before = world_state(&h);
        type_into(&mut h, |h| layer_box(h, 0), typed);
        assert_eq!(world_state(&h), before, "typing {typed:?} as a weight");
        assert!(
            h.query_by_label_contains(&format!("weight {typed:?} refused"))
                .is_some(),
            "no message for {typed:?}"
        );
    }
    type_into(&mut h, |h| layer_box(h, 0), "0.5");
    assert_eq!(wind(&h).noise.layers[0].weight(), 0.5);
    type_into(&mut h, |h| layer_box(h, 1), "0");
    assert_eq!(
        wind(&h).noise.layers[0].step(),
        layer.step(),
        "a step of 0 refused"
    );
    type_into(&mut h, |h| layer_box(h, 1), "0.7");
    assert_eq!(wind(&h).noise.layers[0].step(), 0.7);

    // The boxes only a local wind or a curve with an exponent shows: a sphere's radius
    // and falloff, a box's half sizes, the curve's p.
    h.get_by_label("local (a region around the wind)").click();
    h.run();
    open(&mut h, "local wind 1");
    refused_everywhere(&mut h, &["radius", "falloff"]);
    h.get_by_label("box").click();
    h.run();
    refused_everywhere(&mut h, &["half x", "half y", "half z"]);
    every_blade_on_power_curve(&mut h);
    refused_everywhere(&mut h, &["p"]);
}
