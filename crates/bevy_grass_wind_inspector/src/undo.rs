//! Undo and redo of the panel's edits: each step is what the panel's values were before
//! an edit (every wind, the clock, pause and speed, the trample settings, every GPU
//! field and its lasting edits, the Blades section's values, and,
//! when the edit changed blades, every blade). A slider dragged over many frames is one
//! step: a step closes when no pointer button is held.

use bevy::prelude::*;
use bevy_grass_wind::field::{GrassField, GrassFieldEdits};
use bevy_grass_wind::trample::TrampleSettings;
use bevy_grass_wind::{Blade, GrassClock, Wind, WindModel};

/// What an undo step puts back.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Every wind, by entity.
    pub winds: Vec<(Entity, WindModel)>,
    /// Every blade, when the step changed blades.
    pub blades: Option<Vec<(Entity, Blade)>>,
    /// The Blades section's values.
    pub panel_blade: Blade,
    /// The grass clock.
    pub clock: Option<GrassClock>,
    /// Whether the virtual clock was paused, and its speed.
    pub time: Option<(bool, f64)>,
    /// The trample map's settings.
    pub trample: Option<TrampleSettings>,
    /// Every GPU field, by entity.
    pub fields: Vec<(Entity, GrassField)>,
    /// Every GPU field's lasting edits (the Paint tool's), by entity.
    pub edits: Vec<(Entity, GrassFieldEdits)>,
}

impl Snapshot {
    /// The panel's values now, `panel_blade` the Blades section's (blades left out: see
    /// [`UndoHistory::note_blades`]).
    pub fn take(world: &mut World, panel_blade: &Blade) -> Self {
        let mut q = world.query::<(Entity, &Wind)>();
        let mut winds: Vec<(Entity, WindModel)> =
            q.iter(world).map(|(e, w)| (e, w.0.clone())).collect();
        winds.sort_by_key(|(e, _)| *e);
        let mut q = world.query::<(Entity, &GrassField)>();
        let mut fields: Vec<(Entity, GrassField)> =
            q.iter(world).map(|(e, f)| (e, f.clone())).collect();
        fields.sort_by_key(|(e, _)| *e);
        let mut q = world.query::<(Entity, &GrassFieldEdits)>();
        let mut edits: Vec<(Entity, GrassFieldEdits)> =
            q.iter(world).map(|(e, m)| (e, m.clone())).collect();
        edits.sort_by_key(|(e, _)| *e);
        Self {
            fields,
            edits,
            winds,
            blades: None,
            panel_blade: panel_blade.clone(),
            clock: world.get_resource::<GrassClock>().copied(),
            time: world
                .get_resource::<Time<Virtual>>()
                .map(|t| (t.is_paused(), t.relative_speed_f64())),
            trample: world.get_resource::<TrampleSettings>().copied(),
        }
    }

    fn same_values(&self, other: &Self) -> bool {
        self.winds == other.winds
            && self.panel_blade == other.panel_blade
            && self.clock == other.clock
            && self.time == other.time
            && self.trample == other.trample
            && self.fields == other.fields
            && self.edits == other.edits
    }

