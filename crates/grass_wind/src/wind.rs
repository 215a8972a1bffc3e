//! Wind in time: the scalar ω(t) ∈ [−1, 1] of the model.
//!
//! ω(t) is a weighted sum of layers of smoothed value noise, each layer
//! `F(t, Δt) = Lerp(Hash(j), Hash(j+1), Smooth(u))` with `j = ⌊t/Δt⌋`, `u = t/Δt − j`.
//! Everything here is evaluated in `f64`: the hash multiplies a sine by 43758.5453, so in
//! `f32` the wind after an hour of play would no longer be the model's wind.

pub use crate::check::MIN_STEP;
use crate::check::{check_mean, check_step, check_strength, check_weight};
use crate::error::ModelError;
#[cfg(feature = "bevy_reflect")]
use bevy_reflect::std_traits::ReflectDefault;

/// `x − ⌊x⌋`, in `[0, 1)`.
#[inline]
pub fn fract(x: f64) -> f64 {
    x - x.floor()
}

/// The model's hash of an integer step: `2 · fract(sin(j · 127.1) · 43758.5453) − 1`.
///
/// Deterministic, in `[−1, 1)`, defined for negative `j` too.
///
/// ```
/// assert_eq!(grass_wind::hash(0), -1.0);
/// assert!((grass_wind::hash(2) - 0.618079392516).abs() < 1e-12);
/// ```
#[inline]
pub fn hash(j: i64) -> f64 {
    hash_at(j as f64)
}

/// [`hash`] of a step already held as an integral `f64` (exact for |j| < 2⁵³).
#[inline]
pub(crate) fn hash_at(j: f64) -> f64 {
    2.0 * fract((j * 127.1).sin() * 43758.5453) - 1.0
}

/// Ease-in/ease-out: `u² · (3 − 2u)`.
#[inline]
pub fn smooth(u: f64) -> f64 {
    u * u * (3.0 - 2.0 * u)
}

/// `a + (b − a) · c`.
#[inline]
pub fn lerp(a: f64, b: f64, c: f64) -> f64 {
    a + (b - a) * c
}

/// The step index `j = ⌊t/Δt⌋` (as an integral `f64`) and the offset `u = t/Δt − j`.
#[inline]
pub(crate) fn step_and_offset(t: f64, step: f64) -> (f64, f64) {
    let x = t / step;
    let j = x.floor();
    (j, x - j)
}

/// One layer of smoothed noise, `F(t, Δt)` of the model.
///
/// Continuous, with zero slope at every step boundary `t = j·Δt`.
///
/// ```
/// let f = grass_wind::noise(1.25, 0.8);
/// assert!((f - 0.224821825870).abs() < 1e-12);
/// ```
#[inline]
pub fn noise(t: f64, step: f64) -> f64 {
    let (j, u) = step_and_offset(t, step);
    lerp(hash_at(j), hash_at(j + 1.0), smooth(u))
}

/// A layer of the wind: its weight and its step Δt (seconds between two hash values).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "RawLayer", into = "RawLayer")
)]
pub struct NoiseLayer {
    weight: f64,
    step: f64,
}

/// The unchecked form a layer is read from and written to.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct RawLayer {
    weight: f64,
    step: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<RawLayer> for NoiseLayer {
    type Error = ModelError;
    fn try_from(raw: RawLayer) -> Result<Self, ModelError> {
        NoiseLayer::new(raw.weight, raw.step)
    }
}

#[cfg(feature = "serde")]
impl From<NoiseLayer> for RawLayer {
    fn from(layer: NoiseLayer) -> Self {
        RawLayer {
            weight: layer.weight,
            step: layer.step,
        }
    }
}

impl NoiseLayer {
    /// The seed's slow layer: weight 0.9, Δt = 0.8 s.
    pub const SEED_SLOW: NoiseLayer = NoiseLayer {
        weight: 0.9,
        step: 0.8,
    };
    /// The seed's fast layer: weight 0.1, Δt = 0.15 s.
    pub const SEED_FAST: NoiseLayer = NoiseLayer {
        weight: 0.1,
        step: 0.15,
    };

