//! The field pass's slots: each frame, once Bevy knows what every camera and every shadow
//! sees, each chunk in view gets a slot of its field's instance buffer (its mesh tag),
//! kept while it stays in view, and the field pass (`pass`) poses the blades of the
//! chunks in view, and those alone, into their slots.

use bevy::asset::RenderAssetUsages;
use bevy::camera::primitives::Aabb;
use bevy::camera::visibility::ViewVisibility;
use bevy::mesh::MeshTag;
use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy::render::renderer::RenderDevice;
use bevy::render::storage::ShaderBuffer;

use grass_wind::scatter::seed;

use crate::field::build::{FieldChunkBlades, FieldChunkCell, FieldChunkOf};
use crate::field::layout::FieldLayout;
use crate::field::material::GrassFieldMaterial;
use crate::field::reach::CameraReach;
use crate::field::stream::FieldStats;
use crate::field::support::binding_limit;

pub use crate::field::build::NO_SLOT;

/// The bytes of a blade's instance before its joints: its root and height (`f32`s), its
/// up axis (two 16-bit fractions, octahedral), the patches' width and shade noise at its
/// place, the colour patches' noise there and the share of its height a cut leaves (four
/// 16-bit fractions). The rest of what a blade is (its plant, whether it is dead, its yaw,
/// the draws its width, shade, level of detail, fade, shadow and twist go by) is made
/// again from its key where it is read: a few hashes, not bytes.
pub const INSTANCE_HEAD_BYTES: u64 = 28;

/// The bytes of one blade's instance in a field of `segments` segments, which the field
/// pass makes, poses and lays out once a frame for each blade of a chunk in view, and
/// which the cull and every pass that draws the blade only read:
/// [`INSTANCE_HEAD_BYTES`], then its joints relative to its root over its height (three
/// 16-bit signed fractions a joint, good to 1.5e-5 of the height, from a word of their
/// own). Where `previous` (some view needs motion vectors or reads its blades back:
/// [`FieldLayout::previous`]), the frame before's joints follow in the same form, then
/// its share (4 bytes). Without the previous pose: 36 bytes at 1 segment, 64 at 6, 124
/// at 16; with it, 48, 104 and 224. Whether a blade was posed the frame before is the
/// CPU's to say (the slot held the same chunk), so the instance names no chunk or frame.
pub fn instance_bytes(segments: u32, previous: bool) -> u64 {
    let joints = 4 * (3 * u64::from(segments)).div_ceil(2);
    if previous {
        INSTANCE_HEAD_BYTES + 2 * joints + 4
    } else {
        INSTANCE_HEAD_BYTES + joints
    }
}

/// How much GPU memory the field pass may take. Read each frame; a field made while a
/// value was smaller keeps its buffers until it is built again.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Resource, Default, Debug)]
pub struct FieldPassSettings {
    /// The most bytes of instances one field may keep: its slots are this over
    /// (blades a chunk × [`instance_bytes`]), at least 1, at most 65,535 and at most its
    /// chunks. Default 128 MiB (wgpu's default limit on a storage buffer binding): 103
    /// chunks of the sandbox's meadow (9,000 blades of 6 segments each). Chunks in view
    /// beyond that are not drawn, the farthest first, and this is reported once.
    pub max_instance_bytes: u64,
    /// The blades one camera may draw a frame (its shadow maps draw the same ones), over
    /// every field: the field cull keeps them in the camera's share of
    /// [`FieldDrawn`](crate::field::FieldDrawn), [`DRAWN_BYTES`](crate::field::DRAWN_BYTES) each.
    /// Its chunks are given room nearest first; from the first that does not fit, no
    /// farther chunk is drawn, and this is reported once. Default 524,288 (4 MiB a
    /// camera).
    pub instances_per_view: u32,
    /// The cameras the field cull has room for, 1 to
    /// [`MAX_FIELD_VIEWS`](crate::field::MAX_FIELD_VIEWS). Shadow maps take no room: each
    /// draws the blades of the camera it serves (a point or spot light's, the first
    /// camera's). Default 4. A camera past them draws no field.
    pub views: u32,
    /// Keep the blades' previous pose in their instances whether or not a view needs it
    /// (a motion-vector prepass or [`ReadDrawnBlades`](crate::field::ReadDrawnBlades)
    /// keeps it anyway): for a game's own shader that reads it. Default `false`: an
    /// instance is [`instance_bytes`]`(segments, false)`.
    pub keep_previous: bool,
    /// Pose every blade of every chunk in view, whether or not a camera keeps it: for a
    /// game's own shader that reads the instances of blades no camera draws. Default
    /// `false`: the field pass lays out every such blade's head (its root, height and
    /// up, which the cull reads), and poses by the model only the blades the cull kept
    /// for some camera (each once, however many keep it).
    pub pose_unkept: bool,
}

