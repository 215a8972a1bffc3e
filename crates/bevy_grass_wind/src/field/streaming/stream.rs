//! Streaming a field's chunks: only the chunks within the field's draw range of an active
//! 3D camera are spawned, and they are spawned and despawned as the cameras move, so a
//! field of any size costs what the ground in view costs.

use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;

use crate::field::build::spawn_chunk;
use crate::field::cameras::FieldCameras;
use crate::field::component::GrassField;
use crate::field::layout::FieldLayout;
use crate::field::mesh::FieldMeshes;
use crate::field::thin::Fades;

/// A field with no fade and more chunks than this is drawn within
/// [`UNFADED_RANGE`] of each camera (reported once): set its `fade_start` to say how far.
pub const MAX_UNFADED_CHUNKS: u64 = 16_384;

/// How far a large field with no fade is drawn ([`MAX_UNFADED_CHUNKS`]).
pub const UNFADED_RANGE: f32 = 250.0;

/// A field's spawned chunks, kept by the field plugin.
#[derive(Component, Clone, Debug, Default)]
pub struct FieldStream {
    chunks: HashMap<(u32, u32), Vec<Entity>>,
    /// The cameras' ground positions the chunks were chosen for; `None` before the first.
    eyes: Option<Vec<(Vec3, f32)>>,
    reported: bool,
}

impl FieldStream {
    /// The cells whose chunks are spawned.
    pub fn cells(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.chunks.keys().copied()
    }

    /// How many chunks are spawned (near level; a LOD spawns a far one beside each).
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }
}

/// Present where the adapter cannot run the field pass (no compute shaders, as on
/// WebGL2, or fewer than 8 storage buffers a shader stage), with why: no field chunk is
/// spawned, so nothing is drawn for the fields and nothing fails; their layouts are
/// still built, so [`FieldBlades`](crate::field::FieldBlades) and anchors still answer, and CPU
/// blades still draw.
#[derive(Resource, Clone, Debug, PartialEq, Eq)]
pub struct FieldsUnsupported(pub String);

/// What the GPU fields draw this tick, over every field: kept by the field plugin.
#[derive(Resource, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Resource, Debug, Default)]
pub struct FieldStats {
    /// Fields built and valid.
    pub fields: usize,
    /// Chunks spawned near the cameras (each drawn at one or two levels).
    pub chunks: usize,
    /// Blade draws in the spawned chunks' near level (draws the rim or the density
    /// drops included).
    pub blade_draws: u64,
    /// GPU memory of the fields: their settings and ground buffers and their meshes
    /// (one blade's ribbon a level, vertices and indices), in bytes. Their slots and instances are in
    /// [`instance_bytes`](Self::instance_bytes); the winds and the trample map, shared by
    /// every field, are in neither.
    pub gpu_bytes: u64,
    /// Blades of the chunks in view of a camera last frame, whose heads the field pass
    /// laid out (each once, however many passes draw it); it posed those of them a
    /// camera kept ([`FieldFrameStats::posed`](crate::field::FieldFrameStats::posed)
    /// counts them), or all of them with
    /// [`FieldPassSettings::pose_unkept`](crate::field::FieldPassSettings::pose_unkept).
    pub posed_blades: u64,
    /// Chunks in view last frame that found no slot and were not drawn
    /// ([`FieldPassSettings`](crate::field::FieldPassSettings)).
    pub unposed_chunks: u64,
    /// GPU memory of the fields' slots, instances (the field pass's poses) and their
    /// marks (two bits a blade), in bytes.
    pub instance_bytes: u64,
    /// Blades drawn, over every camera (its shadow maps draw the same ones and are not
    /// counted again), as the field cull's counters said when last read back (every
    /// [`COUNTS_EVERY`](crate::field::COUNTS_EVERY) frames).
    pub drawn_blades: u64,
    /// Blades a view kept and had no room for
    /// ([`FieldPassSettings::instances_per_view`](crate::field::FieldPassSettings)), not drawn.
    pub undrawn_blades: u64,
    /// GPU memory of the kept blades ([`FieldDrawn`](crate::field::FieldDrawn)), in bytes.
    pub drawn_bytes: u64,
}

