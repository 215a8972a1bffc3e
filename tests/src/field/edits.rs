//! Lasting edits on the CPU, through the running app: `GrassEdit` messages clear, mow
//! and restore a field's blades as the brushes' formulas say (`FieldBlades::blade`,
//! `nearest_blade`, poses, anchors); the same messages give the same mask bit for bit; a
//! saved mask loads into a new app with the same blades; a bad edit is warned of once,
//! naming its value, and changes nothing.

use super::*;
use crate::bad_input::Warnings;
use bevy_grass_wind::field::{EditAction, GrassBrush, GrassEdit, GrassFieldEdits};
use bevy_grass_wind::grass_wind::scatter::{channel, seed};

/// A clear with a fading rim, a turned rectangle cleared, a restore over part of the
/// first, a mow, and a clear that overlaps the mow.
fn brushes() -> Vec<(GrassBrush, EditAction)> {
    vec![
        (
            GrassBrush::Circle {
                center: Vec3::new(-2.0, 5.0, 0.5),
                radius: 2.5,
                falloff: 1.0,
            },
            EditAction::Clear,
        ),
        (
            GrassBrush::Rect {
                center: Vec3::new(3.0, 0.0, -1.5),
                half_size: Vec2::new(1.5, 0.75),
                yaw: 0.6,
            },
            EditAction::Clear,
        ),
        (
            GrassBrush::Circle {
                center: Vec3::new(-1.5, 0.0, 0.5),
                radius: 0.8,
                falloff: 0.0,
            },
            EditAction::Restore,
        ),
        (
            GrassBrush::Circle {
                center: Vec3::new(2.5, 0.0, 2.0),
                radius: 2.0,
                falloff: 0.75,
            },
            EditAction::Mow { keep: 0.3 },
        ),
        (
            GrassBrush::Circle {
                center: Vec3::new(3.5, 0.0, 2.5),
                radius: 1.0,
                falloff: 0.5,
            },
            EditAction::Clear,
        ),
    ]
}

/// A field 12 × 8 at (0.5, 0, −0.25) (so that local and world coordinates differ), built,
/// then `edits` sent in one tick.
fn edited(edits: &[(GrassBrush, EditAction)]) -> (App, Entity) {
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn((small_field(), Transform::from_xyz(0.5, 0.0, -0.25)))
        .id();
    app.update();
    for &(brush, action) in edits {
        app.world_mut().write_message(GrassEdit {
            field,
            brush,
            action,
        });
    }
    app.update();
    (app, field)
}

/// A brush's strength at ground point `p` (world X, Z), from its definition: a disc full
/// within radius − falloff fading linearly to radius; a rectangle turned by yaw about +Y.
fn strength(brush: &GrassBrush, p: Vec2) -> f32 {
    match *brush {
        GrassBrush::Circle {
            center,
            radius,
            falloff,
        } => {
            let d = p.distance(Vec2::new(center.x, center.z));
            if d >= radius {
                0.0
            } else if d <= radius - falloff {
                1.0
            } else {
                ((radius - d) / falloff).clamp(0.0, 1.0)
            }
        }
        GrassBrush::Rect {
            center,
            half_size,
            yaw,
        } => {
            let d = Vec3::new(p.x - center.x, 0.0, p.y - center.z);
            let local = Quat::from_rotation_y(-yaw) * d;
            if local.x.abs() <= half_size.x && local.z.abs() <= half_size.y {
                1.0
            } else {
                0.0
            }
        }
    }
}

/// The share cleared and kept at a blade whose root is at `root` (world), from the edits'
/// rules: the cell of 0.25 holding the root (relative to the field's center) acts as its
/// center does, in 256ths; a clear raises the share cleared to the strength, a mow lowers
/// the share kept to 1 − s(1 − keep), a restore undoes both where it reaches.
fn shares(edits: &[(GrassBrush, EditAction)], root: Vec3, center: Vec3) -> (f32, f32) {
    let local = Vec2::new(root.x - center.x, root.z - center.z);
    let cell = (local * 4.0).floor();
    let at = (cell + 0.5) * 0.25 + Vec2::new(center.x, center.z);
    let (mut clear, mut keep) = (0u32, 256u32);
    let q = |v: f32| (v * 256.0).round().clamp(0.0, 256.0) as u32;
    for (brush, action) in edits {
        let s = strength(brush, at);
        if s <= 0.0 {
            continue;
        }
        match *action {
            EditAction::Clear => clear = clear.max(q(s)),
            EditAction::Mow { keep: k } => keep = keep.min(q(1.0 - s * (1.0 - k))),
            EditAction::Restore => (clear, keep) = (0, 256),
        }
    }
    (clear as f32 / 256.0, keep as f32 / 256.0)
}

