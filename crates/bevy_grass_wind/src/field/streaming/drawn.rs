//! The blades each camera draws: every frame the field cull (`cull`, in the render world)
//! keeps, for each camera and each chunk in view of any, the blades that camera draws
//! (and its shadow maps with it), compacted into that camera's share of one buffer,
//! [`FieldDrawn`], and each chunk's draw for the camera and its shadow maps is an
//! indirect draw of as many instances of one blade's ribbon as it kept. Each camera has
//! room for
//! [`FieldPassSettings::instances_per_view`] blades, given to its chunks nearest first:
//! from the first chunk that does not fit, no farther chunk is drawn (so a still camera
//! draws the same blades frame after frame), and the blades left out are counted and
//! reported once, from the cull's counters, read back every [`COUNTS_EVERY`] frames.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::storage::ShaderBuffer;

use crate::field::material::GrassFieldMaterial;
use crate::field::slots::FieldPassSettings;
use crate::field::stream::FieldStats;

/// The most cameras the field cull keeps blades for (their shadow maps take no room); a
/// camera past them draws no field blade.
pub const MAX_FIELD_VIEWS: u32 = 16;

/// The words of the field cull's counters: the instances each of the
/// [`MAX_FIELD_VIEWS`] views asked for, those that found no room, the instances each
/// view placed (the room it has used, which each field's cull goes on from), the blades
/// kept by any view (each once: those the field pass poses), then the blades the cull
/// read over every view (those of the chunks whose boxes the view did not reject).
pub(crate) const COUNTER_WORDS: usize = 2 * MAX_FIELD_VIEWS as usize + 3;

/// The counters' word of the blades kept by any view this frame.
pub(crate) const POSED_WORD: usize = 2 * MAX_FIELD_VIEWS as usize + 1;

/// Frames between two readbacks of the field cull's counters ([`FieldStats`]).
pub const COUNTS_EVERY: u32 = 30;

/// The bytes of one kept blade in [`FieldDrawn::buffer`]: its place in its field's
/// instances, and the share of its width it is drawn at (an `f32` whose sign bit is set
/// where its shadow is not drawn), which the vertex shader draws it by.
pub const DRAWN_BYTES: u64 = 8;

/// The most bytes one storage buffer binding may take here (wgpu's default limit).
const MAX_BINDING_BYTES: u64 = 128 << 20;

/// The field cull's output, shared by every field, kept by the field plugin from
/// [`FieldPassSettings`].
#[derive(Resource, Clone, Debug)]
pub struct FieldDrawn {
    /// The blades each view draws, [`DRAWN_BYTES`] each, [`instances_per_view`](Self::instances_per_view)
    /// a view, bound at 111 in every field's material.
    pub buffer: Handle<ShaderBuffer>,
    /// The cull's counters, a `u32` each: the instances each of the
    /// [`MAX_FIELD_VIEWS`] views asked for last frame, then those that found no room,
    /// then those each view placed.
    pub counts: Handle<ShaderBuffer>,
    /// The blades a view may draw.
    pub instances_per_view: u32,
    /// The views there is room for.
    pub views: u32,
    frames: u32,
    reported: bool,
    /// A readback asked for and not yet answered (none is asked for meanwhile: an app
    /// without a renderer asks once).
    reading: bool,
}

impl FieldDrawn {
    /// The GPU memory the kept blades take, in bytes.
    pub fn gpu_bytes(&self) -> u64 {
        u64::from(self.instances_per_view) * u64::from(self.views) * DRAWN_BYTES
    }
}

/// `settings`' room for kept blades, within the limits: 1 to [`MAX_FIELD_VIEWS`] views, at
/// least one blade a view, and all of them in one binding of 128 MiB; and what was
/// refused, if anything was.
pub(crate) fn drawn_room(settings: &FieldPassSettings) -> ((u32, u32), Option<String>) {
    let mut why = Vec::new();
    let views = settings.views.clamp(1, MAX_FIELD_VIEWS);
    if views != settings.views {
        why.push(format!(
            "FieldPassSettings::views {} is outside 1 to {MAX_FIELD_VIEWS}",
            settings.views
        ));
    }
    let most = (MAX_BINDING_BYTES / DRAWN_BYTES / u64::from(views)) as u32;
    let per_view = settings.instances_per_view.clamp(1, most);
    if per_view != settings.instances_per_view {
        why.push(format!(
            "FieldPassSettings::instances_per_view {} is outside 1 to {most} (128 MiB over \
             {views} views of {DRAWN_BYTES} bytes a blade)",
            settings.instances_per_view
        ));
    }
    ((per_view, views), (!why.is_empty()).then(|| why.join("; ")))
}

