//! Bad values through the running app, set by ordinary code and through reflection as an
//! inspector does: every public component and resource a game writes, with NaN, ±∞, 0,
//! negative, −0.0, tiny, huge values, 0 and 10⁶ segments, empty layer lists, zero and
//! vertical directions. For each: no panic; no NaN or infinity in any pose, attachment,
//! patch mesh vertex or GPU wind upload; each fault reported once, not every frame; a
//! faulty blade stands straight, and poses as before on the first tick after the value
//! is put back.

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
            Wind::steady(0.6).with_region(WindRegion::sphere(3.0, 1.0).radial()),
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
                half_extents: Vec2::splat(2.0),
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

/// Sets `path` of component `T` on `entity` to `value` through reflection, as an
/// inspector does: the registry's `ReflectComponent` reads the component, the path is
/// set on a copy, and the copy is inserted back (which is also how an immutable
/// component, such as a relationship, is edited).
fn set_reflected<T: Component + Reflect>(
    world: &mut World,
    entity: Entity,
    path: &str,
    value: &dyn PartialReflect,
) {
    let registry = world.resource::<AppTypeRegistry>().clone();
    let registry = registry.read();
    let reflect = registry
        .get_type_data::<ReflectComponent>(std::any::TypeId::of::<T>())
        .expect("registered for reflection");
    let mut copy = reflect
        .reflect(world.entity(entity))
        .expect("the entity has the component")
        .reflect_clone()
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    copy.reflect_path_mut(path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .try_apply(value)
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    reflect.insert(
        &mut world.entity_mut(entity),
        copy.as_partial_reflect(),
        &registry,
    );
}

const FLOATS: [f32; 8] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    0.0,
    -1.0,
    -0.0,
    1e-30,
    1e30,
];

/// One bad value: a name, and how to set it.
type Case = (String, Box<dyn Fn(&mut World, &Scene)>);

