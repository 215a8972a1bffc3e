//! The panel's Trample section, driven as a person would: its sliders set
//! `TrampleSettings`, undo puts them back, typed nonsense is refused, and "clear trails"
//! empties the map.

use bevy::prelude::*;
use bevy_grass_wind::trample::{GrassTrampler, TrampleMap, TrampleSettings};
use egui_kittest::kittest::Queryable;

use crate::panel::{harness, open, set_slider, slider_box, type_into, undo};

fn settings(h: &egui_kittest::Harness<'_, crate::panel::Panel>) -> TrampleSettings {
    *h.state().app.world().resource::<TrampleSettings>()
}

#[test]
fn the_trample_section_sets_the_settings_undoes_them_and_clears_the_trails() {
    let (mut h, _) = harness("trample");
    h.run();
    open(&mut h, "Trample");
    set_slider(&mut h, "flatten", 0.5);
    assert_eq!(settings(&h).flatten, 0.5);
    set_slider(&mut h, "recovery (s)", 10.0);
    assert_eq!(settings(&h).recovery, 10.0);
    undo(&mut h);
    assert_eq!(settings(&h).recovery, 3.0, "the recovery undone");
    undo(&mut h);
    assert_eq!(
        settings(&h),
        TrampleSettings::default(),
        "the flatten undone"
    );

    for typed in ["abc", "NaN", "-1", "5"] {
        type_into(&mut h, |h| slider_box(h, "flatten"), typed);
        assert_eq!(settings(&h), TrampleSettings::default(), "typing {typed:?}");
        assert!(
            h.query_by_label_contains(&format!("flatten {typed:?} refused"))
                .is_some()
        );
    }
    type_into(&mut h, |h| slider_box(h, "cell size (m)"), "0.5");
    assert_eq!(settings(&h).cell_size, 0.5);

    // A trail, shown as cells in use, then cleared.
    let app = &mut h.state_mut().app;
    app.world_mut()
        .spawn((GrassTrampler::default(), Transform::default()));
    app.update();
    let cells = app.world().resource::<TrampleMap>().len();
    assert!(cells > 0);
    h.run();
    assert!(
        h.query_by_label(&format!("cells in use: {cells}"))
            .is_some()
    );
    h.get_by_label("clear trails").click();
    h.run();
    assert!(h.state().app.world().resource::<TrampleMap>().is_empty());
}
