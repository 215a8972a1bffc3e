//! The trample map on the GPU: [`FieldTrample`] keeps a window of the map's cells around
//! each camera in a buffer every field's shader reads, and uploads only the cells that
//! changed (`grass_wind::trample::gpu`), so drawn blades are trampled and cut as the CPU
//! poses them.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::renderer::RenderDevice;
use bevy::render::storage::ShaderBuffer;
use grass_wind::trample::gpu::{
    MAX_WINDOWS, RECORD_BYTES, Record, TrampleWindows, VIEW_BYTES, WINDOW_SIDE_RANGE,
};

use crate::frame::WindFrame;
use crate::trample::TrampleMap;

/// How the GPU fields see the trample map. Read when the plugin starts and whenever it
/// changes; a value out of range is reported and the one in use kept.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Resource, Default, Debug)]
pub struct FieldTrampleSettings {
    /// Cells along each side of a camera's window, in [8, 2048] (default 256: 64 m at
    /// the default 0.25 m cells, so trails show up to 32 m or more from the camera).
    /// Beyond every window the GPU draws grass untrampled; the CPU still knows it. Each
    /// window takes 32 bytes a cell of GPU memory (2 MiB at 256).
    pub window_cells: u32,
    /// How many cameras have a window: the active 3D cameras in order of
    /// [`Camera::order`], in [1, 8] (default 2).
    pub cameras: u32,
}

impl Default for FieldTrampleSettings {
    fn default() -> Self {
        Self {
            window_cells: 256,
            cameras: 2,
        }
    }
}

/// The GPU's copy of the trample map: the buffer the fields' shader reads (binding 106
/// of the field pass), and what was uploaded last tick.
#[derive(Resource, Debug)]
pub struct FieldTrample {
    /// The settings, the time and the windows (`grass_wind::trample::gpu::TrampleView`),
    /// then the cells' records, 32 bytes each (`grass_wind::trample::gpu::record`); written
    /// in place, record by record.
    pub buffer: Handle<ShaderBuffer>,
    pub(crate) windows: TrampleWindows,
    settings: FieldTrampleSettings,
    view_bytes: Vec<u8>,
    /// The view changed since the render world last took it.
    pub(crate) view_changed: bool,
    /// Bumped when the cell buffer is made anew: writes meant for the old one are
    /// dropped.
    pub(crate) generation: u64,
    /// Nothing is trampled and every record is untouched grass: nothing to do.
    idle: bool,
    /// The bytes uploaded last tick: the records that changed and the view.
    pub last_upload: usize,
    /// The records that changed last tick.
    pub last_records: usize,
}

impl FromWorld for FieldTrample {
    fn from_world(world: &mut World) -> Self {
        let settings = *world.get_resource_or_init::<FieldTrampleSettings>();
        let limit = binding_limit(world.get_resource::<RenderDevice>());
        let (windows, settings) = match windows_for(settings, limit) {
            Ok(w) => (w, settings),
            Err(e) => {
                warn!("FieldTrampleSettings: {e}; the defaults are used");
                let d = FieldTrampleSettings::default();
                (windows_for(d, limit).expect("the defaults are valid"), d)
            }
        };
        let mut buffers = world.resource_mut::<Assets<ShaderBuffer>>();
        Self {
            buffer: buffers.add(ShaderBuffer::with_size(
                windows.buffer_size(),
                RenderAssetUsages::default(),
            )),
            view_bytes: windows.view(0.0).bytes(),
            windows,
            settings,
            // A zeroed view already says: no window, nothing trampled.
            view_changed: false,
            generation: 0,
            idle: true,
            last_upload: 0,
            last_records: 0,
        }
    }
}

/// The largest storage binding the adapter takes, in bytes, where there is one.
fn binding_limit(device: Option<&RenderDevice>) -> Option<u64> {
    device.map(|d| d.limits().max_storage_buffer_binding_size)
}

/// The most cells along a window's side with which `cameras` windows fit in a storage
/// binding of `limit` bytes (at least the smallest side).
fn side_within(limit: u64, cameras: u32) -> u32 {
    let per_cell = (RECORD_BYTES as u64) * u64::from(cameras.max(1));
    let cells = limit.saturating_sub(VIEW_BYTES as u64) / per_cell;
    ((cells as f64).sqrt().floor() as u32).max(WINDOW_SIDE_RANGE.0)
}

/// The windows `settings` ask for; where their buffer would pass the adapter's largest
/// storage binding (`limit`), with fewer cells a side, said once with the value and the
/// limit (a larger buffer would stop the app at wgpu's validation).
fn windows_for(
    settings: FieldTrampleSettings,
    limit: Option<u64>,
) -> Result<TrampleWindows, grass_wind::ModelError> {
    let windows = TrampleWindows::new(settings.window_cells, settings.cameras as usize)?;
    let Some(limit) = limit.filter(|&l| windows.buffer_size() as u64 > l) else {
        return Ok(windows);
    };
    let side = side_within(limit, settings.cameras).min(settings.window_cells);
    warn!(
        "FieldTrampleSettings: window_cells {} for {} cameras needs a buffer of {} bytes, more \
         than the adapter's largest storage binding of {limit} bytes; {side} cells a side are \
         used",
        settings.window_cells,
        settings.cameras,
        windows.buffer_size()
    );
    TrampleWindows::new(side, settings.cameras as usize)
}