/// Bytes of a ribbon's mesh through `joints` joints (two vertices a joint of a position,
/// a colour and a place on the ribbon, six indices a segment).
fn mesh_bytes(joints: usize) -> u64 {
    let vertices = 2 * joints as u64;
    let indices = (joints.saturating_sub(1) as u64) * 6;
    vertices * (12 + 16 + 8) + indices * 4
}

/// How far from a camera a field's chunks are drawn: its fade's end (`None`: everywhere).
fn draw_range(field: &GrassField) -> Option<f32> {
    Fades::of(field).fade.map(|(_, end)| end)
}

/// The cells within `range` (plus the chunk's own reach) of any of `eyes`; every cell
/// with no range.
fn cells_near(
    layout: &FieldLayout,
    eyes: &[(Vec3, f32)],
    range: Option<f32>,
) -> HashSet<(u32, u32)> {
    let spec = &layout.spec;
    let (cx, cz) = spec.grid();
    let mut cells = HashSet::new();
    let Some(range) = range else {
        for z in 0..cz {
            for x in 0..cx {
                cells.insert((x, z));
            }
        }
        return cells;
    };
    // In the field's own frame: a turned or tilted field's chunks turn with it, and a
    // scaled field's are as much larger (the reach taken along its least scaled axis).
    let shrink = if layout.is_turned() {
        let b = layout.basis;
        b.x_axis.length().min(b.z_axis.length()).max(1e-6)
    } else {
        1.0
    };
    // A camera of lower detail (`FieldCamera`) draws within as much less.
    for &(eye, detail) in eyes {
        let reach = (range * detail + spec.tallest()) / shrink + spec.chunk_size;
        let eye = layout.to_local(eye).xz();
        let at = eye + spec.half_size;
        let lo = ((at - reach) / spec.chunk_size).floor().max(Vec2::ZERO);
        let hi = ((at + reach) / spec.chunk_size).floor();
        if !(lo.is_finite() && hi.is_finite()) || hi.x < 0.0 || hi.y < 0.0 {
            continue;
        }
        let hi = hi.min(Vec2::new(cx as f32 - 1.0, cz as f32 - 1.0));
        for z in lo.y as u32..=hi.y as u32 {
            for x in lo.x as u32..=hi.x as u32 {
                let (a, b) = spec.chunk_rect((x, z));
                let nearest = eye.clamp(a, b);
                if nearest.distance(eye) <= reach {
                    cells.insert((x, z));
                }
            }
        }
    }
    cells
}

/// The 3D cameras the chunks are streamed for.
type Cameras<'w, 's> =
    Query<'w, 's, (Entity, &'static Camera, &'static GlobalTransform), With<Camera3d>>;

