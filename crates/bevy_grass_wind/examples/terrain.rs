//! A field on a terrain's heights, as a terrain crate gives them: a height at any world
//! point. Here the terrain is fractal value noise (the way such crates build hills),
//! and the field reads it through `GrassField::with_heights`, relative to its own
//! center. The blades, their ground (`FieldSoil`) and every blade the game asks about
//! (`FieldBlades`) stand on the same heights.
//!
//! ```sh
//! cargo run --release --example terrain
//! ```

use bevy::prelude::*;
use bevy_grass_wind::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, TerrainExample))
        .run();
}

/// Hills of value noise: `octaves` layers, each twice as fine and half as high as the
/// one before, the first `size` across and `amplitude` high.
#[derive(Clone, Copy, Debug)]
pub struct Terrain {
    /// Which hills.
    pub seed: u32,
    /// The size of the first layer's hills, in metres.
    pub size: f32,
    /// The first layer's height, up and down, in metres.
    pub amplitude: f32,
    /// How many layers.
    pub octaves: u32,
}

impl Terrain {
    /// The height at the world point `p` (X, Z).
    pub fn height(&self, p: Vec2) -> f32 {
        let (mut sum, mut size, mut amplitude) = (0.0, self.size, self.amplitude);
        for octave in 0..self.octaves {
            sum += amplitude * value_noise(self.seed.wrapping_add(octave), p / size);
            size *= 0.5;
            amplitude *= 0.5;
        }
        sum
    }
}

/// Smooth noise in [-1, 1] at `q`: a value from `seed` at each whole lattice point,
/// blended between the four around `q` with smoothstep weights.
fn value_noise(seed: u32, q: Vec2) -> f32 {
    let cell = q.floor();
    let f = q - cell;
    let w = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let at = |dx: i32, dz: i32| {
        let (x, z) = (cell.x as i32 + dx, cell.y as i32 + dz);
        let mut h =
            seed ^ (x as u32).wrapping_mul(0x9e37_79b9) ^ (z as u32).wrapping_mul(0x85eb_ca6b);
        h ^= h >> 16;
        h = h.wrapping_mul(0x7feb_352d);
        h ^= h >> 15;
        h = h.wrapping_mul(0x846c_a68b);
        h ^= h >> 16;
        (h >> 8) as f32 / 8_388_608.0 - 1.0
    };
    let near = at(0, 0) + (at(1, 0) - at(0, 0)) * w.x;
    let far = at(0, 1) + (at(1, 1) - at(0, 1)) * w.x;
    near + (far - near) * w.y
}

/// The example's terrain.
pub const TERRAIN: Terrain = Terrain {
    seed: 7,
    size: 16.0,
    amplitude: 2.0,
    octaves: 3,
};

/// Where the example's field stands.
pub const CENTER: Vec3 = Vec3::new(40.0, 0.0, -25.0);

/// The example, for an app that has Bevy's renderer.
pub struct TerrainExample;

impl Plugin for TerrainExample {
    fn build(&self, app: &mut App) {
        app.add_plugins(GrassWindPlugin::default())
            .insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.9)))
            .add_systems(Startup, setup);
    }
}

fn setup(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        // Ground to the horizon under a sky, fading into the distance fog, below the
        // lowest valley (the hills' layers add up to at most 3.5 m up or down).
        FieldHorizon {
            ground_height: -3.6,
            ..default()
        },
        Transform::from_translation(CENTER + Vec3::new(0.0, 10.0, 24.0))
            .looking_at(CENTER, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(5.0, 10.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn(Wind::default());
    commands.spawn(field());
}

/// The example's field on the terrain, with its ground. A field's heights are above its
/// center and at points relative to it: the terrain's, less the center's own height.
pub fn field() -> (GrassField, FieldSoil, Transform) {
    (
        GrassField::new(Vec2::splat(30.0))
            .with_density(120.0)
            .with_heights(|p| TERRAIN.height(CENTER.xz() + p) - CENTER.y),
        FieldSoil::default(),
        Transform::from_translation(CENTER),
    )
}