    /// Puts the values back: winds by entity (a global wind spawned since is despawned,
    /// one despawned since is spawned again), the clock, pause and speed, the Blades
    /// section's values and the blades.
    fn restore(&self, world: &mut World, panel_blade: &mut Blade) {
        let mut q = world.query::<(Entity, &Wind)>();
        let now: Vec<(Entity, bool)> = q
            .iter(world)
            .map(|(e, w)| (e, w.region.is_none()))
            .collect();
        for &(e, global) in &now {
            if global && !self.winds.iter().any(|(w, _)| *w == e) {
                world.despawn(e);
            }
        }
        for (e, model) in &self.winds {
            match world.get_mut::<Wind>(*e) {
                Some(mut wind) => {
                    if wind.0 != *model {
                        wind.0 = model.clone();
                    }
                }
                None => {
                    world.spawn(Wind(model.clone()));
                }
            }
        }
        if let (Some(clock), Some(mut now)) = (self.clock, world.get_resource_mut::<GrassClock>()) {
            *now = clock;
        }
        if let (Some((paused, speed)), Some(mut time)) =
            (self.time, world.get_resource_mut::<Time<Virtual>>())
        {
            if paused {
                time.pause();
            } else {
                time.unpause();
            }
            time.set_relative_speed_f64(speed);
        }
        if let Some(settings) = self.trample
            && world.get_resource::<TrampleSettings>() != Some(&settings)
        {
            world.insert_resource(settings);
        }
        for (e, field) in &self.fields {
            if let Some(mut f) = world.get_mut::<GrassField>(*e)
                && *f != *field
            {
                *f = field.clone();
            }
        }
        for (e, edits) in &self.edits {
            if let Some(mut m) = world.get_mut::<GrassFieldEdits>(*e)
                && *m != *edits
            {
                *m = edits.clone();
            }
        }
        *panel_blade = self.panel_blade.clone();
        if let Some(blades) = &self.blades {
            for (e, blade) in blades {
                if let Some(mut b) = world.get_mut::<Blade>(*e)
                    && *b != *blade
                {
                    *b = blade.clone();
                }
            }
        }
    }
}

fn all_blades(world: &mut World) -> Vec<(Entity, Blade)> {
    let mut q = world.query::<(Entity, &Blade)>();
    q.iter(world).map(|(e, b)| (e, b.clone())).collect()
}

/// The panel's undo and redo steps.
#[derive(Clone, Debug, Default)]
pub struct UndoHistory {
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    /// The step being made (a drag in progress).
    open: Option<Snapshot>,
    /// The blades as they were before the open step changed them.
    noted: Option<Vec<(Entity, Blade)>>,
}

/// The most steps kept.
pub const MAX_UNDO: usize = 200;

impl UndoHistory {
    /// Steps that can be undone.
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    /// Steps that can be redone.
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }

    /// Called before the panel changes blades: keeps every blade's values for the step.
    pub fn note_blades(&mut self, world: &mut World) {
        let open_has = self.open.as_ref().is_some_and(|s| s.blades.is_some());
        if self.noted.is_none() && !open_has {
            self.noted = Some(all_blades(world));
        }
    }

    /// After a frame of the panel: `before` the values at its start, `after` at its end.
    /// A change opens a step (or joins the open one); the step closes once no pointer
    /// button is held.
    pub fn record(&mut self, before: Snapshot, after: &Snapshot, pointer_down: bool) {
        let changed = !before.same_values(after) || self.noted.is_some();
        if changed {
            let step = self.open.get_or_insert(before);
            if step.blades.is_none() {
                step.blades = self.noted.take();
            }
            self.noted = None;
        }
        if !pointer_down && let Some(step) = self.open.take() {
            self.undo.push(step);
            if self.undo.len() > MAX_UNDO {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
    }

    /// Undoes the last step (`panel_blade`, the Blades section's values, included);
    /// false when there is none.
    pub fn undo(&mut self, world: &mut World, panel_blade: &mut Blade) -> bool {
        if let Some(open) = self.open.take() {
            self.undo.push(open);
        }
        let Some(step) = self.undo.pop() else {
            return false;
        };
        let now = swap_in(step, world, panel_blade);
        self.redo.push(now);
        true
    }

    /// Redoes the last undone step (`panel_blade` included); false when there is none.
    pub fn redo(&mut self, world: &mut World, panel_blade: &mut Blade) -> bool {
        let Some(step) = self.redo.pop() else {
            return false;
        };
        let now = swap_in(step, world, panel_blade);
        self.undo.push(now);
        true
    }
}

/// Restores `step` and returns what it replaced (the blades too when `step` holds
/// them), for the other stack.
fn swap_in(step: Snapshot, world: &mut World, panel_blade: &mut Blade) -> Snapshot {
    let mut now = Snapshot::take(world, panel_blade);
    if step.blades.is_some() {
        now.blades = Some(all_blades(world));
    }
    step.restore(world, panel_blade);
    now
}
