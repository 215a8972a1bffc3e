//! The bad values of the sweep, each a name and how to set it: by ordinary code, or
//! through reflection as an inspector does.

use super::*;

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
pub(super) type Case = (String, Box<dyn Fn(&mut World, &Scene)>);

pub(super) fn cases() -> Vec<Case> {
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
                    Some(WindRegion::sphere(v, v).with_radial(true));
            }),
        ));
        cases.push((
            format!("local Wind box half size = {v}"),
            Box::new(move |w, s| {
                w.get_mut::<Wind>(s.local).expect("local").region =
                    Some(WindRegion::cuboid(Vec3::splat(2.0 * v), 1.0));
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
            ("half_size", |f, v| f.half_size = Vec2::splat(v)),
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
            "spec.half_size.x",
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
                half_size: Vec2::NAN,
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