impl Default for FieldPassSettings {
    fn default() -> Self {
        Self {
            max_instance_bytes: 128 << 20,
            instances_per_view: 1 << 19,
            views: 4,
            keep_previous: false,
            pose_unkept: false,
        }
    }
}

/// A field's slots, kept by the field plugin: which chunk each slot holds, and what the
/// field pass poses this frame.
#[derive(Component, Debug, Clone)]
pub struct FieldSlots {
    /// The chunk number in each slot, `u32` each ([`NO_SLOT`]: none), then each slot's
    /// chunk seed (`grass_wind::scatter::seed::chunk_seed`, 0 for none), bound at 107.
    pub slots: Handle<ShaderBuffer>,
    /// The instances, [`instance_bytes`] each, blades a chunk × slots, bound at 108; only the
    /// GPU writes them.
    pub instances: Handle<ShaderBuffer>,
    /// The field's ground and settings (the material's binding 104).
    pub(crate) ground: Handle<ShaderBuffer>,
    /// Two bits a blade, [`MARKS_PER_WORD`] blades a `u32`, [`mark_words`] words a slot
    /// (binding 118): kept this frame by some camera (set by the cull, cleared by the
    /// field pass before it), and posed the frame before (the field pass's).
    pub(crate) marks: Handle<ShaderBuffer>,
    of_cell: HashMap<(u32, u32), u32>,
    map: Vec<u32>,
    free: Vec<u32>,
    /// How many blades of the chunk in each slot were posed the frame before (0 for a
    /// slot given since).
    posed_before: Vec<u32>,
    /// This frame's chunks to pose: slot, chunk number, blades (its first ones), and how
    /// many of them were posed in that slot the frame before.
    pub(crate) draws: Vec<[u32; 4]>,
    /// Chunks in view this frame that found no slot.
    pub overflow: u32,
    /// The bytes of one blade's instance ([`instance_bytes`]).
    instance: u64,
    reported: bool,
}

/// The blades one `u32` of a field's marks holds (two bits each: kept, posed).
pub(crate) const MARKS_PER_WORD: u32 = 16;

/// The words of marks a slot of `per_chunk` blades takes.
pub(crate) fn mark_words(per_chunk: u32) -> u32 {
    per_chunk.div_ceil(MARKS_PER_WORD)
}

/// How many slots a field of `per_chunk` blades a chunk of `instance` bytes each, of
/// `chunks` chunks, has room for within `budget` bytes and the device's binding `limit`:
/// at most 65,535 and its chunks; and why fewer than the budget asks for, if so. `None`
/// where not even one chunk's instances fit one binding.
fn slot_room(
    (per_chunk, instance, chunks): (u64, u64, u64),
    budget: u64,
    limit: u64,
) -> (Option<u32>, Option<String>) {
    let chunk = per_chunk * instance;
    if chunk > limit {
        return (
            None,
            Some(format!(
                "one chunk's instances take {chunk} bytes ({per_chunk} blades of {instance}), \
                 past the adapter's storage binding limit of {limit} bytes; it is not drawn"
            )),
        );
    }
    let why = (budget > limit).then(|| {
        format!(
            "FieldPassSettings::max_instance_bytes is {budget}, past the adapter's storage \
             binding limit of {limit} bytes; its instances are held to the limit"
        )
    });
    let capacity = (budget.min(limit) / chunk)
        .clamp(1, 65_535)
        .min(chunks.max(1));
    (Some(capacity as u32), why)
}

