//! [`FieldDraws`]: what the field cull made this frame, which the draws, the readback
//! and the tests read.

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::render_resource::{BindGroup, Buffer};
use bevy::render::sync_world::MainEntity;

use super::kept::{KeptBindGroup, KeptBuffer, KeptFor};

/// The bytes of one chunk's indirect draw for one view: index count, instance count,
/// first index, base vertex, first instance.
pub(super) const ARGS_BYTES: u64 = 20;

/// The draws a slot has in a view's row: its near and far level as the camera draws
/// them, then the same as its shadow maps draw them (the casters alone, which lead each
/// level's range of kept blades).
pub const SLOT_DRAWS: u32 = 4;

/// One field's cull buffers, kept from frame to frame: its list (its chunks, the views
/// and their order) and its chunks' counts, and the bind group of them.
#[derive(Default)]
pub(super) struct CullKept {
    pub list: KeptBuffer,
    pub wanted: KeptBuffer,
    pub bind: KeptBindGroup,
}

/// The draws the field cull makes this frame, in the render world, which
/// [`DrawFieldChunk`](super::draw::DrawFieldChunk) reads: the draws' buffer, each view's row in
/// it, and each chunk entity's draw in a row.
#[derive(Resource, Default)]
pub struct FieldDraws {
    /// Each view's row, and whether it is a shadow map (which draws the casters alone).
    pub(super) views: HashMap<Entity, (u32, bool)>,
    /// Each chunk entity's draw in a row, and its field.
    pub(super) chunks: HashMap<MainEntity, (u32, Entity)>,
    /// Draws a view has: [`SLOT_DRAWS`] for each slot of every field.
    pub(super) stride: u32,
    pub(super) args: KeptBuffer,
    /// Bind groups and dispatch sizes (chunks, views), made in `PrepareBindGroups`.
    pub(super) ready: Vec<(BindGroup, [u32; 2])>,
    /// The fields (their places in this frame's work) whose lists were written this
    /// frame, until the bind groups are made.
    pub(super) pending: Vec<usize>,
    /// Each field's list and counts' buffers and its bind group, kept while it is culled.
    pub(super) kept: KeptFor<Entity, CullKept>,
    /// The fields whose cull runs this frame.
    pub(super) culled: Vec<Entity>,
    /// The fields said to be past the draws' room.
    pub(super) reported: bevy::platform::collections::HashSet<Entity>,
    /// The rows this frame: one a camera.
    pub(super) rows: u32,
    /// Each camera's row (its main view's).
    pub(super) cameras: HashMap<MainEntity, u32>,
    /// Each field's first draw in a row.
    pub(super) bases: HashMap<Entity, u32>,
    /// The cull's counters this frame (`FieldDrawn::counts`), whose word
    /// [`POSED_WORD`](crate::field::drawn::POSED_WORD) the frame's stats copy.
    pub(super) counts: Option<Buffer>,
}

impl FieldDraws {
    /// The draws' buffer: five `u32`s a draw (index count, instance count, first index,
    /// base vertex, first instance), a row of draws a view.
    pub fn args(&self) -> Option<&Buffer> {
        self.args.get()
    }

    /// The row of the main view of the camera `camera` (a main-world entity), if the
    /// cull keeps blades for it this frame.
    pub(super) fn camera_row(&self, camera: MainEntity) -> Option<u32> {
        self.cameras.get(&camera).copied()
    }

    /// The draws a row has, and field `field`'s first among them, if its cull runs
    /// this frame.
    pub(super) fn field_draws(&self, field: Entity) -> Option<(u32, u32)> {
        self.culled
            .contains(&field)
            .then(|| Some((self.stride, *self.bases.get(&field)?)))
            .flatten()
    }

    /// Where in [`args`](Self::args) the draw of `chunk` for `view` (render-world
    /// entities) is, if the cull made one this frame.
    pub fn offset(&self, view: Entity, chunk: MainEntity) -> Option<u64> {
        let (row, shadow) = *self.views.get(&view)?;
        let (draw, _) = *self.chunks.get(&chunk)?;
        let draw = draw + if shadow { 2 } else { 0 };
        Some((u64::from(row) * u64::from(self.stride) + u64::from(draw)) * ARGS_BYTES)
    }
}