/// Every id the field's chunks draw from, standing or not.
fn all_ids(layout: &FieldLayout) -> Vec<BladeId> {
    let (cx, cz) = layout.spec.grid();
    let n = layout.spec.blades_per_chunk();
    let mut ids = Vec::new();
    for z in 0..cz {
        for x in 0..cx {
            ids.extend((0..n).map(|index| BladeId {
                cell: (x, z),
                index,
            }));
        }
    }
    ids
}

/// Every blade of the field as `FieldBlades` answers it, by id.
fn answers(app: &mut App, field: Entity, ids: &[BladeId]) -> Vec<Option<FieldBlade>> {
    app.world_mut()
        .run_system_cached_with(
            |In((field, ids)): In<(Entity, Vec<BladeId>)>, fields: FieldBlades| {
                ids.iter()
                    .map(|&id| fields.blade(field, id).map(|b| b.data))
                    .collect::<Vec<_>>()
            },
            (field, ids.to_vec()),
        )
        .expect("the query runs")
}

#[test]
fn cleared_and_mowed_blades_are_as_the_brushes_say() {
    let edits = brushes();
    let (plain_app, plain_field) = edited(&[]);
    let (mut app, field) = edited(&edits);
    let center = app.world().get::<FieldLayout>(field).expect("built").center;
    // Every blade the unedited field has, and what the edits make of each.
    let before = plain_app
        .world()
        .get::<FieldLayout>(plain_field)
        .expect("built")
        .blades();
    let ids: Vec<BladeId> = before.iter().map(|(id, _)| *id).collect();
    let after = answers(&mut app, field, &ids);
    let spec = app
        .world()
        .get::<GrassField>(field)
        .expect("a field")
        .spec
        .clone();
    let (mut cleared, mut thinned, mut mowed, mut kept) = (0, 0, 0, 0);
    for ((id, blade), got) in before.iter().zip(&after) {
        let (clear, keep) = shares(&edits, blade.root, center);
        let u = seed::unit(seed::draw(spec.blade_key(*id), channel::CLEAR));
        if clear > 0.0 && u < clear {
            assert_eq!(
                *got, None,
                "blade {id:?} at {} is cleared ({clear})",
                blade.root
            );
            if clear < 1.0 {
                thinned += 1;
            }
            cleared += 1;
            continue;
        }
        let got = got.unwrap_or_else(|| panic!("blade {id:?} at {} stands", blade.root));
        assert_eq!(got.root, blade.root);
        assert_eq!(got.height, blade.height * keep, "blade {id:?}'s height");
        if keep < 1.0 {
            mowed += 1;
        } else {
            kept += 1;
        }
    }
    // Each rule was met: whole clears, thinned rims, mowing, untouched grass.
    assert!(
        cleared > 100 && thinned > 10 && mowed > 50 && kept > 500,
        "cleared {cleared} (thinned {thinned}), mowed {mowed}, untouched {kept}"
    );
    // The mask holds only the edited ground: a few tiles of 4 × 4 m.
    let tiles = app
        .world()
        .get::<GrassFieldEdits>(field)
        .expect("edits")
        .mask()
        .tiles();
    assert!((1..=16).contains(&tiles), "{tiles} tiles");
}

/// A field built again (its look changed) keeps its edits: the same blades stand.
#[test]
fn a_field_built_again_keeps_its_edits() {
    let (mut app, field) = edited(&brushes());
    let ids = all_ids(app.world().get::<FieldLayout>(field).expect("built"));
    let before = answers(&mut app, field, &ids);
    app.world_mut()
        .get_mut::<GrassField>(field)
        .expect("a field")
        .tip_color = Color::srgb(0.9, 0.8, 0.2);
    app.update();
    assert!(
        app.world()
            .get::<FieldLayout>(field)
            .expect("built")
            .edits
            .is_some(),
        "the rebuilt layout has the edits"
    );
    assert_eq!(answers(&mut app, field, &ids), before);
}

