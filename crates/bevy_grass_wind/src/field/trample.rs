//! The trample map on the GPU: [`FieldTrample`] keeps a window of the map's cells around
//! each camera in a buffer every field's shader reads, and uploads only the cells that
//! changed (`grass_wind::trample::gpu`), so drawn blades are trampled and cut as the CPU
//! poses them.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::storage::ShaderBuffer;
use grass_wind::trample::gpu::{MAX_WINDOWS, RECORD_BYTES, Record, TrampleWindows};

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
        let (windows, settings) = match windows_for(settings) {
            Ok(w) => (w, settings),
            Err(e) => {
                warn!("FieldTrampleSettings: {e}; the defaults are used");
                let d = FieldTrampleSettings::default();
                (windows_for(d).expect("the defaults are valid"), d)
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

fn windows_for(settings: FieldTrampleSettings) -> Result<TrampleWindows, grass_wind::ModelError> {
    TrampleWindows::new(settings.window_cells, settings.cameras as usize)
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
pub(crate) fn upload_trample(
    frame: Res<WindFrame>,
    map: Option<ResMut<TrampleMap>>,
    settings: Res<FieldTrampleSettings>,
    mut trample: ResMut<FieldTrample>,
    cameras: Query<(Entity, &Camera, &GlobalTransform), With<Camera3d>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut reported: Local<Option<FieldTrampleSettings>>,
) {
    let Some(mut map) = map else {
        return;
    };
    let trample = &mut *trample;
    if *settings != trample.settings && *reported != Some(*settings) {
        match windows_for(*settings) {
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
    let centres: Vec<Vec2> = cameras
        .iter()
        .take(MAX_WINDOWS)
        .map(|&(_, _, at)| Vec2::new(at.x, at.z))
        .collect();
    let t = frame.time();
    // The map is read, and its change log taken: not a change of the map (no pose is
    // redone for it).
    let cells = &mut map.bypass_change_detection().cells;
    trample.windows.update(cells, &centres, t);
    trample.idle = cells.is_empty();
    trample.view_bytes = trample.windows.view(t).bytes();
    trample.view_changed = true;
    trample.last_records = trample.windows.take_written();
    trample.last_upload = trample.last_records * RECORD_BYTES + trample.view_bytes.len();
}