    /// A layer of `weight` (finite, any sign) and `step` Δt (finite, ≥ [`MIN_STEP`]).
    ///
    /// ```
    /// use grass_wind::NoiseLayer;
    /// assert!(NoiseLayer::new(0.5, 2.0).is_ok());
    /// let err = NoiseLayer::new(0.5, 0.0).unwrap_err();
    /// assert_eq!(err.field, "step");
    /// ```
    pub fn new(weight: f64, step: f64) -> Result<Self, ModelError> {
        Ok(Self {
            weight: check_weight(weight)?,
            step: check_step(step)?,
        })
    }

    /// The layer's weight.
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// The layer's step Δt, in seconds.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Sets the weight; on error the layer is left as it was.
    pub fn set_weight(&mut self, weight: f64) -> Result<(), ModelError> {
        self.weight = check_weight(weight)?;
        Ok(())
    }

    /// Sets the step Δt; on error the layer is left as it was.
    pub fn set_step(&mut self, step: f64) -> Result<(), ModelError> {
        self.step = check_step(step)?;
        Ok(())
    }

    /// Checks the values again (they may have been set through reflection).
    pub fn validate(&self) -> Result<(), ModelError> {
        Self::new(self.weight, self.step).map(|_| ())
    }

    /// This layer's term of ω: `weight · F(t, Δt)`.
    #[inline]
    pub fn term(&self, t: f64) -> f64 {
        self.weight * noise(t, self.step)
    }
}

/// The wind's time signal: ω(t) = clamp(Σ weightₖ · F(t, Δtₖ), −1, 1).
///
/// The default is the seed's `0.9 · F(t, 0.8) + 0.1 · F(t, 0.15)`.
///
/// ```
/// let wind = grass_wind::WindNoise::default();
/// assert!((wind.omega(0.4) - -0.557417733601).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "bevy_reflect", derive(bevy_reflect::Reflect))]
#[cfg_attr(feature = "bevy_reflect", reflect(Debug, PartialEq, Default))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindNoise {
    /// The layers, summed. Weights whose absolute values add up to at most 1 keep the sum
    /// inside [−1, 1]; it is clamped in any case. No layers: a wind of 0.
    pub layers: Vec<NoiseLayer>,
}

impl Default for WindNoise {
    fn default() -> Self {
        Self::seed()
    }
}

impl WindNoise {
    /// The seed's two layers.
    pub fn seed() -> Self {
        Self {
            layers: vec![NoiseLayer::SEED_SLOW, NoiseLayer::SEED_FAST],
        }
    }

    /// No layers at all: ω = 0 always (a steady wind then comes from its mean alone).
    pub fn none() -> Self {
        Self { layers: Vec::new() }
    }

    /// ω(t), in [−1, 1].
    #[inline]
    pub fn omega(&self, t: f64) -> f64 {
        self.layers
            .iter()
            .map(|layer| layer.term(t))
            .sum::<f64>()
            .clamp(-1.0, 1.0)
    }

    /// Checks every layer; the error names the layer (`layers[1].step`).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (i, layer) in self.layers.iter().enumerate() {
            layer
                .validate()
                .map_err(|e| e.within(&format!("layers[{i}]")))?;
        }
        Ok(())
    }
}

/// The wind's value with its steady part `mean` and its `strength`:
/// `strength · clamp(mean + omega, −1, 1)`.
#[inline]
pub fn wind_value(omega: f64, mean: f64, strength: f64) -> f64 {
    strength * (mean + omega).clamp(-1.0, 1.0)
}

/// Checks a wind's mean (in [−1, 1]) and strength (in [0, 1]).
pub fn validate_mean_strength(mean: f64, strength: f64) -> Result<(), ModelError> {
    check_mean(mean)?;
    check_strength(strength)?;
    Ok(())
}

