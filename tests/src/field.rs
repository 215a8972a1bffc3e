//! GPU fields built in an app without a renderer (Bevy's `backends: None`), so these run
//! on any machine: chunks and their levels of detail, density and height images, and
//! anchors that make a CPU twin of a drawn blade.

use std::time::Duration;

use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::VisibilityRange;
use bevy::mesh::{MeshTag, VertexAttributeValues};
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy::render::settings::WgpuSettings;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    FieldBladeAnchor, FieldChunkCell, FieldChunkOf, FieldHeightmap, FieldLayout, FieldLevel,
    FieldLod, GrassField, GrassFieldPlugin, GrassFields, NO_SLOT,
};
use bevy_grass_wind::grass_wind::gpu::FieldBlade;
use bevy_grass_wind::grass_wind::scatter::{BladeId, FieldSpec};
use bevy_grass_wind::prelude::*;

/// Bevy's default plugins without a renderer or a window, the grass and field plugins,
/// the clock at `time`.
pub(crate) fn app(time: f64) -> App {
    app_with(time, ())
}

/// [`app`] with more plugins.
pub(crate) fn app_with<M>(time: f64, plugins: impl bevy::app::Plugins<M>) -> App {
    let mut app = windless_app(time, plugins);
    app.world_mut().spawn(Wind::default());
    app
}

/// [`app_with`] without its wind.
pub(crate) fn windless_app<M>(time: f64, plugins: impl bevy::app::Plugins<M>) -> App {
    windless_app_with(time, plugins, AssetPlugin::default())
}

/// [`windless_app`] with its assets as `assets` says (a folder, watched or not).
pub(crate) fn windless_app_with<M>(
    time: f64,
    plugins: impl bevy::app::Plugins<M>,
    assets: AssetPlugin,
) -> App {
    windless_app_before(time, plugins, assets, |_| {})
}

/// [`windless_app_with`], with `before` run on the app before any plugin is added (to
/// register asset sources).
pub(crate) fn windless_app_before<M>(
    time: f64,
    plugins: impl bevy::app::Plugins<M>,
    assets: AssetPlugin,
    before: impl FnOnce(&mut App),
) -> App {
    grass_wind_tests::init_pools();
    let mut app = App::new();
    before(&mut app);
    app.add_plugins(
        grass_wind_tests::windowless_plugins()
            .set(RenderPlugin {
                render_creation: WgpuSettings {
                    backends: None,
                    ..default()
                }
                .into(),
                ..default()
            })
            .set(assets),
    )
    .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
    .add_plugins(plugins)
    .insert_resource(GrassClock::Manual(time))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        16,
    )));
    app.finish();
    app.cleanup();
    app
}

fn small_field() -> GrassField {
    GrassField {
        spec: FieldSpec {
            half_extents: Vec2::new(6.0, 4.0),
            density: 30.0,
            chunk_size: 4.0,
            segments: 6,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    }
}

/// Every blade of a built field, made again from its layout.
pub(crate) fn built_blades(world: &World, field: Entity) -> Vec<FieldBlade> {
    let layout = world.get::<FieldLayout>(field).expect("built");
    layout.blades().into_iter().map(|(_, b)| b).collect()
}

/// Each vertex's (blade, joint, level) in a chunk mesh, as the shader reads them.
fn places(mesh: &Mesh) -> Vec<(u32, u32, u32)> {
    let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION) else {
        panic!("chunk meshes hold positions");
    };
    p.iter()
        .map(|v| (v[0] as u32, v[1] as u32 / 2, v[2] as u32))
        .collect()
}

