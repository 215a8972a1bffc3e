//! What the panel's controls do, as functions of the world: public, so they can be
//! tested or scripted without a panel.

use std::path::{Path, PathBuf};

use bevy::prelude::*;
use bevy_grass_wind::field::{FieldStyle, FieldStyleHandle, GrassField};
use bevy_grass_wind::patch::InPatch;
use bevy_grass_wind::presets::{BladeSettings, GrassPreset, PresetError};
use bevy_grass_wind::{Blade, GrassClock, Influence, RegionShape, Wind, WindFrame, WindModel};

/// Which blades the Blades section changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BladeTarget {
    /// Every blade.
    #[default]
    All,
    /// The blades drawn in the same patch as the picked blade.
    FieldPatch,
    /// The picked blade alone.
    Picked,
}

/// The wind's direction as a compass angle in degrees: 0 along +X, 90 along +Z.
pub fn direction_degrees(wind: &WindModel) -> f64 {
    f64::from(wind.direction.z.atan2(wind.direction.x).to_degrees())
}

/// Points the wind at `degrees` (0 along +X, 90 along +Z), keeping it horizontal.
pub fn set_direction_degrees(wind: &mut WindModel, degrees: f64) {
    let r = degrees.to_radians() as f32;
    wind.direction = Vec3::new(r.cos(), 0.0, r.sin());
}

/// Gives `blade`'s height, segments, influence and stiffness to the blades `target`
/// names (`picked`: the picked blade, for `Field` and `Picked`). Returns how many
/// blades changed.
pub fn apply_blade_settings(
    world: &mut World,
    target: BladeTarget,
    picked: Option<Entity>,
    blade: &Blade,
) -> usize {
    let field = picked.and_then(|p| world.get::<InPatch>(p).map(|i| i.0));
    let mut q = world.query::<(Entity, &mut Blade, Option<&InPatch>)>();
    let mut changed = 0;
    for (entity, mut b, patch) in q.iter_mut(world) {
        let chosen = match target {
            BladeTarget::All => true,
            BladeTarget::FieldPatch => field.is_some() && patch.map(|p| p.0) == field,
            BladeTarget::Picked => Some(entity) == picked,
        };
        if chosen && *b != *blade {
            *b = blade.clone();
            changed += 1;
        }
    }
    changed
}

/// The wind's time now, as the plugin computes it from its clock (the last tick's time
/// while the clock holds a value that is not finite).
pub fn wind_time(world: &World) -> f64 {
    let elapsed = world.resource::<Time<Virtual>>().elapsed_secs_f64();
    world
        .resource::<GrassClock>()
        .seconds(elapsed)
        .unwrap_or_else(|| world.resource::<WindFrame>().time())
}

/// Moves the wind's time to `t` (pause and speed still apply from there).
pub fn scrub_to(world: &mut World, t: f64) {
    let elapsed = world.resource::<Time<Virtual>>().elapsed_secs_f64();
    let mut clock = world.resource_mut::<GrassClock>();
    *clock = match *clock {
        GrassClock::Manual(_) => GrassClock::Manual(t),
        _ => GrassClock::Offset(t - elapsed),
    };
}

/// Moves the wind's time on by `dt` seconds: one step while paused.
pub fn step_time(world: &mut World, dt: f64) {
    let t = wind_time(world);
    scrub_to(world, t + dt);
}

/// The `.ron` files of `dir`, sorted.
pub fn preset_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    files
}

/// The `.style.ron` files in `dir`, sorted.
pub fn style_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".style.ron"))
        .collect();
    files.sort();
    files
}

/// The asset source the panel loads style files from by path, so that a field follows
/// its style's file on disk: the sandbox registers it over its `styles` folder.
pub const STYLES_SOURCE: &str = "styles";

/// Reads the field style file at `path` and dresses the [`GrassField`] on `field` in it
/// at once, checked against that field ([`FieldStyle::dress`]). Where the app has an
/// asset source named [`STYLES_SOURCE`] (the sandbox's, over its styles folder), the
/// entity's [`FieldStyleHandle`] then loads the file by its path there, so the field
/// follows the file as it changes on disk; elsewhere it holds the style as read. A broken
/// file, a style that does not suit the field, or an entity with no field changes
/// nothing.
pub fn apply_field_style(world: &mut World, field: Entity, path: &Path) -> Result<(), String> {
    let style = FieldStyle::load_file(path).map_err(|e| e.to_string())?;
    let Some(mut grass) = world.get_mut::<GrassField>(field) else {
        return Err(format!("{field} has no GrassField"));
    };
    let dressed = style
        .dress(&grass)
        .map_err(|e| format!("{}: {e} on this field", path.display()))?;
    *grass = dressed;
    let by_path = world.get_resource::<AssetServer>().and_then(|server| {
        server.get_source(STYLES_SOURCE).ok()?;
        let name = path.file_name()?.to_string_lossy().into_owned();
        Some(server.load::<FieldStyle>(format!("{STYLES_SOURCE}://{name}")))
    });
    let handle = match by_path {
        Some(handle) => handle,
        None => match world.get_resource_mut::<Assets<FieldStyle>>() {
            Some(mut styles) => styles.add(style),
            None => return Ok(()),
        },
    };
    world.entity_mut(field).insert(FieldStyleHandle(handle));
    Ok(())
}

/// Loads the preset file at `path` and applies it; on error nothing changes. Returns
/// the settings in use before it, which applied again revert the load.
pub fn load_preset(world: &mut World, path: &Path) -> Result<GrassPreset, PresetError> {
    let preset = GrassPreset::load_file(path)?;
    let before = GrassPreset::capture(world, BladeSettings::default());
    preset.apply(world);
    Ok(before)
}