impl FieldSlots {
    fn new(layout: &FieldLayout, capacity: u32, assets: &mut SlotAssets) -> Self {
        let per_chunk = u64::from(layout.spec.blades_per_chunk().max(1));
        let instance = instance_bytes(layout.spec.segments, layout.previous);
        let map = vec![NO_SLOT; capacity as usize];
        let slots = assets.buffers.add(ShaderBuffer::new(
            &words(&map, layout),
            RenderAssetUsages::default(),
        ));
        let instances = assets.buffers.add(ShaderBuffer::with_size(
            (u64::from(capacity) * per_chunk * instance) as usize,
            RenderAssetUsages::RENDER_WORLD,
        ));
        let marks = assets.buffers.add(ShaderBuffer::with_size(
            (u64::from(capacity) * u64::from(mark_words(per_chunk as u32)) * 4).max(16) as usize,
            RenderAssetUsages::RENDER_WORLD,
        ));
        let mut ground = Handle::default();
        if let Some(mut material) = assets.materials.get_mut(&layout.material) {
            material.extension.slots = slots.clone();
            material.extension.instances = instances.clone();
            material.extension.cameras = assets.cameras.buffer.clone();
            ground = material.extension.ground.clone();
        }
        Self {
            slots,
            instances,
            ground,
            marks,
            of_cell: HashMap::new(),
            posed_before: vec![0; map.len()],
            map,
            free: (0..capacity).rev().collect(),
            instance,
            draws: Vec::new(),
            overflow: 0,
            reported: false,
        }
    }

    /// How many slots the field has.
    pub fn capacity(&self) -> u32 {
        self.map.len() as u32
    }

    /// The slot of the chunk at `cell`, while it is in view.
    pub fn slot(&self, cell: (u32, u32)) -> Option<u32> {
        self.of_cell.get(&cell).copied()
    }

    /// The bytes of GPU memory the slots, the poses and their marks take.
    pub fn gpu_bytes(&self, per_chunk: u32) -> u64 {
        let slots = u64::from(self.capacity());
        let per_chunk = per_chunk.max(1);
        slots * 4
            + slots * u64::from(per_chunk) * self.instance
            + slots * u64::from(mark_words(per_chunk)) * 4
    }

    /// The blades of the chunks in view this frame, whose heads the field pass lays out
    /// (it poses those of them a camera keeps).
    pub fn posed(&self) -> u64 {
        self.draws.iter().map(|d| u64::from(d[2])).sum()
    }
}

/// The slot map as the shaders read it: the chunk number in each slot, then each slot's
/// chunk seed (`seed::chunk_seed`, 0 for an empty slot), so that a vertex makes its
/// blade's key with one hash.
fn words(map: &[u32], layout: &FieldLayout) -> Vec<u8> {
    let columns = layout.spec.grid().0.max(1);
    let field = seed::field_key(layout.spec.seed);
    let seeds = map.iter().map(|&chunk| {
        if chunk == NO_SLOT {
            0
        } else {
            seed::chunk_seed(seed::chunk_key(field, (chunk % columns, chunk / columns)))
        }
    });
    map.iter()
        .copied()
        .chain(seeds)
        .flat_map(u32::to_le_bytes)
        .collect()
}

#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct SlotAssets<'w> {
    buffers: ResMut<'w, Assets<ShaderBuffer>>,
    materials: ResMut<'w, Assets<GrassFieldMaterial>>,
    cameras: Res<'w, crate::field::cameras::FieldCameras>,
    /// The device, whose storage binding limit the instances are held to.
    device: Option<Res<'w, RenderDevice>>,
}

/// A chunk as the slots read it: its field, cell and blades, whether it is in view (and
/// its box and place, to test against the cameras), and its mesh tag.
type SlotChunk<'a> = (
    &'a FieldChunkOf,
    &'a FieldChunkCell,
    &'a FieldChunkBlades,
    (&'a ViewVisibility, Option<&'a Aabb>, &'a GlobalTransform),
    &'a mut MeshTag,
);

