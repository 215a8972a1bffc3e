//! The winds of one frame packed for a shader: what a GPU needs to bend blades by the
//! same model the CPU computes, a few KiB whatever the number of blades.
//!
//! WGSL has no `f64`, so the shader never sees the absolute time and never evaluates
//! Hash. For each layer of each wind the CPU tabulates Hash(j) over the steps the frame's
//! felt times need ([`WindTable`](crate::WindTable), built in `f64`), and uploads the first step j₀ with
//! the offset x₀ = t/Δt − j₀, a small number that `f32` holds well after months of play.
//! The shader forms a blade's x = x₀ − (r·d)/c/Δt, j = ⌊x⌋, u = x − j, and reads
//! Hash(j₀ + j) and Hash(j₀ + j + 1) from the table.
//!
//! Far from the world origin (r·d)/(c·Δt) is a large number that `f32` keeps only to a
//! few thousandths of a step (at 4 km with c = 1 m/s, ~27,000 steps), so a field's
//! blades take their felt time from a local origin o near them instead
//! ([`GpuWinds::local_layers`]): the CPU forms x₀(o) = (t − (o·d)/c)/Δt − j₀ in `f64`
//! and uploads it as whole steps and a fraction, and the shader adds
//! −((r − o)·d)/(c·Δt) from the small r − o.
//!
//! The layout is plain little-endian `f32`/`u32` words in the order of the fields below,
//! which is the order of the WGSL structs of the same names (`model.wgsl` in
//! `bevy_grass_wind`): 16-byte aligned, as both uniform and storage buffers need.
//!
//! ```
//! use glam::Vec3;
//! use grass_wind::gpu::GpuWinds;
//! use grass_wind::{WindModel, WindSet};
//!
//! let mut set = WindSet::default();
//! set.push(&WindModel::default(), Vec3::ZERO, (86_400.0, 86_400.0))?;
//! let winds = GpuWinds::pack(&set, 86_400.0);
//! assert_eq!(winds.winds.len(), 1);
//! assert_eq!(winds.layers.len(), 2); // the seed's two layers
//! // Times are relative to each table's start: small, whatever the time of day.
//! assert!(winds.layers.iter().all(|l| (0.0..2.0).contains(&l.time_in_steps)));
//! # Ok::<(), grass_wind::ModelError>(())
//! ```

use glam::{DVec3, Quat, Vec3};

use crate::world::{RegionShape, WindSet};

/// The most winds a frame uploads; the rest are left out (and said so by the caller).
pub const MAX_WINDS: usize = 16;

/// The region kind of a [`GpuWind`]: blows everywhere.
pub const REGION_NONE: u32 = 0;
/// The region kind of a [`GpuWind`]: a ball of radius `extents.x`.
pub const REGION_SPHERE: u32 = 1;
/// The region kind of a [`GpuWind`]: a box of half extents `extents`.
pub const REGION_BOX: u32 = 2;

/// One wind, resolved for the frame (80 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GpuWind {
    /// The wind's position, the center of its region.
    pub origin: [f32; 3],
    /// [`REGION_NONE`], [`REGION_SPHERE`] or [`REGION_BOX`].
    pub region: u32,
    /// The unit horizontal direction (zero for a radial wind).
    pub direction: [f32; 3],
    /// The strength s.
    pub strength: f32,
    /// The region's size: a sphere's radius in `x`, a box's half extents.
    pub extents: [f32; 3],
    /// The region's falloff band.
    pub falloff: f32,
    /// The steady part m.
    pub mean: f32,
    /// The wave speed c (0: no spatial waves).
    pub wave_speed: f32,
    /// 1 when the wind blows away from its center, else 0.
    pub radial: u32,
    /// The index of its first layer in [`GpuWinds::layers`].
    pub first_layer: u32,
    /// How many layers it has.
    pub layer_count: u32,
    /// Padding to 16-byte alignment.
    pub _pad: [u32; 3],
}

