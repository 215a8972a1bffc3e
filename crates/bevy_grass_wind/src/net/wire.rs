//! What a server sends its clients: one [`GrassUpdate`] a tick, and how a client checks
//! it before taking anything from it.

use bevy::prelude::*;
use grass_wind::WindModel;
use grass_wind::trample::{MAX_MAP_CELLS, TrampleCell};
use serde::{Deserialize, Serialize};

use crate::trample::TrampleSettings;

/// One server tick of grass, as a client receives it (a `bevy_replicon` server message
/// on an ordered, reliable channel). Applied whole, in tick order, or refused whole.
#[derive(Message, Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct GrassUpdate {
    /// The server's tick, counted from 1 when its plugin started: each is newer than
    /// the last.
    pub tick: u32,
    /// The grass clock's time at that tick (the client's `GrassClock::Manual`).
    pub time: f64,
    /// A snapshot: the client forgets its map before it takes `cells`, and takes
    /// `masks` whole.
    pub snapshot: bool,
    /// The trample settings, in a snapshot and whenever they change.
    pub settings: Option<NetSettings>,
    /// Every wind, in the server's order, in a snapshot and whenever one changes,
    /// comes or goes.
    pub winds: Option<Vec<NetWind>>,
    /// Each networked field's edit mask (`GrassFieldEdits::save`), in a snapshot.
    pub masks: Vec<NetMask>,
    /// The edits the server applied this tick, in order.
    pub edits: Vec<NetEdit>,
    /// Cells of the trample map: their value at this tick, or gone.
    pub cells: Vec<NetCell>,
    /// Whether every cell that changed on the server has now been sent: the client's
    /// map equals the server's at this tick.
    pub complete: bool,
}

/// [`TrampleSettings`] on the wire.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct NetSettings {
    /// [`TrampleSettings::cell_size`].
    pub cell_size: f32,
    /// [`TrampleSettings::recovery`].
    pub recovery: f32,
    /// [`TrampleSettings::flatten`].
    pub flatten: f32,
    /// [`TrampleSettings::regrow`].
    pub regrow: f32,
}

impl From<TrampleSettings> for NetSettings {
    fn from(s: TrampleSettings) -> Self {
        Self {
            cell_size: s.cell_size,
            recovery: s.recovery,
            flatten: s.flatten,
            regrow: s.regrow,
        }
    }
}

impl From<NetSettings> for TrampleSettings {
    fn from(s: NetSettings) -> Self {
        Self {
            cell_size: s.cell_size,
            recovery: s.recovery,
            flatten: s.flatten,
            regrow: s.regrow,
        }
    }
}

/// A [`Wind`](crate::Wind) on the wire: its model and its entity's position.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct NetWind {
    /// The wind.
    pub model: WindModel,
    /// Its entity's position (a local wind's center).
    pub origin: [f32; 3],
}

/// A networked field's edit mask, as `GrassFieldEdits::save` writes it.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct NetMask {
    /// The field's [`GrassNetId`](super::GrassNetId).
    pub field: u32,
    /// The mask's bytes.
    pub bytes: Vec<u8>,
}

/// A `GrassEdit` on the wire, its field named by [`GrassNetId`](super::GrassNetId).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct NetEdit {
    /// The field's [`GrassNetId`](super::GrassNetId).
    pub field: u32,
    /// The brush.
    pub brush: NetBrush,
    /// What it does.
    pub action: NetAction,
}

/// A `GrassBrush` on the wire.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum NetBrush {
    /// `GrassBrush::Circle`.
    Circle {
        /// Its center.
        center: [f32; 3],
        /// Its radius.
        radius: f32,
        /// Its falloff.
        falloff: f32,
    },
    /// `GrassBrush::Rect`.
    Rect {
        /// Its center.
        center: [f32; 3],
        /// Its half extents.
        half_size: [f32; 2],
        /// Its turn about +Y.
        yaw: f32,
    },
}

/// An `EditAction` on the wire.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum NetAction {
    /// `EditAction::Clear`.
    Clear,
    /// `EditAction::Restore`.
    Restore,
    /// `EditAction::Mow`.
    Mow {
        /// The share of the height kept.
        keep: f32,
    },
}

/// A cell of the trample map on the wire: (i, k) and its value.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct NetCell {
    /// The cell's column.
    pub i: i32,
    /// The cell's row.
    pub k: i32,
    /// Its value.
    pub value: CellValue,
}

/// A cell's value: gone (untouched grass), trampled only, or trampled and cut.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum CellValue {
    /// Back to untouched grass: forgotten.
    Gone,
    /// Trampled and never cut (keep share 1, cut time 0).
    Trampled {
        /// Depth p.
        depth: f64,
        /// Direction e (X, Z).
        direction: [f32; 2],
        /// Stamp time τ.
        stamped: f64,
    },
    /// Every field of the cell.
    Full {
        /// Depth p.
        depth: f64,
        /// Direction e (X, Z).
        direction: [f32; 2],
        /// Stamp time τ.
        stamped: f64,
        /// Keep share κ.
        keep: f32,
        /// Cut time τ_c.
        cut: f64,
    },
}