/// Gives each chunk in view (of a camera or a shadow, as Bevy's visibility says this
/// frame) a slot and its mesh tag, frees the slots of those gone from view, and lists
/// what the field pass poses. After Bevy's visibility, before extraction.
pub(crate) fn assign_slots(
    mut commands: Commands,
    mut fields: Query<(Entity, Ref<FieldLayout>, Option<&mut FieldSlots>)>,
    mut chunks: Query<SlotChunk>,
    (cameras, reach): (
        Query<(&Camera, &GlobalTransform), With<Camera3d>>,
        CameraReach,
    ),
    settings: Option<Res<FieldPassSettings>>,
    (mut stats, mut assets): (ResMut<FieldStats>, SlotAssets),
    mut reported: Local<HashSet<(Entity, String)>>,
) {
    let (mut posed, mut unposed, mut bytes) = (0, 0, 0);
    let settings = settings.map(|s| *s).unwrap_or_default();
    let eyes: Vec<Vec3> = cameras
        .iter()
        .filter(|(camera, _)| camera.is_active)
        .map(|(_, t)| t.translation())
        .collect();
    // The cells in view of each field, with the blades drawn there: in view of some view
    // (as Bevy's visibility says), and met by some camera's view widened for its lights'
    // shadows (a shadow map draws its camera's blades alone: a chunk only a shadow map
    // sees would draw nothing, and is not posed).
    let throw = reach.reach();
    let mut in_view: HashMap<Entity, HashMap<(u32, u32), u32>> = HashMap::new();
    for (of, cell, blades, (visible, aabb, place), _) in &chunks {
        if visible.get() && aabb.is_none_or(|aabb| reach.sees(aabb, place, throw)) {
            let cells = in_view.entry(of.0).or_default();
            let count = cells.entry(cell.0).or_insert(0);
            *count = (*count).max(blades.0);
        }
    }
    let mut tags: HashMap<Entity, HashMap<(u32, u32), u32>> = HashMap::new();
    for (entity, layout, slots) in &mut fields {
        if !layout.valid {
            // Not drawn: nothing to pose, and the old slots go with their buffers.
            if slots.is_some() {
                commands.entity(entity).remove::<FieldSlots>();
            }
            continue;
        }
        let mut fresh = None;
        let slots = match slots {
            Some(slots) if !layout.is_changed() => slots.into_inner(),
            _ => {
                let (cx, cz) = layout.spec.grid();
                let shape = (
                    u64::from(layout.spec.blades_per_chunk().max(1)),
                    instance_bytes(layout.spec.segments, layout.previous),
                    u64::from(cx) * u64::from(cz),
                );
                let limit = binding_limit(assets.device.as_deref());
                let (room, why) = slot_room(shape, settings.max_instance_bytes, limit);
                if let Some(why) = why
                    && reported.insert((entity, why.clone()))
                {
                    warn!("GrassField on {entity}: {why}");
                }
                let Some(capacity) = room else {
                    if slots.is_some() {
                        commands.entity(entity).remove::<FieldSlots>();
                    }
                    continue;
                };
                fresh.insert(FieldSlots::new(&layout, capacity, &mut assets))
            }
        };
        let cells = in_view.remove(&entity).unwrap_or_default();
        let changed = update_slots(slots, &layout, &cells, &eyes);
        if slots.overflow > 0 && !slots.reported {
            warn!(
                "GrassField on {entity}: {} chunks in view and {} slots ({} bytes of poses \
                 at most, FieldPassSettings::max_instance_bytes): the farthest {} are not \
                 drawn",
                cells.len(),
                slots.capacity(),
                settings.max_instance_bytes,
                slots.overflow
            );
            slots.reported = true;
        }
        if changed && let Some(mut buffer) = assets.buffers.get_mut(&slots.slots) {
            buffer.data = Some(words(&slots.map, &layout));
        }
        posed += slots.posed();
        unposed += u64::from(slots.overflow);
        bytes += slots.gpu_bytes(layout.spec.blades_per_chunk());
        tags.insert(entity, slots.of_cell.clone());
        if let Some(fresh) = fresh {
            commands.entity(entity).insert(fresh);
        }
    }
    if (
        stats.posed_blades,
        stats.unposed_chunks,
        stats.instance_bytes,
    ) != (posed, unposed, bytes)
    {
        stats.posed_blades = posed;
        stats.unposed_chunks = unposed;
        stats.instance_bytes = bytes;
    }
    for (of, cell, _, _, mut tag) in &mut chunks {
        let slot = tags
            .get(&of.0)
            .and_then(|cells| cells.get(&cell.0))
            .copied()
            .unwrap_or(NO_SLOT);
        if tag.0 != slot {
            tag.0 = slot;
        }
    }
}

