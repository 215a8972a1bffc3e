//! Anchors: a CPU twin of a drawn blade, posed as it and carrying attachments.

use super::*;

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
            |In((field, id)): In<(Entity, BladeId)>, fields: FieldBlades| {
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
