//! Acro (rate) mode in the deterministic sim: centred sticks hold the rates at zero, a
//! scripted full-stick roll turns the drone once round and leaves it level and flying, the
//! bots fly the track in every mode, and a replay of an acro run with its own rates flies
//! again bit for bit.

use gazerace::airframe::Airframe;
use gazerace::control::{AcroRates, AxisRates, Command, FlightMode, FlightPhase, Sticks};
use gazerace::pilot::{BotParams, PilotKind, PilotRecipe, ReplayPilot};
use gazerace::run::{RunConfig, fly, refly};
use gazerace::sim::{Sim, SimConfig};
use gazerace::track::Track;
use std::path::Path;

/// An empty 200 m arena with one far gate.
fn open_field() -> (Track, Airframe) {
    let a = Airframe::default_iris();
    let text = r#"Track(
        name: "field",
        bounds: (min: (-100.0, -100.0, 0.0), max: (100.0, 100.0, 40.0)),
        start: (position: (0.0, 0.0, 0.0)),
        gates: [(id: "far", center: (90.0, 90.0, 2.0))],
        order: [Forward("far")],
    )"#;
    (
        Track::from_ron_str(text, Path::new("field.ron"), a.span_m()).unwrap(),
        a,
    )
}

fn acro(rates: AcroRates) -> SimConfig {
    SimConfig {
        flight_mode: FlightMode::Acro,
        acro: rates,
        ..SimConfig::default()
    }
}

/// The throttle stick that carries the Iris's weight in acro (thrust is linear in the stick
/// between idle and full).
fn hover_stick(a: &Airframe) -> f32 {
    let idle = gazerace::control::ACRO_IDLE_FRACTION;
    let u = (a.hover_throttle() - idle) / (1.0 - idle);
    2.0 * u - 1.0
}

fn sticks(roll: f32, pitch: f32, yaw: f32, throttle: f32) -> Command {
    Command {
        sticks: Sticks {
            roll,
            pitch,
            yaw,
            throttle,
        },
        ..Command::HOLD
    }
}

/// Arms, takes off automatically and settles: the drone is flying in acro.
fn airborne(sim: &mut Sim) {
    sim.step(&Command::toggle());
    let mut n = 0;
    while sim.phase() != FlightPhase::Flying {
        sim.step(&Command::HOLD);
        n += 1;
        assert!(n < 4000, "no take-off: {:?}", sim.phase());
    }
}

#[test]
fn centred_sticks_hold_the_body_rates_at_zero() {
    let (t, a) = open_field();
    let mut sim = Sim::new(&t, &a, acro(AcroRates::default()));
    airborne(&mut sim);
    // A short roll and pitch input puts the drone into a lean and a rotation…
    let kick = sticks(0.4, -0.3, 0.2, hover_stick(&a));
    for _ in 0..40 {
        sim.step(&kick);
    }
    assert!(
        sim.state().body_rates.length() > 0.5,
        "the kick did not rotate"
    );
    let lean = sim.state().attitude;
    // …and centred sticks stop the rotation within half a second (the P rate loop behind a
    // 30 ms motor lag overshoots once) and keep it stopped: the attitude is held where it is
    // (acro does not level).
    let centre = sticks(0.0, 0.0, 0.0, hover_stick(&a));
    for _ in 0..(0.5 / sim.dt_s()) as usize {
        sim.step(&centre);
    }
    let held = sim.state().attitude;
    for _ in 0..(1.0 / sim.dt_s()) as usize {
        sim.step(&centre);
        assert!(
            sim.state().body_rates.length() < 0.01,
            "rates not held at zero: {:?}",
            sim.state().body_rates
        );
    }
    let drift_deg = held.angle_between(sim.state().attitude).to_degrees();
    assert!(drift_deg < 3.0, "attitude drifted {drift_deg}°");
    assert!(
        lean.angle_between(glam::Quat::IDENTITY).to_degrees() > 3.0,
        "the kick did not lean the drone"
    );
    assert_eq!(sim.phase(), FlightPhase::Flying);
}