/// Spawns the chunks that come within a field's draw range of a camera and despawns those
/// that leave it (with a chunk's hysteresis, so a camera on a boundary does not churn).
pub(crate) fn stream_chunks(
    mut commands: Commands,
    mut fields: Query<(
        Entity,
        &GrassField,
        Ref<FieldLayout>,
        Option<&mut FieldStream>,
    )>,
    (cameras, details): (Cameras, Res<FieldCameras>),
    mut field_meshes: ResMut<FieldMeshes>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut stats: ResMut<FieldStats>,
    unsupported: Option<Res<FieldsUnsupported>>,
) {
    // The field pass's figures come from `assign_slots`, after Bevy's visibility.
    let mut new = FieldStats {
        posed_blades: stats.posed_blades,
        unposed_chunks: stats.unposed_chunks,
        instance_bytes: stats.instance_bytes,
        drawn_blades: stats.drawn_blades,
        undrawn_blades: stats.undrawn_blades,
        drawn_bytes: stats.drawn_bytes,
        ..FieldStats::default()
    };
    let eyes: Vec<(Vec3, f32)> = cameras
        .iter()
        .filter(|(_, camera, t)| camera.is_active && t.translation().is_finite())
        // Each camera's detail as the shaders last had it (`FieldCamera`).
        .map(|(entity, _, t)| (t.translation(), details.detail_of(entity)))
        .collect();
    for (entity, field, layout, stream) in &mut fields {
        let mut fresh = FieldStream::default();
        let is_new = stream.is_none();
        let stream = match stream {
            Some(stream) => stream.into_inner(),
            None => &mut fresh,
        };
        // A field built again has a new layout, and its old chunks are gone with it.
        if layout.is_changed() {
            stream.chunks.clear();
            stream.eyes = None;
        }
        if unsupported.is_none() {
            stream_field(
                &mut commands,
                (entity, field, &layout, stream),
                &eyes,
                (&mut field_meshes, &mut meshes),
            );
        }
        if layout.valid {
            let per_chunk = layout.spec.blades_per_chunk();
            let segments = layout.spec.segments;
            new.fields += 1;
            new.chunks += stream.chunk_count();
            new.blade_draws += stream.chunk_count() as u64 * u64::from(per_chunk);
            // One blade's ribbon a level, shared by every chunk of the field.
            new.gpu_bytes += layout.gpu_bytes as u64 + mesh_bytes(segments as usize + 1);
            if let Some(lod) = Fades::of(field).lod.and(field.lod) {
                new.gpu_bytes += mesh_bytes(lod.far_joints(segments).len());
            }
        }
        if is_new {
            commands.entity(entity).insert(fresh);
        }
    }
    stats.set_if_neq(new);
}

/// [`stream_chunks`] for one field.
fn stream_field(
    commands: &mut Commands,
    (entity, field, layout, stream): (Entity, &GrassField, &FieldLayout, &mut FieldStream),
    eyes: &[(Vec3, f32)],
    (field_meshes, meshes): (&mut FieldMeshes, &mut Assets<Mesh>),
) {
    if !layout.valid {
        return;
    }
    let (cx, cz) = layout.spec.grid();
    let mut range = draw_range(field);
    if range.is_none() && u64::from(cx) * u64::from(cz) > MAX_UNFADED_CHUNKS {
        if !stream.reported {
            warn!(
                "GrassField on {entity}: {cx} x {cz} chunks and no fade_start: drawn within \
                     {UNFADED_RANGE} of each camera (at most {MAX_UNFADED_CHUNKS} chunks are \
                     drawn everywhere); set fade_start to say how far"
            );
            stream.reported = true;
        }
        range = Some(UNFADED_RANGE);
    }
    // With no camera, a field small enough to draw everywhere is (headless apps,
    // tools and tests still see its chunks); a large one waits for a camera.
    if eyes.is_empty() && u64::from(cx) * u64::from(cz) <= MAX_UNFADED_CHUNKS {
        range = None;
    }
    // Chosen again once a camera has moved a quarter chunk, or cameras come or go.
    let moved = match (&stream.eyes, range) {
        (None, _) => true,
        (Some(old), None) => old.is_empty() != eyes.is_empty(),
        (Some(old), Some(_)) => {
            old.len() != eyes.len()
                || old
                    .iter()
                    .zip(eyes)
                    .any(|(a, b)| a.1 != b.1 || a.0.distance(b.0) > layout.spec.chunk_size * 0.25)
        }
    };
    if !moved {
        return;
    }
    let wanted = cells_near(layout, eyes, range);
    let kept = cells_near(layout, eyes, range.map(|r| r + layout.spec.chunk_size));
    let gone: Vec<(u32, u32)> = stream
        .chunks
        .keys()
        .filter(|cell| !kept.contains(*cell))
        .copied()
        .collect();
    for cell in gone {
        for chunk in stream.chunks.remove(&cell).unwrap_or_default() {
            commands.entity(chunk).despawn();
        }
    }
    for cell in wanted {
        if stream.chunks.contains_key(&cell) {
            continue;
        }
        let spawned = spawn_chunk(
            commands,
            entity,
            field,
            layout,
            cell,
            (field_meshes, meshes),
        );
        stream.chunks.insert(cell, spawned);
    }
    stream.eyes = Some(eyes.to_vec());
}
