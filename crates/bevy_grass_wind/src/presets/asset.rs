//! Presets as Bevy assets: the loader, the preset a game wants applied, and the plugin.

use bevy::asset::{AssetLoadFailedEvent, AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;

use super::{GrassPreset, PresetError};
use crate::schedule::GrassWindSchedule;

/// Loads `.ron` presets as [`GrassPreset`] assets.
#[derive(Default, TypePath)]
pub struct GrassPresetLoader;

impl AssetLoader for GrassPresetLoader {
    type Asset = GrassPreset;
    type Settings = ();
    type Error = PresetError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<GrassPreset, PresetError> {
        let (bytes, file) = read_asset(reader, load_context).await?;
        GrassPreset::from_bytes(&bytes, &file)
    }

    fn extensions(&self) -> &[&str] {
        &["ron"]
    }
}

/// An asset file's bytes and its path, for errors.
pub(crate) async fn read_asset(
    reader: &mut dyn Reader,
    load_context: &LoadContext<'_>,
) -> Result<(Vec<u8>, String), PresetError> {
    let file = load_context.path().to_string();
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .await
        .map_err(|source| PresetError::Io {
            file: file.clone(),
            source,
        })?;
    Ok((bytes, file))
}

/// The preset a game wants applied: set it to a handle (`asset_server.load(...)`), and
/// the preset is applied once it loads, and again whenever it changes (hot reload with
/// Bevy's `file_watcher`). A preset that fails to load is reported and changes nothing.
#[derive(Resource, Clone, Debug, Default)]
pub struct ActivePreset {
    /// The preset to apply.
    pub handle: Option<Handle<GrassPreset>>,
    /// The last load error, for a panel to show (the log has it too).
    pub error: Option<String>,
}

/// Registers the preset asset and its loader, and applies [`ActivePreset`] in the
/// schedule of [`GrassWindPlugin`](crate::GrassWindPlugin), before its systems: done by
/// that plugin when the app has Bevy's `AssetPlugin`.
pub(crate) fn install(app: &mut App) {
    let schedule = GrassWindSchedule::of(app);
    app.init_asset::<GrassPreset>()
        .init_asset_loader::<GrassPresetLoader>()
        .init_resource::<ActivePreset>()
        .add_systems(
            schedule,
            apply_active_preset.before(crate::schedule::GrassWindSystems::Winds),
        );
}

/// Applies the active preset when it has loaded or changed, and keeps its load error.
fn apply_active_preset(
    mut commands: Commands,
    mut loaded: MessageReader<AssetEvent<GrassPreset>>,
    mut failed: MessageReader<AssetLoadFailedEvent<GrassPreset>>,
    mut active: ResMut<ActivePreset>,
    presets: Res<Assets<GrassPreset>>,
) {
    let id = active.handle.as_ref().map(Handle::id);
    let apply = loaded
        .read()
        .any(|e| id.is_some_and(|id| e.is_loaded_with_dependencies(id) || e.is_modified(id)));
    let error = failed
        .read()
        .filter(|f| Some(f.id) == id)
        .map(|f| f.error.to_string())
        .last();
    if let Some(error) = error {
        warn!("preset not applied, settings kept: {error}");
        active.error = Some(error);
    }
    if apply && let Some(preset) = id.and_then(|id| presets.get(id)).cloned() {
        commands.queue(move |world: &mut World| preset.apply(world));
        active.error = None;
    }
}
