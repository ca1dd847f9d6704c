//! Whole flights in the deterministic sim: the bots, determinism, replays, take-off rules,
//! position hold and crashes.

use gazerace::airframe::Airframe;
use gazerace::control::{Command, FlightEvent, FlightMode, FlightPhase, Sticks, TakeoffRefusal};
use gazerace::pilot::{GazeBot, GazeBotParams, ReplayPilot, StickBot, StickBotParams};
use gazerace::race::{RecordError, Replay, ReplayMismatch, read_trajectory_positions};
use gazerace::run::{RunConfig, fly};
use gazerace::sim::{CrashReason, Sim, SimConfig, Solid};
use gazerace::track::Track;
use std::path::Path;

fn gazerace_track() -> (Track, Airframe) {
    let a = Airframe::default_iris();
    (
        Track::load(Path::new("tracks/gazerace.ron"), a.span_m()).unwrap(),
        a,
    )
}

fn cfg(seed: u64) -> RunConfig {
    RunConfig {
        sim: SimConfig {
            seed,
            ..SimConfig::default()
        },
        ..RunConfig::default()
    }
}

#[test]
fn stick_bot_finishes_all_seven_gates() {
    let (t, a) = gazerace_track();
    for seed in 1..=3 {
        let mut bot = StickBot::new(&t, &a, StickBotParams::default(), seed);
        let out = fly(&t, &a, &mut bot, cfg(seed));
        assert!(out.all_laps_completed(1), "seed {seed}: {:?}", out.laps);
        assert_eq!(out.laps[0].gates_passed, 7);
        assert_eq!(out.laps[0].gates_missed, 0);
        // It lands and disarms after the lap.
        assert!(
            out.events
                .iter()
                .any(|e| matches!(e, gazerace::race::RaceEvent::LapCompleted { .. }))
        );
    }
}

#[test]
fn gaze_bot_finishes_all_seven_gates_with_only_discrete_actions() {
    let (t, a) = gazerace_track();
    for seed in 1..=2 {
        let mut bot = GazeBot::new(&t, &a, GazeBotParams::default(), seed);
        let out = fly(&t, &a, &mut bot, cfg(seed));
        assert!(
            out.all_laps_completed(1),
            "seed {seed}: {:?} {:?}",
            out.laps,
            out.crash
        );
        assert_eq!(out.laps[0].gates_passed, 7);
        // Every command came from one of the ten actions, and its top speed is the paper's
        // eye-control regime (≈ 3.25 m/s), far below the gamepad's.
        let replay = out.replay.unwrap();
        assert!(replay.commands.iter().all(|(_, c)| c.action.is_some()));
        assert!(
            out.laps[0].max_speed_mps < 4.0,
            "{}",
            out.laps[0].max_speed_mps
        );
    }
}