/// Writes the world's global winds and `blades` as `name`.ron in `dir`, atomically; a
/// name that is not a plain file name is refused ([`GrassPreset::check_name`]). Returns
/// the file written.
pub fn save_preset(
    world: &mut World,
    dir: &Path,
    name: &str,
    blades: BladeSettings,
) -> Result<PathBuf, PresetError> {
    GrassPreset::capture(world, blades).save(dir, name)
}

/// Rust that spawns the world's winds (local ones at their place) and makes a blade of
/// the panel's settings, with this crate's API: what "copy as Rust" puts on the
/// clipboard. Only values that differ from the defaults are written.
pub fn rust_code(world: &mut World, blade: &Blade) -> String {
    use std::fmt::Write as _;
    let mut q = world.query::<(Entity, &Wind, Option<&GlobalTransform>)>();
    let mut winds: Vec<(Entity, WindModel, Transform)> = q
        .iter(world)
        .map(|(e, w, t)| {
            (
                e,
                w.0.clone(),
                t.map_or(Transform::IDENTITY, |t| t.compute_transform()),
            )
        })
        .collect();
    winds.sort_by_key(|(e, w, _)| (w.region.is_some(), *e));
    let mut out = String::from(
        "use bevy::prelude::*;\nuse bevy_grass_wind::prelude::*;\n\n\
         /// The winds tuned in the grass panel.\n\
         fn spawn_winds(mut commands: Commands) {\n",
    );
    for (_, wind, at) in &winds {
        let mut chain = String::from("Wind::default()");
        let d = WindModel::default();
        if wind.direction != d.direction {
            let v = wind.direction;
            let _ = write!(
                chain,
                "\n            .with_direction(Vec3::new({:?}, {:?}, {:?}))",
                v.x, v.y, v.z
            );
        }
        if wind.strength != d.strength {
            let _ = write!(chain, "\n            .with_strength({:?})", wind.strength);
        }
        if wind.mean != d.mean {
            let _ = write!(chain, "\n            .with_mean({:?})", wind.mean);
        }
        if wind.wave_speed != d.wave_speed {
            let _ = write!(
                chain,
                "\n            .with_wave_speed({:?})",
                wind.wave_speed
            );
        }
        if wind.noise != d.noise {
            if wind.noise.layers.is_empty() {
                chain.push_str("\n            .with_noise(WindNoise::none())");
            } else {
                chain.push_str(
                    "\n            .with_noise(WindNoise {\n                layers: vec![\n",
                );
                for layer in &wind.noise.layers {
                    let _ = writeln!(
                        chain,
                        "                    NoiseLayer::new({:?}, {:?}).expect(\"a valid layer\"),",
                        layer.weight(),
                        layer.step()
                    );
                }
                chain.push_str("                ],\n            })");
            }
        }
        match &wind.region {
            None => {
                let _ = writeln!(out, "    commands.spawn(\n        {chain},\n    );");
            }
            Some(region) => {
                let shape = match region.shape {
                    RegionShape::Sphere { radius } => {
                        format!("WindRegion::sphere({radius:?}, {:?})", region.falloff)
                    }
                    RegionShape::Box { half_size: h } => format!(
                        "WindRegion::cuboid(Vec3::new({:?}, {:?}, {:?}), {:?})",
                        2.0 * h.x,
                        2.0 * h.y,
                        2.0 * h.z,
                        region.falloff
                    ),
                };
                let radial = if region.radial {
                    ".with_radial(true)"
                } else {
                    ""
                };
                let (t, r) = (at.translation, at.rotation);
                // A region is turned with its entity: a turned one keeps its rotation.
                let turned = if r.angle_between(Quat::IDENTITY) > 1e-6 {
                    format!(
                        "\n            .with_rotation(Quat::from_xyzw({:?}, {:?}, {:?}, {:?}))",
                        r.x, r.y, r.z, r.w
                    )
                } else {
                    String::new()
                };
                let _ = writeln!(
                    out,
                    "    commands.spawn((\n        {chain}\n            .with_region({shape}{radial}),\n        \
                     Transform::from_xyz({:?}, {:?}, {:?}){turned},\n    ));",
                    t.x, t.y, t.z
                );
            }
        }
    }
    out.push_str("}\n\n/// A blade of the panel's settings.\nfn grass_blade() -> Blade {\n    ");
    let _ = write!(out, "Blade::new({:?}, {})", blade.height, blade.segments);
    let d = Blade::new(blade.height, blade.segments);
    if blade.influence != d.influence {
        let curve = match blade.influence {
            Influence::Linear => "Influence::Linear".to_owned(),
            Influence::Power(p) => format!("Influence::Power({p:?})"),
            Influence::PowerPlusLinear(p) => format!("Influence::PowerPlusLinear({p:?})"),
        };
        let _ = write!(out, "\n        .with_influence({curve})");
    }
    if blade.stiffness != d.stiffness {
        let _ = write!(out, "\n        .with_stiffness({:?})", blade.stiffness);
    }
    out.push_str("\n}\n");
    out
}

/// The world's global winds and `blades` as preset RON: what "copy as RON" puts on the
/// clipboard ([`GrassPreset::from_ron`] reads it back).
pub fn ron_text(world: &mut World, blades: BladeSettings) -> String {
    GrassPreset::capture(world, blades).to_ron()
}