/// Makes [`FieldDrawn`] from the settings once there is a field, and again when they
/// change, and gives every field's material its buffer.
pub(crate) fn size_field_drawn(
    mut commands: Commands,
    settings: Option<Res<FieldPassSettings>>,
    drawn: Option<ResMut<FieldDrawn>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut materials: ResMut<Assets<GrassFieldMaterial>>,
) {
    if drawn.is_none() && materials.is_empty() {
        // No field yet: no memory taken.
        return;
    }
    let settings = settings.map(|s| *s).unwrap_or_default();
    let ((per_view, views), refused) = drawn_room(&settings);
    let handle = match drawn {
        Some(drawn) if (drawn.instances_per_view, drawn.views) == (per_view, views) => {
            drawn.buffer.clone()
        }
        old => {
            if let Some(why) = refused {
                warn!("{why}: kept within the limit");
            }
            let buffer = buffers.add(ShaderBuffer::with_size(
                (u64::from(per_view) * u64::from(views) * DRAWN_BYTES) as usize,
                RenderAssetUsages::RENDER_WORLD,
            ));
            let counts = match old {
                Some(old) => old.counts.clone(),
                None => buffers.add(ShaderBuffer::new(
                    &[0; 4 * COUNTER_WORDS],
                    RenderAssetUsages::RENDER_WORLD,
                )),
            };
            commands.insert_resource(FieldDrawn {
                buffer: buffer.clone(),
                counts,
                instances_per_view: per_view,
                views,
                frames: 0,
                reported: false,
                reading: false,
            });
            buffer
        }
    };
    // A material made or rebuilt since (a field built again) is given the buffer too.
    let stale: Vec<_> = materials
        .iter()
        .filter(|(_, m)| m.extension.drawn != handle)
        .map(|(id, _)| id)
        .collect();
    for id in stale {
        if let Some(mut material) = materials.get_mut(id) {
            material.extension.drawn = handle.clone();
        }
    }
}

/// Every [`COUNTS_EVERY`] frames, reads the field cull's counters back into
/// [`FieldStats`], and reports once the views that asked for more room than they have.
pub(crate) fn read_field_counts(mut commands: Commands, drawn: Option<ResMut<FieldDrawn>>) {
    let Some(mut drawn) = drawn else {
        return;
    };
    drawn.frames = drawn.frames.wrapping_add(1);
    if drawn.frames % COUNTS_EVERY != 1 || drawn.reading {
        return;
    }
    drawn.reading = true;
    commands
        .spawn(Readback::buffer(drawn.counts.clone()))
        .observe(
            |event: On<ReadbackComplete>,
             mut commands: Commands,
             mut stats: ResMut<FieldStats>,
             mut drawn: ResMut<FieldDrawn>| {
                let words: Vec<u32> = event
                    .data
                    .chunks_exact(4)
                    .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                    .collect();
                commands.entity(event.entity).despawn();
                drawn.reading = false;
                let counts = counts_of(&words, drawn.views, drawn.instances_per_view);
                if counts.unplaced > 0 && !drawn.reported {
                    warn!(
                        "GPU grass fields: a view asked to draw {} blades and has room for {} \
                     (FieldPassSettings::instances_per_view): {} blades were not drawn",
                        counts.most, drawn.instances_per_view, counts.unplaced
                    );
                    drawn.reported = true;
                }
                let new = (counts.drawn, counts.unplaced, drawn.gpu_bytes());
                if (stats.drawn_blades, stats.undrawn_blades, stats.drawn_bytes) != new {
                    (stats.drawn_blades, stats.undrawn_blades, stats.drawn_bytes) = new;
                }
            },
        );
}

/// What the counters say: the blades drawn over every view, those that found no room,
/// and the most one view asked for.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct Counts {
    pub drawn: u64,
    pub unplaced: u64,
    pub most: u32,
}

pub(crate) fn counts_of(words: &[u32], views: u32, per_view: u32) -> Counts {
    let asked = &words[..(views as usize).min(words.len())];
    // Each chunk's blades are counted against its view whether they fit or not, and
    // those that did not fit against the last word too.
    let unplaced = words
        .get(MAX_FIELD_VIEWS as usize)
        .map_or(0, |&n| u64::from(n));
    let total: u64 = asked.iter().map(|&n| u64::from(n)).sum();
    Counts {
        drawn: total
            .saturating_sub(unplaced)
            .min(u64::from(per_view) * asked.len() as u64),
        unplaced,
        most: asked.iter().copied().max().unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_out_of_the_limits_is_kept_within_them_and_named() {
        let ok = FieldPassSettings::default();
        let ((per_view, views), why) = drawn_room(&ok);
        assert_eq!((per_view, views), (ok.instances_per_view, ok.views));
        assert_eq!(why, None);
        let bad = FieldPassSettings {
            views: 40,
            instances_per_view: 0,
            ..ok
        };
        let ((per_view, views), why) = drawn_room(&bad);
        assert_eq!((per_view, views), (1, MAX_FIELD_VIEWS));
        let why = why.expect("refused");
        assert!(why.contains("views 40") && why.contains("1 to 16"), "{why}");
        assert!(why.contains("instances_per_view 0"), "{why}");
        let huge = FieldPassSettings {
            views: 8,
            instances_per_view: u32::MAX,
            ..ok
        };
        let ((per_view, _), why) = drawn_room(&huge);
        assert_eq!(u64::from(per_view) * 8 * DRAWN_BYTES, MAX_BINDING_BYTES);
        assert!(why.expect("refused").contains("128 MiB"));
    }

    #[test]
    fn the_counters_give_what_was_drawn_and_what_found_no_room() {
        let mut words = vec![0; MAX_FIELD_VIEWS as usize + 1];
        words[0] = 500;
        words[1] = 1_200;
        words[2] = 7; // past the views in use: not counted
        words[MAX_FIELD_VIEWS as usize] = 200;
        let counts = counts_of(&words, 2, 1_000);
        assert_eq!(
            counts,
            Counts {
                drawn: 1_500,
                unplaced: 200,
                most: 1_200
            }
        );
    }
}
