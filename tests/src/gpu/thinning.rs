//! Thinning with distance, read back from the field's own shader: the scale
//! `field_blade_scale` gives each blade's width, near level and far, at 16 distances
//! through the LOD band and the fade, is the CPU's [`GrassField::blade_scale`], which is
//! written from the rules (exactly one level draws a blade the far level has; the others
//! shrink away one by one; the survivors widen by 1 over the share left).

use bevy::prelude::*;
use bevy_grass_wind::field::{BladeId, FieldLayout, FieldLod, GrassField};

use super::Gpu;

#[test]
fn each_blade_is_thinned_widened_and_faded_as_the_cpu_says() {
    let Some(gpu) =
        Gpu::for_test("gpu::thinning::each_blade_is_thinned_widened_and_faded_as_the_cpu_says")
    else {
        return;
    };
    let lod = FieldLod {
        distance: 3.0,
        margin: 4.0,
        blades: 0.4,
        segments: 2,
    };
    let looks = [
        (Some(lod), Some(8.0)),
        (Some(FieldLod { margin: 0.0, ..lod }), Some(4.0)),
        (None, Some(5.0)),
    ];
    let (app, fields) = super::row_app(
        looks
            .into_iter()
            .enumerate()
            .map(|(i, (lod, fade_start))| GrassField {
                lod,
                fade_start,
                fade_distance: 3.0,
                ..super::small_field(900 + i as u64, 4)
            })
            .collect(),
    );
    for field in fields {
        let world = app.world();
        let spec = world.get::<GrassField>(field).expect("a field");
        let ids: Vec<BladeId> = world
            .get::<FieldLayout>(field)
            .expect("built")
            .blades()
            .into_iter()
            .map(|(id, _)| id)
            .collect();
        let drawn = gpu.field_joints(&app, field);
        let (mut values, mut flipped, mut worst) = (0usize, 0usize, 0.0f32);
        let (mut switched, mut shrinking, mut widened) = (0, 0, 0);
        for &id in &ids {
            for level in 0..2 {
                let got = drawn.scales(id, level);
                for (k, &d) in drawn.distances.iter().enumerate() {
                    let want = spec.blade_scale(id, level, d);
                    values += 1;
                    if (got[k] > 0.0) != (want > 0.0) {
                        // At a blade's own threshold one rounding of the band's progress
                        // may tip it: counted, and bounded below.
                        flipped += 1;
                        continue;
                    }
                    let error = (got[k] - want).abs() / want.max(1.0);
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-5,
                        "{:?} blade {id:?} level {level} at {d}: shader {}, CPU {want}",
                        spec.lod,
                        got[k]
                    );
                    if level == 1 && want > 0.0 && spec.blade_scale(id, 0, d) == 0.0 {
                        switched += 1;
                    }
                    if want > 0.0 && want < 0.99 {
                        shrinking += 1;
                    }
                    if want > 1.01 {
                        widened += 1;
                    }
                }
            }
        }
        eprintln!(
            "thinning, lod {:?}, fade {:?}: {} blades, {values} scales, worst {worst:e}, \
             {flipped} tipped at a threshold; {switched} drawn far, {shrinking} shrinking, \
             {widened} widened, on {}",
            spec.lod.map(|l| (l.distance, l.margin)),
            spec.fade_start,
            ids.len(),
            gpu.adapter
        );
        assert!(ids.len() > 1000, "{} blades", ids.len());
        assert!(flipped * 1000 <= values, "{flipped} of {values} tipped");
        // The cases mean something: each field thins, and with a LOD switches and widens.
        assert!(shrinking > 100, "{shrinking} shrinking");
        if spec.lod.is_some() {
            assert!(switched > 100 && widened > 100, "{switched} {widened}");
        }
    }
}

/// A density image of floats at the ends of f32 (−MAX and MAX side by side, whose
/// difference overflows): the grid holds its values within ±1e30, so reading between
/// them gives no NaN, and the GPU keeps exactly the blades the CPU keeps, no more.
#[test]
fn a_density_of_extreme_floats_keeps_the_same_blades_on_the_gpu_and_the_cpu() {
    use bevy::asset::RenderAssetUsages;
    use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
    use bevy_grass_wind::prelude::Wind;
    let Some(gpu) = Gpu::for_test(
        "gpu::thinning::a_density_of_extreme_floats_keeps_the_same_blades_on_the_gpu_and_the_cpu",
    ) else {
        return;
    };
    let (w, h) = (8u32, 4u32);
    let data: Vec<u8> = (0..w * h)
        .flat_map(|k| {
            let v = match k % 3 {
                0 => -f32::MAX,
                1 => f32::MAX,
                _ => 0.5,
            };
            v.to_le_bytes()
        })
        .collect();
    let image = Image::new(
        Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::R32Float,
        RenderAssetUsages::all(),
    );
    let mut app = crate::gpu::shader_app(2.0);
    app.world_mut().spawn(Wind::default());
    let map = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    let field = app
        .world_mut()
        .spawn(GrassField {
            density_map: Some(map),
            ..super::small_field(77, 3)
        })
        .id();
    app.update();
    app.update();
    let layout = app.world().get::<FieldLayout>(field).expect("built");
    let ids: Vec<BladeId> = layout.blades().into_iter().map(|(id, _)| id).collect();
    let every = {
        let spec = &layout.spec;
        let (cx, cz) = spec.grid();
        u64::from(cx * cz) * u64::from(spec.blades_per_chunk())
    };
    // Some kept, some not: the density means something here.
    assert!(
        ids.len() > 100 && (ids.len() as u64) < every * 9 / 10,
        "{} of {every}",
        ids.len()
    );
    let drawn = gpu.field_joints(&app, field);
    assert_eq!(drawn.ids(), ids, "the GPU keeps the CPU's blades");
}