impl FieldTrample {
    /// The buffer's bytes as the GPU holds them once this tick's writes are made.
    pub fn buffer_bytes(&self) -> Vec<u8> {
        let mut bytes = self.view_bytes.clone();
        bytes.extend(self.windows.record_bytes());
        bytes
    }

    /// The view's bytes of the last tick (the start of the buffer).
    pub fn view_bytes(&self) -> &[u8] {
        &self.view_bytes
    }

    /// Every record, as the GPU holds it once this tick's writes are made.
    pub fn records(&self) -> &[Record] {
        self.windows.records()
    }

    /// Window `w`'s first cell (i, k), if a camera has it.
    pub fn window(&self, w: usize) -> Option<(i32, i32)> {
        self.windows.origin(w)
    }

    /// The GPU memory the map takes: the view and the records.
    pub fn gpu_bytes(&self) -> usize {
        self.windows.buffer_size()
    }

    /// The records written since the render world last took them, by record index.
    pub(crate) fn take_writes(&mut self) -> Vec<(u32, Record)> {
        self.windows.take_writes()
    }
}

/// Follows the map and the cameras: the records that changed this tick are marked for
/// upload, and the view is written. Nothing is done while nothing is trampled.
#[allow(clippy::too_many_arguments)]
pub(crate) fn upload_trample(
    frame: Res<WindFrame>,
    map: Option<ResMut<TrampleMap>>,
    settings: Res<FieldTrampleSettings>,
    mut trample: ResMut<FieldTrample>,
    cameras: Query<(Entity, &Camera, &GlobalTransform), With<Camera3d>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut reported: Local<Option<FieldTrampleSettings>>,
    device: Option<Res<RenderDevice>>,
) {
    let Some(mut map) = map else {
        return;
    };
    let trample = &mut *trample;
    if *settings != trample.settings && *reported != Some(*settings) {
        match windows_for(*settings, binding_limit(device.as_deref())) {
            Ok(windows) => {
                // A new size: a new, zeroed buffer, which the field pass binds;
                // the new copy starts empty and writes every cell in its windows.
                trample.windows = windows;
                trample.settings = *settings;
                trample.generation += 1;
                trample.idle = false;
                trample.view_changed = true;
                if let Some(mut buffer) = buffers.get_mut(&trample.buffer) {
                    buffer.buffer_description.size = trample.windows.buffer_size() as u64;
                }
                map.bypass_change_detection().cells.log_changes(false);
                *reported = None;
            }
            Err(e) => {
                warn!("FieldTrampleSettings: {e}; the settings in use are kept");
                *reported = Some(*settings);
            }
        }
    }
    if map.is_empty() && trample.idle {
        trample.last_upload = 0;
        trample.last_records = 0;
        return;
    }
    let mut cameras: Vec<_> = cameras
        .iter()
        .filter(|(_, camera, _)| camera.is_active)
        .map(|(entity, camera, at)| (camera.order, entity, at.translation()))
        .collect();
    cameras.sort_by_key(|&(order, entity, _)| (order, entity));
    let centers: Vec<Vec2> = cameras
        .iter()
        .take(MAX_WINDOWS)
        .map(|&(_, _, at)| Vec2::new(at.x, at.z))
        .collect();
    let t = frame.time();
    // The map is read, and its change log taken: not a change of the map (no pose is
    // redone for it).
    let cells = &mut map.bypass_change_detection().cells;
    trample.windows.update(cells, &centers, t);
    trample.idle = cells.is_empty();
    trample.view_bytes = trample.windows.view(t).bytes();
    trample.view_changed = true;
    trample.last_records = trample.windows.take_written();
    trample.last_upload = trample.last_records * RECORD_BYTES + trample.view_bytes.len();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest accepted windows (2048 cells a side for 8 cameras: 1 GiB) on an
    /// adapter whose storage bindings hold 128 MiB: cut to what fits, so no buffer passes
    /// the limit; windows that fit are kept as asked.
    #[test]
    fn windows_are_cut_to_the_adapters_largest_binding() {
        let limit = 128 << 20;
        let settings = FieldTrampleSettings {
            window_cells: 2048,
            cameras: 8,
        };
        let full = windows_for(settings, None).expect("valid");
        assert!(full.buffer_size() as u64 > 1 << 30);
        let cut = windows_for(settings, Some(limit)).expect("valid");
        assert!(cut.buffer_size() as u64 <= limit, "{}", cut.buffer_size());
        let side = side_within(limit, 8);
        assert_eq!(side, 724, "√(128 MiB / 256 B)");
        let one_more = TrampleWindows::new(side + 1, 8).expect("valid");
        assert!(
            one_more.buffer_size() as u64 > limit,
            "the largest that fits"
        );
        let kept = windows_for(FieldTrampleSettings::default(), Some(limit)).expect("valid");
        assert_eq!(
            kept.buffer_size(),
            windows_for(FieldTrampleSettings::default(), None)
                .expect("valid")
                .buffer_size()
        );
    }
}