#[test]
fn nearest_blade_passes_cleared_grass_by_and_poses_are_mowed() {
    let edits = brushes();
    let (mut app, field) = edited(&edits);
    let center = app.world().get::<FieldLayout>(field).expect("built").center;
    // 1 from the first clear's center (wholly cleared within 1.5 of it), 1.5 from the
    // restore's (which reaches 0.8): the nearest standing blade is at least 0.5 off.
    let (near, pose) = app
        .world_mut()
        .run_system_cached(|fields: FieldBlades| {
            let near = fields
                .nearest_blade(Vec3::new(-3.0, 0.0, 0.5))
                .expect("a blade");
            // A blade in the mow's full strength, 0.3 of its height.
            let mowed = fields
                .nearest_blade(Vec3::new(2.0, 0.0, 1.6))
                .expect("a blade");
            (near.data, (fields.pose(&mowed), mowed.data))
        })
        .expect("the query runs");
    let from = Vec2::new(near.root.x + 3.0, near.root.z - 0.5).length();
    assert!(
        from > 0.45,
        "the nearest blade stands {from} from the point"
    );
    assert!(shares(&edits, near.root, center).0 < 1.0);
    let (pose, mowed) = pose;
    let (_, keep) = shares(&edits, mowed.root, center);
    assert!(keep < 0.5, "a mowed blade ({keep})");
    let length: f32 = pose.joints().windows(2).map(|w| w[0].distance(w[1])).sum();
    assert!(
        (length - mowed.height).abs() < 1e-4,
        "the pose is {length} long, the blade {} tall",
        mowed.height
    );
}

#[test]
fn the_same_edits_give_the_same_mask_and_a_saved_mask_the_same_blades() {
    let edits = brushes();
    let (mut a, fa) = edited(&edits);
    let (b, fb) = edited(&edits);
    let bytes = a.world().get::<GrassFieldEdits>(fa).expect("edits").save();
    assert_eq!(
        bytes,
        b.world().get::<GrassFieldEdits>(fb).expect("edits").save(),
        "the same messages in the same order, the same mask"
    );
    // In another order the mask differs (the restore then comes first).
    let mut turned = edits.clone();
    turned.swap(0, 2);
    let (c, fc) = edited(&turned);
    assert_ne!(
        bytes,
        c.world().get::<GrassFieldEdits>(fc).expect("edits").save()
    );

    // Loaded into a new app: the same blades.
    let (mut fresh, ff) = edited(&[]);
    let mut slot = fresh
        .world_mut()
        .get_mut::<GrassFieldEdits>(ff)
        .expect("edits");
    // A broken file first: refused whole, nothing changed.
    assert!(slot.load(&bytes[..bytes.len() - 3]).is_err());
    assert!(slot.is_empty());
    slot.load(&bytes).expect("a saved mask loads");
    fresh.update();
    let ids = all_ids(fresh.world().get::<FieldLayout>(ff).expect("built"));
    assert_eq!(answers(&mut a, fa, &ids), answers(&mut fresh, ff, &ids));
}

#[test]
fn an_anchor_on_a_cleared_blade_is_reported_once_and_left_and_a_mowed_one_follows() {
    let mut app = app(1.0);
    let field = app.world_mut().spawn(small_field()).id();
    app.update();
    let layout = app
        .world()
        .get::<FieldLayout>(field)
        .expect("built")
        .clone();
    let blades = layout.blades();
    let (gone, _) = blades[0];
    let (low, low_blade) = blades[blades.len() - 1];
    let gone_anchor = app
        .world_mut()
        .spawn(FieldBladeAnchor::new(field, gone))
        .id();
    let low_anchor = app
        .world_mut()
        .spawn(FieldBladeAnchor::new(field, low))
        .id();
    app.update();
    let at = *app.world().get::<Transform>(gone_anchor).expect("placed");
    let (warnings, _guard) = Warnings::capture(&mut app);
    let root = layout.blade(gone).expect("a blade").root;
    app.world_mut().write_message(GrassEdit {
        field,
        brush: GrassBrush::Circle {
            center: root,
            radius: 0.5,
            falloff: 0.0,
        },
        action: EditAction::Clear,
    });
    app.world_mut().write_message(GrassEdit {
        field,
        brush: GrassBrush::Rect {
            center: low_blade.root,
            half_size: Vec2::splat(0.5),
            yaw: 0.0,
        },
        action: EditAction::Mow { keep: 0.5 },
    });
    for _ in 0..5 {
        app.update();
    }
    let said: Vec<String> = warnings
        .logged()
        .into_iter()
        .filter(|w| w.contains("FieldBladeAnchor"))
        .collect();
    assert_eq!(said.len(), 1, "reported once: {said:?}");
    assert_eq!(
        *app.world().get::<Transform>(gone_anchor).expect("kept"),
        at
    );
    // The mowed blade's twin is mowed: half its height.
    let twin = app.world().get::<Blade>(low_anchor).expect("a twin");
    assert_eq!(twin.height, low_blade.height * 0.5);
}

