//! [`FieldWinds`]: the frame's winds on the GPU, uploaded once a tick for every field.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::gpu::{GpuWinds, MAX_WINDS};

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
            last_upload: 0,
        }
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
    let data = [
        packed.wind_bytes(),
        packed.layer_bytes(),
        packed.hash_bytes(),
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
    let mut count = Vec::with_capacity(16);
    for word in [packed.winds.len() as u32, 0, 0, 0] {
        count.extend(word.to_le_bytes());
    }
    if let Some(mut buffer) = buffers.get_mut(&field_winds.count) {
        buffer.data = Some(count);
    }
    field_winds.last_upload = packed.size() + 16;
}