#[test]
fn a_scripted_full_stick_roll_turns_once_round_and_leaves_the_drone_level_and_flying() {
    let (t, a) = open_field();
    for air_mode in [true, false] {
        let rates = AcroRates {
            air_mode,
            ..AcroRates::default()
        };
        let mut sim = Sim::new(&t, &a, acro(rates));
        airborne(&mut sim);
        // Climb for room: full throttle for 1.5 s, then hover for a moment.
        for _ in 0..(1.5 / sim.dt_s()) as usize {
            sim.step(&sticks(0.0, 0.0, 0.0, 1.0));
        }
        for _ in 0..(0.5 / sim.dt_s()) as usize {
            sim.step(&sticks(0.0, 0.0, 0.0, hover_stick(&a)));
        }
        let z0 = sim.state().position.z;
        // Full right roll until the integrated roll angle reaches one turn less the angle
        // the rate loop needs to stop, then centred sticks. Throttle: a quarter above hover
        // (the roll spends half the turn with little lift).
        let mut rolled = 0.0f32;
        let stop_margin = 670f32.to_radians() * 0.04; // the rate loop's time constant
        let mut steps = 0;
        while rolled < std::f32::consts::TAU - stop_margin {
            sim.step(&sticks(1.0, 0.0, 0.0, 0.25));
            rolled += sim.state().body_rates.x * sim.dt_s();
            steps += 1;
            assert!(steps < 2000, "the roll never came round ({rolled} rad)");
        }
        let roll_s = steps as f32 * sim.dt_s();
        // Betaflight's default max rate is 670 deg/s: one turn in about 0.54 s, plus the
        // rate loop's ramp.
        assert!((0.5..0.8).contains(&roll_s), "one roll took {roll_s} s");
        for _ in 0..(0.3 / sim.dt_s()) as usize {
            sim.step(&sticks(0.0, 0.0, 0.0, hover_stick(&a)));
        }
        let tilt_deg = sim.state().tilt().to_degrees();
        assert!(
            tilt_deg < 12.0,
            "air mode {air_mode}: {tilt_deg}° off level"
        );
        // Still flying, and it hovers on: nothing touched, height kept within a few metres.
        for _ in 0..(1.0 / sim.dt_s()) as usize {
            let out = sim.step(&sticks(0.0, 0.0, 0.0, hover_stick(&a)));
            assert!(out.crash.is_none() && out.collision.is_none(), "{out:?}");
        }
        assert_eq!(sim.phase(), FlightPhase::Flying);
        let dz = sim.state().position.z - z0;
        assert!(dz.abs() < 4.0, "air mode {air_mode}: height changed {dz} m");
        assert!(sim.state().height_m > 1.0);
    }
}

#[test]
fn zero_throttle_without_air_mode_idles_and_with_it_keeps_control() {
    // At zero throttle with full roll: air mode raises the motors to give the roll; without it
    // the motors on the low side stay at idle and only the high side pushes, so the roll
    // builds up more slowly (Betaflight's mixer without air mode at low throttle).
    let (t, a) = open_field();
    let mut rate_after = Vec::new();
    for air_mode in [true, false] {
        let mut sim = Sim::new(
            &t,
            &a,
            acro(AcroRates {
                air_mode,
                ..AcroRates::default()
            }),
        );
        airborne(&mut sim);
        for _ in 0..(2.0 / sim.dt_s()) as usize {
            sim.step(&sticks(0.0, 0.0, 0.0, 1.0));
        }
        for _ in 0..(0.1 / sim.dt_s()) as usize {
            sim.step(&sticks(1.0, 0.0, 0.0, -1.0));
        }
        rate_after.push(sim.state().body_rates.x.to_degrees());
    }
    assert!(
        rate_after[0] > 1.3 * rate_after[1],
        "air mode {} deg/s vs without {} deg/s",
        rate_after[0],
        rate_after[1]
    );
}

#[test]
fn the_bots_fly_the_track_in_every_mode_and_acro_replays_bit_for_bit() {
    let a = Airframe::default_iris();
    let t = Track::load(Path::new("tracks/gazerace.ron"), a.span_m()).unwrap();
    let rates = AcroRates {
        roll: AxisRates {
            center_dps: 100.0,
            max_dps: 800.0,
            expo: 0.3,
        },
        ..AcroRates::default()
    };
    for mode in [
        FlightMode::PositionHold,
        FlightMode::Angle,
        FlightMode::Acro,
    ] {
        for kind in [PilotKind::StickBot, PilotKind::GazeBot] {
            let recipe = PilotRecipe::new(&kind, &BotParams::default()).unwrap();
            let cfg = RunConfig {
                sim: SimConfig {
                    flight_mode: mode,
                    acro: rates,
                    seed: 3,
                    ..SimConfig::default()
                },
                stuck_after_s: Some(60.0),
                ..RunConfig::default()
            };
            let mut pilot = recipe.build(&t, &a, 3, &cfg.sim);
            let out = fly(&t, &a, pilot.as_mut(), cfg);
            assert!(
                out.all_laps_completed(1),
                "{kind} in {}: {:?} {:?}",
                mode.name(),
                out.end,
                out.laps
            );
            if mode == FlightMode::Acro {
                // The replay carries the rates; flying it again gives the same trajectory.
                let replay = out.replay.as_ref().expect("a replay");
                assert_eq!(replay.acro, rates);
                let text = serde_json::to_string(replay).unwrap();
                let back: gazerace::race::Replay = serde_json::from_str(&text).unwrap();
                assert_eq!(refly(&t, &a, &back).trajectory_hash, out.trajectory_hash);
                let mut r = ReplayPilot::new(&back);
                let again = fly(&t, &a, &mut r, RunConfig::of_replay(&back));
                assert_eq!(again.trajectory_hash, out.trajectory_hash);
            } else {
                // Other modes' replay files are as they were.
                let replay = out.replay.as_ref().expect("a replay");
                assert!(replay.acro.is_default());
                assert!(!serde_json::to_string(replay).unwrap().contains("acro"));
            }
        }
    }
}