/// Frees the slots of the cells gone from view, gives the new ones the free slots
/// (nearest a camera first), and lists the draws; whether the slot map changed.
fn update_slots(
    slots: &mut FieldSlots,
    layout: &FieldLayout,
    cells: &HashMap<(u32, u32), u32>,
    eyes: &[Vec3],
) -> bool {
    let mut changed = false;
    let gone: Vec<(u32, u32)> = slots
        .of_cell
        .keys()
        .filter(|cell| !cells.contains_key(*cell))
        .copied()
        .collect();
    for cell in gone {
        if let Some(slot) = slots.of_cell.remove(&cell) {
            slots.map[slot as usize] = NO_SLOT;
            slots.posed_before[slot as usize] = 0;
            slots.free.push(slot);
            changed = true;
        }
    }
    let distance = |cell: (u32, u32)| {
        let (min, max) = layout.chunk_box(cell);
        let center = (min + max) * 0.5;
        eyes.iter()
            .map(|e| e.distance_squared(center))
            .fold(f32::INFINITY, f32::min)
    };
    let mut new: Vec<((u32, u32), f32)> = cells
        .keys()
        .filter(|cell| !slots.of_cell.contains_key(*cell))
        .map(|&cell| (cell, distance(cell)))
        .collect();
    new.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    slots.overflow = 0;
    for (cell, _) in new {
        let Some(slot) = slots.free.pop() else {
            slots.overflow += 1;
            continue;
        };
        slots.of_cell.insert(cell, slot);
        slots.map[slot as usize] = layout.chunk_number(cell);
        changed = true;
    }
    slots.draws.clear();
    for (&cell, &slot) in &slots.of_cell {
        let blades = cells.get(&cell).copied().unwrap_or(0);
        let before = std::mem::replace(&mut slots.posed_before[slot as usize], blades);
        slots
            .draws
            .push([slot, layout.chunk_number(cell), blades, before]);
    }
    slots.draws.sort_unstable();
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use grass_wind::scatter::FieldSpec;

    fn slots(capacity: u32) -> FieldSlots {
        FieldSlots {
            slots: Handle::default(),
            instances: Handle::default(),
            ground: Handle::default(),
            marks: Handle::default(),
            of_cell: HashMap::new(),
            map: vec![NO_SLOT; capacity as usize],
            posed_before: vec![0; capacity as usize],
            free: (0..capacity).rev().collect(),
            draws: Vec::new(),
            overflow: 0,
            instance: instance_bytes(6, false),
            reported: false,
        }
    }

    #[test]
    fn slots_are_held_to_the_binding_limit_and_a_chunk_past_it_is_named() {
        let mib = 1u64 << 20;
        // 9,000 blades of 64 bytes: 576,000 bytes a chunk.
        let shape = (9_000, 64, 1_000);
        assert_eq!(slot_room(shape, 128 * mib, 128 * mib), (Some(233), None));
        // A budget past the limit is held to it, and said.
        let (room, why) = slot_room(shape, 1 << 40, 128 * mib);
        assert_eq!(room, Some(233));
        let why = why.expect("said");
        assert!(
            why.contains("1099511627776") && why.contains("134217728"),
            "{why}"
        );
        // At most the field's chunks, and 65,535.
        assert_eq!(slot_room((1, 64, 10), 1 << 40, 1 << 40).0, Some(10));
        assert_eq!(
            slot_room((1, 64, 1 << 30), 1 << 40, 1 << 40).0,
            Some(65_535)
        );
        // One chunk past the limit: none, named with its bytes and the limit.
        let (room, why) = slot_room((262_144, 1_024, 4), 128 * mib, 128 * mib);
        assert_eq!(room, None);
        let why = why.expect("said");
        assert!(
            why.contains("268435456") && why.contains("134217728"),
            "{why}"
        );
    }

    #[test]
    fn an_instance_holds_its_head_and_one_pose_or_two_of_three_halves_a_joint() {
        // 7 words of head; each pose N joints of three 16-bit halves, in whole words; the
        // previous pose's share one word more.
        for (segments, words) in [(1, 2), (3, 5), (6, 9), (7, 11), (16, 24)] {
            assert_eq!(
                instance_bytes(segments, false),
                4 * (7 + words),
                "{segments} segments"
            );
            assert_eq!(
                instance_bytes(segments, true),
                4 * (7 + 2 * words + 1),
                "{segments} segments, with the previous pose"
            );
        }
        // As light as the issue asks at the sandbox's 6 segments: at most 64 bytes.
        assert_eq!(instance_bytes(6, false), 64);
        assert_eq!(
            [1, 16].map(|n| instance_bytes(n, false)),
            [36, 124],
            "the figures the docs give"
        );
    }

    fn layout() -> FieldLayout {
        FieldLayout {
            spec: FieldSpec {
                half_size: Vec2::splat(4.0),
                chunk_size: 2.0,
                ..FieldSpec::default()
            },
            center: Vec3::ZERO,
            basis: Mat3::IDENTITY,
            heights: None,
            mesh: None,
            density: None,
            edits: None,
            material: Handle::default(),
            gpu_bytes: 0,
            valid: true,
            previous: false,
        }
    }

    /// Each frame's draws: (cell's chunk number, blades, blades posed in its slot the
    /// frame before).
    fn frame(
        slots: &mut FieldSlots,
        layout: &FieldLayout,
        cells: &[((u32, u32), u32)],
    ) -> Vec<(u32, u32, u32)> {
        let cells: HashMap<(u32, u32), u32> = cells.iter().copied().collect();
        update_slots(slots, layout, &cells, &[Vec3::ZERO]);
        let mut draws: Vec<(u32, u32, u32)> =
            slots.draws.iter().map(|d| (d[1], d[2], d[3])).collect();
        draws.sort_unstable();
        draws
    }

    #[test]
    fn a_pose_has_a_previous_one_only_where_its_slot_held_its_chunk_the_frame_before() {
        let layout = layout();
        let mut slots = slots(2);
        let (a, b, c) = ((0, 0), (1, 0), (2, 0));
        let (na, nb, nc) = (0, 1, 2);
        // New in view: nothing posed before.
        assert_eq!(frame(&mut slots, &layout, &[(a, 40)]), [(na, 40, 0)]);
        // Kept: its blades were posed; a second chunk is new.
        assert_eq!(
            frame(&mut slots, &layout, &[(a, 40), (b, 10)]),
            [(na, 40, 40), (nb, 10, 0)]
        );
        // More of a kept chunk's blades drawn: only the first 10 were posed before.
        assert_eq!(
            frame(&mut slots, &layout, &[(a, 40), (b, 40)]),
            [(na, 40, 40), (nb, 40, 10)]
        );
        // `a` leaves and `c` takes its slot in the same frame: `c` has no previous pose.
        let free = slots.slot(a).expect("a slot");
        assert_eq!(
            frame(&mut slots, &layout, &[(b, 40), (c, 40)]),
            [(nb, 40, 40), (nc, 40, 0)]
        );
        assert_eq!(slots.slot(c), Some(free));
        // Gone a frame and back: posed afresh.
        frame(&mut slots, &layout, &[(b, 40)]);
        assert_eq!(
            frame(&mut slots, &layout, &[(b, 40), (c, 40)]),
            [(nb, 40, 40), (nc, 40, 0)]
        );
        // Beyond the slots: not posed, counted.
        assert_eq!(
            frame(&mut slots, &layout, &[(a, 40), (b, 40), (c, 40)]),
            [(nb, 40, 40), (nc, 40, 40)]
        );
        assert_eq!(slots.overflow, 1);
    }
}
