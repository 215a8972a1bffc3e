//! The model of MODEL.md written again from its formulas, plainly and apart from the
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
