//! The field cull, read back from a real render on whatever Vulkan driver the machine has
//! (in CI the software one, lavapipe): the blades the GPU kept for a camera are the ones
//! the CPU says that camera draws. The CPU's answer comes from its own rules, not from
//! the shader: the blade exists (`FieldLayout::blade`), the camera's fade and level of
//! detail keep it at some level (`GrassField::blade_scale`, the rules the thinning test
//! checks against the shader), and a sphere about its root, its height plus its widened
//! width across, meets the camera's frustum (each half-space of Bevy's `Frustum`, as its
//! `intersects_sphere` tests them, the far plane left out as Bevy culls meshes), widened
//! for a blade that casts a shadow by as far as the camera's lights throw it. A shadow
//! map draws its camera's blades and culls none of its own. Blades within a hair of the
//! frustum's edge may fall either way in f32; they are counted and reported, and no
//! other may differ.
//!
//! Without a driver the test says it did not run; with `GRASS_WIND_REQUIRE_RENDER=1`
//! (which `.ci/run` sets) that is a failure.

mod cameras;
mod drawn;
mod edits;
mod limits;
mod mesh;
mod phases;
mod posed;
mod room;
mod shadows;
mod steady;

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::common::render_env::{NO_DRIVER, not_run, vulkan_driver};
use bevy::camera::RenderTarget;
use bevy::camera::primitives::Frustum;
use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::storage::ShaderBuffer;
use bevy::time::TimeUpdateStrategy;
use bevy_grass_wind::field::{
    BladeId, COUNTS_EVERY, FieldDrawn, FieldLayout, FieldLod, FieldPassSettings, FieldShadows,
    FieldSlots, FieldStats, GrassField, GrassFieldPlugin, MAX_FIELD_VIEWS,
};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

/// A 16 × 16 field with a level of detail and a fade, seen by a perspective camera from
/// one side, looking across it: part of it is out of the view, part thinned, part far.
fn app(settings: FieldPassSettings) -> (App, Entity, Entity) {
    app_with(settings, None)
}

/// An app with the real renderer and the grass plugins, its clock at `t` and 16 ms a
/// frame. The render world stays in the app (not on a thread of its own), so the tests
/// can read what the render world's systems made.
pub(crate) fn render_app(t: f64) -> App {
    render_app_with(t, bevy::render::settings::WgpuSettings::default())
}

/// [`render_app`] on a device made with `settings` (its limits, say).
pub(crate) fn render_app_with(t: f64, settings: bevy::render::settings::WgpuSettings) -> App {
    let mut app = App::new();
    app.add_plugins(
        grass_wind_tests::windowless_plugins()
            .set(bevy::render::RenderPlugin {
                render_creation: settings.into(),
                ..default()
            })
            .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>(),
    )
    .add_plugins((GrassWindPlugin::default(), GrassFieldPlugin))
    .insert_resource(GrassClock::Manual(t))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        16,
    )));
    app
}

/// The same, with a sun casting shadows in two cascades and the field's shadows these.
pub(crate) fn app_with(
    settings: FieldPassSettings,
    shadows: Option<FieldShadows>,
) -> (App, Entity, Entity) {
    let mut app = render_app(2.0);
    app.insert_resource(settings);
    if shadows.is_some() {
        app.world_mut().spawn((
            DirectionalLight {
                shadow_maps_enabled: true,
                ..default()
            },
            Transform::from_xyz(3.0, 10.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
            CascadeShadowConfigBuilder {
                num_cascades: 2,
                first_cascade_far_bound: 5.0,
                maximum_distance: 14.0,
                ..default()
            }
            .build(),
        ));
    }
    let target = grass_wind_tests::render_target(app.world_mut(), 96, 64);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            RenderTarget::Image(target.into()),
            Transform::from_xyz(-6.0, 1.2, 7.0).looking_at(Vec3::new(3.0, 0.0, -2.0), Vec3::Y),
        ))
        .id();
    app.world_mut().spawn(Wind::default());
    let field = app
        .world_mut()
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(8.0),
                density: 40.0,
                chunk_size: 2.0,
                seed: 515,
                ..FieldSpec::default()
            },
            lod: Some(FieldLod {
                distance: 5.0,
                margin: 2.0,
                blades: 0.4,
                segments: 2,
            }),
            fade_start: Some(9.0),
            fade_distance: 3.0,
            shadows: shadows.unwrap_or_default(),
            ..GrassField::default()
        })
        .id();
    app.finish();
    app.cleanup();
    (app, camera, field)
}

