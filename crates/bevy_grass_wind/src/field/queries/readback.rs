//! What a camera drew, read back from the GPU: put [`ReadDrawnBlades`] on a camera and,
//! each frame it is there, the blades its main view drew arrive on it as
//! [`DrawnBlades`], laid out by the field's own vertex function in the render world
//! (the pass `field_read.wgsl`), so that a game (or a test) reads what the screen shows.
//! With no [`ReadDrawnBlades`] anywhere there is no buffer, no pass and no copy.

use std::sync::atomic::{AtomicBool, Ordering};

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::storage::ShaderBuffer;
use grass_wind::scatter::BladeId;

/// On a camera: read back the blades its main view drew, each frame it is present.
#[derive(Component, Reflect, Clone, Copy, Debug, Default)]
#[reflect(Component, Default, Debug)]
pub struct ReadDrawnBlades;

/// Put on (and replaced on) the same camera entity when a readback arrives.
#[derive(Component, Reflect, Clone, Debug, Default)]
#[reflect(Component, Default, Debug)]
pub struct DrawnBlades {
    /// The `GrassClock` time the blades were posed at, in seconds.
    pub time: f64,
    /// The time of the pose the motion vectors came from (the previous frame's).
    pub previous_time: f64,
    /// The blades the camera's main view drew, by field and id.
    pub blades: Vec<DrawnBlade>,
}

/// One blade a camera drew, as the GPU laid it out.
#[derive(Reflect, Clone, Debug)]
#[reflect(Debug)]
pub struct DrawnBlade {
    /// The field it belongs to.
    pub field: Entity,
    /// The id `FieldBlades::blade` answers.
    pub id: grass_wind::scatter::BladeId,
    /// The root as drawn, in world space.
    pub root: Vec3,
    /// The drawn spine relative to `root` (joint 0 is zero): the segments of its
    /// level, plus one. Relative, so that f32 keeps it exact far from the origin.
    pub joints: Vec<Vec3>,
    /// The same spine, relative to `root`, as posed at `previous_time`.
    pub previous: Vec<Vec3>,
    /// The share of its height the blade is drawn at: below 1 inside a fade or a
    /// level's band, 1 elsewhere.
    ///
    /// A field's fade and level bands narrow the ribbon rather than shorten it: this is
    /// the share of its width it is drawn at there ([`GrassField::blade_scale`]), and
    /// `joints` are the whole blade's.
    ///
    /// [`GrassField::blade_scale`]: crate::field::GrassField::blade_scale
    pub scale: f32,
}

/// The words of the readback's header: the words of records written (or asked for),
/// the blades that found no room, the two times (f64, two words each), two unused.
pub(crate) const HEADER_WORDS: usize = 8;

/// The words of a record before its joints: the field's entity (2), the blade's cell
/// (2) and index, its joints `n`, its scale, its root (3), its level; then `n` joints
/// now and `n` at the previous pose, 3 floats each.
const RECORD_WORDS: usize = 11;

/// The records' room a camera's readback starts with, in words (1 MiB).
const FIRST_WORDS: u32 = 1 << 18;

/// The most room a camera's readback takes, in words (128 MiB, one storage binding):
/// past it the frame's blades are not all read, and this is reported once.
pub const MAX_DRAWN_READ_WORDS: u32 = (128 << 20) / 4 - HEADER_WORDS as u32;

/// A camera's readback, kept by the field plugin while the camera has
/// [`ReadDrawnBlades`]: the buffer the render world writes, the room it has for
/// records (words), the entity that copies it back, and the room the last copy asked
/// for.
#[derive(Component, Debug)]
pub(crate) struct DrawnReader {
    pub(crate) buffer: Handle<ShaderBuffer>,
    pub(crate) words: u32,
    reader: Entity,
    wanted: u32,
}

/// On the entity that copies a camera's readback back: the camera.
#[derive(Component, Debug)]
pub(crate) struct DrawnReaderOf(Entity);

