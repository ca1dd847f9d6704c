//! Gate passage edge cases and lap metrics against hand-computed trajectories.

use gazerace::airframe::Airframe;
use gazerace::race::{Race, RaceEvent};
use gazerace::sim::{CrashReason, Solid, StepOutcome};
use gazerace::track::Track;
use glam::Vec3;
use std::path::Path;

/// Three gates on the x axis at x = 5, 10, 15 (1.4 m openings at z = 2), flown forward.
fn line_track() -> Track {
    let text = r#"Track(
        name: "line",
        bounds: (min: (-5.0, -5.0, 0.0), max: (25.0, 5.0, 6.0)),
        start: (position: (0.0, 0.0, 0.0)),
        gates: [
            (id: "a", center: (5.0, 0.0, 2.0)),
            (id: "b", center: (10.0, 0.0, 2.0)),
            (id: "c", center: (15.0, 0.0, 2.0)),
        ],
        order: [Forward("a"), Forward("b"), Forward("c")],
    )"#;
    Track::from_ron_str(
        text,
        Path::new("line.ron"),
        Airframe::default_iris().span_m(),
    )
    .unwrap()
}

/// Feeds a polyline to the race, `dt` seconds per segment, starting the timer at t = 0.
fn fly(race: &mut Race, points: &[Vec3], dt: f64) {
    race.start(0.0);
    for (i, w) in points.windows(2).enumerate() {
        let speed = (w[1] - w[0]).length() / dt as f32;
        race.update(
            (i + 1) as f64 * dt,
            w[0],
            w[1],
            speed,
            &StepOutcome::default(),
        );
    }
}