/// One layer of a wind, with the frame's time in it (32 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GpuLayer {
    /// The layer's weight.
    pub weight: f32,
    /// Its step Δt, in seconds.
    pub step: f32,
    /// x₀ = t/Δt − j₀ − `whole_steps`: the frame's time in steps from the table's first
    /// step, less the whole steps kept apart (for a point at `origin`).
    pub time_in_steps: f32,
    /// The index of Hash(j₀) in [`GpuWinds::hashes`].
    pub first_hash: u32,
    /// How many hashes the layer's table holds (lookups are clamped to them).
    pub hash_count: u32,
    /// Whole steps of x₀ kept apart from `time_in_steps`, so that it stays a fraction
    /// however long the table: 0 in [`GpuWinds::layers`], ⌊x₀(o)⌋ in
    /// [`GpuWinds::local_layers`].
    pub whole_steps: i32,
    /// The ground point (X, Z) the felt time is taken from: the world origin in
    /// [`GpuWinds::layers`], the local origin o in [`GpuWinds::local_layers`]. A point
    /// at r feels x = `whole_steps` + `time_in_steps` − ((r − o)·d)/(c·Δt).
    pub origin: [f32; 2],
}

/// The most whole steps [`GpuWinds::local_layers`] keeps apart, either way.
const WHOLE_STEPS_LIMIT: f64 = (1u32 << 30) as f64;

/// What a layer's time is made from, in `f64`, for [`GpuWinds::local_layers`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct LayerTime {
    /// x₀ = t/Δt − j₀ at the world origin.
    steps: f64,
    /// d/(c·Δt) for a wind with waves along a direction, else zero: x₀(o) = x₀ − o · this.
    per_metre: DVec3,
}

/// The winds of a frame, packed: what is uploaded each frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GpuWinds {
    /// The winds, at most [`MAX_WINDS`].
    pub winds: Vec<GpuWind>,
    /// Every wind's layers, one after the other.
    pub layers: Vec<GpuLayer>,
    /// Every layer's hash table, one after the other.
    pub hashes: Vec<f32>,
    /// Each layer's time in `f64`, for the local origins.
    times: Vec<LayerTime>,
}

impl GpuWinds {
    /// Packs the winds of `set` for the frame's time `t` (the time the set's tables were
    /// built around), reusing nothing.
    pub fn pack(set: &WindSet, t: f64) -> Self {
        let mut packed = Self::default();
        packed.repack(set, t);
        packed
    }

    /// [`pack`](Self::pack) into `self`, keeping its allocations.
    pub fn repack(&mut self, set: &WindSet, t: f64) {
        self.winds.clear();
        self.layers.clear();
        self.hashes.clear();
        self.times.clear();
        for (wind, table) in set.iter().take(MAX_WINDS) {
            let (region, extents, falloff, radial) = match wind.region {
                None => (REGION_NONE, [0.0; 3], 0.0, 0),
                Some(r) => {
                    let (kind, extents) = match r.shape {
                        RegionShape::Sphere { radius } => (REGION_SPHERE, [radius, 0.0, 0.0]),
                        RegionShape::Box { half_size } => (REGION_BOX, half_size.to_array()),
                    };
                    (kind, extents, r.falloff, u32::from(r.radial))
                }
            };
            let first_layer = self.layers.len() as u32;
            let waves_along = wind.wave_speed > 0.0 && !wind.is_radial();
            for layer in table.layers() {
                let first_hash = self.hashes.len() as u32;
                self.hashes.extend(layer.hashes.iter().map(|&h| h as f32));
                // In f64, then rounded: the difference of two large numbers is exact
                // enough here and small enough for f32.
                let steps = t / layer.step - layer.first;
                self.layers.push(GpuLayer {
                    weight: layer.weight as f32,
                    step: layer.step as f32,
                    time_in_steps: steps as f32,
                    first_hash,
                    hash_count: layer.hashes.len() as u32,
                    whole_steps: 0,
                    origin: [0.0; 2],
                });
                let per_metre = if waves_along {
                    wind.direction_f64 / (wind.wave_speed * layer.step)
                } else {
                    DVec3::ZERO
                };
                self.times.push(LayerTime { steps, per_metre });
            }
            self.winds.push(GpuWind {
                origin: wind.origin.to_array(),
                region,
                direction: wind.direction.to_array(),
                strength: wind.strength as f32,
                extents,
                falloff,
                mean: wind.mean as f32,
                wave_speed: wind.wave_speed as f32,
                radial,
                first_layer,
                layer_count: self.layers.len() as u32 - first_layer,
                _pad: [0; 3],
            });
        }
    }