/// Said once an app: a camera drew more blades than its readback may hold.
static REPORTED: AtomicBool = AtomicBool::new(false);

/// Gives each camera with [`ReadDrawnBlades`] its readback (anew when it asked for more
/// room), and takes it away, buffer and copy, from a camera that no longer asks or is
/// gone.
pub(crate) fn follow_drawn_readers(
    mut commands: Commands,
    asking: Query<(Entity, Option<&DrawnReader>), With<ReadDrawnBlades>>,
    stale: Query<(Entity, &DrawnReader), Without<ReadDrawnBlades>>,
    readers: Query<(Entity, &DrawnReaderOf)>,
    cameras: Query<(), With<DrawnReader>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
) {
    for (camera, reader) in &stale {
        commands.entity(reader.reader).try_despawn();
        commands.entity(camera).remove::<DrawnReader>();
    }
    for (entity, of) in &readers {
        if cameras.get(of.0).is_err() && asking.get(of.0).is_err() {
            commands.entity(entity).try_despawn();
        }
    }
    for (camera, reader) in &asking {
        let words = match reader {
            None => FIRST_WORDS,
            Some(r) if r.wanted > r.words => r.wanted,
            Some(_) => continue,
        };
        if let Some(old) = reader {
            commands.entity(old.reader).try_despawn();
        }
        let bytes = (HEADER_WORDS + words as usize) * 4;
        let buffer = buffers.add(ShaderBuffer::with_size(
            bytes,
            RenderAssetUsages::RENDER_WORLD,
        ));
        let reader = commands
            .spawn((Readback::buffer(buffer.clone()), DrawnReaderOf(camera)))
            .observe(
                move |event: On<ReadbackComplete>,
                      mut commands: Commands,
                      mut cameras: Query<&mut DrawnReader>| {
                    let Ok(mut reader) = cameras.get_mut(camera) else {
                        return;
                    };
                    if reader.reader != event.entity {
                        // A copy of a buffer since replaced.
                        return;
                    }
                    match decode(&event.data, reader.words) {
                        Ok(blades) => {
                            commands.entity(camera).try_insert(blades);
                        }
                        Err(asked) => {
                            let room = asked.min(MAX_DRAWN_READ_WORDS);
                            if room > reader.words {
                                reader.wanted = room;
                            } else if !REPORTED.swap(true, Ordering::Relaxed) {
                                warn!(
                                    "ReadDrawnBlades: camera {camera} drew blades whose \
                                     joints take {asked} words, more than a readback may \
                                     hold ({MAX_DRAWN_READ_WORDS}): those frames are not \
                                     read back"
                                );
                            }
                        }
                    }
                },
            )
            .id();
        commands.entity(camera).insert(DrawnReader {
            buffer,
            words,
            reader,
            wanted: 0,
        });
    }
}

