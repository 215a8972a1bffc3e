//! Field styles (features `render` and `presets`): a field's look as an asset,
//! [`FieldStyle`], read from RON (`assets/styles/*.style.ron`) and set on a field's entity
//! with [`FieldStyleHandle`]. The style is applied to the entity's [`GrassField`] when it
//! loads and again whenever it changes (hot reload with Bevy's `file_watcher`), which
//! builds the field again. A style that fails to read or check is reported (the log, and
//! [`FieldStyleError`] on the field) and changes nothing.

use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use grass_wind::ModelError;
use grass_wind::scatter::{FieldClumps, FieldSpec, FieldVariation};
use serde::{Deserialize, Serialize};

use crate::field::component::{FieldDryness, GrassField};
use crate::field::variety::{FieldHues, FieldLight, FieldPlants};
use crate::presets::PresetError;

/// The look of a field: its blades' shapes and colours. Every value is optional in the
/// file (an absent one takes the default, [`GrassField::default`]'s).
#[derive(Asset, TypePath, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FieldStyle {
    /// The style's name, as a panel shows it.
    pub name: String,
    /// Blades a square unit; `None` keeps the field's.
    pub density: Option<f32>,
    /// The range blade heights are drawn from (start, end).
    pub height: (f32, f32),
    /// Blade widths at the root.
    pub width: (f32, f32),
    /// Stiffnesses.
    pub stiffness: (f32, f32),
    /// Exponents of the influence curve.
    pub exponent: (f32, f32),
    /// Shades (a brightness factor on the colour).
    pub shade: (f32, f32),
    /// The colour at the root, sRGB, each channel in [0, 1].
    pub root_color: (f32, f32, f32),
    /// The colour at the tip, sRGB.
    pub tip_color: (f32, f32, f32),
    /// How much of the width is left at the tip, in [0, 1].
    pub tip_width: f32,
    /// The material's roughness, in [0, 1].
    pub roughness: f32,
    /// Patches of taller, darker or bare grass across the field; `None` for none.
    pub variation: Option<FieldVariation>,
    /// The colour of dry grass, sRGB ([`FieldDryness`]).
    pub dry_color: (f32, f32, f32),
    /// The share of each living blade's length, from its tip, gone dry, in [0, 1].
    pub dry_tips: f32,
    /// The share of dead blades, in [0, 1].
    pub dead: f32,
    /// Blades gathered into clumps; `None` for none.
    pub clumps: Option<FieldClumps>,
    /// How far a blade may turn about its spine, root to tip, in radians in [0, π].
    pub twist: f32,
    /// Colour patches; `None` for none.
    pub hues: Option<StyleHues>,
    /// The share of blades that are flowers, in [0, 1] ([`FieldPlants`]).
    pub flowers: f32,
    /// A flower's head colour, sRGB.
    pub flower_color: (f32, f32, f32),
    /// A flower head's width, in units.
    pub flower_size: f32,
    /// The share of blades that are seed heads, in [0, 1].
    pub seed_heads: f32,
    /// A seed head's ear colour, sRGB.
    pub seed_color: (f32, f32, f32),
    /// How far the normal turns out towards a blade's edges, in radians ([`FieldLight`]).
    pub rounding: f32,
    /// The share of light let through a blade, in [0, 1].
    pub translucency: f32,
    /// The ambient light at the root, as a share of the tip's, in [0, 1].
    pub root_ambient: f32,
}

/// A style's colour patches ([`FieldHues`]), its colour in sRGB.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StyleHues {
    /// The colour the patches turn tips towards, sRGB.
    pub color: (f32, f32, f32),
    /// The patches' size, in units.
    pub size: f32,
    /// The most a tip turns, in [0, 1].
    pub amount: f32,
    /// How much of that turn a blade of grass takes, in [0, 1] (0: only flowers turn).
    pub grass: f32,
}

impl Default for StyleHues {
    fn default() -> Self {
        let hues = FieldHues::default();
        Self {
            color: srgb_of(hues.color),
            size: hues.size,
            amount: hues.amount,
            grass: hues.grass,
        }
    }
}

fn srgb_of(c: Color) -> (f32, f32, f32) {
    let c = c.to_srgba();
    (c.red, c.green, c.blue)
}

fn srgb(c: (f32, f32, f32)) -> Color {
    Color::srgb(c.0, c.1, c.2)
}

impl Default for FieldStyle {
    fn default() -> Self {
        Self::of(&GrassField::default())
    }
}

