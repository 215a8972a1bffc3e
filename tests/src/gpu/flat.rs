//! Flat ground: the blades the GPU makes are the CPU's bit for bit, far from the origin
//! and under a density map.

use bevy::prelude::*;
use bevy_grass_wind::field::{BladeId, FieldLayout, GrassField};
use bevy_grass_wind::grass_wind::scatter::FieldSpec;
use bevy_grass_wind::prelude::*;

use super::{Gpu, same_blade};

#[test]
fn the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground() {
    let Some(gpu) =
        Gpu::for_test("gpu::flat::the_gpu_makes_the_cpus_blades_bit_for_bit_on_flat_ground")
    else {
        return;
    };
    let mut app = crate::gpu::shader_app(2.0);
    app.world_mut().spawn(Wind::default());
    // A stripe pattern of density, which thins the field by each blade's own draw.
    let stripes = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(crate::field::image(16, 4, |x, _| (x * 17) as u8));
    let fields: Vec<Entity> = [
        (Vec3::new(1500.0, 3.0, -2500.0), None),
        (Vec3::new(-30.0, 0.0, 12.0), Some(stripes)),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (at, density_map))| {
        let field = GrassField {
            spec: FieldSpec {
                half_size: Vec2::new(7.0, 5.0),
                density: 40.0,
                seed: 0xDEAD_BEEF_0000_0000 + i as u64,
                chunk_size: 4.0,
                ..FieldSpec::default()
            },
            density_map,
            ..GrassField::default()
        };
        app.world_mut()
            .spawn((field, Transform::from_translation(at)))
            .id()
    })
    .collect();
    app.update();
    app.update();
    for field in fields {
        let world = app.world();
        let layout = world.get::<FieldLayout>(field).expect("built");
        let blades = layout.blades();
        let drawn = gpu.field_joints(&app, field);
        let ids: Vec<BladeId> = blades.iter().map(|(id, _)| *id).collect();
        assert_eq!(drawn.ids(), ids, "the GPU's blades are the CPU's");
        let mut exact = (0, 0);
        for (id, blade) in &blades {
            same_blade(&drawn.blade(*id).expect("made"), blade, &mut exact);
        }
        eprintln!(
            "flat field at {}: {} blades, {} of {} values bit for bit the CPU's on {}",
            layout.center,
            blades.len(),
            exact.0,
            exact.1,
            gpu.adapter
        );
        assert_eq!(exact.0, exact.1, "on flat ground every value is the CPU's");
        assert!(blades.len() > 1000, "{} blades", blades.len());
    }
}
