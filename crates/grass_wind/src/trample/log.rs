//! The logs of the cells that changed, one for each copy of a map kept elsewhere.

/// The most changes a log holds before it gives up naming them and says that every
/// cell may have changed.
pub const CHANGE_LOG_LIMIT: usize = 1 << 20;

/// The cells that changed since the log was last taken ([`TrampleCells::take_changes`](super::TrampleCells::take_changes)):
/// what a copy of the map kept elsewhere (the GPU's) must write again.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CellChanges {
    /// Cells stamped, cut, forgotten or put back, in the order of the changes; a cell
    /// changed twice is named twice.
    pub cells: Vec<(i32, i32)>,
    /// Any cell may have changed (the map was cleared or loaded, or the log outgrew
    /// [`CHANGE_LOG_LIMIT`]): a copy is rebuilt from [`TrampleCells::cells`](super::TrampleCells::cells) instead.
    pub all: bool,
}

impl CellChanges {
    pub(crate) fn push(&mut self, key: (i32, i32)) {
        if self.all {
            return;
        }
        if self.cells.len() >= CHANGE_LOG_LIMIT {
            self.everything();
        } else {
            self.cells.push(key);
        }
    }

    pub(crate) fn everything(&mut self) {
        self.all = true;
        self.cells = Vec::new();
    }

    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        !self.all && self.cells.is_empty()
    }
}

/// A copy of the map kept elsewhere, which takes the changes of its own log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChangeLog {
    /// The GPU's copy.
    Gpu,
    /// A replica's (a network's clients).
    Replica,
}

/// Each copy's log, while it is kept.
#[derive(Debug, Clone, Default)]
pub(crate) struct Logs([Option<CellChanges>; 2]);

impl Logs {
    pub(crate) fn set(&mut self, which: ChangeLog, on: bool) {
        self.0[which as usize] = on.then(|| CellChanges {
            cells: Vec::new(),
            all: true,
        });
    }

    pub(crate) fn is_on(&self, which: ChangeLog) -> bool {
        self.0[which as usize].is_some()
    }

    pub(crate) fn take(&mut self, which: ChangeLog) -> CellChanges {
        match &mut self.0[which as usize] {
            Some(log) => std::mem::take(log),
            None => CellChanges::default(),
        }
    }

    /// Every copy may have to be rebuilt.
    pub(crate) fn everything(&mut self) {
        for log in self.0.iter_mut().flatten() {
            log.everything();
        }
    }
}

/// Names `key` in every log kept.
#[inline]
pub(crate) fn note(logs: &mut Logs, key: (i32, i32)) {
    for log in logs.0.iter_mut().flatten() {
        log.push(key);
    }
}
