//! [`BladeAttachment`]: an entity that follows a point of a blade, and the system that
//! moves it.

use bevy::prelude::*;

use crate::pose::BladePose;

/// Makes its entity follow a point on a blade's segment every tick: a flower on the tip,
/// a butterfly, a dew-drop emitter.
///
/// The plugin writes the entity's `Transform` and `GlobalTransform` in world space, so
/// the entity should have no parent. `offset` is applied in the segment's frame (its
/// local +Y along the segment).
///
/// It is a relationship: the blade lists its attachments in [`BladeAttachments`], and
/// despawning the blade despawns them. To move an attachment to another blade, insert
/// a new `BladeAttachment`.
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Debug)]
#[require(Transform)]
#[relationship(relationship_target = BladeAttachments)]
pub struct BladeAttachment {
    /// The blade entity to follow.
    #[relationship]
    pub blade: Entity,
    /// The segment index, 0 for the one at the root; indices past the last segment mean
    /// the last.
    pub segment: u32,
    /// Where along the segment, 0 at its start joint, 1 at its end.
    pub along: f32,
    /// A transform relative to that point, in the segment's frame.
    pub offset: Transform,
}

impl BladeAttachment {
    /// Follow the tip of `blade`.
    pub fn tip(blade: Entity) -> Self {
        Self {
            blade,
            segment: u32::MAX,
            along: 1.0,
            offset: Transform::IDENTITY,
        }
    }

    /// Follow the start of segment `segment` of `blade`.
    pub fn segment(blade: Entity, segment: u32) -> Self {
        Self {
            blade,
            segment,
            along: 0.0,
            offset: Transform::IDENTITY,
        }
    }

    /// The same attachment, `along` the segment (0 start, 1 end).
    pub fn with_along(mut self, along: f32) -> Self {
        self.along = along;
        self
    }

    /// The same attachment with an offset in the segment's frame.
    pub fn with_offset(mut self, offset: Transform) -> Self {
        self.offset = offset;
        self
    }
}

/// The attachments that follow a blade, kept by Bevy from their [`BladeAttachment`]s
/// (despawned with the blade).
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Debug)]
#[relationship_target(relationship = BladeAttachment, linked_spawn)]
pub struct BladeAttachments(Vec<Entity>);

impl BladeAttachments {
    /// The attachments, in the order they were added.
    pub fn entities(&self) -> &[Entity] {
        &self.0
    }
}

/// Moves attachments to their blade's segment: in parallel when there are enough of them
/// to pay for the tasks (a task scope allocates), on this thread otherwise.
pub(crate) fn follow_blades(
    blades: Query<&BladePose>,
    mut attachments: Query<(&BladeAttachment, &mut Transform, &mut GlobalTransform)>,
) {
    const PARALLEL_FROM: usize = 1024;
    let follow = |(attachment, mut transform, mut global): (
        &BladeAttachment,
        Mut<Transform>,
        Mut<GlobalTransform>,
    )| {
        let Ok(pose) = blades.get(attachment.blade) else {
            return;
        };
        let Some(last) = pose.segment_count().checked_sub(1) else {
            return;
        };
        let i = (attachment.segment as usize).min(last);
        let Some(segment) = pose.segment(i) else {
            return;
        };
        let along = if attachment.along.is_finite() {
            attachment.along
        } else {
            0.0
        };
        let start = pose.joints()[i];
        let end = pose.joints()[i + 1];
        let at = Transform {
            translation: start.lerp(end, along),
            ..segment
        };
        let world = at * attachment.offset;
        if world.translation.is_finite() && world.rotation.is_finite() {
            *transform = world;
            *global = GlobalTransform::from(world);
        }
    };
    if attachments.iter().len() < PARALLEL_FROM {
        attachments.iter_mut().for_each(follow);
    } else {
        attachments.par_iter_mut().for_each(follow);
    }
}