/// The blades a readback holds, or, where some found no room in its `words`, the room
/// they asked for (in words, with half as much again to spare).
pub(crate) fn decode(data: &[u8], words: u32) -> Result<DrawnBlades, u32> {
    let word = |i: usize| -> u32 {
        data.get(4 * i..4 * i + 4)
            .map_or(0, |w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    };
    let float = |i: usize| f32::from_bits(word(i));
    let vec = |i: usize| Vec3::new(float(i), float(i + 1), float(i + 2));
    let time = |i: usize| f64::from_bits(u64::from(word(i)) | (u64::from(word(i + 1)) << 32));
    let (used, left_out) = (word(0), word(1));
    if left_out > 0 || used > words {
        return Err(used
            .max(words.saturating_add(1))
            .saturating_add(used / 2)
            .next_power_of_two());
    }
    let mut blades = Vec::new();
    let end = HEADER_WORDS + used as usize;
    let mut at = HEADER_WORDS;
    while at + RECORD_WORDS <= end {
        let n = word(at + 5) as usize;
        let next = at + RECORD_WORDS + 6 * n;
        if next > end {
            break;
        }
        let bits = u64::from(word(at)) | (u64::from(word(at + 1)) << 32);
        if let Some(field) = Entity::try_from_bits(bits) {
            let joints = (0..n).map(|j| vec(at + RECORD_WORDS + 3 * j)).collect();
            let previous = (0..n)
                .map(|j| vec(at + RECORD_WORDS + 3 * (n + j)))
                .collect();
            blades.push(DrawnBlade {
                field,
                id: BladeId {
                    cell: (word(at + 2), word(at + 3)),
                    index: word(at + 4),
                },
                root: vec(at + 7),
                joints,
                previous,
                scale: float(at + 6),
            });
        }
        at = next;
    }
    // The GPU writes them in whatever order its threads run: by field and id here.
    blades.sort_by_key(|b| (b.field, b.id.cell.1, b.id.cell.0, b.id.index));
    Ok(DrawnBlades {
        time: time(2),
        previous_time: time(4),
        blades,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(w: &[u32]) -> Vec<u8> {
        w.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    #[test]
    fn a_readback_is_decoded_record_by_record() {
        let field = Entity::from_raw_u32(7).expect("an entity");
        let bits = field.to_bits();
        let t = 2.5f64.to_bits();
        let p = 2.25f64.to_bits();
        let f = |x: f32| x.to_bits();
        // One blade of two joints (a far one), then one of one joint.
        let mut record = vec![bits as u32, (bits >> 32) as u32, 3, 4, 9, 2, f(0.5)];
        record.extend([f(1.0), f(2.0), f(3.0), 1]);
        record.extend([0, 0, 0, f(0.1), f(0.2), f(0.3)]);
        record.extend([0, 0, 0, f(0.4), f(0.5), f(0.6)]);
        let mut other = vec![bits as u32, (bits >> 32) as u32, 0, 1, 2, 1, f(1.0)];
        other.extend([f(-1.0), 0, 0, 0, 0, 0, 0, 0, 0, 0]);
        let used = (record.len() + other.len()) as u32;
        let mut data = vec![
            used,
            0,
            t as u32,
            (t >> 32) as u32,
            p as u32,
            (p >> 32) as u32,
        ];
        data.extend([0, 0]);
        data.extend(&record);
        data.extend(&other);
        let drawn = decode(&words(&data), 64).expect("all in");
        assert_eq!((drawn.time, drawn.previous_time), (2.5, 2.25));
        assert_eq!(drawn.blades.len(), 2);
        // Sorted by id: cell (0, 1) before (3, 4).
        let (a, b) = (&drawn.blades[0], &drawn.blades[1]);
        assert_eq!((a.id.cell, a.id.index, a.joints.len()), ((0, 1), 2, 1));
        assert_eq!(b.field, field);
        assert_eq!((b.id.cell, b.id.index, b.scale), ((3, 4), 9, 0.5));
        assert_eq!(b.root, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(b.joints, [Vec3::ZERO, Vec3::new(0.1, 0.2, 0.3)]);
        assert_eq!(b.previous, [Vec3::ZERO, Vec3::new(0.4, 0.5, 0.6)]);
    }

    #[test]
    fn a_readback_short_of_room_asks_for_more_and_gives_nothing() {
        // Blades left out: more room, whatever was written.
        let data = words(&[100, 3, 0, 0, 0, 0, 0, 0]);
        let asked = decode(&data, 64).expect_err("short of room");
        assert!(asked > 100, "{asked}");
        // Asked for past the room.
        let data = words(&[80, 0, 0, 0, 0, 0, 0, 0]);
        assert!(decode(&data, 64).expect_err("past the room") >= 80);
        // A record that runs past what was written is not read.
        let data = words(&[5, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0]);
        assert!(decode(&data, 64).expect("in room").blades.is_empty());
    }
}