fn cases() -> Vec<Case> {
    let mut cases: Vec<Case> = Vec::new();
    for v in FLOATS {
        for path in ["height", "stiffness"] {
            cases.push((
                format!("Blade.{path} = {v} (reflected)"),
                Box::new(move |w, s| set_reflected::<Blade>(w, s.blade, path, &v)),
            ));
        }
        cases.push((
            format!("Blade.influence = Power({v})"),
            Box::new(move |w, s| {
                w.get_mut::<Blade>(s.blade).expect("blade").influence = Influence::Power(v);
            }),
        ));
        cases.push((
            format!("Blade.influence = PowerPlusLinear({v})"),
            Box::new(move |w, s| {
                w.get_mut::<Blade>(s.blade).expect("blade").influence =
                    Influence::PowerPlusLinear(v);
            }),
        ));
        let d = f64::from(v);
        for path in ["0.strength", "0.mean", "0.wave_speed"] {
            cases.push((
                format!("Wind.{path} = {d} (reflected)"),
                Box::new(move |w, s| set_reflected::<Wind>(w, s.wind, path, &d)),
            ));
        }
        for path in ["0.noise.layers[0].weight", "0.noise.layers[0].step"] {
            cases.push((
                format!("Wind.{path} = {d} (reflected)"),
                Box::new(move |w, s| set_reflected::<Wind>(w, s.wind, path, &d)),
            ));
        }
        cases.push((
            format!("local Wind region radius and falloff = {v}"),
            Box::new(move |w, s| {
                w.get_mut::<Wind>(s.local).expect("local").region =
                    Some(WindRegion::sphere(v, v).radial());
            }),
        ));
        cases.push((
            format!("local Wind box half extents = {v}"),
            Box::new(move |w, s| {
                w.get_mut::<Wind>(s.local).expect("local").region =
                    Some(WindRegion::cuboid(Vec3::splat(v), 1.0));
            }),
        ));
        cases.push((
            format!("Wind.direction = ({v}, 0, {v})"),
            Box::new(move |w, s| {
                w.get_mut::<Wind>(s.wind).expect("wind").direction = Vec3::new(v, 0.0, v);
            }),
        ));
        for path in ["along", "offset.translation.y", "offset.scale.x"] {
            cases.push((
                format!("BladeAttachment.{path} = {v} (reflected)"),
                Box::new(move |w, s| set_reflected::<BladeAttachment>(w, s.flower, path, &v)),
            ));
        }
        for path in ["width", "tip_width"] {
            cases.push((
                format!("BladeLook.{path} = {v} (reflected)"),
                Box::new(move |w, s| set_reflected::<BladeLook>(w, s.blade, path, &v)),
            ));
        }
        cases.push((
            format!("GrassPatch.roughness = {v} (reflected)"),
            Box::new(move |w, s| set_reflected::<GrassPatch>(w, s.patch, "roughness", &v)),
        ));
        for path in ["translation.x", "scale.y", "scale"] {
            cases.push((
                format!("the blade's Transform.{path} = {v}"),
                Box::new(move |w, s| {
                    let mut t = w.get_mut::<Transform>(s.blade).expect("transform");
                    match path {
                        "translation.x" => t.translation.x = v,
                        "scale.y" => t.scale.y = v,
                        _ => t.scale = Vec3::splat(v),
                    }
                }),
            ));
        }
        cases.push((
            format!("the local wind's Transform.translation = {v}"),
            Box::new(move |w, s| {
                w.get_mut::<Transform>(s.local)
                    .expect("transform")
                    .translation = Vec3::splat(v);
            }),
        ));
        cases.push((
            format!("GrassClock::Manual({d})"),
            Box::new(move |w, _| *w.resource_mut::<GrassClock>() = GrassClock::Manual(d)),
        ));
        cases.push((
            format!("GrassClock::Offset({d})"),
            Box::new(move |w, _| *w.resource_mut::<GrassClock>() = GrassClock::Offset(d)),
        ));
        for (name, set) in [
            (
                "density",
                (|f: &mut FieldSpec, v: f32| f.density = v) as fn(&mut FieldSpec, f32),
            ),
            ("half_extents", |f, v| f.half_extents = Vec2::splat(v)),
            ("chunk_size", |f, v| f.chunk_size = v),
            ("height", |f, v| f.height = v..1.0),
            ("width", |f, v| f.width = 0.01..v),
            ("stiffness", |f, v| f.stiffness = v..v),
            ("exponent", |f, v| f.exponent = 1.0..v),
        ] {
            cases.push((
                format!("GrassField.spec.{name} = {v}"),
                Box::new(move |w, s| {
                    set(
                        &mut w.get_mut::<GrassField>(s.field).expect("field").spec,
                        v,
                    );
                }),
            ));
        }
        for path in [
            "spec.density",
            "spec.half_extents.x",
            "spec.chunk_size",
            "tip_width",
        ] {
            cases.push((
                format!("GrassField.{path} = {v} (reflected)"),
                Box::new(move |w, s| set_reflected::<GrassField>(w, s.field, path, &v)),
            ));
        }
        cases.push((
            format!("GrassField.spec.height = {v}..1 (reflected)"),
            Box::new(move |w, s| {
                set_reflected::<GrassField>(w, s.field, "spec.height", &(v..1.0f32));
            }),
        ));
        cases.push((
            format!("GrassField.tip_width and fade = {v}"),
            Box::new(move |w, s| {
                let mut f = w.get_mut::<GrassField>(s.field).expect("field");
                f.tip_width = v;
                f.fade_start = Some(v);
                f.fade_distance = v;
            }),
        ));
    }
    for n in [0u32, 1_000_000, u32::MAX] {
        cases.push((
            format!("Blade.segments = {n} (reflected)"),
            Box::new(move |w, s| set_reflected::<Blade>(w, s.blade, "segments", &n)),
        ));
        cases.push((
            format!("GrassField.spec.segments = {n}"),
            Box::new(move |w, s| {
                w.get_mut::<GrassField>(s.field)
                    .expect("field")
                    .spec
                    .segments = n
            }),
        ));
        cases.push((
            format!("BladeAttachment.segment = {n} (reflected)"),
            Box::new(move |w, s| set_reflected::<BladeAttachment>(w, s.flower, "segment", &n)),
        ));
    }
    for (name, d) in [
        ("zero", Vec3::ZERO),
        ("vertical", Vec3::Y),
        ("NaN", Vec3::NAN),
    ] {
        cases.push((
            format!("Wind.direction {name} (reflected)"),
            Box::new(move |w, s| set_reflected::<Wind>(w, s.wind, "0.direction", &d)),
        ));
    }
    cases.push((
        "Wind.noise.layers = [] (reflected)".into(),
        Box::new(|w, s| {
            w.get_mut::<Wind>(s.wind)
                .expect("wind")
                .noise
                .layers
                .clear();
        }),
    ));
    cases.push((
        "BladeAttachment.blade = a despawned blade".into(),
        Box::new(|w, s| {
            let gone = w.spawn(Blade::default()).id();
            w.despawn(gone);
            w.entity_mut(s.flower).insert(BladeAttachment::tip(gone));
        }),
    ));
    cases.push((
        "Scatter with bad values spawned into the patch".into(),
        Box::new(|w, s| {
            let scatter = Scatter {
                count: 20,
                half_extents: Vec2::NAN,
                height: f32::NAN..f32::INFINITY,
                segments: 0..=0,
                stiffness: -1.0..f32::NAN,
                influence: Influence::Power(f32::NAN),
                color_variation: f32::INFINITY,
                ..Scatter::default()
            };
            let mut commands = w.commands();
            scatter.spawn(&mut commands, s.patch, Vec3::ZERO);
            w.flush();
        }),
    ));
    cases
}