#[test]
fn bad_edits_are_each_warned_of_once_and_change_nothing() {
    let (mut app, field) = edited(&brushes());
    let stranger = app.world_mut().spawn(Transform::default()).id();
    let before = app
        .world()
        .get::<GrassFieldEdits>(field)
        .expect("edits")
        .save();
    let (warnings, _guard) = Warnings::capture(&mut app);
    let circle = |center: Vec3, radius: f32, falloff: f32| GrassBrush::Circle {
        center,
        radius,
        falloff,
    };
    let bad = [
        (
            field,
            circle(Vec3::new(f32::NAN, 0.0, 0.0), 1.0, 0.0),
            EditAction::Clear,
            "center",
        ),
        (
            field,
            circle(Vec3::ZERO, -1.0, 0.0),
            EditAction::Clear,
            "radius",
        ),
        (
            field,
            circle(Vec3::ZERO, 1.0, 1.5),
            EditAction::Clear,
            "falloff",
        ),
        (
            field,
            circle(Vec3::ZERO, 1.0, 0.0),
            EditAction::Mow { keep: 1.0 },
            "keep",
        ),
        (
            field,
            circle(Vec3::ZERO, 1.0, 0.0),
            EditAction::Mow { keep: -0.1 },
            "keep",
        ),
        (
            stranger,
            circle(Vec3::ZERO, 1.0, 0.0),
            EditAction::Clear,
            "no GrassField",
        ),
    ];
    for (target, brush, action, _) in bad {
        app.world_mut().write_message(GrassEdit {
            field: target,
            brush,
            action,
        });
    }
    for _ in 0..3 {
        app.update();
    }
    let said: Vec<String> = warnings
        .logged()
        .into_iter()
        .filter(|w| w.contains("GrassEdit"))
        .collect();
    assert_eq!(said.len(), bad.len(), "one warning each: {said:?}");
    for ((_, _, _, name), warning) in bad.iter().zip(&said) {
        assert!(warning.contains(name), "{warning:?} names {name}");
    }
    assert_eq!(
        app.world()
            .get::<GrassFieldEdits>(field)
            .expect("edits")
            .save(),
        before,
        "the mask is as it was"
    );
}

#[test]
fn edits_logged_as_json_and_read_back_give_the_same_mask() {
    let edits = brushes();
    let (a, fa) = edited(&edits);
    // Logged as a game would: each message as JSON, the field as its entity's bits.
    let log: Vec<String> = edits
        .iter()
        .map(|&(brush, action)| {
            serde_json::to_string(&GrassEdit {
                field: fa,
                brush,
                action,
            })
            .expect("an edit writes")
        })
        .collect();
    assert!(
        log[0].contains("\"Circle\"") && log[0].contains(&fa.to_bits().to_string()),
        "the brush by name, the field by its bits: {}",
        log[0]
    );
    // Read back and sent again, in another app whose field is the same entity.
    let (mut b, fb) = edited(&[]);
    assert_eq!(fa, fb, "the same spawn order, the same entity");
    for line in &log {
        let edit: GrassEdit = serde_json::from_str(line).expect("an edit reads");
        b.world_mut().write_message(edit);
    }
    b.update();
    assert_eq!(
        a.world().get::<GrassFieldEdits>(fa).expect("edits").save(),
        b.world().get::<GrassFieldEdits>(fb).expect("edits").save(),
        "the same edits read from the log, the same mask"
    );
    // Bits that name no entity are refused when read, naming them.
    // (an entity's low 32 bits are its index, never 0).
    let none = 1u64 << 32;
    let bad = log[0].replacen(&fa.to_bits().to_string(), &none.to_string(), 1);
    let err = serde_json::from_str::<GrassEdit>(&bad).expect_err("no entity has these bits");
    assert!(
        err.to_string()
            .contains(&format!("{none} is not an entity")),
        "{err}"
    );
}