#[test]
fn far_chunks_draw_a_subset_of_the_same_blades_through_the_same_joints() {
    let lod = FieldLod {
        distance: 12.0,
        margin: 4.0,
        blades: 0.3,
        segments: 2,
    };
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn(GrassField {
            lod: Some(lod),
            fade_start: Some(40.0),
            fade_distance: 5.0,
            ..small_field()
        })
        .id();
    app.update();
    let world = app.world_mut();
    let layout = world.get::<FieldLayout>(field).expect("built").clone();
    let mut q = world.query::<(
        &FieldChunkOf,
        &FieldChunkCell,
        &FieldLevel,
        &MeshTag,
        &Aabb,
        &Mesh3d,
        &VisibilityRange,
    )>();
    let chunks: Vec<_> = q
        .iter(world)
        .map(|(of, cell, level, tag, aabb, mesh, range)| {
            assert_eq!(of.0, field);
            // In no view (no camera here): no slot of the field pass's.
            assert_eq!(tag.0, NO_SLOT, "chunk {:?}", cell.0);
            (level.0, cell.0, *aabb, mesh.0.clone(), range.clone())
        })
        .collect();
    let meshes = world.resource::<Assets<Mesh>>();
    let (cx, cz) = layout.spec.grid();
    assert_eq!(
        chunks.len(),
        2 * (cx * cz) as usize,
        "a near and a far entity a chunk"
    );
    for cell in (0..cz).flat_map(|z| (0..cx).map(move |x| (x, z))) {
        let near: Vec<_> = chunks.iter().filter(|c| c.1 == cell && c.0 == 0).collect();
        let far: Vec<_> = chunks.iter().filter(|c| c.1 == cell && c.0 == 1).collect();
        assert_eq!((near.len(), far.len()), (1, 1), "chunk {cell:?}");
        let (near, far) = (near[0], far[0]);
        // The same box, so Bevy measures both levels from the same centre; it holds
        // the chunk's blades.
        assert_eq!(near.2, far.2);
        let (min, max) = layout.chunk_box(cell);
        assert_eq!(near.2, Aabb::from_min_max(min, max));
        let chunk = layout.chunk(cell);
        assert!(chunk.min.cmpge(min).all() && chunk.max.cmple(max).all());
        let near_places = places(meshes.get(&near.3).expect("near mesh"));
        let far_places = places(meshes.get(&far.3).expect("far mesh"));
        // Near: one blade's ribbon through every joint, level 0 (drawn once for each blade
        // the field cull keeps).
        assert_eq!(near_places.len(), 2 * 7);
        assert!(near_places.iter().all(|p| p.0 == 0 && p.2 == 0));
        let mut joints: Vec<u32> = near_places.iter().map(|p| p.1).collect();
        joints.sort_unstable();
        assert_eq!(joints, (0..14).map(|k| k / 2).collect::<Vec<_>>());
        // Far: through joints 0, 3 and 6 of the same blade: points of the near drawing, so
        // nothing moves at the switch.
        assert_eq!(far_places.len(), 2 * 3);
        for p in &far_places {
            assert!(p.0 == 0 && [0, 3, 6].contains(&p.1) && p.2 == 1, "{p:?}");
            assert!(near_places.contains(&(p.0, p.1, 0)));
        }
        // Culling never hides a blade the shader would draw: the near chunk is kept
        // while any of its roots is nearer than the LOD band's end, the far one
        // from when any is past its start until all are past the field's fade.
        let centre = (min + max) * 0.5;
        let reach = chunk
            .blades
            .iter()
            .map(|b| b.root.distance(centre))
            .fold(0.0f32, f32::max);
        assert_eq!(near.4.start_margin.start, 0.0);
        assert!(near.4.end_margin.end >= 16.0 + reach);
        assert!(far.4.start_margin.start <= (12.0 - reach).max(0.0));
        assert!(far.4.end_margin.end >= 45.0 + reach);
        for range in [&near.4, &far.4] {
            assert!(range.use_aabb);
            // Abrupt, so Bevy adds no dither (a fragment discard): the shader thins.
            assert!(range.is_abrupt(), "a soft range turns the dither on");
        }
    }
}

#[test]
fn a_bad_lod_is_reported_and_the_field_drawn_in_full() {
    let mut app = app(1.0);
    let field = app
        .world_mut()
        .spawn(GrassField {
            lod: Some(FieldLod {
                blades: f32::NAN,
                ..FieldLod::default()
            }),
            ..small_field()
        })
        .id();
    app.update();
    let world = app.world_mut();
    assert!(!built_blades(world, field).is_empty());
    let mut q = world.query::<&FieldLevel>();
    assert!(q.iter(world).all(|l| l.0 == 0));
    assert!(
        FieldLod {
            blades: f32::NAN,
            ..FieldLod::default()
        }
        .validate()
        .expect_err("NaN")
        .to_string()
        .contains("lod.blades")
    );
}