/// The words of a buffer, read back once.
pub(crate) fn read_words(app: &mut App, buffers: &[Handle<ShaderBuffer>]) -> Vec<Vec<u32>> {
    let slots: Vec<Arc<Mutex<Option<Vec<u32>>>>> = buffers.iter().map(|_| Arc::default()).collect();
    for (buffer, slot) in buffers.iter().zip(&slots) {
        let slot = slot.clone();
        app.world_mut()
            .spawn(Readback::buffer(buffer.clone()))
            .observe(move |event: On<ReadbackComplete>, mut commands: Commands| {
                let words = event
                    .data
                    .chunks_exact(4)
                    .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                    .collect();
                // The first frame's copy only: both buffers from the same frame.
                let mut slot = slot.lock().expect("slot");
                if slot.is_none() {
                    *slot = Some(words);
                }
                commands.entity(event.entity).despawn();
            });
    }
    for _ in 0..100 {
        app.update();
        if slots.iter().all(|s| s.lock().expect("slot").is_some()) {
            return slots
                .iter()
                .map(|s| s.lock().expect("slot").take().expect("read"))
                .collect();
        }
    }
    panic!("no readback in 100 frames");
}

/// What the CPU says a camera keeps of the chunks in `cells`: the blades that exist, that
/// the camera at `eye` keeps at some level, and whose sphere is inside each of `planes`
/// (a frustum's half-spaces), the sphere of a blade whose shadow the field's shadow range
/// keeps widened by `reach` of its height (how far the camera's lights throw shadows);
/// with the blades within a thousandth of their radius of an edge, and how many were out
/// of view and how many thinned.
struct Oracle {
    kept: BTreeSet<(u32, u32, u32)>,
    edge: BTreeSet<(u32, u32, u32)>,
    out_of_view: usize,
    thinned: usize,
}

fn oracle(
    layout: &FieldLayout,
    spec: &GrassField,
    cells: &[(u32, u32)],
    eye: Vec3,
    planes: &[Vec4],
    reach: f32,
) -> Oracle {
    oracle_thrown(layout, spec, cells, (eye, planes), (reach, None))
}

/// [`oracle`] with a caster's sphere widened by `reach` of its height every way and, where
/// there is a sun, swept along its direction by its share of the blade's height (the
/// cull's capsule: a half-space is met where either end of it is).
fn oracle_thrown(
    layout: &FieldLayout,
    spec: &GrassField,
    cells: &[(u32, u32)],
    (eye, planes): (Vec3, &[Vec4]),
    (reach, sun): (f32, Option<(Vec3, f32)>),
) -> Oracle {
    use bevy_grass_wind::grass_wind::scatter::{channel, seed};
    let range = spec.shadows.range().expect("a valid shadow range");
    let casts_at_all = spec.shadows != FieldShadows::Off;
    let mut o = Oracle {
        kept: BTreeSet::new(),
        edge: BTreeSet::new(),
        out_of_view: 0,
        thinned: 0,
    };
    let (light, along) = sun.unwrap_or((Vec3::ZERO, 0.0));
    let inside = |c: Vec3, r: f32, a: f32| {
        planes
            .iter()
            .all(|p| p.dot(c.extend(1.0)) + r + a * p.truncate().dot(light).max(0.0) > 0.0)
    };
    for &cell in cells {
        for index in 0..layout.spec.blades_per_chunk() {
            let id = BladeId { cell, index };
            let Some(blade) = layout.blade(id) else {
                continue;
            };
            let d = blade.root.distance(eye);
            let casts = casts_at_all
                && range.is_none_or(|(start, end)| {
                    let u = seed::unit(seed::draw(spec.spec.blade_key(id), channel::SHADOW));
                    d < start + (end - start) * u
                });
            let scale = (0..2)
                .map(|level| spec.blade_scale(id, level, d))
                .find(|&s| s > 0.0);
            let Some(scale) = scale else {
                o.thinned += 1;
                continue;
            };
            let mut radius = blade.height + blade.width * scale.max(1.0);
            let mut swept = 0.0;
            if casts {
                radius += reach * blade.height;
                swept = along * blade.height;
            }
            let key = (cell.0, cell.1, index);
            let is_in = inside(blade.root, radius, swept);
            if is_in != inside(blade.root, radius * 0.999, swept * 0.999)
                || is_in != inside(blade.root, radius * 1.001, swept * 1.001)
            {
                o.edge.insert(key);
            }
            if is_in {
                o.kept.insert(key);
            } else {
                o.out_of_view += 1;
            }
        }
    }
    o
}

