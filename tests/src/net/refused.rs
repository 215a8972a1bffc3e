//! A client takes no update it should not: before a snapshot, out of order, with a time
//! that is not finite or goes back, a cell out of range, a bad mask. Each is refused
//! whole with one warning that names the value, and the client's grass is left as it
//! was. A client's own tramplers and edits are not applied, and told of once.

use super::*;
use crate::bad_input::Warnings;
use bevy_grass_wind::net::{CellValue, GrassUpdate, NetCell, NetMask};

/// A client that has taken the server's first ticks.
fn followed() -> (App, App) {
    let mut server = server();
    let mut client = app(GrassClientPlugin);
    server.connect_client(&mut client);
    for tick in 1..=40 {
        server_tick(&mut server, tick);
        server.exchange_with_client(&mut client);
        client.update();
    }
    (server, client)
}

/// An update a client would take after `tick` at `time`, with nothing in it.
fn empty(tick: u32, time: f64) -> GrassUpdate {
    GrassUpdate {
        tick,
        time,
        snapshot: false,
        settings: None,
        winds: None,
        masks: Vec::new(),
        edits: Vec::new(),
        cells: Vec::new(),
        complete: true,
    }
}

#[test]
fn a_bad_update_is_refused_whole_and_the_grass_is_left_as_it_was() {
    let (_server, mut client) = followed();
    let replica = client.world().resource::<GrassReplica>().clone();
    let (tick, time) = (replica.tick.expect("taken"), replica.time);
    let before = state(&mut client);
    let clock = *client.world().resource::<GrassClock>();
    let good_cell = NetCell {
        i: 3,
        k: 4,
        value: CellValue::Trampled {
            depth: 0.5,
            direction: [1.0, 0.0],
            stamped: time,
        },
    };
    let bad_cell = NetCell {
        i: 5,
        k: 5,
        value: CellValue::Trampled {
            depth: 1.5,
            direction: [1.0, 0.0],
            stamped: time,
        },
    };
    let cases: Vec<(GrassUpdate, &str)> = vec![
        (empty(tick, time + 1.0), "out of order"),
        (empty(tick - 3, time + 1.0), "out of order"),
        (empty(tick + 1, f64::NAN), "NaN is not finite"),
        (empty(tick + 1, time - 1.0), "goes back"),
        (
            GrassUpdate {
                cells: vec![good_cell, bad_cell],
                ..empty(tick + 1, time + 0.05)
            },
            "depth is 1.5",
        ),
        (
            GrassUpdate {
                cells: vec![NetCell {
                    value: CellValue::Trampled {
                        depth: 0.5,
                        direction: [3.0, 0.0],
                        stamped: time,
                    },
                    ..good_cell
                }],
                ..empty(tick + 1, time + 0.05)
            },
            "direction is",
        ),
        (
            GrassUpdate {
                cells: vec![good_cell],
                masks: vec![NetMask {
                    field: 1,
                    bytes: b"not a mask".to_vec(),
                }],
                ..empty(tick + 1, time + 0.05)
            },
            "the mask of field 1",
        ),
    ];
    let (warnings, _guard) = Warnings::capture(&mut client);
    for (n, (update, says)) in cases.into_iter().enumerate() {
        let seen = warnings.logged().len();
        client.world_mut().write_message(update);
        client.update();
        let said = warnings.logged()[seen..].to_vec();
        assert_eq!(said.len(), 1, "case {n}: one warning, not {said:?}");
        assert!(
            said[0].contains("refused") && said[0].contains(says),
            "case {n}: {said:?} should say {says:?}"
        );
        assert_eq!(state(&mut client), before, "case {n}: the grass changed");
        assert_eq!(*client.world().resource::<GrassClock>(), clock);
        let now = client.world().resource::<GrassReplica>();
        assert_eq!(now.tick, Some(tick), "case {n}");
        assert_eq!(now.refused, n as u64 + 1);
    }
    // The good update after them is taken.
    client.world_mut().write_message(GrassUpdate {
        cells: vec![good_cell],
        ..empty(tick + 1, time + 0.05)
    });
    client.update();
    let map = client.world().resource::<TrampleMap>();
    assert!(map.cells().cell(3, 4).is_some());
    assert_eq!(
        client.world().resource::<GrassReplica>().tick,
        Some(tick + 1)
    );
}

#[test]
fn a_client_takes_no_update_before_a_snapshot() {
    let mut client = app(GrassClientPlugin);
    client.update();
    let before = state(&mut client);
    let (warnings, _guard) = Warnings::capture(&mut client);
    client.world_mut().write_message(empty(7, 1.0));
    client.update();
    let said = warnings.logged();
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].contains("tick 7") && said[0].contains("no snapshot"),
        "{said:?}"
    );
    assert_eq!(state(&mut client), before);
    assert_eq!(client.world().resource::<GrassReplica>().tick, None);
}

/// A client's own trampler and edit change nothing: the map and the mask stay the
/// server's, and each is told of once.
#[test]
fn a_client_sends_and_makes_no_grass_state_of_its_own() {
    let (mut server, mut client) = followed();
    let (warnings, _guard) = Warnings::capture(&mut client);
    client
        .world_mut()
        .spawn((GrassTrampler::default(), Transform::from_xyz(4.0, 0.0, 4.0)));
    let field = field_of(client.world_mut());
    for tick in 41..=60 {
        client.world_mut().write_message(GrassEdit {
            field,
            brush: GrassBrush::Circle {
                center: Vec3::new(4.0, 0.0, 4.0),
                radius: 1.0,
                falloff: 0.0,
            },
            action: EditAction::Clear,
        });
        server_tick(&mut server, tick);
        server.exchange_with_client(&mut client);
        client.update();
        let tick = server
            .world()
            .resource::<bevy_grass_wind::net::GrassNetStats>()
            .tick;
        same(&mut server, &mut client, tick, "the client");
    }
    let said = warnings.logged();
    let trampler = said
        .iter()
        .filter(|w| w.contains("stamps nothing here"))
        .count();
    let edit = said
        .iter()
        .filter(|w| w.contains("are not applied"))
        .count();
    assert_eq!((trampler, edit), (1, 1), "{said:?}");
}