#[test]
fn bad_values_everywhere_never_panic_leave_a_nan_or_repeat_a_report() {
    // Its warnings are counted: alone, so no other test's land among them (a thread
    // waiting on Bevy's task pool runs other apps' systems too).
    if !grass_wind_tests::in_own_process(
        "bad_input::bad_values_everywhere_never_panic_leave_a_nan_or_repeat_a_report",
    ) {
        return;
    }
    let (mut faulted, mut forced) = (0, 0);
    for (name, set) in cases() {
        let mut app = crate::field::app_with(2.5, GrassPatchPlugin);
        let (warnings, _guard) = Warnings::capture(&mut app);
        let s = scene(&mut app);
        app.update();
        app.update();
        assert_all_finite(app.world_mut(), &format!("{name}, before"));
        let saved = (
            app.world().get::<Blade>(s.blade).cloned(),
            app.world().get::<Transform>(s.blade).copied(),
            app.world().get::<Wind>(s.wind).cloned(),
            app.world().get::<Wind>(s.local).cloned(),
            app.world().get::<Transform>(s.local).copied(),
            *app.world().resource::<GrassClock>(),
        );
        let before = app
            .world()
            .get::<BladePose>(s.blade)
            .expect("posed")
            .clone();
        warnings.0.lock().expect("warnings").clear();

        set(app.world_mut(), &s);
        for _ in 0..6 {
            app.update();
            assert_all_finite(app.world_mut(), &name);
        }
        // Reported once each, not every frame.
        let logged = warnings.logged();
        let mut seen = std::collections::HashMap::<&str, usize>::new();
        for w in &logged {
            *seen.entry(w.as_str()).or_default() += 1;
        }
        assert!(
            seen.values().all(|&n| n == 1),
            "{name}: repeated reports {seen:?}"
        );
        // A fault that is not a blade's (a wind's, the clock's, a field's, an
        // attachment's) is one warning, whatever it breaks downstream; one the model
        // refuses is never silent.
        let world = app.world();
        let wind_fault = [s.wind, s.local].into_iter().any(|e| {
            let at = world.get::<GlobalTransform>(e).map(|t| t.translation());
            world
                .get::<Wind>(e)
                .is_some_and(|w| at.is_none_or(|at| w.resolve(at).is_err()))
        });
        let clock_fault = world.resource::<GrassClock>().seconds(2.5).is_none();
        let field = world.get::<GrassField>(s.field).expect("the field");
        let field_fault = field.spec.validate().is_err() || field.checked_lod().is_err();
        let not_a_blade = [
            "Wind",
            "local Wind",
            "the local wind",
            "GrassClock",
            "GrassField",
            "BladeAttachment",
        ]
        .iter()
        .any(|p| name.starts_with(p));
        if not_a_blade {
            assert!(
                logged.len() <= 1,
                "{name}: {} warnings for one fault: {logged:?}",
                logged.len()
            );
        }
        for (fault, what) in [
            (wind_fault, "Wind on"),
            (clock_fault, "GrassClock"),
            (field_fault, "GrassField on"),
        ] {
            if fault {
                assert!(
                    logged.len() == 1 && logged[0].contains(what),
                    "{name}: the fault is not one warning naming {what:?}: {logged:?}"
                );
            }
        }
        // A field whose spec is refused draws nothing.
        if field.spec.validate().is_err() {
            let chunks = world
                .get::<bevy_grass_wind::field::FieldChunks>(s.field)
                .map_or(0, |c| c.entities().len());
            assert_eq!(chunks, 0, "{name}: a refused field spawned chunks");
        }
        // A value the blade's own checks refuse is never cleaned up in silence: the
        // blade is faulty, for that value.
        if let Some(Err(refused)) = app.world().get::<Blade>(s.blade).map(Blade::shape) {
            forced += 1;
            let pose = app.world().get::<BladePose>(s.blade).expect("posed");
            let fault = pose.fault().map(|f| f.error().field.clone());
            assert_eq!(
                fault.as_deref(),
                Some(refused.field.as_str()),
                "{name}: refused ({refused}) but not a fault of it"
            );
        }
        // A faulty blade is reported (once, above, and by one warning in all), and
        // stands straight along its transform's up (or has no pose).
        if let Some(pose) = app.world().get::<BladePose>(s.blade)
            && pose.fault().is_some()
        {
            let named = format!("Blade on {}", s.blade);
            assert!(
                logged.iter().any(|w| w.contains(&named)),
                "{name}: not reported: {logged:?}"
            );
            assert!(
                logged.len() <= 1,
                "{name}: {} warnings for one blade fault: {logged:?}",
                logged.len()
            );
        }
        if let Some(pose) = app.world().get::<BladePose>(s.blade)
            && pose.fault().is_some()
            && pose.joints().len() > 1
        {
            let root = pose.joints()[0];
            let up = (pose.joints()[1] - root).normalize_or_zero();
            for j in &pose.joints()[1..] {
                let along = (*j - root).normalize_or_zero();
                assert!(
                    along.dot(up) > 1.0 - 1e-5,
                    "{name}: a faulty blade is not straight"
                );
            }
        }
        if app
            .world()
            .get::<BladePose>(s.blade)
            .is_some_and(|p| p.fault().is_some())
        {
            faulted += 1;
        }
        // Put back: the blade poses as before, and as its untouched twin, on the next
        // tick (the twin, always the same blade, tells a fault from a changed wind).
        let world = app.world_mut();
        let (blade, transform, wind, local, local_at, clock) = saved.clone();
        if let (Some(b), Some(t)) = (blade, transform) {
            world.entity_mut(s.blade).insert((b, t));
        }
        if let Some(w) = wind {
            world.entity_mut(s.wind).insert(w);
        }
        if let (Some(w), Some(t)) = (local, local_at) {
            world.entity_mut(s.local).insert((w, t));
        }
        *world.resource_mut::<GrassClock>() = clock;
        // Right after one update, as the README says.
        app.update();
        let world = app.world();
        let after = world.get::<BladePose>(s.blade).expect("posed again");
        let twin = world.get::<BladePose>(s.twin).expect("the twin");
        assert!(
            after.fault().is_none(),
            "{name}: still faulty once put back"
        );
        assert_eq!(
            after.joints(),
            twin.joints(),
            "{name}: not posed as its twin"
        );
        assert_eq!(
            after.joints(),
            before.joints(),
            "{name}: not posed as before"
        );
    }
    // The sweep did reach the faults it is about (heights, stiffness, curves, segments
    // and transforms out of range), and every value the blade's checks refuse faulted it.
    assert!(faulted >= 25, "only {faulted} cases faulted the blade");
    assert!(
        forced >= 20,
        "only {forced} cases were refused by the blade's checks"
    );
}
