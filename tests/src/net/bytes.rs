//! What the meadow costs on the wire, and the budget that bounds it: the bytes a tick a
//! client gets for the sandbox's walker, 100 players and 1,000 tramplers (printed; run
//! with `-- --nocapture` to see them), and, past the budget, the nearest cells first
//! and a map that converges once the traffic calms.

use super::*;
use bevy_grass_wind::net::{GrassClientFocus, GrassNetBudget, GrassNetStats};
use bevy_replicon::test_app::TestClientEntity;

/// A server with `n` walkers at 1.4 m/s (radius 0.35, as the sandbox's), each on a
/// circle of its own over a square of side `side`; with `wind`, each carries the
/// sandbox walker's radial wind too. One client, whose focus is walker 0.
fn crowd(n: u32, side: f32, wind: bool) -> (App, App) {
    let mut server = app(GrassServerPlugin);
    let mut client = app(GrassClientPlugin);
    server.connect_client(&mut client);
    let me = **client.world().resource::<TestClientEntity>();
    let world = server.world_mut();
    world.spawn(Wind::default());
    let per_side = (n as f32).sqrt().ceil() as u32;
    for w in 0..n {
        let cell = side / per_side as f32;
        let center = Vec2::new(
            (w % per_side) as f32 * cell - side / 2.0,
            (w / per_side) as f32 * cell - side / 2.0,
        );
        let radius = 0.3 * cell.min(10.0) + 0.5;
        // 1.4 m/s at 20 ticks a second.
        let period = std::f32::consts::TAU * radius / 0.07;
        let walk = Walk {
            center,
            radius,
            period,
            phase: w as f32,
        };
        let mut e = world.spawn((
            walk,
            GrassTrampler {
                radius: 0.35,
                strength: 1.0,
            },
            Transform::from_translation(walk.at(0)),
        ));
        if wind {
            e.insert(Wind::steady(0.9).with_region(WindRegion::sphere(0.9, 0.5).with_radial(true)));
        }
        if w == 0 {
            e.insert(GrassClientFocus(me));
        }
    }
    (server, client)
}

/// Runs `ticks` ticks; the mean and the most bytes a tick the client got, and the most
/// cells a tick.
fn run(
    server: &mut App,
    client: &mut App,
    ticks: std::ops::RangeInclusive<u32>,
) -> (f64, usize, usize) {
    let (mut sum, mut most, mut cells, mut n) = (0usize, 0usize, 0usize, 0usize);
    for tick in ticks {
        server_tick(server, tick);
        let stats = server.world().resource::<GrassNetStats>().clone();
        sum += stats.max_client_bytes;
        most = most.max(stats.max_client_bytes);
        cells = cells.max(stats.cells);
        n += 1;
        server.exchange_with_client(client);
        client.update();
    }
    (sum as f64 / n.max(1) as f64, most, cells)
}

/// The figures, and the budget kept: no tick sends more cells than it allows.
#[test]
fn net_bytes_a_tick_for_a_walker_100_players_and_1000_tramplers() {
    let budget = GrassNetBudget::default();
    let allowed = GrassNetBudget::cells(budget.bytes_per_tick);
    println!(
        "budget: {} B of cells a tick a client ({allowed} cells)",
        budget.bytes_per_tick
    );
    for (name, n, side, wind) in [
        ("the sandbox's walker", 1, 10.0, true),
        ("100 players", 100, 100.0, false),
        ("1,000 tramplers", 1000, 200.0, false),
    ] {
        for limited in [false, true] {
            let (mut server, mut client) = crowd(n, side, wind);
            if !limited {
                server.insert_resource(GrassNetBudget {
                    bytes_per_tick: usize::MAX / 2,
                    ..budget
                });
            }
            // The snapshot and the first footprints, then 200 ticks of walking.
            run(&mut server, &mut client, 1..=20);
            let (mean, most, cells) = run(&mut server, &mut client, 21..=220);
            let how = if limited {
                "within the budget"
            } else {
                "unbounded"
            };
            println!(
                "{name}, {how}: {mean:.0} B a tick on average, {most} B at most, {cells} cells \
                 at most (at 20 ticks a second: {:.1} KiB/s)",
                mean * 20.0 / 1024.0
            );
            if limited {
                assert!(
                    cells <= allowed,
                    "{name}: {cells} cells in a tick, over {allowed}"
                );
            }
            assert!(mean > 0.0);
        }
    }
}

/// Past the budget: every tick the cells nearest the client's focus are the server's,
/// the far ones wait; once the tramplers stop, the map converges, bit for bit.
#[test]
fn past_the_budget_the_nearest_cells_come_first_and_the_map_converges() {
    let (mut server, mut client) = crowd(1000, 200.0, false);
    run(&mut server, &mut client, 1..=10);
    let mut behind = 0;
    for tick in 11..=60 {
        run(&mut server, &mut client, tick..=tick);
        let stats = server.world().resource::<GrassNetStats>().clone();
        behind = behind.max(stats.pending);
        // Walker 0's surroundings (within 2 m) are the server's.
        let focus = {
            let world = server.world_mut();
            let mut q = world.query_filtered::<&GlobalTransform, With<GrassClientFocus>>();
            q.single(world).expect("the focus").translation()
        };
        let near = |app: &App| {
            let map = app.world().resource::<TrampleMap>();
            let mut cells: Vec<_> = map
                .cells()
                .cells()
                .into_iter()
                .filter(|((i, k), _)| {
                    let h = map.cells().params().cell_size;
                    let c = Vec2::new((*i as f32 + 0.5) * h, (*k as f32 + 0.5) * h);
                    c.distance(focus.xz()) < 2.0
                })
                .collect();
            cells.sort_by_key(|(key, _)| *key);
            cells
        };
        assert_eq!(near(&client), near(&server), "tick {tick}: near the focus");
        assert!(!near(&server).is_empty());
    }
    assert!(behind > 0, "the budget was never passed");
    assert!(!client.world().resource::<GrassReplica>().complete);
    // The traffic calms: the tramplers stop, the trails recover and are forgotten.
    let walkers: Vec<Entity> = {
        let world = server.world_mut();
        let mut q = world.query_filtered::<Entity, With<GrassTrampler>>();
        q.iter(world).collect()
    };
    for w in walkers {
        server.world_mut().entity_mut(w).remove::<GrassTrampler>();
    }
    let mut converged = None;
    for tick in 61..=400 {
        run(&mut server, &mut client, tick..=tick);
        if client.world().resource::<GrassReplica>().complete {
            let (map, _) = state(&mut server);
            assert_eq!(
                state(&mut client).0,
                map,
                "tick {tick}: complete but not equal"
            );
            converged.get_or_insert(tick);
        }
    }
    let at = converged.expect("the client's map converged");
    println!("past the budget: converged at tick {at}, after {behind} cells were owed at most");
}