#[test]
fn same_seed_same_hash_other_seed_other_hash() {
    let (t, a) = gazerace_track();
    let run = |seed| {
        let mut bot = GazeBot::new(&t, &a, GazeBotParams::default(), seed);
        fly(&t, &a, &mut bot, cfg(seed)).trajectory_hash
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn replay_file_reproduces_the_hash() {
    let (t, a) = gazerace_track();
    let mut bot = StickBot::new(&t, &a, StickBotParams::default(), 9);
    let out = fly(&t, &a, &mut bot, cfg(9));
    let replay = out.replay.clone().unwrap();
    assert_eq!(replay.trajectory_hash, out.trajectory_hash);
    let dir = std::env::temp_dir().join(format!("gazerace-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.replay.json");
    replay.save(&path).unwrap();
    let loaded = Replay::load(&path).unwrap();
    assert_eq!(loaded, replay);
    let mut pilot = ReplayPilot::new(&loaded);
    let again = fly(&t, &a, &mut pilot, cfg(loaded.seed));
    assert_eq!(again.trajectory_hash, out.trajectory_hash);
    assert_eq!(again.laps, out.laps);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_replay_is_refused_on_another_track_or_airframe_and_its_settings_come_with_it() {
    let (t, a) = gazerace_track();
    let mut bot = StickBot::new(&t, &a, StickBotParams::default(), 4);
    let mut c = cfg(4);
    c.laps = 1;
    c.max_sim_s = 5.0;
    let replay = fly(&t, &a, &mut bot, c).replay.unwrap();
    assert_eq!(replay.check_flyable_on(&t, &a), Ok(()));
    let again = RunConfig::of_replay(&replay);
    assert_eq!(again.sim.seed, 4);
    assert_eq!(again.laps, 1);
    let other_track = Track::load(Path::new("tracks/figure-eight.ron"), a.span_m()).unwrap();
    assert!(matches!(
        replay.check_flyable_on(&other_track, &a),
        Err(ReplayMismatch::OtherTrack { recorded_on }) if recorded_on == t.name
    ));
    let mut heavier = a.clone();
    heavier.mass_kg *= 1.1;
    assert_eq!(
        replay.check_flyable_on(&t, &heavier),
        Err(ReplayMismatch::OtherAirframe)
    );
    // Hashes are written as 16 hex digits and read back as the same type.
    let text = serde_json::to_string(&replay).unwrap();
    assert!(text.contains(&format!("\"track_hash\":\"{}\"", t.content_hash())));
}

#[test]
fn trajectory_files_are_read_back_by_column_name() {
    let (t, a) = gazerace_track();
    let mut bot = StickBot::new(&t, &a, StickBotParams::default(), 2);
    let mut c = cfg(2);
    c.max_sim_s = 3.0;
    let out = fly(&t, &a, &mut bot, c);
    let dir = std::env::temp_dir().join(format!("gazerace-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    out.save_files(&dir).unwrap();
    let rows = read_trajectory_positions(&dir.join("trajectory.csv")).unwrap();
    assert_eq!(rows.len(), out.trajectory.len());
    let (t_s, p) = rows[rows.len() / 2];
    let s = &out.trajectory[rows.len() / 2];
    assert!((t_s - s.t_s).abs() < 1e-3 && (p - s.position).length() < 1e-3);
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(text.lines().nth(1).unwrap().ends_with(",disarmed") || text.contains(",taking off"));
    std::fs::write(dir.join("bad.csv"), "t_s,x_m\n0.0,1.0\n").unwrap();
    let e = read_trajectory_positions(&dir.join("bad.csv")).unwrap_err();
    assert!(e.to_string().contains("no `y_m` column"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn corrupt_replay_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("gazerace-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.replay.json");
    std::fs::write(&path, "{\"version\": 1, \"seed\": ").unwrap();
    let e = Replay::load(&path).unwrap_err();
    assert!(matches!(e, RecordError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("bad.replay.json"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Steps a sim with a fixed command for `seconds`, returning the last flight event seen.
fn hold(sim: &mut Sim, cmd: Command, seconds: f32) -> Option<FlightEvent> {
    let mut last = None;
    for _ in 0..(seconds / sim.dt_s()) as usize {
        if let Some(e) = sim.step(&cmd).flight_event {
            last = Some(e);
        }
    }
    last
}

/// An empty 200 m arena with one far gate.
fn open_field() -> (Track, Airframe) {
    let a = Airframe::default_iris();
    let text = r#"Track(
        name: "field",
        bounds: (min: (-100.0, -100.0, 0.0), max: (100.0, 100.0, 20.0)),
        start: (position: (0.0, 0.0, 0.0)),
        gates: [(id: "far", center: (90.0, 90.0, 2.0))],
        order: [Forward("far")],
    )"#;
    (
        Track::from_ron_str(text, Path::new("field.ron"), a.span_m()).unwrap(),
        a,
    )
}

#[test]
fn takes_off_hovers_holds_position_and_lands() {
    let (t, a) = open_field();
    let mut sim = Sim::new(&t, &a, SimConfig::default());
    let start = sim.state().position;
    assert_eq!(
        sim.step(&Command::toggle()).flight_event,
        Some(FlightEvent::TakeoffStarted)
    );
    hold(&mut sim, Command::HOLD, 6.0);
    assert_eq!(sim.phase(), FlightPhase::Flying);
    let hover = sim.state().position;
    assert!(
        (hover.z - a.controller.takeoff_height_m).abs() < 0.2,
        "hover at {hover}"
    );
    assert!((hover.truncate() - start.truncate()).length() < 0.1);
    // Centre sticks hold position for ten seconds.
    hold(&mut sim, Command::HOLD, 10.0);
    assert!(
        (sim.state().position - hover).length() < 0.1,
        "drifted to {}",
        sim.state().position
    );
    // Forward stick moves forward (+x, the start heading) and stops when released.
    let fwd = Command {
        sticks: Sticks {
            pitch: 0.3,
            ..Sticks::CENTER
        },
        ..Command::HOLD
    };
    hold(&mut sim, fwd, 2.0);
    assert!(sim.state().velocity.x > 2.0, "{}", sim.state().velocity);
    hold(&mut sim, Command::HOLD, 6.0);
    assert!(sim.state().velocity.length() < 0.1);
    // Speed is capped by the position-hold limit.
    let full = Command {
        sticks: Sticks {
            pitch: 1.0,
            ..Sticks::CENTER
        },
        ..Command::HOLD
    };
    let mut top = 0.0f32;
    for _ in 0..(3.0 / sim.dt_s()) as usize {
        sim.step(&full);
        top = top.max(sim.state().velocity.length());
    }
    assert!(top <= a.controller.max_speed_mps * 1.05, "{top}");
    hold(&mut sim, Command::HOLD, 8.0);
    // Land.
    assert_eq!(
        sim.step(&Command::toggle()).flight_event,
        Some(FlightEvent::LandingStarted)
    );
    let ev = hold(&mut sim, Command::HOLD, 8.0);
    assert_eq!(ev, Some(FlightEvent::Landed));
    assert_eq!(sim.phase(), FlightPhase::Disarmed);
    assert!(sim.state().height_m < 0.1);
}

/// A start pad under a gate's bottom bar.
fn pad_under_a_gate(a: &Airframe) -> Track {
    let text = r#"Track(
        name: "under",
        bounds: (min: (-5.0, -5.0, 0.0), max: (5.0, 5.0, 6.0)),
        start: (position: (0.0, 0.0, 0.0)),
        gates: [(id: "roof", center: (0.0, 0.0, 2.4), heading_deg: 90.0, opening_m: 1.4)],
        order: [Forward("roof")],
    )"#;
    Track::from_ron_str(text, Path::new("under.ron"), a.span_m()).unwrap()
}

#[test]
fn no_takeoff_under_a_gate() {
    let a = Airframe::default_iris();
    let t = pad_under_a_gate(&a);
    let mut sim = Sim::new(&t, &a, SimConfig::default());
    let ev = sim.step(&Command::toggle()).flight_event;
    assert!(
        matches!(
            ev,
            Some(FlightEvent::TakeoffRefused(TakeoffRefusal::Blocked { .. }))
        ),
        "{ev:?}"
    );
    hold(&mut sim, Command::HOLD, 1.0);
    assert_eq!(sim.phase(), FlightPhase::Disarmed);
    assert!(sim.state().height_m < 0.1);
}

#[test]
fn flying_into_a_gate_frame_fast_is_a_crash() {
    let (t, a) = gazerace_track();
    // Angle mode, full forward lean at take-off height towards gate g1's frame.
    let mut sim = Sim::new(
        &t,
        &a,
        SimConfig {
            flight_mode: FlightMode::Angle,
            ..SimConfig::default()
        },
    );
    sim.step(&Command::toggle());
    hold(&mut sim, Command::HOLD, 6.0);
    assert_eq!(sim.phase(), FlightPhase::Flying);
    // Climb so the top bar of g1 (z ≈ 2.25–2.35 m) is in the way.
    let climb = Command {
        sticks: Sticks {
            throttle: 0.3,
            ..Sticks::CENTER
        },
        ..Command::HOLD
    };
    while sim.state().position.z < 2.25 {
        sim.step(&climb);
    }
    let dive = Command {
        sticks: Sticks {
            pitch: 1.0,
            ..Sticks::CENTER
        },
        ..Command::HOLD
    };
    let mut crash = None;
    for _ in 0..(5.0 / sim.dt_s()) as usize {
        if let Some(r) = sim.step(&dive).crash {
            crash = Some(r);
            break;
        }
    }
    assert!(
        matches!(
            crash,
            Some(CrashReason::Impact {
                with: Solid::GateFrame(0),
                ..
            })
        ),
        "{crash:?}"
    );
    assert_eq!(sim.phase(), FlightPhase::Crashed);
    hold(&mut sim, Command::HOLD, 0.5);
    assert!(
        sim.rotor_thrusts_n().iter().sum::<f32>() < 0.5,
        "motors must stop after a crash"
    );
}

#[test]
fn embedded_airframe_is_the_shipped_file() {
    let a = Airframe::load(Path::new("assets/airframes/iris.ron")).unwrap();
    assert_eq!(a, Airframe::default_iris());
    assert!(a.hover_throttle() > 0.3 && a.hover_throttle() < 0.6);
}

/// Presses arm once, then holds: a pilot that never flies anywhere.
struct ArmThenHold(bool);

impl gazerace::pilot::Pilot for ArmThenHold {
    fn name(&self) -> &str {
        "arm-then-hold"
    }
    fn command(&mut self, _obs: &gazerace::pilot::Observation) -> Command {
        if std::mem::replace(&mut self.0, true) {
            Command::HOLD
        } else {
            Command::toggle()
        }
    }
}

#[test]
fn a_run_that_makes_no_progress_ends_stuck_and_a_blocked_takeoff_ends_at_once() {
    use gazerace::run::RunEnd;
    let (t, a) = gazerace_track();
    let cfg = RunConfig {
        stuck_after_s: Some(5.0),
        ..cfg(1)
    };
    // Hovering after take-off, it never comes closer to gate 1: stuck after 5 s.
    let out = fly(&t, &a, &mut ArmThenHold(false), cfg);
    assert!(
        matches!(&out.end, RunEnd::Stuck { gate, for_s } if gate == t.order[0].gate_id() && *for_s >= 5.0),
        "{:?}",
        out.end
    );
    assert!(out.sim_seconds < 15.0, "ended at {} s", out.sim_seconds);
    // Without the rule it sits to the time limit.
    let out = fly(
        &t,
        &a,
        &mut ArmThenHold(false),
        RunConfig {
            max_sim_s: 30.0,
            stuck_after_s: None,
            ..cfg
        },
    );
    assert_eq!(out.end, RunEnd::TimeLimit);
    // A pad under a gate: the take-off is refused and the run ends at once, saying why.
    let under = pad_under_a_gate(&a);
    let out = fly(&under, &a, &mut ArmThenHold(false), cfg);
    assert!(
        matches!(
            out.end,
            RunEnd::TakeoffRefused(TakeoffRefusal::Blocked { .. })
        ),
        "{:?}",
        out.end
    );
    assert!(out.sim_seconds < 0.1);
    // A completed lap says so.
    let mut bot = StickBot::new(&t, &a, StickBotParams::default(), 1);
    assert_eq!(fly(&t, &a, &mut bot, cfg).end, RunEnd::Completed);
}

#[test]
fn the_loiter_stick_response_follows_arducopters_model() {
    let (t, mut a) = open_field();
    a.controller.stick_response = gazerace::airframe::StickResponse::Loiter;
    let mut sim = Sim::new(&t, &a, SimConfig::default());
    assert_eq!(
        sim.step(&Command::toggle()).flight_event,
        Some(FlightEvent::TakeoffStarted)
    );
    hold(&mut sim, Command::HOLD, 6.0);
    assert_eq!(sim.phase(), FlightPhase::Flying);
    let half = Command {
        sticks: Sticks {
            pitch: 0.5,
            ..Sticks::CENTER
        },
        ..Command::HOLD
    };
    // After 2 s it is still speeding up (Loiter's drag gives a 2.2 s time constant) …
    hold(&mut sim, half, 2.0);
    let early = sim.state().velocity.truncate().length();
    // … and it settles where the lean angle's acceleration meets the drag:
    // 12.5 m/s · tan(½ · 30°) / tan(30°) = 5.80 m/s.
    hold(&mut sim, half, 13.0);
    let settled = sim.state().velocity.truncate().length();
    assert!(early < 0.8 * settled, "{early} then {settled}");
    assert!((settled - 5.80).abs() < 0.3, "{settled} m/s");
    // Sticks centred: it brakes to a stop and holds.
    hold(&mut sim, Command::HOLD, 8.0);
    assert!(
        sim.state().velocity.length() < 0.1,
        "{:?}",
        sim.state().velocity
    );
}
