//! The panel's Field section, driven as a person would: a style button dresses the field
//! in a shipped style file (and keeps it as the field's style), its sliders tune the
//! look, undo puts it back, typed nonsense and a broken file are refused.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_grass_wind::field::{FieldStyle, FieldStyleHandle, GrassField};
use egui_kittest::kittest::Queryable;

use crate::panel::{Panel, harness, open, set_slider, slider_box, type_into, undo};

fn field(h: &egui_kittest::Harness<'_, Panel>) -> GrassField {
    let world = h.state().app.world();
    world
        .iter_entities()
        .find_map(|e| e.get::<GrassField>().cloned())
        .expect("a field")
}

/// The shipped styles, and a broken one, in a folder of their own.
fn styles_copy() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grass-wind-styles-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/styles");
    for name in ["wheat", "meadow"] {
        std::fs::copy(
            shipped.join(format!("{name}.style.ron")),
            dir.join(format!("{name}.style.ron")),
        )
        .expect("copy");
    }
    std::fs::write(dir.join("broken.style.ron"), "(flowers: 2.0)").expect("write");
    dir
}

#[test]
fn the_field_section_dresses_tunes_and_undoes_a_fields_look() {
    let (mut h, _) = harness("field-style");
    let dir = styles_copy();
    {
        let panel = h.state_mut();
        panel.state.styles_dir = dir.clone();
        panel.app.init_resource::<Assets<FieldStyle>>();
        panel.app.world_mut().spawn(GrassField::default());
        panel.app.update();
    }
    h.run();
    open(&mut h, "Field");
    assert!(h.query_by_label_contains("style: none").is_some());
    let plain = field(&h);

    h.get_by_label("style wheat").click();
    h.run();
    h.run();
    assert!(h.query_by_label_contains("style: wheat").is_some());
    let wheat = FieldStyle::load_file(dir.join("wheat.style.ron")).expect("wheat");
    let dressed = field(&h);
    assert_eq!(dressed.spec.height, wheat.height.0..wheat.height.1);
    assert_eq!(dressed.plants.seed_heads, wheat.seed_heads);
    assert_eq!(dressed.twist, wheat.twist);
    assert_eq!(dressed.spec.seed, plain.spec.seed, "the seed stays");
    let world = h.state().app.world();
    let kept = world
        .iter_entities()
        .find_map(|e| e.get::<FieldStyleHandle>().map(|s| s.id()))
        .expect("the field keeps its style");
    assert_eq!(
        world.resource::<Assets<FieldStyle>>().get(kept),
        Some(&wheat)
    );

    set_slider(&mut h, "twist (rad)", 1.5);
    assert_eq!(field(&h).twist, 1.5);
    set_slider(&mut h, "translucency", 0.6);
    assert_eq!(field(&h).light.translucency, 0.6);
    // The seed heads give way to the flowers: the two shares are at most 1.
    set_slider(&mut h, "flowers", 0.5);
    let both = field(&h).plants;
    assert_eq!((both.flowers, both.seed_heads), (0.5, 0.5));
    for typed in ["abc", "NaN", "-1", "2"] {
        type_into(&mut h, |h| slider_box(h, "rounding (rad)"), typed);
        assert_eq!(field(&h).light.rounding, wheat.rounding, "typing {typed:?}");
        assert!(
            h.query_by_label_contains(&format!("rounding (rad) {typed:?} refused"))
                .is_some()
        );
    }
    undo(&mut h);
    undo(&mut h);
    undo(&mut h);
    assert_eq!(field(&h), dressed, "the tuning undone");
    undo(&mut h);
    assert_eq!(field(&h), plain, "the style undone");

    // A broken style changes nothing and says why.
    h.get_by_label("style broken").click();
    h.run();
    assert_eq!(field(&h), plain);
    assert!(
        h.query_by_label_contains("style not applied, the field kept")
            .is_some()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
