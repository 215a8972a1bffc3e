//! [`FieldWinds`]: the frame's winds on the GPU, uploaded once a tick for every field.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::gpu::{GpuLayer, GpuWinds, MAX_WINDS, layer_bytes};

use crate::field::layout::FieldLayout;
use crate::frame::WindFrame;

/// The buffers every field's shader reads the winds from, rewritten each tick from
/// [`WindFrame`] (only the winds: a few KiB whatever the number of blades).
#[derive(Resource, Debug, Clone)]
pub struct FieldWinds {
    /// `array<GpuWind>`.
    pub winds: Handle<ShaderBuffer>,
    /// `array<GpuLayer>`.
    pub layers: Handle<ShaderBuffer>,
    /// `array<f32>`: the hashes.
    pub hashes: Handle<ShaderBuffer>,
    /// `vec4<u32>`: the number of winds.
    pub count: Handle<ShaderBuffer>,
    /// The bytes each buffer has room for: kept while the winds fit, so the buffers are
    /// written in place.
    capacity: [usize; 3],
    packed: GpuWinds,
    /// This tick's winds, hashes and count as bytes, unpadded: what the assets above
    /// hold, and what the field pass takes at extraction.
    frame: [Vec<u8>; 3],
    /// The bytes uploaded last tick.
    pub last_upload: usize,
}

impl FromWorld for FieldWinds {
    fn from_world(world: &mut World) -> Self {
        let capacity = [MAX_WINDS * 80, 64 * 32, 1024 * 4];
        let mut buffers = world.resource_mut::<Assets<ShaderBuffer>>();
        let mut add = |size: usize| {
            buffers.add(ShaderBuffer::new(
                &vec![0u8; size],
                RenderAssetUsages::default(),
            ))
        };
        Self {
            winds: add(capacity[0]),
            layers: add(capacity[1]),
            hashes: add(capacity[2]),
            count: add(16),
            capacity,
            packed: GpuWinds::default(),
            frame: Default::default(),
            last_upload: 0,
        }
    }
}

impl FieldWinds {
    /// How many layers the tick's winds have, all winds together.
    pub fn layer_count(&self) -> u32 {
        self.packed.layers.len() as u32
    }

    /// The winds, their hashes and their count as this tick packed them (bindings 100,
    /// 102 and 103 of the field pass), taken straight from the main world at extraction
    /// so that they are always of the same tick as the layers, whatever order Bevy's
    /// asset events run in.
    pub(crate) fn frame_bytes(&self) -> &[Vec<u8>; 3] {
        &self.frame
    }

    /// The layers the field pass binds (at 101) to pose `layout`'s chunks `chunks` (each
    /// a chunk's number, in the order of the pass's entries): the tick's layers, then
    /// for each chunk the same layers with the felt time taken from the chunk's center
    /// (docs/model.md's local origin: [`GpuWinds::local_layers`]), 32 bytes a layer. A blade
    /// then forms its felt time from its offset to its chunk's center, at most half a
    /// chunk's diagonal, so its pose is as exact 16 km from the world origin as beside
    /// it.
    pub fn local_layer_bytes(
        &self,
        layout: &FieldLayout,
        chunks: impl IntoIterator<Item = u32>,
    ) -> Vec<u8> {
        let spec = &layout.spec;
        let columns = spec.grid().0.max(1);
        let mut layers: Vec<GpuLayer> = self.packed.layers.clone();
        for chunk in chunks {
            let cell = Vec2::new((chunk % columns) as f32, (chunk / columns) as f32);
            let middle = -spec.half_size + (cell + 0.5) * spec.chunk_size;
            let origin = layout.to_world(Vec3::new(middle.x, 0.0, middle.y));
            self.packed.local_layers(origin, &mut layers);
        }
        let mut bytes = Vec::new();
        layer_bytes(&layers, &mut bytes);
        bytes
    }
}

/// Packs the tick's winds and writes them into the buffers; when they outgrow a buffer,
/// it is made larger (the field pass binds the buffers anew each frame).
pub(crate) fn upload_winds(
    frame: Res<WindFrame>,
    mut field_winds: ResMut<FieldWinds>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
) {
    let field_winds = &mut *field_winds;
    field_winds.packed.repack(frame.winds(), frame.time());
    let packed = &field_winds.packed;
    let mut count = Vec::with_capacity(16);
    for word in [packed.winds.len() as u32, 0, 0, 0] {
        count.extend(word.to_le_bytes());
    }
    field_winds.frame = [packed.wind_bytes(), packed.hash_bytes(), count];
    let data = [
        field_winds.frame[0].clone(),
        packed.layer_bytes(),
        field_winds.frame[1].clone(),
    ];
    let handles = [
        field_winds.winds.clone(),
        field_winds.layers.clone(),
        field_winds.hashes.clone(),
    ];
    for ((mut bytes, handle), capacity) in data
        .into_iter()
        .zip(&handles)
        .zip(&mut field_winds.capacity)
    {
        if bytes.len() > *capacity {
            *capacity = bytes.len().next_power_of_two();
        }
        bytes.resize(*capacity, 0);
        if let Some(mut buffer) = buffers.get_mut(handle) {
            buffer.data = Some(bytes);
        }
    }
    if let Some(mut buffer) = buffers.get_mut(&field_winds.count) {
        buffer.data = Some(field_winds.frame[2].clone());
    }
    field_winds.last_upload = field_winds.packed.size() + 16;
}
