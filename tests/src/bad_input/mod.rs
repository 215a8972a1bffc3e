//! Bad values through the running app, set by ordinary code and through reflection as an
//! inspector does: every public component and resource a game writes, with NaN, ±∞, 0,
//! negative, −0.0, tiny, huge values, 0 and 10⁶ segments, empty layer lists, zero and
//! vertical directions. For each: no panic; no NaN or infinity in any pose, attachment,
//! patch mesh vertex or GPU wind upload; each fault reported once, not every frame; a
//! faulty blade stands straight, and poses as before on the first tick after the value
//! is put back.

mod sweep;
mod values;

use std::sync::{Arc, Mutex};

use bevy::ecs::reflect::ReflectComponent;
use bevy::log::tracing;
use bevy::log::tracing_subscriber::{self, Layer, layer::SubscriberExt};
use bevy::mesh::VertexAttributeValues;
use bevy::prelude::*;
use bevy::reflect::{GetPath, PartialReflect};
use bevy::render::storage::ShaderBuffer;
use bevy_grass_wind::field::{FieldWinds, GrassField};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::patch::{BladeLook, GrassPatch, GrassPatchPlugin, InPatch, Scatter};
use bevy_grass_wind::prelude::*;

/// The warnings logged on this thread.
#[derive(Clone, Default)]
pub(crate) struct Warnings(pub(crate) Arc<Mutex<Vec<String>>>);

impl Warnings {
    /// Collects the warnings of this thread until the guard is dropped, and runs every
    /// schedule of `app` on this thread so that its systems' warnings are among them.
    pub(crate) fn capture(app: &mut App) -> (Self, tracing::subscriber::DefaultGuard) {
        let warnings = Warnings::default();
        let subscriber = tracing_subscriber::registry().with(warnings.clone());
        let guard = tracing::subscriber::set_default(subscriber);
        for (_, schedule) in app.world_mut().resource_mut::<Schedules>().iter_mut() {
            schedule.set_executor(bevy::ecs::schedule::SingleThreadedExecutor::new());
        }
        (warnings, guard)
    }

    /// The warnings collected so far.
    pub(crate) fn logged(&self) -> Vec<String> {
        self.0.lock().expect("warnings").clone()
    }
}

impl<S: tracing::Subscriber> Layer<S> for Warnings {
    fn on_event(&self, event: &tracing::Event<'_>, _: tracing_subscriber::layer::Context<'_, S>) {
        if *event.metadata().level() > tracing::Level::WARN {
            return;
        }
        struct Message(String);
        impl tracing::field::Visit for Message {
            fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
                if field.name() == "message" {
                    self.0 = format!("{value:?}");
                }
            }
        }
        let mut message = Message(String::new());
        event.record(&mut message);
        self.0.lock().expect("warnings").push(message.0);
    }
}

/// The entities the sweep writes to, and a twin of the blade that is never touched.
struct Scene {
    blade: Entity,
    twin: Entity,
    wind: Entity,
    local: Entity,
    flower: Entity,
    patch: Entity,
    field: Entity,
}

fn scene(app: &mut App) -> Scene {
    let world = app.world_mut();
    let wind = world.spawn(Wind::default().with_wave_speed(4.0)).id();
    let local = world
        .spawn((
            Wind::steady(0.6).with_region(WindRegion::sphere(3.0, 1.0).with_radial(true)),
            Transform::from_xyz(1.0, 0.0, 0.5),
        ))
        .id();
    let patch = world.spawn(GrassPatch::default()).id();
    let blade = world
        .spawn((
            Blade::new(1.2, 6).with_influence(Influence::Power(2.0)),
            Transform::from_xyz(0.5, 0.0, 0.0),
            BladeLook::default(),
            InPatch(patch),
        ))
        .id();
    let twin = world
        .spawn((
            Blade::new(1.2, 6).with_influence(Influence::Power(2.0)),
            Transform::from_xyz(0.5, 0.0, 0.0),
        ))
        .id();
    let flower = world.spawn(BladeAttachment::tip(blade)).id();
    let field = world
        .spawn(GrassField {
            spec: FieldSpec {
                half_size: Vec2::splat(2.0),
                density: 20.0,
                chunk_size: 2.0,
                ..FieldSpec::default()
            },
            ..GrassField::default()
        })
        .id();
    Scene {
        blade,
        twin,
        wind,
        local,
        flower,
        patch,
        field,
    }
}

/// Every number the plugin wrote is finite: poses, attachments, patch meshes, the GPU
/// wind upload.
fn assert_all_finite(world: &mut World, what: &str) {
    let mut poses = world.query::<(Entity, &BladePose)>();
    for (e, pose) in poses.iter(world) {
        assert!(
            pose.joints().iter().all(|j| j.is_finite())
                && pose
                    .segments()
                    .iter()
                    .all(|s| s.translation.is_finite() && s.rotation.is_finite()),
            "{what}: the pose of {e} is not finite"
        );
    }
    let mut placed =
        world.query_filtered::<(&Transform, &GlobalTransform), With<BladeAttachment>>();
    for (t, g) in placed.iter(world) {
        assert!(
            t.translation.is_finite() && t.rotation.is_finite() && g.translation().is_finite(),
            "{what}: an attachment is not finite"
        );
    }
    for (_, mesh) in world.resource::<Assets<Mesh>>().iter() {
        if let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        {
            assert!(
                p.iter().flatten().all(|v| v.is_finite()),
                "{what}: a mesh vertex is not finite"
            );
        }
    }
    let winds = world.resource::<FieldWinds>();
    let buffers = world.resource::<Assets<ShaderBuffer>>();
    let words = |h: &Handle<ShaderBuffer>| -> Vec<f32> {
        let data = buffers
            .get(h)
            .and_then(|b| b.data.clone())
            .unwrap_or_default();
        data.chunks_exact(4)
            .map(|w| f32::from_le_bytes([w[0], w[1], w[2], w[3]]))
            .collect()
    };
    // Each wind's floats (80 bytes: words 0–2, 4–8, 8–13); each layer's (words 0–2);
    // every hash. The scene always has winds with layers, so none of these is empty.
    let count = buffers
        .get(&winds.count)
        .and_then(|b| b.data.clone())
        .and_then(|d| {
            d.get(..4)
                .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
        })
        .unwrap_or(0) as usize;
    assert!(count > 0, "{what}: no GPU wind uploaded");
    let layers = winds.layer_count() as usize;
    assert!(layers > 0, "{what}: no GPU layer uploaded");
    assert!(
        words(&winds.hashes).len() >= 2 * layers,
        "{what}: fewer GPU hashes than the layers need"
    );
    for (i, wind) in words(&winds.winds).chunks_exact(20).take(count).enumerate() {
        for k in [0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13] {
            assert!(
                wind[k].is_finite(),
                "{what}: GPU wind {i}, word {k} = {}",
                wind[k]
            );
        }
    }
    for (i, layer) in words(&winds.layers)
        .chunks_exact(8)
        .take(layers)
        .enumerate()
    {
        assert!(
            layer[..3].iter().all(|v| v.is_finite()),
            "{what}: GPU layer {i}"
        );
    }
    assert!(
        words(&winds.hashes).iter().all(|v| v.is_finite()),
        "{what}: a GPU hash"
    );
}