impl FieldStyle {
    /// The style a field has now.
    pub fn of(field: &GrassField) -> Self {
        let spec = &field.spec;
        let range = |r: &core::ops::Range<f32>| (r.start, r.end);
        let srgb = srgb_of;
        let plants = &field.plants;
        let light = &field.light;
        Self {
            name: String::new(),
            density: Some(spec.density),
            height: range(&spec.height),
            width: range(&spec.width),
            stiffness: range(&spec.stiffness),
            exponent: range(&spec.exponent),
            shade: range(&spec.shade),
            root_color: srgb(field.root_color),
            tip_color: srgb(field.tip_color),
            tip_width: field.tip_width,
            roughness: field.roughness,
            variation: spec.variation,
            dry_color: srgb(field.dryness.color),
            dry_tips: field.dryness.tips,
            dead: field.dryness.dead,
            clumps: spec.clumps,
            twist: field.twist,
            hues: field.hues.map(|h| StyleHues {
                color: srgb(h.color),
                size: h.size,
                amount: h.amount,
                grass: h.grass,
            }),
            flowers: plants.flowers,
            flower_color: srgb(plants.flower_color),
            flower_size: plants.flower_size,
            seed_heads: plants.seed_heads,
            seed_color: srgb(plants.seed_color),
            rounding: light.rounding,
            translucency: light.translucency,
            root_ambient: light.root_ambient,
        }
    }

    /// The style's twist, colour patches, plants and light, as a field has them.
    fn look(&self) -> (f32, Option<FieldHues>, FieldPlants, FieldLight) {
        let hues = self.hues.map(|h| FieldHues {
            color: srgb(h.color),
            size: h.size,
            amount: h.amount,
            grass: h.grass,
        });
        let plants = FieldPlants {
            flowers: self.flowers,
            flower_color: srgb(self.flower_color),
            flower_size: self.flower_size,
            seed_heads: self.seed_heads,
            seed_color: srgb(self.seed_color),
        };
        let light = FieldLight {
            rounding: self.rounding,
            translucency: self.translucency,
            root_ambient: self.root_ambient,
        };
        (self.twist, hues, plants, light)
    }

    /// Sets the style's values on `field`, leaving what it does not say (the rectangle,
    /// the seed, the segments, the ground, the LOD, …); a value already equal is not
    /// written, so an unchanged style does not rebuild the field.
    pub fn apply(&self, field: &mut GrassField) {
        let mut spec = field.spec.clone();
        self.apply_spec(&mut spec);
        if spec != field.spec {
            field.spec = spec;
        }
        if field.root_color != srgb(self.root_color) {
            field.root_color = srgb(self.root_color);
        }
        if field.tip_color != srgb(self.tip_color) {
            field.tip_color = srgb(self.tip_color);
        }
        if field.tip_width != self.tip_width {
            field.tip_width = self.tip_width;
        }
        if field.roughness != self.roughness {
            field.roughness = self.roughness;
        }
        let dryness = FieldDryness {
            color: srgb(self.dry_color),
            tips: self.dry_tips,
            dead: self.dead,
        };
        if field.dryness != dryness {
            field.dryness = dryness;
        }
        let (twist, hues, plants, light) = self.look();
        if field.twist != twist {
            field.twist = twist;
        }
        if field.hues != hues {
            field.hues = hues;
        }
        if field.plants != plants {
            field.plants = plants;
        }
        if field.light != light {
            field.light = light;
        }
    }

    fn apply_spec(&self, spec: &mut FieldSpec) {
        if let Some(density) = self.density {
            spec.density = density;
        }
        spec.height = self.height.0..self.height.1;
        spec.width = self.width.0..self.width.1;
        spec.stiffness = self.stiffness.0..self.stiffness.1;
        spec.exponent = self.exponent.0..self.exponent.1;
        spec.shade = self.shade.0..self.shade.1;
        spec.variation = self.variation;
        spec.clumps = self.clumps;
    }

    /// `field` dressed in the style, checked as the field it makes (its chunks and its
    /// rectangle with the style's blades): a style may suit one field and not another.
    ///
    /// # Errors
    /// The first value the dressed field refuses, and its limit.
    pub fn dress(&self, field: &GrassField) -> Result<GrassField, ModelError> {
        let mut dressed = field.clone();
        self.apply(&mut dressed);
        dressed.spec.validate()?;
        dressed.validate_look()?;
        Ok(dressed)
    }