    /// The winds as bytes, for a buffer of WGSL `array<GpuWind>`.
    pub fn wind_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.winds.len() * 80);
        for w in &self.winds {
            words(
                &mut out,
                &[
                    f(w.origin[0]),
                    f(w.origin[1]),
                    f(w.origin[2]),
                    w.region,
                    f(w.direction[0]),
                    f(w.direction[1]),
                    f(w.direction[2]),
                    f(w.strength),
                    f(w.extents[0]),
                    f(w.extents[1]),
                    f(w.extents[2]),
                    f(w.falloff),
                    f(w.mean),
                    f(w.wave_speed),
                    w.radial,
                    w.first_layer,
                    w.layer_count,
                    0,
                    0,
                    0,
                ],
            );
        }
        out
    }

    /// Every layer of [`layers`](Self::layers) again, appended to `out` in the same
    /// order, with the frame's time taken from the local origin `origin` (docs/model.md's
    /// o; its height is unused, as the waves run along the ground): x₀(o) = (t −
    /// (o·d)/c)/Δt − j₀ in `f64`, split into [`GpuLayer::whole_steps`] and a fraction.
    /// Winds without waves, and radial winds (whose waves run from their own center),
    /// get x₀ itself, split the same way.
    pub fn local_layers(&self, origin: Vec3, out: &mut Vec<GpuLayer>) {
        let o = DVec3::new(f64::from(origin.x), 0.0, f64::from(origin.z));
        out.extend(self.layers.iter().zip(&self.times).map(|(layer, time)| {
            let steps = time.steps - o.dot(time.per_metre);
            // The lookup clamps to the table (far shorter than 2^30 steps), so whole
            // steps beyond ±2^30 read the same edge, and the shader's sum of them and
            // the fraction's steps cannot overflow an i32.
            let whole = steps.floor().clamp(-WHOLE_STEPS_LIMIT, WHOLE_STEPS_LIMIT);
            GpuLayer {
                time_in_steps: (steps - whole) as f32,
                whole_steps: whole as i32,
                origin: [origin.x, origin.z],
                ..*layer
            }
        }));
    }

    /// The layers as bytes, for a buffer of WGSL `array<GpuLayer>`.
    pub fn layer_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.layers.len() * 32);
        layer_bytes(&self.layers, &mut out);
        out
    }

    /// The hashes as bytes, for a buffer of WGSL `array<f32>`.
    pub fn hash_bytes(&self) -> Vec<u8> {
        self.hashes.iter().flat_map(|h| h.to_le_bytes()).collect()
    }

    /// The bytes uploaded in all.
    pub fn size(&self) -> usize {
        self.winds.len() * 80 + self.layers.len() * 32 + self.hashes.len() * 4
    }
}

/// `layers` as bytes appended to `out`, for a buffer of WGSL `array<GpuLayer>` (32 bytes
/// a layer).
pub fn layer_bytes(layers: &[GpuLayer], out: &mut Vec<u8>) {
    out.reserve(layers.len() * 32);
    for l in layers {
        words(
            out,
            &[
                f(l.weight),
                f(l.step),
                f(l.time_in_steps),
                l.first_hash,
                l.hash_count,
                l.whole_steps as u32,
                f(l.origin[0]),
                f(l.origin[1]),
            ],
        );
    }
}

/// The largest influence exponent p a [`FieldBlade`] holds.
pub const MAX_FIELD_EXPONENT: f32 = 8.0;

/// The widest blade a [`FieldBlade`] holds, in world units.
pub const MAX_FIELD_WIDTH: f32 = 1.0;

