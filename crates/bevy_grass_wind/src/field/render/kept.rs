//! GPU objects kept from frame to frame: the field pass's, the cull's and the readback's
//! buffers are written in place each frame and made again only when what they must hold
//! outgrows them, and their bind groups only when a buffer they bind is another. A
//! steady frame (a still camera, the same chunks in view) makes none; the render world's
//! [`FieldGpuObjects`] counts those made.

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::render::render_resource::{
    BindGroup, BindGroupLayout, BindGroupLayoutId, Buffer, BufferDescriptor, BufferId, BufferUsages,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};

use super::cull::entry;

/// The GPU objects the fields' render world has made (buffers and bind groups), in the
/// render world: counted where they are made, so a test or a profiler sees that a steady
/// frame makes none.
#[derive(Resource, Default, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldGpuObjects {
    /// The buffers made so far.
    pub buffers: u64,
    /// The bind groups made so far.
    pub bind_groups: u64,
}

/// A storage buffer written in place each frame, made again (at the next power of two
/// of what it must hold) only when what it holds outgrows it.
#[derive(Default)]
pub(crate) struct KeptBuffer(Option<Buffer>);

impl KeptBuffer {
    /// The buffer, holding `bytes` from its start (a whole number of words; at least 16
    /// bytes are kept, so that no binding is empty).
    pub(crate) fn write(
        &mut self,
        (device, queue): (&RenderDevice, &RenderQueue),
        label: &'static str,
        bytes: &[u8],
        made: &mut FieldGpuObjects,
    ) -> &Buffer {
        self.write_as((device, queue), (label, BufferUsages::STORAGE), bytes, made)
    }

    /// [`write`](Self::write), the buffer made with `usage` (a uniform, say).
    pub(crate) fn write_as(
        &mut self,
        (device, queue): (&RenderDevice, &RenderQueue),
        (label, usage): (&'static str, BufferUsages),
        bytes: &[u8],
        made: &mut FieldGpuObjects,
    ) -> &Buffer {
        let buffer = self.sized(device, label, bytes.len() as u64, usage, made);
        if !bytes.is_empty() {
            queue.write_buffer(buffer, 0, bytes);
        }
        buffer
    }

    /// The buffer, of at least `size` bytes (and 16) with `usage` (and copies into it),
    /// its contents what they were.
    pub(crate) fn sized(
        &mut self,
        device: &RenderDevice,
        label: &'static str,
        size: u64,
        usage: BufferUsages,
        made: &mut FieldGpuObjects,
    ) -> &Buffer {
        let size = size.max(16).next_multiple_of(4);
        let usage = usage | BufferUsages::COPY_DST;
        if self
            .0
            .as_ref()
            .is_none_or(|b| b.size() < size || !b.usage().contains(usage))
        {
            made.buffers += 1;
            self.0 = Some(device.create_buffer(&BufferDescriptor {
                label: Some(label),
                size: size.next_power_of_two(),
                usage,
                mapped_at_creation: false,
            }));
        }
        self.0.as_ref().expect("a buffer was made above")
    }

    /// The buffer, if one was made.
    pub(crate) fn get(&self) -> Option<&Buffer> {
        self.0.as_ref()
    }
}

/// A bind group made again only when its layout or a buffer it binds is another.
#[derive(Default)]
pub(crate) struct KeptBindGroup {
    key: Option<(BindGroupLayoutId, Vec<(u32, BufferId)>)>,
    group: Option<BindGroup>,
}

impl KeptBindGroup {
    /// The bind group of `layout` binding all of each buffer of `entries` at its binding.
    pub(crate) fn get(
        &mut self,
        device: &RenderDevice,
        label: &'static str,
        layout: &BindGroupLayout,
        entries: &[(u32, &Buffer)],
        made: &mut FieldGpuObjects,
    ) -> BindGroup {
        let key = (
            layout.id(),
            entries
                .iter()
                .map(|(b, buffer)| (*b, buffer.id()))
                .collect(),
        );
        match &self.group {
            Some(group) if self.key.as_ref() == Some(&key) => group.clone(),
            _ => {
                made.bind_groups += 1;
                let bound: Vec<_> = entries
                    .iter()
                    .map(|(b, buffer)| entry(*b, buffer))
                    .collect();
                let group = device.create_bind_group(label, layout, &bound);
                self.key = Some(key);
                self.group = Some(group.clone());
                group
            }
        }
    }
}

/// Kept objects of each field (or other key), dropped with the fields gone this frame.
pub(crate) struct KeptFor<K, T>(HashMap<K, (T, bool)>);

impl<K, T> Default for KeptFor<K, T> {
    fn default() -> Self {
        Self(HashMap::default())
    }
}

impl<K: Eq + core::hash::Hash, T: Default> KeptFor<K, T> {
    /// The objects of `key`, kept past the next [`sweep`](Self::sweep).
    pub(crate) fn of(&mut self, key: K) -> &mut T {
        let (kept, used) = self.0.entry(key).or_default();
        *used = true;
        kept
    }

    /// Drops the objects no [`of`](Self::of) asked for since the last sweep.
    pub(crate) fn sweep(&mut self) {
        self.0.retain(|_, (_, used)| core::mem::take(used));
    }
}