/// The most hash values one layer of a [`WindTable`] holds.
///
/// A range that fits is tabulated whole, with a step of margin at each end, and a time
/// outside it is still right: it falls back to computing the hash. A range that does not
/// fit (a very slow wave over a very large field) is [held](WindTable::held): the table
/// keeps the middle `MAX_TABLE_STEPS` steps, and a felt time beyond them is held at the
/// table's edge, on the CPU and in the shader alike (`model.wgsl`'s `layer_term`).
pub const MAX_TABLE_STEPS: usize = 1 << 16;

/// The hash values Hash(j) of every layer over the steps a frame needs, tabulated once
/// so that ω at many nearby times (one per blade, with spatial waves) costs no sine.
///
/// [`WindTable::omega`] gives exactly [`WindNoise::omega`]: the same operations on the
/// same values.
///
/// ```
/// use grass_wind::{WindNoise, WindTable};
/// let wind = WindNoise::default();
/// let mut table = WindTable::default();
/// table.rebuild(&wind, 10.0, 12.0);
/// assert_eq!(table.omega(11.3), wind.omega(11.3));
/// ```
#[derive(Debug, Clone, Default)]
pub struct WindTable {
    layers: Vec<TableLayer>,
}

#[derive(Debug, Clone, Default)]
struct TableLayer {
    weight: f64,
    step: f64,
    /// The first step held, as an integral f64.
    first: f64,
    /// Hash(first), Hash(first + 1), …
    hashes: Vec<f64>,
    /// The steps the asked range needed, when more than the table holds: times are then
    /// held at the table's edge instead of falling back to the hash.
    needed: Option<f64>,
}

/// One layer of a [`WindTable`], read-only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableLayerView<'a> {
    /// The layer's weight.
    pub weight: f64,
    /// Its step Δt, in seconds.
    pub step: f64,
    /// The first step j₀ held, as an integral `f64`.
    pub first: f64,
    /// Hash(j₀), Hash(j₀ + 1), …
    pub hashes: &'a [f64],
}

impl TableLayer {
    #[inline]
    fn hash(&self, j: f64) -> f64 {
        let k = j - self.first;
        if k >= 0.0 && k < self.hashes.len() as f64 {
            self.hashes[k as usize]
        } else {
            hash_at(j)
        }
    }

    #[inline]
    fn noise(&self, t: f64) -> f64 {
        if self.needed.is_some() {
            return self.held_noise(t);
        }
        let (j, u) = step_and_offset(t, self.step);
        lerp(self.hash(j), self.hash(j + 1.0), smooth(u))
    }

    /// F with the time in steps held to the table, [j₀, j₀ + count − 1]: what the shader
    /// computes everywhere (see [`MAX_TABLE_STEPS`]).
    #[inline]
    fn held_noise(&self, t: f64) -> f64 {
        let (j, u) = step_and_offset(t, self.step);
        let k = j - self.first;
        let top = self.hashes.len() - 1;
        if k < 0.0 {
            self.hashes[0]
        } else if k >= top as f64 {
            self.hashes[top]
        } else {
            let k = k as usize;
            lerp(self.hashes[k], self.hashes[k + 1], smooth(u))
        }
    }
}