#[test]
fn a_fade_that_starts_inside_the_lod_band_is_refused() {
    let lod = FieldLod::default(); // its band is 25 to 30 m
    for (fade_start, refused) in [(10.0, true), (27.0, true), (29.99, true), (30.0, false)] {
        let spec = GrassField {
            lod: Some(lod),
            fade_start: Some(fade_start),
            ..small_field()
        };
        match spec.checked_lod() {
            Err(e) => {
                assert!(refused, "fade from {fade_start}: {e}");
                let text = e.to_string();
                assert!(text.contains("fade_start") && text.contains("30"), "{text}");
            }
            Ok(got) => {
                assert!(!refused, "fade from {fade_start} is inside the band");
                assert_eq!(got, Some(lod));
            }
        }
        let mut app = app(1.0);
        app.world_mut().spawn(spec);
        app.update();
        let world = app.world_mut();
        let far = world
            .query::<&FieldLevel>()
            .iter(world)
            .filter(|l| l.0 == 1)
            .count();
        // Refused: drawn in full, without the far level (as any bad LOD is).
        assert_eq!(
            far == 0,
            refused,
            "fade from {fade_start}: {far} far chunks"
        );
    }
}

#[test]
fn a_field_the_wind_tables_cannot_hold_is_reported_once() {
    // Its warnings are counted: alone, so no other test's land among them.
    if !grass_wind_tests::in_own_process(
        "field::a_field_the_wind_tables_cannot_hold_is_reported_once",
    ) {
        return;
    }
    let mut app = windless_app(3.0, ());
    let (warnings, _guard) = crate::bad_input::Warnings::capture(&mut app);
    // 1 mm/s waves over 80 m: 100,000 steps of 0.8 s, more than a table's 65,536.
    let wind = app
        .world_mut()
        .spawn(Wind::default().with_wave_speed(0.001))
        .id();
    app.world_mut().spawn(GrassField {
        spec: FieldSpec {
            half_extents: Vec2::new(40.0, 1.0),
            density: 1.0,
            ..FieldSpec::default()
        },
        ..GrassField::default()
    });
    for _ in 0..10 {
        app.update();
    }
    let logged = warnings.logged();
    let held: Vec<_> = logged.iter().filter(|w| w.contains("wind table")).collect();
    assert_eq!(held.len(), 1, "{logged:?}");
    assert!(
        held[0].contains(&format!("Wind on {wind}")) && held[0].contains("65536"),
        "{}",
        held[0]
    );
    // Faster waves fit: nothing more is said.
    app.world_mut()
        .get_mut::<Wind>(wind)
        .expect("the wind")
        .wave_speed = 6.0;
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(warnings.logged().len(), logged.len());
}

/// A `w` × `h` RGBA8 image whose red channel is `red(x, y)` (0 to 255).
pub(crate) fn image(w: u32, h: u32, red: impl Fn(u32, u32) -> u8) -> Image {
    let mut data = Vec::new();
    for y in 0..h {
        for x in 0..w {
            data.extend_from_slice(&[red(x, y), 0, 0, 255]);
        }
    }
    Image::new(
        Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8Unorm,
        RenderAssetUsages::default(),
    )
}

#[test]
fn a_density_map_thins_the_field_and_a_heightmap_raises_it() {
    let mut app = app(1.0);
    // Density: black on the −X half, white on the +X half. Height: a ramp along Z, row
    // by row (row 0 at −Z), 0 to 2 m.
    let (density, heights) = {
        let mut images = app.world_mut().resource_mut::<Assets<Image>>();
        let density = images.add(image(8, 2, |x, _| if x < 4 { 0 } else { 255 }));
        let heights = images.add(image(2, 5, |_, y| (y * 255 / 4) as u8));
        (density, heights)
    };
    let plain = app.world_mut().spawn(small_field()).id();
    let field = app
        .world_mut()
        .spawn(GrassField {
            density_map: Some(density),
            heightmap: Some(FieldHeightmap {
                image: heights,
                height: 2.0,
            }),
            ..small_field()
        })
        .id();
    app.update();
    let world = app.world_mut();
    let all = built_blades(world, plain);
    let some = built_blades(world, field);
    // The −X half is empty but for the blades within the bilinear blend of the middle
    // (a cell is 1.5 m wide, so the blend spans x in (−0.75, 0.75)).
    assert!(
        some.iter().all(|b| b.root.x > -0.75),
        "blades left of the middle"
    );
    let right = all.iter().filter(|b| b.root.x > 0.75).count();
    let kept = some.iter().filter(|b| b.root.x > 0.75).count();
    assert_eq!(kept, right, "the white half keeps every blade");
    // Heights: row centres at z = −3.2, −1.6, 0, 1.6, 3.2 hold 0, 0.5, 1, 1.5, 2 m
    // (0, 63, 127, 191, 255 of 255), linear between and held past the ends.
    let row = [0.0, 63.0, 127.0, 191.0, 255.0].map(|v: f32| v / 255.0 * 2.0);
    for b in &some {
        let at = ((b.root.z + 4.0) / 1.6 - 0.5).clamp(0.0, 4.0);
        let (i, f) = (at.floor() as usize, at.fract());
        let want = row[i] + (row[(i + 1).min(4)] - row[i]) * f;
        assert!(
            (b.root.y - want).abs() < 1e-4,
            "at z = {}: y = {}, want {want}",
            b.root.z,
            b.root.y
        );
        // Along the slope's normal: tilted towards −Z, where the ground is lower.
        assert!(b.up.z < -0.1 || at <= 0.0 || at >= 4.0, "up = {}", b.up);
    }
}

