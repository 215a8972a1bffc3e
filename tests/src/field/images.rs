//! Density and height images: a density map thins the field, a heightmap raises it,
//! and a field waits for its images.

use super::*;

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
    // Heights: row centers at z = −3.2, −1.6, 0, 1.6, 3.2 hold 0, 0.5, 1, 1.5, 2 m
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