    /// Checks every value: the blades' as [`FieldSpec::validate`] checks them (on the
    /// default field's rectangle and chunks), the colours, the tip's width and the
    /// roughness; a density, if given, must be above 0. The error names the first bad
    /// value and its limit. A style valid here may still not suit a field of other
    /// chunks or another rectangle: [`dress`](Self::dress) checks it against the field
    /// it dresses, as the plugin does before applying it.
    pub fn validate(&self) -> Result<(), ModelError> {
        // A style's density dresses a field that keeps its rectangle: none at all would
        // leave a meadow sized by its density (the sandbox's) endless.
        if let Some(density) = self.density
            && (density.is_nan() || density <= 0.0)
        {
            return Err(ModelError::new(
                "density",
                density,
                "must be > 0 (blades a unit², or leave it out to keep the field's)",
            ));
        }
        let mut spec = FieldSpec::default();
        self.apply_spec(&mut spec);
        spec.validate()?;
        let (twist, hues, plants, light) = self.look();
        GrassField {
            twist,
            hues,
            plants,
            light,
            ..GrassField::default()
        }
        .validate_look()?;
        let hue = self.hues.map_or((0.0, 0.0, 0.0), |h| h.color);
        for (name, c) in [
            ("root_color", self.root_color),
            ("tip_color", self.tip_color),
            ("dry_color", self.dry_color),
            ("flower_color", self.flower_color),
            ("seed_color", self.seed_color),
            ("hues.color", hue),
        ] {
            for (channel, v) in ["0", "1", "2"].into_iter().zip([c.0, c.1, c.2]) {
                if !(0.0..=1.0).contains(&v) {
                    return Err(ModelError::new(
                        format!("{name}.{channel}"),
                        v,
                        "must be in [0, 1]",
                    ));
                }
            }
        }
        for (name, v) in [
            ("tip_width", self.tip_width),
            ("roughness", self.roughness),
            ("dry_tips", self.dry_tips),
            ("dead", self.dead),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(ModelError::new(name, v, "must be in [0, 1]"));
            }
        }
        Ok(())
    }

    /// Reads a style from RON text and checks it; `file` names it in errors, which give
    /// the line and column (of the bad value's key, for a value out of range).
    pub fn from_ron(text: &str, file: &str) -> Result<Self, PresetError> {
        let style: FieldStyle = ron::from_str(text).map_err(|e| PresetError::Parse {
            file: file.to_owned(),
            line: e.span.start.line,
            column: e.span.start.col,
            source: e.code,
        })?;
        style.validate().map_err(|source| {
            // The value's own key (`height` of `height.end`), or the style's flat key for
            // a field's grouped value (`flowers` of `plants.flowers`).
            let mut keys = source.field.split('.');
            let first = keys.next().unwrap_or_default();
            let last = keys.next_back().unwrap_or(first);
            let (line, column) = place_of(text, first)
                .or_else(|| place_of(text, last))
                .unwrap_or((1, 1));
            PresetError::Invalid {
                file: file.to_owned(),
                line,
                column,
                source,
            }
        })?;
        Ok(style)
    }

    /// Reads a style from a file's bytes; `file` names it in errors.
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Self, PresetError> {
        Self::from_ron(crate::presets::utf8_text(bytes, file)?, file)
    }

    /// Reads a style file.
    pub fn load_file(path: impl AsRef<std::path::Path>) -> Result<Self, PresetError> {
        let (bytes, file) = crate::presets::read_file(path.as_ref())?;
        Self::from_bytes(&bytes, &file)
    }
}

/// The 1-based line and column of the first `key:` in `text`.
fn place_of(text: &str, key: &str) -> Option<(usize, usize)> {
    for (i, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(at) = line[from..].find(key) {
            let start = from + at;
            let rest = line[start + key.len()..].trim_start();
            let whole = !line[..start]
                .chars()
                .last()
                .is_some_and(|c| c.is_alphanumeric() || c == '_');
            if whole && rest.starts_with(':') {
                return Some((i + 1, line[..start].chars().count() + 1));
            }
            from = start + key.len();
        }
    }
    None
}

/// Loads `.style.ron` files as [`FieldStyle`] assets.
#[derive(Default, TypePath)]
pub struct FieldStyleLoader;

impl AssetLoader for FieldStyleLoader {
    type Asset = FieldStyle;
    type Settings = ();
    type Error = PresetError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<FieldStyle, PresetError> {
        let (bytes, file) = crate::presets::read_asset(reader, load_context).await?;
        FieldStyle::from_bytes(&bytes, &file)
    }

    fn extensions(&self) -> &[&str] {
        &["style.ron"]
    }
}

impl GrassField {
    /// A field `size` wide (X) and deep (Z), centered on its entity, dressed in `style`
    /// ([`FieldStyle::dress`]).
    ///
    /// # Errors
    /// The first value the dressed field refuses (the size, or a style that does not suit
    /// it), and its limit.
    pub fn from_style(size: Vec2, style: &FieldStyle) -> Result<Self, ModelError> {
        style.dress(&Self::new(size))
    }
}

