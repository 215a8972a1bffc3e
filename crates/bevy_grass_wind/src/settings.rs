//! What a game sets while it runs: the clock ([`GrassClock`]) and the solver
//! ([`GrassWindSettings`], [`Solver`]).

use std::fmt;
use std::str::FromStr;

use bevy::prelude::*;

/// Where the grass's time comes from.
///
/// `Game` (the default) follows the default `Time` (`Time<Virtual>` in `Update` and
/// `PostUpdate`), so pausing and speeding up virtual time pause and speed up the wind.
/// `Manual` uses a time the game sets every frame, such as a server's clock, so every
/// client of a networked game sees the same gusts (the model keeps no state to sync).
#[derive(Resource, Reflect, Clone, Copy, Debug, Default, PartialEq)]
#[reflect(Resource, Default, Debug)]
pub enum GrassClock {
    /// `Time::elapsed_secs_f64()` of the default `Time`.
    #[default]
    Game,
    /// The default `Time` plus this many seconds: a game that starts its wind at another
    /// time, or a slider that scrubs through it while pause and speed still apply.
    Offset(f64),
    /// This many seconds.
    Manual(f64),
}

impl GrassClock {
    /// The wind's time, in seconds, when the game's `Time` has run `elapsed` seconds;
    /// `None` when the clock's own value is not finite (the plugin then keeps the time
    /// of the last tick, and says so once).
    ///
    /// ```
    /// use bevy_grass_wind::GrassClock;
    /// assert_eq!(GrassClock::Game.seconds(2.0), Some(2.0));
    /// assert_eq!(GrassClock::Offset(10.0).seconds(2.0), Some(12.0));
    /// assert_eq!(GrassClock::Manual(5.0).seconds(2.0), Some(5.0));
    /// assert_eq!(GrassClock::Manual(f64::NAN).seconds(2.0), None);
    /// ```
    pub fn seconds(&self, elapsed: f64) -> Option<f64> {
        let t = match *self {
            GrassClock::Game => elapsed,
            GrassClock::Offset(offset) => elapsed + offset,
            GrassClock::Manual(t) => t,
        };
        t.is_finite().then_some(t)
    }
}

/// Settings a game may change while it runs. Insert your own before adding the plugin
/// to start with other values.
#[derive(Resource, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Resource, Default, Debug)]
pub struct GrassWindSettings {
    /// Which solver computes the poses.
    pub solver: Solver,
}

/// The solver that turns a blade and its wind into a pose.
///
/// It reads from and prints as `fast` or `reference`:
///
/// ```
/// use bevy_grass_wind::Solver;
/// assert_eq!("reference".parse::<Solver>(), Ok(Solver::Reference));
/// assert_eq!(Solver::Fast.to_string(), "fast");
/// assert!("quick".parse::<Solver>().unwrap_err().to_string().contains("fast or reference"));
/// ```
#[derive(Reflect, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[reflect(Default, Debug)]
pub enum Solver {
    /// `f32` with a polynomial sine and cosine, within
    /// [`SEGMENT_ERROR_BOUND`](grass_wind::batch::SEGMENT_ERROR_BOUND) of the reference
    /// per unit of segment length.
    #[default]
    Fast,
    /// The model's formulas, plainly, in `f64`: the oracle.
    Reference,
}

impl Solver {
    /// Every solver, in the order of its names.
    pub const ALL: [Solver; 2] = [Solver::Fast, Solver::Reference];

    /// The solver's name: `fast` or `reference`.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Fast => "fast",
            Solver::Reference => "reference",
        }
    }
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no [`Solver`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("solver = {0} is unknown: must be fast or reference")]
pub struct UnknownSolver(pub String);

impl FromStr for Solver {
    type Err = UnknownSolver;

    fn from_str(s: &str) -> Result<Self, UnknownSolver> {
        Solver::ALL
            .into_iter()
            .find(|solver| solver.name() == s)
            .ok_or_else(|| UnknownSolver(s.to_owned()))
    }
}
