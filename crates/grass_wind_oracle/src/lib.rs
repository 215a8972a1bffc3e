//! The model of docs/model.md written again from its formulas, plainly and apart from the
//! crates, for tests to hold them to: the integration tests and the CLI's tests use it.
//! No Bevy and no glam here, so it shares no code with what it checks.

/// Hash(j) = 2 · fract(sin(j · 127.1) · 43758.5453) − 1.
pub fn hash(j: f64) -> f64 {
    let x = (j * 127.1).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

/// F(t, Δt).
pub fn layer(t: f64, dt: f64) -> f64 {
    let j = (t / dt).floor();
    let u = t / dt - j;
    let s = u * u * (3.0 - 2.0 * u);
    let (a, b) = (hash(j), hash(j + 1.0));
    a + (b - a) * s
}

/// The seed's ω(t).
pub fn omega(t: f64) -> f64 {
    (0.9 * layer(t, 0.8) + 0.1 * layer(t, 0.15)).clamp(-1.0, 1.0)
}

/// The model's 2-D joints for height `h`, `n` segments, influence `inf`, stiffness `k`,
/// bend `b`.
pub fn joints_2d(h: f64, n: u32, inf: &dyn Fn(f64) -> f64, k: f64, b: f64) -> Vec<(f64, f64)> {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let l = h / f64::from(n);
    let mut out = vec![(0.0, 0.0)];
    let (mut x, mut y) = (0.0, 0.0);
    for i in 1..=n {
        let s = f64::from(i) / f64::from(n);
        let a = (k * half_pi * inf(s) * b).clamp(-half_pi, half_pi);
        x += a.sin() * l;
        y += a.cos() * l;
        out.push((x, y));
    }
    out
}

/// A small deterministic generator for test inputs (xorshift64*).
pub struct Rng(pub u64);

impl Rng {
    /// A number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// ω(t) from any layers `(weight, Δt)`: Σ weight · F(t, Δt), clamped to [−1, 1].
pub fn omega_layers(t: f64, layers: &[(f64, f64)]) -> f64 {
    layers
        .iter()
        .map(|&(w, dt)| w * layer(t, dt))
        .sum::<f64>()
        .clamp(-1.0, 1.0)
}

/// The seed's layers, (weight, Δt).
pub const SEED_LAYERS: [(f64, f64); 2] = [(0.9, 0.8), (0.1, 0.15)];

/// A 3-vector, X and Z the ground, Y up.
pub type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn length(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The shape of a local wind's region, around the wind's position.
#[derive(Clone, Copy, Debug)]
pub enum ModelShape {
    /// A ball of this radius.
    Sphere(f64),
    /// An axis-aligned box of these half extents.
    Box(V3),
}

/// A local wind's region: full strength deeper than `falloff` inside the shape, fading
/// linearly to 0 at its surface; `radial` blows away from the center.
#[derive(Clone, Copy, Debug)]
pub struct ModelRegion {
    /// The shape.
    pub shape: ModelShape,
    /// The falloff band, inside the surface.
    pub falloff: f64,
    /// Blows away from the center (horizontally).
    pub radial: bool,
}

impl ModelRegion {
    /// The weight at `offset` from the center.
    pub fn weight(&self, offset: V3) -> f64 {
        let depth = match self.shape {
            ModelShape::Sphere(r) => r - length(offset),
            ModelShape::Box(h) => (0..3)
                .map(|i| h[i] - offset[i].abs())
                .fold(f64::INFINITY, f64::min),
        };
        if depth < 0.0 {
            0.0
        } else if self.falloff > 0.0 {
            (depth / self.falloff).min(1.0)
        } else {
            1.0
        }
    }
}

/// One wind in the world, as docs/model.md's "From the model to a 3-D scene" has it.
#[derive(Clone, Debug)]
pub struct ModelWind {
    /// The direction it blows toward (its Y is dropped and the rest normalised).
    pub direction: V3,
    /// Strength s.
    pub strength: f64,
    /// Steady part m.
    pub mean: f64,
    /// Layers of ω, (weight, Δt).
    pub layers: Vec<(f64, f64)>,
    /// Wave speed c (0: none).
    pub wave_speed: f64,
    /// Its position (a region's center).
    pub origin: V3,
    /// Its region, for a local wind.
    pub region: Option<ModelRegion>,
}

impl Default for ModelWind {
    /// The seed's wind: +X, strength 1, no steady part, the seed's layers, everywhere.
    fn default() -> Self {
        Self {
            direction: [1.0, 0.0, 0.0],
            strength: 1.0,
            mean: 0.0,
            layers: SEED_LAYERS.to_vec(),
            wave_speed: 0.0,
            origin: [0.0; 3],
            region: None,
        }
    }
}

impl ModelWind {
    /// The unit horizontal direction.
    pub fn unit_direction(&self) -> V3 {
        let d = [self.direction[0], 0.0, self.direction[2]];
        scale(d, 1.0 / length(d))
    }

    /// The time a point at `p` feels at `t`: t − (r·d)/c, or for a radial wind
    /// t − (horizontal distance from its center)/c; t without waves.
    pub fn felt_time(&self, p: V3, t: f64) -> f64 {
        if self.wave_speed <= 0.0 {
            return t;
        }
        let radial = self.region.is_some_and(|r| r.radial);
        let along = if radial {
            let o = sub(p, self.origin);
            (o[0] * o[0] + o[2] * o[2]).sqrt()
        } else {
            dot(p, self.unit_direction())
        };
        t - along / self.wave_speed
    }

    /// The horizontal wind vector at `p` and `t`: d · s · clamp(m + ω(t'), −1, 1) · weight.
    pub fn vector(&self, p: V3, t: f64) -> V3 {
        let offset = sub(p, self.origin);
        let (direction, weight) = match self.region {
            None => (self.unit_direction(), 1.0),
            Some(region) => {
                let weight = region.weight(offset);
                let direction = if region.radial {
                    let across = [offset[0], 0.0, offset[2]];
                    let l = length(across);
                    if l > 0.0 {
                        scale(across, 1.0 / l)
                    } else {
                        [0.0; 3]
                    }
                } else {
                    self.unit_direction()
                };
                (direction, weight)
            }
        };
        if weight == 0.0 {
            return [0.0; 3];
        }
        let omega = omega_layers(self.felt_time(p, t), &self.layers);
        let value = self.strength * (self.mean + omega).clamp(-1.0, 1.0);
        scale(direction, value * weight)
    }
}

/// The wind a blade rooted at `p` feels from `winds` at `t`: their vectors added, the
/// sum's length clamped to 1.
pub fn wind_sum(winds: &[ModelWind], p: V3, t: f64) -> V3 {
    let sum = winds.iter().fold([0.0; 3], |s, w| add(s, w.vector(p, t)));
    let l = length(sum);
    if l > 1.0 { scale(sum, 1.0 / l) } else { sum }
}

/// World joints of a blade rooted at `root` with unit up axis `up`, height `h`, `n`
/// segments, influence `inf`, stiffness `k`, feeling the wind vector `w`: the wind
/// projected across `up` gives the bending direction and b = min(‖w⊥‖, 1);
/// α_i = clamp(k · (π/2) · Inf(i/N) · b, −π/2, π/2), and each joint is the last plus
/// L · (sin α_i · ŵ⊥ + cos α_i · up).
pub fn joints_3d(
    root: V3,
    up: V3,
    h: f64,
    n: u32,
    inf: &dyn Fn(f64) -> f64,
    k: f64,
    w: V3,
) -> Vec<V3> {
    let across = sub(w, scale(up, dot(w, up)));
    let l = length(across);
    let (dir, b) = if l > 0.0 {
        (scale(across, 1.0 / l), l.min(1.0))
    } else {
        ([0.0; 3], 0.0)
    };
    joints_2d(h, n, inf, k, b)
        .into_iter()
        .map(|(x, y)| add(root, add(scale(dir, x), scale(up, y))))
        .collect()
}

/// A cell of [`TrampleOracle`]: (p, e, τ, κ, τ_c); κ = 1 when never cut.
pub type OracleCell = (f64, [f64; 2], f64, f64, f64);

/// docs/model.md's "Interaction: trampling and cutting", from its formulas: square cells of
/// side `h`, recovery `t_r`, regrowth `t_g`, kept in a sorted map.
#[derive(Clone, Debug)]
pub struct TrampleOracle {
    /// The cell side h.
    pub h: f64,
    /// The recovery time T_r.
    pub t_r: f64,
    /// The regrowth time T_g.
    pub t_g: f64,
    /// Cell (i, k) → (p, e, τ, κ, τ_c); κ = 1 when never cut.
    pub cells: std::collections::BTreeMap<(i64, i64), OracleCell>,
}

fn smooth01(x: f64) -> f64 {
    let u = x.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

impl TrampleOracle {
    /// An empty map.
    pub fn new(h: f64, t_r: f64, t_g: f64) -> Self {
        Self {
            h,
            t_r,
            t_g,
            cells: Default::default(),
        }
    }

    /// R(Δ) for the period `period`.
    pub fn recovery(delta: f64, period: f64) -> f64 {
        if delta <= 0.0 {
            1.0
        } else {
            1.0 - smooth01(delta / period)
        }
    }

    fn trample_of(&self, cell: &OracleCell, t: f64) -> f64 {
        cell.0 * Self::recovery(t - cell.2, self.t_r)
    }

    fn share_of(&self, cell: &OracleCell, t: f64) -> f64 {
        1.0 - (1.0 - cell.3) * Self::recovery(t - cell.4, self.t_g)
    }

    /// Every cell whose center lies within `rho` of the segment `c0`–`c1`: its key, δ
    /// and the unit vector from the nearest point to the center.
    fn swept(&self, c0: [f64; 2], c1: [f64; 2], rho: f64) -> Vec<((i64, i64), f64, [f64; 2])> {
        let mut out = Vec::new();
        let m = [c1[0] - c0[0], c1[1] - c0[1]];
        let mm = m[0] * m[0] + m[1] * m[1];
        let lo = [c0[0].min(c1[0]) - rho, c0[1].min(c1[1]) - rho];
        let hi = [c0[0].max(c1[0]) + rho, c0[1].max(c1[1]) + rho];
        let (i0, i1) = (
            (lo[0] / self.h).floor() as i64 - 1,
            (hi[0] / self.h).ceil() as i64 + 1,
        );
        let (k0, k1) = (
            (lo[1] / self.h).floor() as i64 - 1,
            (hi[1] / self.h).ceil() as i64 + 1,
        );
        for i in i0..=i1 {
            for k in k0..=k1 {
                let c = [(i as f64 + 0.5) * self.h, (k as f64 + 0.5) * self.h];
                let s = if mm > 0.0 {
                    (((c[0] - c0[0]) * m[0] + (c[1] - c0[1]) * m[1]) / mm).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let near = [c0[0] + m[0] * s, c0[1] + m[1] * s];
                let d = [c[0] - near[0], c[1] - near[1]];
                let delta = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let e = if delta > 0.0 {
                    [d[0] / delta, d[1] / delta]
                } else if mm > 0.0 {
                    [m[0] / mm.sqrt(), m[1] / mm.sqrt()]
                } else {
                    [1.0, 0.0]
                };
                out.push(((i, k), delta, e));
            }
        }
        out
    }

    /// A trampler of radius ρ and strength q from `c0` to `c1` (X, Z) at `t`.
    pub fn stamp(&mut self, c0: [f64; 2], c1: [f64; 2], rho: f64, q: f64, t: f64) {
        for (key, delta, e) in self.swept(c0, c1, rho) {
            let f = q * (1.0 - smooth01(delta / rho));
            let cell = self
                .cells
                .get(&key)
                .copied()
                .unwrap_or((0.0, [1.0, 0.0], 0.0, 1.0, 0.0));
            if f > self.trample_of(&cell, t) {
                self.cells.insert(key, (f, e, t, cell.3, cell.4));
            }
        }
    }

    /// A cutter of radius ρ and keep share κ from `c0` to `c1` at `t`.
    pub fn cut(&mut self, c0: [f64; 2], c1: [f64; 2], rho: f64, kappa: f64, t: f64) {
        for (key, delta, _) in self.swept(c0, c1, rho) {
            if delta >= rho {
                continue;
            }
            let cell = self
                .cells
                .get(&key)
                .copied()
                .unwrap_or((0.0, [1.0, 0.0], 0.0, 1.0, 0.0));
            if kappa < self.share_of(&cell, t) {
                self.cells.insert(key, (cell.0, cell.1, cell.2, kappa, t));
            }
        }
    }

    /// The four cells around ground point `r` (X, Z) with their bilinear weights.
    fn around(&self, r: [f64; 2]) -> [((i64, i64), f64); 4] {
        let (u, v) = (r[0] / self.h - 0.5, r[1] / self.h - 0.5);
        let (i, k) = (u.floor(), v.floor());
        let (fx, fz) = (u - i, v - k);
        let (i, k) = (i as i64, k as i64);
        [
            ((i, k), (1.0 - fx) * (1.0 - fz)),
            ((i + 1, k), fx * (1.0 - fz)),
            ((i, k + 1), (1.0 - fx) * fz),
            ((i + 1, k + 1), fx * fz),
        ]
    }

    /// a⃗(r, t), (X, Z).
    pub fn trample(&self, r: [f64; 2], t: f64) -> [f64; 2] {
        let mut a = [0.0, 0.0];
        for (key, w) in self.around(r) {
            if let Some(cell) = self.cells.get(&key) {
                let tr = self.trample_of(cell, t);
                a[0] += w * tr * cell.1[0];
                a[1] += w * tr * cell.1[1];
            }
        }
        a
    }

    /// h(r, t).
    pub fn height_share(&self, r: [f64; 2], t: f64) -> f64 {
        self.around(r)
            .iter()
            .map(|(key, w)| w * self.cells.get(key).map_or(1.0, |c| self.share_of(c, t)))
            .sum()
    }
}

/// World joints of a trampled blade, read from docs/model.md's "Interaction" section: rooted
/// at `root` with unit up axis û = `up`, height `h` · `share`, `n` segments, influence
/// `inf`, stiffness `k`, under the wind vector w⃗ = `w` and the trample vector a⃗ = `a`
/// (both horizontal), flatten λ = `lambda`.
///
/// docs/model.md: a = min(‖a⃗‖, 1) (the length of a⃗ itself, before any projection); w⃗⊥ =
/// w⃗ − û(w⃗·û) with ŵ⊥ its direction, â⊥ likewise; segment i bends by β⃗_i = (π/2) ·
/// [(1 − a) · k · Influence(S_i) · min(‖w⃗⊥‖, 1) · ŵ⊥ + a · λ · â⊥], at α_i =
/// min(‖β⃗_i‖, π/2) toward ĝ_i = β⃗_i/‖β⃗_i‖, and joint_i = joint_{i−1} + L · (sin α_i ·
/// ĝ_i + cos α_i · û), L = H·h/N.
#[allow(clippy::too_many_arguments)]
pub fn trampled_joints_3d(
    root: V3,
    up: V3,
    h: f64,
    n: u32,
    inf: &dyn Fn(f64) -> f64,
    k: f64,
    w: V3,
    a: V3,
    share: f64,
    lambda: f64,
) -> Vec<V3> {
    // The direction of v, or zero for a zero vector.
    let direction = |v: V3| {
        let l = length(v);
        if l > 0.0 { scale(v, 1.0 / l) } else { [0.0; 3] }
    };
    let depth = length(a).min(1.0);
    let w_perp = sub(w, scale(up, dot(w, up)));
    let a_perp = sub(a, scale(up, dot(a, up)));
    let w_hat = direction(w_perp);
    let a_hat = direction(a_perp);
    let wind_part = length(w_perp).min(1.0);
    let segment = h * share / f64::from(n);
    let mut joints = vec![root];
    for i in 1..=n {
        let s_i = f64::from(i) / f64::from(n);
        let beta = scale(
            add(
                scale(w_hat, (1.0 - depth) * k * inf(s_i) * wind_part),
                scale(a_hat, depth * lambda),
            ),
            std::f64::consts::FRAC_PI_2,
        );
        let alpha = length(beta).min(std::f64::consts::FRAC_PI_2);
        let g = direction(beta);
        let step = add(scale(g, alpha.sin()), scale(up, alpha.cos()));
        let last = joints[joints.len() - 1];
        joints.push(add(last, scale(step, segment)));
    }
    joints
}
