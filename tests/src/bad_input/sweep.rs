//! The sweep: each bad value set in the running app, the app held to what it must do
//! with it, then the value put back.

use super::values::cases;
use super::*;

#[test]
fn bad_values_everywhere_never_panic_leave_a_nan_or_repeat_a_report() {
    // Its warnings are counted: alone, so no other test's land among them (a thread
    // waiting on Bevy's task pool runs other apps' systems too).
    if !grass_wind_tests::in_own_process(
        "bad_input::sweep::bad_values_everywhere_never_panic_leave_a_nan_or_repeat_a_report",
    ) {
        return;
    }
    let (mut faulted, mut forced) = (0, 0);
    for (name, set) in cases() {
        let mut app = crate::field::app_with(2.5, GrassPatchPlugin);
        let (warnings, _guard) = Warnings::capture(&mut app);
        let s = scene(&mut app);
        app.update();
        app.update();
        assert_all_finite(app.world_mut(), &format!("{name}, before"));
        let saved = (
            app.world().get::<Blade>(s.blade).cloned(),
            app.world().get::<Transform>(s.blade).copied(),
            app.world().get::<Wind>(s.wind).cloned(),
            app.world().get::<Wind>(s.local).cloned(),
            app.world().get::<Transform>(s.local).copied(),
            *app.world().resource::<GrassClock>(),
        );
        let before = app
            .world()
            .get::<BladePose>(s.blade)
            .expect("posed")
            .clone();
        warnings.0.lock().expect("warnings").clear();

        set(app.world_mut(), &s);
        for _ in 0..6 {
            app.update();
            assert_all_finite(app.world_mut(), &name);
        }
        // Reported once each, not every frame.
        let logged = warnings.logged();
        let mut seen = std::collections::HashMap::<&str, usize>::new();
        for w in &logged {
            *seen.entry(w.as_str()).or_default() += 1;
        }
        assert!(
            seen.values().all(|&n| n == 1),
            "{name}: repeated reports {seen:?}"
        );
        // A fault that is not a blade's (a wind's, the clock's, a field's, an
        // attachment's) is one warning, whatever it breaks downstream; one the model
        // refuses is never silent.
        let world = app.world();
        let wind_fault = [s.wind, s.local].into_iter().any(|e| {
            let at = world.get::<GlobalTransform>(e).map(|t| t.translation());
            world
                .get::<Wind>(e)
                .is_some_and(|w| at.is_none_or(|at| w.resolve(at).is_err()))
        });
        let clock_fault = world.resource::<GrassClock>().seconds(2.5).is_none();
        let field = world.get::<GrassField>(s.field).expect("the field");
        let field_fault = field.spec.validate().is_err() || field.checked_lod().is_err();
        let not_a_blade = [
            "Wind",
            "local Wind",
            "the local wind",
            "GrassClock",
            "GrassField",
            "BladeAttachment",
        ]
        .iter()
        .any(|p| name.starts_with(p));
        if not_a_blade {
            assert!(
                logged.len() <= 1,
                "{name}: {} warnings for one fault: {logged:?}",
                logged.len()
            );
        }
        for (fault, what) in [
            (wind_fault, "Wind on"),
            (clock_fault, "GrassClock"),
            (field_fault, "GrassField on"),
        ] {
            if fault {
                assert!(
                    logged.len() == 1 && logged[0].contains(what),
                    "{name}: the fault is not one warning naming {what:?}: {logged:?}"
                );
            }
        }
        // A field whose spec is refused draws nothing.
        if field.spec.validate().is_err() {
            let chunks = world
                .get::<bevy_grass_wind::field::FieldChunks>(s.field)
                .map_or(0, |c| c.entities().len());
            assert_eq!(chunks, 0, "{name}: a refused field spawned chunks");
        }
        // A value the blade's own checks refuse is never cleaned up in silence: the
        // blade is faulty, for that value.
        if let Some(Err(refused)) = app.world().get::<Blade>(s.blade).map(Blade::shape) {
            forced += 1;
            let pose = app.world().get::<BladePose>(s.blade).expect("posed");
            let fault = pose.fault().map(|f| f.error().field.clone());
            assert_eq!(
                fault.as_deref(),
                Some(refused.field.as_str()),
                "{name}: refused ({refused}) but not a fault of it"
            );
        }
        // A faulty blade is reported (once, above, and by one warning in all), and
        // stands straight along its transform's up (or has no pose).
        if let Some(pose) = app.world().get::<BladePose>(s.blade)
            && pose.fault().is_some()
        {
            let named = format!("Blade on {}", s.blade);
            assert!(
                logged.iter().any(|w| w.contains(&named)),
                "{name}: not reported: {logged:?}"
            );
            assert!(
                logged.len() <= 1,
                "{name}: {} warnings for one blade fault: {logged:?}",
                logged.len()
            );
        }
        if let Some(pose) = app.world().get::<BladePose>(s.blade)
            && pose.fault().is_some()
            && pose.joints().len() > 1
        {
            let root = pose.joints()[0];
            let up = (pose.joints()[1] - root).normalize_or_zero();
            for j in &pose.joints()[1..] {
                let along = (*j - root).normalize_or_zero();
                assert!(
                    along.dot(up) > 1.0 - 1e-5,
                    "{name}: a faulty blade is not straight"
                );
            }
        }
        if app
            .world()
            .get::<BladePose>(s.blade)
            .is_some_and(|p| p.fault().is_some())
        {
            faulted += 1;
        }
        // Put back: the blade poses as before, and as its untouched twin, on the next
        // tick (the twin, always the same blade, tells a fault from a changed wind).
        let world = app.world_mut();
        let (blade, transform, wind, local, local_at, clock) = saved.clone();
        if let (Some(b), Some(t)) = (blade, transform) {
            world.entity_mut(s.blade).insert((b, t));
        }
        if let Some(w) = wind {
            world.entity_mut(s.wind).insert(w);
        }
        if let (Some(w), Some(t)) = (local, local_at) {
            world.entity_mut(s.local).insert((w, t));
        }
        *world.resource_mut::<GrassClock>() = clock;
        // Right after one update, as the README says.
        app.update();
        let world = app.world();
        let after = world.get::<BladePose>(s.blade).expect("posed again");
        let twin = world.get::<BladePose>(s.twin).expect("the twin");
        assert!(
            after.fault().is_none(),
            "{name}: still faulty once put back"
        );
        assert_eq!(
            after.joints(),
            twin.joints(),
            "{name}: not posed as its twin"
        );
        assert_eq!(
            after.joints(),
            before.joints(),
            "{name}: not posed as before"
        );
    }
    // The sweep did reach the faults it is about (heights, stiffness, curves, segments
    // and transforms out of range), and every value the blade's checks refuse faulted it.
    assert!(faulted >= 25, "only {faulted} cases faulted the blade");
    assert!(
        forced >= 20,
        "only {forced} cases were refused by the blade's checks"
    );
}