/// One blade of a GPU field, as the field's shader makes it from the seed
/// (`grass_wind::scatter::FieldSpec::blade` makes the same on the CPU); nothing of it is
/// stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldBlade {
    /// The root, in world space.
    pub root: Vec3,
    /// The unit axis the blade stands along (the ground's normal, or +Y), with `y > 0`.
    pub up: Vec3,
    /// The turn about `up`, in radians: the blade's X axis is `up`'s arc from +Y applied
    /// to +X turned by `yaw` about +Y.
    pub yaw: f32,
    /// The height H.
    pub height: f32,
    /// The width at the root, up to [`MAX_FIELD_WIDTH`].
    pub width: f32,
    /// The stiffness k ∈ (0, 1].
    pub stiffness: f32,
    /// The influence curve's exponent p ∈ (0, [`MAX_FIELD_EXPONENT`]] (unused by a
    /// linear curve).
    pub exponent: f32,
    /// A tint factor for the blade's colours (1: the field's colours as they are).
    pub shade: f32,
}

impl FieldBlade {
    /// The blade's rotation: +Y to `up` by the shortest arc, after turning +X by `yaw`
    /// about +Y. The arc is the one the shader builds (glam's `from_rotation_arc` snaps
    /// nearly upright axes to +Y, which would tilt the CPU's blade away from the GPU's).
    pub fn rotation(&self) -> Quat {
        let up = self.up;
        let arc = Quat::from_xyzw(up.z, 0.0, -up.x, 1.0 + up.y).normalize();
        arc * Quat::from_rotation_y(self.yaw)
    }
}

fn f(v: f32) -> u32 {
    v.to_bits()
}