fn p(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

#[test]
fn straight_lap_metrics_match_hand_computation() {
    let mut race = Race::new(&line_track(), 1);
    // Along x at 2 m height in 0.5 m segments of 0.25 s: 2 m/s.
    let pts: Vec<Vec3> = (0..=31).map(|i| p(i as f32 * 0.5, 0.0, 2.0)).collect();
    fly(&mut race, &pts, 0.25);
    let lap = &race.laps()[0];
    assert!(lap.completed && !lap.crashed);
    assert_eq!((lap.gates_passed, lap.gates_missed), (3, 0));
    // Gate c (x = 15) is reached on the segment 14.5 → 15.0 (ending on the plane counts),
    // the 30th segment: t = 7.5 s, path 15 m.
    assert!((lap.time_s - 7.5).abs() < 1e-9, "{}", lap.time_s);
    assert!(
        (lap.path_length_m - 15.0).abs() < 1e-4,
        "{}",
        lap.path_length_m
    );
    assert!((lap.avg_speed_mps - 2.0).abs() < 1e-4);
    assert!((lap.max_speed_mps - 2.0).abs() < 1e-4);
    assert!(race.finished());
}

#[test]
fn max_speed_and_path_on_an_uneven_trajectory() {
    let mut race = Race::new(&line_track(), 1);
    // Segments: 3-4-5 triangle leg (5 m in 1 s: 5 m/s), then straight along x.
    let pts = [
        p(0.0, 0.0, 2.0),
        p(3.0, 0.0, 6.0 - 2.0),
        p(4.0, 0.0, 2.0),
        p(16.0, 0.0, 2.0),
    ];
    // (0,0,2)→(3,0,4): √13; (3,0,4)→(4,0,2): √5; then 12 m.
    fly(&mut race, &pts, 1.0);
    let lap = &race.laps()[0];
    let expected = 13f64.sqrt() + 5f64.sqrt() + 12.0;
    assert!((lap.path_length_m - expected).abs() < 1e-4);
    assert!((lap.max_speed_mps - 12.0).abs() < 1e-4);
    assert!((lap.time_s - 3.0).abs() < 1e-9);
}

#[test]
fn crossing_outside_the_opening_does_not_count() {
    let mut race = Race::new(&line_track(), 1);
    // Pass gate a 0.8 m to the side (opening half-width 0.7 m): not passed.
    fly(&mut race, &[p(0.0, 0.8, 2.0), p(6.0, 0.8, 2.0)], 1.0);
    assert_eq!(race.lap_in_progress().gates_passed, 0);
    assert_eq!(race.next_order_index(), 0);
    // Above the top bar.
    fly(
        &mut race,
        &[p(6.0, 0.0, 2.8), p(4.0, 0.0, 2.8), p(6.0, 0.0, 2.8)],
        1.0,
    );
    assert_eq!(race.lap_in_progress().gates_passed, 0);
}

#[test]
fn grazing_inside_the_frame_counts() {
    let mut race = Race::new(&line_track(), 1);
    // 0.69 m off centre: inside the 0.7 m half opening, right against the frame.
    fly(&mut race, &[p(0.0, 0.69, 2.69), p(6.0, 0.69, 2.69)], 1.0);
    assert_eq!(race.lap_in_progress().gates_passed, 1);
}

#[test]
fn reverse_pass_is_reported_not_counted() {
    let mut race = Race::new(&line_track(), 1);
    fly(&mut race, &[p(6.0, 0.0, 2.0), p(4.0, 0.0, 2.0)], 1.0);
    assert_eq!(race.lap_in_progress().gates_passed, 0);
    assert_eq!(race.lap_in_progress().reverse_passes, 1);
    assert!(
        race.events()
            .iter()
            .any(|e| matches!(e, RaceEvent::ReversePass { gate, .. } if gate == "a"))
    );
}

#[test]
fn skipped_gate_is_missed_and_reported() {
    let mut race = Race::new(&line_track(), 1);
    // Pass a, fly round b (off to the side), pass c.
    fly(
        &mut race,
        &[
            p(0.0, 0.0, 2.0),
            p(7.0, 0.0, 2.0),
            p(7.0, 2.0, 2.0),
            p(12.0, 2.0, 2.0),
            p(12.0, 0.0, 2.0),
            p(16.0, 0.0, 2.0),
        ],
        1.0,
    );
    let lap = &race.laps()[0];
    assert_eq!((lap.gates_passed, lap.gates_missed), (2, 1));
    assert!(
        race.events().iter().any(
            |e| matches!(e, RaceEvent::GateMissed { gate, order_index: 1, .. } if gate == "b")
        )
    );
}

#[test]
fn wrong_order_recrossing_is_reported() {
    let mut race = Race::new(&line_track(), 1);
    // Pass a, go back round it, pass a again forward: a is no longer ahead.
    fly(
        &mut race,
        &[
            p(0.0, 0.0, 2.0),
            p(6.0, 0.0, 2.0),
            p(6.0, 2.0, 2.0),
            p(4.0, 2.0, 2.0),
            p(4.0, 0.0, 2.0),
            p(6.0, 0.0, 2.0),
        ],
        1.0,
    );
    let lap = race.lap_in_progress();
    assert_eq!((lap.gates_passed, lap.wrong_order), (1, 1));
}

#[test]
fn laps_repeat_and_collisions_and_crash_are_counted() {
    let track = line_track();
    let mut race = Race::new(&track, 2);
    race.start(0.0);
    let out_col = StepOutcome {
        collision: Some(Solid::GateFrame(1)),
        ..Default::default()
    };
    race.update(1.0, p(0.0, 0.0, 2.0), p(16.0, 0.0, 2.0), 16.0, &out_col);
    // The straight segment passed all three gates in one step: lap 1 is complete.
    assert_eq!(race.laps().len(), 1);
    assert_eq!(race.laps()[0].collisions, 1);
    assert_eq!(race.current_lap(), 2);
    // Lap 2: fly back round and crash.
    let crash = StepOutcome {
        crash: Some(CrashReason::OutOfBounds),
        ..Default::default()
    };
    race.update(2.0, p(16.0, 0.0, 2.0), p(16.0, 3.0, 2.0), 3.0, &crash);
    assert!(race.finished());
    let lap2 = &race.laps()[1];
    assert!(lap2.crashed && !lap2.completed);
    assert_eq!(lap2.time_s, 1.0);
}

#[test]
fn repeated_contacts_with_one_frame_count_once() {
    let mut race = Race::new(&line_track(), 1);
    race.start(0.0);
    let col = StepOutcome {
        collision: Some(Solid::GateFrame(0)),
        ..Default::default()
    };
    for i in 0..5 {
        race.update(
            0.1 * i as f64,
            p(0.0, 0.0, 2.0),
            p(0.0, 0.0, 2.0),
            0.0,
            &col,
        );
    }
    assert_eq!(race.lap_in_progress().collisions, 1);
}
