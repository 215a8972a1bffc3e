//! Presets (feature `presets`): the winds and blade settings of a look, in a RON file
//! that is a Bevy asset.
//!
//! ```ron
//! (
//!     winds: [(direction: (1.0, 0.0, 0.3), strength: 0.8, noise: (layers: [(weight: 0.9, step: 0.8)]))],
//!     blades: (stiffness: Some(0.8)),
//! )
//! ```
//!
//! A value out of range fails the load at that value, with its line; the settings in
//! use stay as they were.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use bevy::prelude::*;
use grass_wind::{Influence, ModelError, WindModel, check};
use serde::{Deserialize, Deserializer, Serialize, de::Error as _};

use crate::blade::Blade;
use crate::wind::Wind;

mod asset;
mod error;
mod write;

pub(crate) use asset::install;
pub(crate) use asset::read_asset;
pub use asset::{ActivePreset, GrassPresetLoader};
pub use error::PresetError;
pub use write::write_file_atomically;

/// A look for the grass: the global winds and the blades' settings.
#[derive(Asset, TypePath, Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct GrassPreset {
    /// The global winds (those without a region), in order. Applying a preset makes the
    /// world's global winds these; local winds (fans, blasts) are left alone.
    #[serde(deserialize_with = "winds")]
    pub winds: Vec<WindModel>,
    /// Settings given to every blade; `None` leaves a blade's own value.
    pub blades: BladeSettings,
}

impl Default for GrassPreset {
    fn default() -> Self {
        Self {
            winds: vec![WindModel::default()],
            blades: BladeSettings::default(),
        }
    }
}

/// Blade settings of a preset; each `None` leaves the blades' own values.
#[derive(Serialize, Deserialize, Reflect, Clone, Debug, Default, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct BladeSettings {
    /// The blades' height H, finite and > 0.
    #[serde(deserialize_with = "height", skip_serializing_if = "Option::is_none")]
    pub height: Option<f32>,
    /// Their number of segments N, from 1 to [`grass_wind::MAX_SEGMENTS`].
    #[serde(deserialize_with = "segments", skip_serializing_if = "Option::is_none")]
    pub segments: Option<u32>,
    /// The influence curve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub influence: Option<Influence>,
    /// Their stiffness k ∈ (0, 1].
    #[serde(
        deserialize_with = "stiffness",
        skip_serializing_if = "Option::is_none"
    )]
    pub stiffness: Option<f32>,
}

fn checked<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    check: impl FnOnce(&T) -> Result<(), ModelError>,
) -> Result<Option<T>, D::Error> {
    let value = Option::<T>::deserialize(d)?;
    if let Some(v) = &value {
        check(v).map_err(D::Error::custom)?;
    }
    Ok(value)
}

fn height<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f32>, D::Error> {
    checked(d, |&h: &f32| check::check_height(h).map(drop))
}

fn segments<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u32>, D::Error> {
    checked(d, |&n: &u32| check::check_segments(n).map(drop))
}

fn stiffness<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f32>, D::Error> {
    checked(d, |&k: &f32| check::check_stiffness(k).map(drop))
}

thread_local! {
    /// The rule a wind broke as a whole while [`winds`] read it, for
    /// [`GrassPreset::from_ron`] to report with the wind's line and as a typed cause.
    static WIND_FAULT: RefCell<Option<ModelError>> = const { RefCell::new(None) };
}

/// Reads the winds, checking each as a whole once read (a direction with a horizontal
/// part, unless radial), so that a fault is reported at that wind's place in the text.
fn winds<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<WindModel>, D::Error> {
    struct Winds;
    impl<'de> serde::de::Visitor<'de> for Winds {
        type Value = Vec<WindModel>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a list of winds")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut winds = Vec::new();
            while let Some(wind) = seq.next_element::<WindModel>()? {
                // Each wind is an entity the preset spawns: a list past the bound is
                // refused at its first wind too many, before it is read further.
                if winds.len() == MAX_PRESET_WINDS {
                    let e = ModelError::new(
                        "winds",
                        format!("more than {MAX_PRESET_WINDS}"),
                        format!("at most MAX_PRESET_WINDS = {MAX_PRESET_WINDS} winds a preset"),
                    );
                    let message = e.to_string();
                    WIND_FAULT.with(|f| *f.borrow_mut() = Some(e));
                    return Err(A::Error::custom(message));
                }
                if let Err(e) = wind.validate() {
                    let e = e.within(&format!("winds[{}]", winds.len()));
                    let message = e.to_string();
                    WIND_FAULT.with(|f| *f.borrow_mut() = Some(e));
                    return Err(A::Error::custom(message));
                }
                winds.push(wind);
            }
            Ok(winds)
        }
    }
    d.deserialize_seq(Winds)
}

/// The most global winds a preset holds (each one an entity it spawns): a preset with
/// more is refused when read, naming the bound: as many as a frame draws
/// (`grass_wind::gpu::MAX_WINDS`).
pub const MAX_PRESET_WINDS: usize = 16;

/// The longest preset name [`GrassPreset::save`] takes.
pub const MAX_PRESET_NAME: usize = 100;

/// A file's bytes and its name for errors.
pub(crate) fn read_file(path: &Path) -> Result<(Vec<u8>, String), PresetError> {
    let file = path.display().to_string();
    match std::fs::read(path) {
        Ok(bytes) => Ok((bytes, file)),
        Err(source) => Err(PresetError::Io { file, source }),
    }
}

/// A file's bytes as UTF-8 text, or the place of the first bad byte.
pub(crate) fn utf8_text<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, PresetError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        PresetError::NotText {
            file: file.to_owned(),
            line: 1 + good.iter().filter(|&&b| b == b'\n').count(),
            column: 1 + good.len() - line_start,
        }
    })
}