/// The blades the GPU kept in `share` (places in the field's instances), by id.
fn by_id(
    share: &[u32],
    of_slot: &std::collections::HashMap<u32, (u32, u32)>,
    per_chunk: u32,
) -> BTreeSet<(u32, u32, u32)> {
    let ids: Vec<(u32, u32, u32)> = share
        .iter()
        .map(|&k| {
            let cell = *of_slot.get(&(k / per_chunk)).expect("a slot in use");
            (cell.0, cell.1, k % per_chunk)
        })
        .collect();
    let set: BTreeSet<_> = ids.iter().copied().collect();
    assert_eq!(set.len(), ids.len(), "each blade kept once");
    set
}

/// A blade by its id: its cell's X and Z and its index.
type Key = (u32, u32, u32);

/// The blades on one side only, less those at an edge: (the CPU's only, the GPU's only,
/// at an edge and on one side only).
fn differences(cpu: &Oracle, gpu: &BTreeSet<Key>) -> (Vec<Key>, Vec<Key>, usize) {
    let missing = cpu
        .kept
        .difference(gpu)
        .filter(|b| !cpu.edge.contains(*b))
        .copied()
        .collect();
    let extra = gpu
        .difference(&cpu.kept)
        .filter(|b| !cpu.edge.contains(*b))
        .copied()
        .collect();
    let edge = cpu
        .kept
        .symmetric_difference(gpu)
        .filter(|b| cpu.edge.contains(*b))
        .count();
    (missing, extra, edge)
}

/// A camera's eye and the half-spaces of its frustum the cull tests against (the far
/// plane left out, as Bevy culls meshes).
fn camera_planes(world: &mut World, camera: Entity) -> (Vec3, Vec<Vec4>) {
    let mut q = world.query::<(&Frustum, &GlobalTransform)>();
    let (frustum, at) = q.get(world, camera).expect("a camera");
    let planes = frustum.half_spaces[..5]
        .iter()
        .map(|h| h.normal_d())
        .collect();
    (at.translation(), planes)
}

/// The slots in use, by slot: their cells.
fn slots_in_use(
    layout: &FieldLayout,
    slots: &FieldSlots,
) -> std::collections::HashMap<u32, (u32, u32)> {
    let (cx, cz) = layout.spec.grid();
    (0..cz)
        .flat_map(|z| (0..cx).map(move |x| (x, z)))
        .filter_map(|cell| slots.slot(cell).map(|slot| (slot, cell)))
        .collect()
}

/// The kept blades (each its place in its field's instances) and the counters, after
/// the cull has kept blades: read back until it has.
fn kept_and_counts(app: &mut App) -> (Vec<u32>, Vec<u32>) {
    for _ in 0..40 {
        for _ in 0..10 {
            app.update();
        }
        let drawn = app.world().resource::<FieldDrawn>().clone();
        let mut words = read_words(app, &[drawn.buffer.clone(), drawn.counts.clone()]);
        if words[1][0] > 0 {
            let counts = words.pop().expect("counts");
            // Two words a kept blade: its place, then the scale it is drawn at.
            let kept = words
                .pop()
                .expect("kept")
                .iter()
                .step_by(2)
                .copied()
                .collect();
            return (kept, counts);
        }
    }
    panic!("the cull kept no blade for the camera");
}