/// The most bytes a [`NetCell`] takes on the wire (two varint keys of 5 bytes, a tag,
/// and the largest value): what the budget counts a cell as.
pub const NET_CELL_BYTES: usize = 5 + 5 + 1 + 8 + 8 + 8 + 4 + 8;

impl CellValue {
    /// The value of `cell`, or gone for `None`; exact, bit for bit.
    pub fn of(cell: Option<&TrampleCell>) -> Self {
        let Some(c) = cell else {
            return Self::Gone;
        };
        let direction = [c.direction.x, c.direction.y];
        if c.keep == 1.0 && c.cut.to_bits() == 0 {
            Self::Trampled {
                depth: c.depth,
                direction,
                stamped: c.stamped,
            }
        } else {
            Self::Full {
                depth: c.depth,
                direction,
                stamped: c.stamped,
                keep: c.keep,
                cut: c.cut,
            }
        }
    }

    /// The cell it stands for (`None`: gone).
    pub fn cell(&self) -> Option<TrampleCell> {
        match *self {
            Self::Gone => None,
            Self::Trampled {
                depth,
                direction,
                stamped,
            } => Some(TrampleCell {
                depth,
                direction: Vec2::from(direction),
                stamped,
                ..TrampleCell::default()
            }),
            Self::Full {
                depth,
                direction,
                stamped,
                keep,
                cut,
            } => Some(TrampleCell {
                depth,
                direction: Vec2::from(direction),
                stamped,
                keep,
                cut,
            }),
        }
    }
}

/// How far from unit length a cell's direction may be.
const UNIT_TOLERANCE: f32 = 1e-3;

impl GrassUpdate {
    /// Whether a client that last took `last` (`None`: nothing yet) may take this
    /// update, or what is wrong with it, naming the value and its limit.
    pub fn check_after(&self, last: Option<(u32, f64)>) -> Result<(), String> {
        let tick = self.tick;
        match last {
            None if !self.snapshot => {
                return Err(format!(
                    "tick {tick} is not a snapshot, and no snapshot has been taken yet"
                ));
            }
            Some((t, _)) if tick <= t => {
                return Err(format!(
                    "tick {tick} is out of order: tick {t} was already taken (ticks must rise)"
                ));
            }
            _ => {}
        }
        if !self.time.is_finite() {
            return Err(format!("time {} is not finite", self.time));
        }
        if let Some((_, t)) = last
            && self.time < t
        {
            return Err(format!(
                "time {} goes back from {t}, the last tick's",
                self.time
            ));
        }
        if self.cells.len() > MAX_MAP_CELLS {
            return Err(format!(
                "{} cells, more than the {MAX_MAP_CELLS} a map holds",
                self.cells.len()
            ));
        }
        if let Some(s) = self.settings {
            TrampleSettings::from(s)
                .params()
                .map_err(|e| format!("the trample settings: {e}"))?;
        }
        for (n, wind) in self.winds.iter().flatten().enumerate() {
            wind.model
                .resolve(Vec3::from(wind.origin))
                .map_err(|e| format!("wind {n}: {e}"))?;
        }
        for cell in &self.cells {
            check_cell(cell, self.time)?;
        }
        Ok(())
    }
}

/// Whether `cell` is a value a map can hold at `time`, or what is wrong with it.
fn check_cell(cell: &NetCell, time: f64) -> Result<(), String> {
    let Some(c) = cell.value.cell() else {
        return Ok(());
    };
    let at = (cell.i, cell.k);
    let bad = |field: &str, value: String, limit: &str| {
        Err(format!("cell {at:?}: {field} is {value}, {limit}"))
    };
    if !(0.0..=1.0).contains(&c.depth) {
        return bad("depth", c.depth.to_string(), "must be in [0, 1]");
    }
    if !(0.0..=1.0).contains(&c.keep) {
        return bad("keep share", c.keep.to_string(), "must be in [0, 1]");
    }
    let length = c.direction.length();
    if !length.is_finite() || (length - 1.0).abs() > UNIT_TOLERANCE {
        return bad(
            "direction",
            format!("{}", c.direction),
            "must be of unit length within 1e-3",
        );
    }
    let times = [
        ("stamp time", c.stamped, c.depth > 0.0),
        ("cut time", c.cut, c.keep < 1.0),
    ];
    for (field, t, used) in times {
        if !t.is_finite() || used && t > time {
            return bad(
                field,
                t.to_string(),
                "must be finite and not after the tick's time",
            );
        }
    }
    Ok(())
}