impl WindTable {
    /// Tabulates `wind`'s layers for times in `[t_min, t_max]`, reusing the allocation.
    pub fn rebuild(&mut self, wind: &WindNoise, t_min: f64, t_max: f64) {
        let (lo, hi) = if t_min <= t_max {
            (t_min, t_max)
        } else {
            (t_max, t_min)
        };
        self.layers
            .resize_with(wind.layers.len(), TableLayer::default);
        for (table, layer) in self.layers.iter_mut().zip(&wind.layers) {
            table.weight = layer.weight;
            table.step = layer.step;
            table.hashes.clear();
            table.needed = None;
            // A step of margin at each end: a felt time at an edge of the range, rounded
            // in f32 on the GPU, still finds its two hashes.
            let (first, _) = step_and_offset(lo, layer.step);
            let (last, _) = step_and_offset(hi, layer.step);
            let (mut first, last) = (first - 1.0, last + 1.0);
            table.first = if first.is_finite() { first } else { 0.0 };
            if !(first.is_finite() && last.is_finite()) {
                continue;
            }
            let mut count = (last - first) + 2.0;
            if count > MAX_TABLE_STEPS as f64 {
                // Too wide to hold: keep the middle of the range, and say so.
                table.needed = Some(((hi - lo) / layer.step).ceil() + 3.0);
                count = MAX_TABLE_STEPS as f64;
                let middle = step_and_offset(0.5 * (lo + hi), layer.step).0;
                first = middle - (MAX_TABLE_STEPS / 2) as f64;
                table.first = first;
            }
            let count = count as usize;
            // A range of the same width covers one step more or less as it slides over
            // the steps: room for one more, so a running game does not grow it later.
            if table.hashes.capacity() < count {
                table.hashes.reserve(count + 1);
            }
            table
                .hashes
                .extend((0..count).map(|k| hash_at(first + k as f64)));
        }
    }

    /// ω(t), the same value as [`WindNoise::omega`] for the wind last tabulated.
    #[inline]
    pub fn omega(&self, t: f64) -> f64 {
        self.layers
            .iter()
            .map(|layer| layer.weight * layer.noise(t))
            .sum::<f64>()
            .clamp(-1.0, 1.0)
    }