fn words(out: &mut Vec<u8>, words: &[u32]) {
    out.extend(words.iter().flat_map(|w| w.to_le_bytes()));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{WindModel, WindRegion};

    #[test]
    fn packs_each_wind_and_layer_with_small_times() {
        let mut set = WindSet::default();
        let t = 1e7;
        set.push(
            &WindModel::default().with_wave_speed(5.0),
            Vec3::ZERO,
            (t - 20.0, t),
        )
        .expect("a wind");
        set.push(
            &WindModel::default()
                .with_region(WindRegion::cuboid(Vec3::splat(2.0), 0.5).with_radial(true)),
            Vec3::new(1.0, 0.0, 2.0),
            (t, t),
        )
        .expect("a local wind");
        let packed = GpuWinds::pack(&set, t);
        assert_eq!(packed.winds.len(), 2);
        assert_eq!(packed.winds[1].region, REGION_BOX);
        assert_eq!(packed.winds[1].radial, 1);
        assert_eq!(packed.winds[1].first_layer, 2);
        assert_eq!(packed.layers.len(), 4);
        for (w, (wind, table)) in packed.winds.iter().zip(set.iter()) {
            for (l, view) in packed.layers[w.first_layer as usize..][..w.layer_count as usize]
                .iter()
                .zip(table.layers())
            {
                // x₀ is the time in steps past the table's first step, well inside it.
                let x = t / view.step - view.first;
                assert!(
                    (f64::from(l.time_in_steps) - x).abs() < 1e-5,
                    "{} vs {x}",
                    l.time_in_steps
                );
                assert!(
                    l.time_in_steps >= 0.0 && (l.time_in_steps as usize) < l.hash_count as usize
                );
                let hashes = &packed.hashes[l.first_hash as usize..][..l.hash_count as usize];
                for (&h, &want) in hashes.iter().zip(view.hashes) {
                    assert_eq!(h, want as f32);
                }
            }
            assert_eq!(w.wave_speed as f64, wind.wave_speed);
        }
        assert_eq!(packed.wind_bytes().len(), 2 * 80);
        assert_eq!(packed.layer_bytes().len(), 4 * 32);
        assert_eq!(packed.size(), 160 + 128 + 4 * packed.hashes.len());
        // A few KiB at most, whatever the blade count.
        assert!(packed.size() < 4096, "{}", packed.size());
    }

    /// x, the felt time in steps from a layer's table start, as the shader forms it from
    /// `layer` for a point at `r` under `wind` (f32 operations, in the shader's order).
    fn shader_steps(layer: &GpuLayer, wind: &GpuWind, r: Vec3) -> f64 {
        let d = Vec3::from(wind.direction);
        let o = Vec3::new(layer.origin[0], 0.0, layer.origin[1]);
        let shift = (r - o).dot(d) / wind.wave_speed;
        let y = layer.time_in_steps - shift / layer.step;
        f64::from(layer.whole_steps) + f64::from(y)
    }

    #[test]
    fn a_local_origin_keeps_felt_times_exact_16_km_from_the_world_origin() {
        use crate::world::horizontal;
        // Waves of 1 m/s along a direction that f32 cannot hold exactly: at 16 km,
        // (r·d)/(c·Δt) is ~100,000 steps of the 0.15 s layer.
        let model = WindModel::default()
            .with_direction(Vec3::new(1.0, 0.0, 0.35))
            .with_wave_speed(1.0);
        let t = 86_400.0;
        let center = Vec3::new(-15_500.0, 0.0, 4_000.0);
        let (lo, hi) = (center - Vec3::splat(8.0), center + Vec3::splat(8.0));
        let mut set = WindSet::default();
        let resolved = model.resolve(Vec3::ZERO).expect("a wind");
        set.push(&model, Vec3::ZERO, resolved.felt_time_range(lo, hi, t))
            .expect("a wind");
        let packed = GpuWinds::pack(&set, t);
        let corner = lo;
        let mut local = Vec::new();
        packed.local_layers(corner, &mut local);
        assert_eq!(local.len(), packed.layers.len());
        let wind = &packed.winds[0];
        let d = horizontal(model.direction).as_dvec3().normalize();
        let (mut worst_local, mut worst_world) = (0.0f64, 0.0f64);
        for (k, ((layer, world), (_, table))) in local
            .iter()
            .zip(&packed.layers)
            .zip(
                set.iter()
                    .flat_map(|(w, t)| t.layers().map(move |l| (w, l))),
            )
            .enumerate()
        {
            assert_eq!(layer.origin, [corner.x, corner.z]);
            // docs/model.md: x₀(o) = (t − (o·d)/c)/Δt − j₀, in f64.
            let x0 = (t - corner.as_dvec3().dot(d)) / table.step - table.first;
            let got = f64::from(layer.whole_steps) + f64::from(layer.time_in_steps);
            assert!(
                (got - x0).abs() < 1e-6,
                "layer {k}: x₀(o) {got} against {x0}"
            );
            assert!((0.0..1.0).contains(&layer.time_in_steps));
            for (i, j) in [(0.0, 0.0), (3.7, 11.2), (15.9, 0.4), (9.1, 15.99)] {
                let r = corner + Vec3::new(i, 0.0, j);
                // The felt time's steps, exactly: (t − (r·d)/c)/Δt − j₀.
                let want = (t - r.as_dvec3().dot(d)) / table.step - table.first;
                worst_local = worst_local.max((shader_steps(layer, wind, r) - want).abs());
                worst_world = worst_world.max((shader_steps(world, wind, r) - want).abs());
            }
        }
        // A hundred-thousandth of a step from the local origin; from the world origin,
        // f32 keeps ~100,000 steps only to thousandths (what drew joints 1e-3 · H off).
        assert!(
            worst_local < 2e-5,
            "from the local origin: {worst_local:e} steps off"
        );
        assert!(
            worst_world > 1e-3,
            "from the world origin: {worst_world:e} steps off"
        );
    }

    #[test]
    fn a_field_blade_stands_along_its_up_axis_however_nearly_upright() {
        let blade = FieldBlade {
            root: Vec3::new(12.5, -0.25, 3.0),
            up: Vec3::new(0.2, 0.95, -0.1).normalize(),
            yaw: 7.0,
            height: 0.8,
            width: 0.04,
            stiffness: 0.6,
            exponent: 2.5,
            shade: 1.1,
        };
        for up in [blade.up, Vec3::new(1e-4, 1.0, -1.5e-4).normalize()] {
            let b = FieldBlade { up, ..blade };
            assert!((b.rotation() * Vec3::Y - up).length() < 1e-6);
        }
    }
}