/// The style of the [`GrassField`] on the same entity: applied to it once loaded, and
/// again whenever the style changes.
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq, Deref)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct FieldStyleHandle(pub Handle<FieldStyle>);

/// Why the field's style could not be applied (its last load error); removed when a
/// style is applied.
#[derive(Component, Clone, Debug, PartialEq, Eq)]
pub struct FieldStyleError(pub String);

pub(crate) fn build(app: &mut App) {
    app.init_asset::<FieldStyle>()
        .init_asset_loader::<FieldStyleLoader>()
        .register_type::<FieldStyleHandle>();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_out_of_range_names_its_key_line_and_limit() {
        let text = "(\n  name: \"x\",\n  height: (0.3, -2.0),\n)\n";
        let e = FieldStyle::from_ron(text, "x.style.ron").expect_err("refused");
        let message = e.to_string();
        assert!(message.starts_with("x.style.ron:3:3:"), "{message}");
        assert!(message.contains("height"), "{message}");
        let e = FieldStyle::from_ron("(tip_color: (0.5, 1.5, 0.0))", "y").expect_err("refused");
        assert!(e.to_string().contains("tip_color.1"), "{e}");
        let e = FieldStyle::from_ron("(colour: (0.5, 0.5, 0.0))", "z").expect_err("refused");
        assert!(e.to_string().starts_with("z:1:"), "{e}");
        // A field's grouped value is placed at the style's own key.
        let text = "(\n  flowers: 0.7,\n  seed_heads: 0.5,\n)\n";
        let e = FieldStyle::from_ron(text, "p")
            .expect_err("refused")
            .to_string();
        assert!(
            e.starts_with("p:3:3:") && e.contains("plants.seed_heads"),
            "{e}"
        );
        let e = FieldStyle::from_ron("(hues: Some((size: -1.0)))", "h").expect_err("refused");
        assert!(e.to_string().contains("hues.size"), "{e}");
        let e = FieldStyle::from_ron("(clumps: Some((size: 0.2, pull: 1.0)))", "c")
            .expect_err("refused");
        assert!(e.to_string().contains("clumps.pull"), "{e}");
    }

    #[test]
    fn a_styles_look_is_the_fields_and_back() {
        let text = "(clumps: Some((size: 0.4, pull: 0.5)), twist: 0.8, \
                    hues: Some((color: (0.9, 0.8, 0.1), size: 5.0, amount: 0.4)), \
                    flowers: 0.05, seed_heads: 0.1, rounding: 0.4, translucency: 0.3, \
                    root_ambient: 0.5)";
        let style = FieldStyle::from_ron(text, "look").expect("valid");
        let mut field = GrassField::default();
        style.apply(&mut field);
        assert_eq!(field.spec.clumps.map(|c| c.pull), Some(0.5));
        assert_eq!(field.twist, 0.8);
        assert_eq!(field.hues.map(|h| h.amount), Some(0.4));
        assert_eq!((field.plants.flowers, field.plants.seed_heads), (0.05, 0.1));
        assert_eq!(field.light.translucency, 0.3);
        let back = FieldStyle::of(&field);
        assert_eq!(
            (back.clumps, back.twist, back.flowers),
            (style.clumps, 0.8, 0.05)
        );
        let hue = back.hues.expect("hues").color;
        assert!(
            (hue.0 - 0.9).abs() < 1e-5 && (hue.2 - 0.1).abs() < 1e-5,
            "{hue:?}"
        );
    }

    #[test]
    fn a_style_sets_the_look_and_keeps_the_rest() {
        let mut field = GrassField::default();
        field.spec.seed = 42;
        field.spec.segments = 9;
        let style = FieldStyle {
            density: None,
            height: (1.0, 1.5),
            root_color: (0.2, 0.1, 0.0),
            roughness: 0.3,
            ..FieldStyle::default()
        };
        style.validate().expect("valid");
        style.apply(&mut field);
        assert_eq!(field.spec.height, 1.0..1.5);
        assert_eq!((field.spec.seed, field.spec.segments), (42, 9));
        assert_eq!(field.spec.density, GrassField::default().spec.density);
        assert_eq!(field.root_color, Color::srgb(0.2, 0.1, 0.0));
        assert_eq!(field.roughness, 0.3);
        assert_eq!(FieldStyle::of(&field).height, (1.0, 1.5));
        // The default style is the default field's look.
        let mut plain = GrassField::default();
        FieldStyle::default().apply(&mut plain);
        assert_eq!(plain.spec, GrassField::default().spec);
    }
}