    /// Each layer's term `weightₖ · F(t, Δtₖ)`, in layer order.
    pub fn terms(&self, t: f64) -> impl Iterator<Item = f64> + '_ {
        self.layers.iter().map(move |l| l.weight * l.noise(t))
    }

    /// How many layers the table was built from.
    pub fn layer_count(&self) -> usize {
        self.layers.len()
    }

    /// The tabulated layers, in layer order: what a GPU upload of the wind needs.
    pub fn layers(&self) -> impl Iterator<Item = TableLayerView<'_>> + '_ {
        self.layers.iter().map(|l| TableLayerView {
            weight: l.weight,
            step: l.step,
            first: l.first,
            hashes: &l.hashes,
        })
    }

    /// The layers whose asked range was wider than [`MAX_TABLE_STEPS`]: for each, its
    /// index, its step Δt and the steps the range needed. Their felt times are held at
    /// the table's edge. The steps needed depend on the width of the range only, so a
    /// caller can report them once.
    pub fn held(&self) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        self.layers
            .iter()
            .enumerate()
            .filter_map(|(i, l)| l.needed.map(|n| (i, l.step, n)))
    }

    /// How many hash values the table holds over all layers.
    pub fn len(&self) -> usize {
        self.layers.iter().map(|l| l.hashes.len()).sum()
    }

    /// Whether the table holds no hash values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn a_table_holds_a_step_of_margin_at_each_end() {
        let wind = WindNoise::default();
        let mut table = WindTable::default();
        table.rebuild(&wind, 10.0, 12.0);
        for layer in table.layers() {
            // floor(t/Δt) over [10, 12], one more step before and after, and the step
            // after the last one that F(t) at its end reads.
            let first = (10.0 / layer.step).floor() - 1.0;
            let last = (12.0 / layer.step).floor() + 1.0;
            assert_eq!(layer.first, first, "Δt = {}", layer.step);
            assert_eq!(layer.hashes.len() as f64, last - first + 2.0);
            for (k, h) in layer.hashes.iter().enumerate() {
                assert_eq!(*h, hash_at(first + k as f64));
            }
        }
        assert_eq!(table.held().count(), 0);
    }

    #[test]
    fn a_range_too_wide_is_held_at_the_table_edge_and_said() {
        let wind = WindNoise::default();
        let mut table = WindTable::default();
        // Over 60,000 s: 75,000 steps of 0.8 s, 400,000 of 0.15 s, more than a table holds.
        table.rebuild(&wind, -30_000.0, 30_000.0);
        let held: Vec<_> = table.held().collect();
        assert_eq!(held.len(), 2, "both layers are too wide: {held:?}");
        for (i, step, needed) in held {
            assert!(needed > MAX_TABLE_STEPS as f64, "layer {i}: {needed}");
            assert_eq!(step, wind.layers[i].step);
        }
        let layer = table.layers().next().expect("a layer");
        assert_eq!(layer.hashes.len(), MAX_TABLE_STEPS);
        // Inside the table: the model. Beyond its ends: the value at the end, F held.
        assert_eq!(table.omega(3.7), wind.omega(3.7));
        let ends: Vec<f64> = table
            .layers()
            .map(|l| l.weight * *l.hashes.last().expect("hashes"))
            .collect();
        for (far, end) in table.terms(1e6).zip(&ends) {
            assert!(close(far, *end, 1e-15), "{far} held at {end}");
        }
        // The same range, narrower than the table, is not held.
        table.rebuild(&wind, -1_000.0, 1_000.0);
        assert_eq!(table.held().count(), 0);
        assert_eq!(table.omega(5_000.0), wind.omega(5_000.0));
    }

    #[test]
    fn hash_vectors() {
        for (j, want) in [
            (-3, -0.452353970279),
            (-1, 0.348777145889),
            (0, -1.000000000000),
            (1, -0.348777145889),
            (2, 0.618079392516),
            (100, 0.527365372429),
            (12345, 0.458258980538),
        ] {
            assert!(close(hash(j), want, 5e-13), "Hash({j}) = {}", hash(j));
        }
    }

    #[test]
    fn omega_vectors() {
        let wind = WindNoise::default();
        for (t, f08, f015, w) in [
            (0.0, -1.000000000000, -1.000000000000, -1.000000000000),
            (0.4, -0.674388572945, 0.495319820488, -0.557417733601),
            (1.25, 0.224821825870, -0.574549040111, 0.144884739272),
            (3.7, 0.275000404483, 0.112780060677, 0.258778370103),
            (-2.3, -0.459474984515, -0.620526235501, -0.475580109614),
            (86400.5, 0.574301572028, 0.076659228974, 0.524537337723),
        ] {
            assert!(close(noise(t, 0.8), f08, 5e-13), "F({t}, 0.8)");
            assert!(close(noise(t, 0.15), f015, 5e-13), "F({t}, 0.15)");
            assert!(close(wind.omega(t), w, 5e-13), "ω({t})");
        }
    }

    #[test]
    fn smooth_and_lerp() {
        assert_eq!(smooth(0.0), 0.0);
        assert_eq!(smooth(1.0), 1.0);
        assert_eq!(smooth(0.5), 0.5);
        assert_eq!(lerp(2.0, 4.0, 0.25), 2.5);
    }

    #[test]
    fn table_matches_direct_inside_and_outside_its_range() {
        let wind = WindNoise::default();
        let mut table = WindTable::default();
        table.rebuild(&wind, -5.0, 5.0);
        for k in -2000..2000 {
            let t = k as f64 * 0.00731;
            assert_eq!(table.omega(t), wind.omega(t), "t = {t}");
        }
    }

    #[test]
    fn layers_reject_bad_steps_and_weights() {
        assert_eq!(NoiseLayer::new(1.0, -1.0).unwrap_err().field, "step");
        assert_eq!(NoiseLayer::new(1.0, f64::NAN).unwrap_err().field, "step");
        assert_eq!(
            NoiseLayer::new(f64::INFINITY, 1.0).unwrap_err().field,
            "weight"
        );
        let mut layer = NoiseLayer::SEED_SLOW;
        assert!(layer.set_step(0.0).is_err());
        assert_eq!(layer, NoiseLayer::SEED_SLOW);
    }

    #[test]
    fn no_layers_is_calm() {
        assert_eq!(WindNoise::none().omega(12.0), 0.0);
    }
}