#[test]
fn a_field_waits_for_its_images_and_is_built_when_they_load() {
    let mut app = app(1.0);
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .reserve_handle();
    let field = app
        .world_mut()
        .spawn(GrassField {
            density_map: Some(handle.clone()),
            ..small_field()
        })
        .id();
    for _ in 0..3 {
        app.update();
    }
    assert!(
        app.world().get::<FieldLayout>(field).is_none(),
        "built before its image"
    );
    app.world_mut()
        .resource_mut::<Assets<Image>>()
        .insert(handle.id(), image(1, 1, |_, _| 255))
        .expect("the reserved handle");
    app.update();
    app.update();
    assert!(
        !built_blades(app.world(), field).is_empty(),
        "built once loaded"
    );
    // Painting the image black empties the field.
    app.world_mut()
        .resource_mut::<Assets<Image>>()
        .insert(handle.id(), image(1, 1, |_, _| 0))
        .expect("the same handle");
    app.update();
    app.update();
    let built = built_blades(app.world(), field);
    assert!(built.is_empty(), "{} blades", built.len());
}

#[test]
fn an_anchor_poses_as_the_drawn_blade_and_carries_attachments() {
    let mut app = app(3.7);
    let field = app.world_mut().spawn(small_field()).id();
    let id = BladeId {
        cell: (1, 1),
        index: 17,
    };
    let anchor = app.world_mut().spawn(FieldBladeAnchor::new(field, id)).id();
    let flower = app.world_mut().spawn(BladeAttachment::tip(anchor)).id();
    let past = BladeId {
        cell: (0, 0),
        index: 1 << 30,
    };
    let missing = app
        .world_mut()
        .spawn(FieldBladeAnchor::new(field, past))
        .id();
    app.update();
    app.update();
    let world = app.world_mut();
    let want = world
        .run_system_cached_with(
            |In((field, id)): In<(Entity, BladeId)>, fields: GrassFields| {
                let blade = fields.blade(field, id).expect("blade 17 of chunk (1, 1)");
                fields.pose(&blade)
            },
            (field, id),
        )
        .expect("the query runs");
    let got = world.get::<BladePose>(anchor).expect("the anchor is posed");
    assert_eq!(
        got.joints(),
        want.joints(),
        "the anchor's pose is the drawn blade's"
    );
    let tip = want.tip().expect("posed");
    let at = world
        .get::<GlobalTransform>(flower)
        .expect("placed")
        .translation();
    assert!(
        at.distance(tip) < 1e-5,
        "the flower at {at}, the tip at {tip}"
    );
    // An id past the chunk's draws leaves the entity as it was, with no pose fault.
    assert_eq!(world.get::<Transform>(missing), Some(&Transform::IDENTITY));
    // The field rebuilt elsewhere: the anchor follows.
    world
        .entity_mut(field)
        .insert(Transform::from_xyz(30.0, 0.0, 0.0));
    app.update();
    app.update();
    let world = app.world_mut();
    let root = world.get::<BladePose>(anchor).expect("posed").joints()[0];
    assert!(root.x > 20.0, "the anchor's root at {root}");
}

#[test]
fn without_a_renderer_the_cull_counters_are_asked_for_once() {
    use bevy::render::gpu_readback::Readback;
    let mut app = app(1.0);
    app.world_mut().spawn(small_field());
    for _ in 0..(3 * bevy_grass_wind::field::COUNTS_EVERY + 2) {
        app.update();
    }
    let world = app.world_mut();
    assert!(
        world
            .get_resource::<bevy_grass_wind::field::FieldDrawn>()
            .is_some(),
        "a field has its kept blades' buffer"
    );
    // No answer comes without a GPU: one readback waits, and no other is asked for.
    let waiting = world.query::<&Readback>().iter(world).count();
    assert_eq!(waiting, 1);
}