impl GrassPreset {
    /// The seed's settings: the model's wind, blades left as they are.
    pub fn breeze() -> Self {
        Self::default()
    }

    /// Reads a preset from RON text; `file` names it in errors, which give the line and
    /// column.
    pub fn from_ron(text: &str, file: &str) -> Result<Self, PresetError> {
        WIND_FAULT.with(|f| f.borrow_mut().take());
        let preset: GrassPreset = ron::from_str(text).map_err(|e| {
            let (line, column) = (e.span.start.line, e.span.start.col);
            match WIND_FAULT.with(|f| f.borrow_mut().take()) {
                Some(source) => PresetError::Invalid {
                    file: file.to_owned(),
                    line,
                    column,
                    source,
                },
                None => PresetError::Parse {
                    file: file.to_owned(),
                    line,
                    column,
                    source: e.code,
                },
            }
        })?;
        Ok(preset)
    }

    /// Reads a preset from a file's bytes; `file` names it in errors. Bytes that are not
    /// UTF-8 are an error at the first bad one.
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Self, PresetError> {
        Self::from_ron(utf8_text(bytes, file)?, file)
    }

    /// Reads a preset file.
    pub fn load_file(path: impl AsRef<Path>) -> Result<Self, PresetError> {
        let (bytes, file) = read_file(path.as_ref())?;
        Self::from_bytes(&bytes, &file)
    }

    /// Checks a name to save a preset as: a plain file name (an optional `.ron` is
    /// dropped) with no `/`, `\`, `..`, drive prefix (`:`), leading `.` or control
    /// character, at most [`MAX_PRESET_NAME`] bytes. Returns the name without `.ron`.
    pub fn check_name(name: &str) -> Result<&str, PresetError> {
        let refuse = |reason| {
            Err(PresetError::Name {
                name: name.to_owned(),
                reason,
            })
        };
        let plain = name.trim();
        let plain = plain.strip_suffix(".ron").unwrap_or(plain);
        if plain.is_empty() {
            return refuse("it is empty");
        }
        if plain.len() > MAX_PRESET_NAME {
            return refuse("it is longer than 100 bytes");
        }
        if plain.contains(['/', '\\']) {
            return refuse("it must not contain / or \\ (a plain file name)");
        }
        if plain.contains("..") || plain.starts_with('.') {
            return refuse("it must not contain .. or start with .");
        }
        if plain.contains(':') {
            return refuse("it must not contain : (a drive prefix)");
        }
        if plain.chars().any(char::is_control) {
            return refuse("it must not contain control characters");
        }
        Ok(plain)
    }

    /// Saves the preset as `name`.ron in `dir` (the name checked by
    /// [`check_name`](Self::check_name)), atomically as [`save_file`](Self::save_file)
    /// does. Returns the file written.
    pub fn save(&self, dir: impl AsRef<Path>, name: &str) -> Result<PathBuf, PresetError> {
        let path = dir
            .as_ref()
            .join(format!("{}.ron", Self::check_name(name)?));
        self.save_file(&path)?;
        Ok(path)
    }

    /// The preset as pretty RON, which [`from_ron`](Self::from_ron) reads back to the
    /// same settings.
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .unwrap_or_else(|e| format!("// cannot write this preset: {e}\n"))
    }

    /// Writes the preset to `path` atomically ([`write_file_atomically`]): a crash or a
    /// full disk part-way leaves the old file whole, and no file or link already beside
    /// it is opened.
    pub fn save_file(&self, path: impl AsRef<Path>) -> Result<(), PresetError> {
        let path = path.as_ref();
        write_file_atomically(path, self.to_ron().as_bytes()).map_err(|source| PresetError::Io {
            file: path.display().to_string(),
            source,
        })
    }

    /// Checks what the field-by-field checks while reading cannot: each wind as a whole
    /// (a direction with a horizontal part, unless radial).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (i, wind) in self.winds.iter().enumerate() {
            wind.validate()
                .map_err(|e| e.within(&format!("winds[{i}]")))?;
        }
        Ok(())
    }

    /// The preset taken from a world: its global winds, and the blade settings given.
    pub fn capture(world: &mut World, blades: BladeSettings) -> Self {
        let mut q = world.query::<&Wind>();
        let winds = q
            .iter(world)
            .filter(|w| w.region.is_none())
            .map(|w| w.0.clone())
            .collect();
        Self { winds, blades }
    }

    /// Applies the preset: the world's global winds become the preset's (reused in
    /// order, spawned or despawned to match), and every blade takes the settings given.
    pub fn apply(&self, world: &mut World) {
        let mut q = world.query::<(Entity, &Wind)>();
        let globals: Vec<Entity> = q
            .iter(world)
            .filter(|(_, w)| w.region.is_none())
            .map(|(e, _)| e)
            .collect();
        for (i, model) in self.winds.iter().enumerate() {
            match globals.get(i) {
                Some(&e) => {
                    if let Some(mut wind) = world.get_mut::<Wind>(e) {
                        wind.0 = model.clone();
                    }
                }
                None => {
                    world.spawn(Wind(model.clone()));
                }
            }
        }
        for &e in globals.iter().skip(self.winds.len()) {
            world.despawn(e);
        }
        let s = &self.blades;
        if s.height.is_none()
            && s.segments.is_none()
            && s.influence.is_none()
            && s.stiffness.is_none()
        {
            return;
        }
        let mut blades = world.query::<&mut Blade>();
        for mut blade in blades.iter_mut(world) {
            if let Some(h) = s.height {
                blade.height = h;
            }
            if let Some(n) = s.segments {
                blade.segments = n;
            }
            if let Some(i) = s.influence {
                blade.influence = i;
            }
            if let Some(k) = s.stiffness {
                blade.stiffness = k;
            }
        }
    }
}
