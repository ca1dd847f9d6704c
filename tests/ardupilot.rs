//! ArduPilot SITL in the loop: the real autopilot flies the simulated drone.
//!
//! These tests need the `arducopter` SITL binary (`$ARDUPILOT_SITL`, `arducopter` on PATH, or
//! the workplace's `../shared/tools/ardupilot-sitl/arducopter`). With `CI` set a missing binary
//! fails them; elsewhere they skip with a message.

use gazerace::airframe::Airframe;
use gazerace::autopilot::AutopilotError;
use gazerace::autopilot::compare::{StepSpec, StepsPilot};
use gazerace::autopilot::{self, ArduPilotOptions, SITL_PHYSICS_RATE_HZ};
use gazerace::control::{Command, FlightPhase, Sticks};
use gazerace::pilot::{Observation, Pilot, StickBot, StickBotParams};
use gazerace::run::{RunConfig, RunEnd};
use gazerace::sim::SimConfig;
use gazerace::track::Track;
use std::path::{Path, PathBuf};

/// One SITL at a time: runs through ArduPilot are not bit-reproducible, and seven processes
/// at once on a 2-core machine shift its timing far from a user's single run.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn binary() -> Option<PathBuf> {
    match autopilot::sitl::find_binary(None) {
        Ok(b) => Some(b),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI needs ArduPilot SITL: {e}"),
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

fn options(name: &str) -> ArduPilotOptions {
    let dir = std::env::temp_dir().join(format!(
        "gazerace-test-ardupilot-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    ArduPilotOptions::in_dir(dir)
}

fn cfg(max_sim_s: f64) -> RunConfig {
    RunConfig {
        sim: SimConfig {
            physics_rate_hz: SITL_PHYSICS_RATE_HZ,
            ..SimConfig::default()
        },
        max_sim_s,
        stuck_after_s: Some(30.0),
        ..RunConfig::default()
    }
}

fn track() -> (Track, Airframe) {
    let airframe = Airframe::default_iris();
    let track = Track::load(Path::new("tracks/gazerace.ron"), airframe.span_m()).unwrap();
    (track, airframe)
}

/// A wide empty field with one gate far off, for stick steps that must not hit anything.
fn field() -> (Track, Airframe) {
    let airframe = Airframe::default_iris();
    let track = Track::from_ron_str(
        r#"Track(
            name: "field",
            bounds: (min: (-100.0, -100.0, 0.0), max: (100.0, 100.0, 30.0)),
            start: (position: (0.0, 0.0, 0.0)),
            gates: [(id: "far", center: (0.0, 80.0, 1.8))],
            order: [Forward("far")],
        )"#,
        Path::new("field.ron"),
        airframe.span_m(),
    )
    .unwrap();
    (track, airframe)
}

/// A pilot that arms, plays (seconds, sticks) once airborne, then lands.
fn script(steps: &[(f64, Sticks)]) -> StepsPilot {
    let steps: Vec<StepSpec> = steps
        .iter()
        .map(|&(seconds, sticks)| StepSpec {
            name: "scripted",
            seconds,
            sticks,
        })
        .collect();
    StepsPilot::new(&steps)
}

#[test]
fn ardupilot_arms_on_raise_yaws_flies_forward_and_lands_clean() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(_) = binary() else { return };
    let (track, airframe) = field();
    let yaw_left = Sticks {
        yaw: -1.0,
        ..Sticks::CENTER
    };
    let forward = Sticks {
        pitch: 0.5,
        ..Sticks::CENTER
    };
    let steps = vec![
        (2.0, Sticks::CENTER),
        (4.0, yaw_left),
        (2.0, Sticks::CENTER),
        (4.0, forward),
        (3.0, Sticks::CENTER),
    ];
    let mut pilot = script(&steps);
    let (outcome, report) =
        autopilot::fly(&track, &airframe, &mut pilot, cfg(60.0), &options("script")).unwrap();
    let mut ours = script(&steps);
    gazerace::run::fly(&track, &airframe, &mut ours, cfg(60.0));
    let mut loiter_airframe = airframe.clone();
    loiter_airframe.controller.stick_response = gazerace::airframe::StickResponse::Loiter;
    let mut ours_loiter = script(&steps);
    gazerace::run::fly(&track, &loiter_airframe, &mut ours_loiter, cfg(60.0));
    for seg in 0..5 {
        eprintln!(
            "segment {seg}: yaw rate {:.1} / {:.1} / {:.1} deg/s, speed {:.2} / {:.2} / {:.2} m/s, height {:.2} / {:.2} / {:.2} m (ArduPilot / built-in Loiter / built-in velocity)",
            pilot.settled_mean(seg, |s| s.yaw_dps),
            ours_loiter.settled_mean(seg, |s| s.yaw_dps),
            ours.settled_mean(seg, |s| s.yaw_dps),
            pilot.settled_mean(seg, |s| s.speed_mps),
            ours_loiter.settled_mean(seg, |s| s.speed_mps),
            ours.settled_mean(seg, |s| s.speed_mps),
            pilot.settled_mean(seg, |s| s.position.z),
            ours_loiter.settled_mean(seg, |s| s.position.z),
            ours.settled_mean(seg, |s| s.position.z),
        );
    }
    // Our Loiter model answers a half stick as ArduPilot does (within 20 %).
    let (ap, model) = (
        pilot.settled_mean(3, |s| s.speed_mps),
        ours_loiter.settled_mean(3, |s| s.speed_mps),
    );
    assert!(
        (model - ap).abs() < 0.2 * ap,
        "ArduPilot {ap} m/s, our Loiter model {model} m/s"
    );
    // Full left yaw stick turns left at about the airframe's rate; the take-off height holds.
    let yaw_dps = pilot.settled_mean(1, |s| s.yaw_dps);
    let want = airframe.controller.max_yaw_rate_dps;
    assert!((yaw_dps - want).abs() < 0.2 * want, "yaw {yaw_dps} deg/s");
    let h = pilot.settled_mean(0, |s| s.position.z);
    assert!(
        (h - airframe.controller.takeoff_height_m).abs() < 0.6,
        "height {h} m"
    );
    assert!(
        pilot.settled_mean(3, |s| s.speed_mps) > 2.0,
        "half forward stick moves it"
    );
    eprintln!("modes {:?}", report.modes);
    assert!(
        report
            .modes
            .iter()
            .any(|m| m.1 == autopilot::sitl::modes::LOITER && m.2)
    );
    assert!(
        report
            .modes
            .iter()
            .any(|m| m.1 == autopilot::sitl::modes::LAND)
    );
    let land = report
        .modes
        .iter()
        .position(|m| m.1 == autopilot::sitl::modes::LAND)
        .unwrap();
    assert!(
        report.modes[land..].iter().any(|m| !m.2),
        "disarmed after landing"
    );
    assert!(outcome.crash.is_none());
    // The script hovers after its last segment: the run ends stuck or at its limit.
    assert!(
        matches!(
            outcome.end,
            RunEnd::Unfinished | RunEnd::TimeLimit | RunEnd::Stuck { .. }
        ),
        "{:?}",
        outcome.end
    );
}

#[test]
fn the_stick_bot_flies_a_lap_of_gazerace_through_ardupilot_and_lands() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(_) = binary() else { return };
    let (track, airframe) = track();
    let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 1);
    let t0 = std::time::Instant::now();
    let (outcome, report) =
        autopilot::fly(&track, &airframe, &mut bot, cfg(200.0), &options("lap")).unwrap();
    let lap = outcome.laps.first().expect("a lap");
    eprintln!(
        "lap {:.1} s, {:.1} m, {} collisions, end {:?}; {} frames, ready after {:.1} s, {:.1} s wall",
        lap.time_s,
        lap.path_length_m,
        lap.collisions,
        outcome.end,
        report.frames,
        report.ready_after_s,
        t0.elapsed().as_secs_f64()
    );
    assert!(lap.completed && !lap.crashed, "{lap:?}");
    assert_eq!((lap.gates_passed, lap.gates_missed), (7, 0), "{lap:?}");
    assert_eq!(outcome.end, RunEnd::Completed);
    assert!(outcome.crash.is_none());
    // A clean landing: Land mode after the lap, no crash, and the drone coming to rest. Most
    // runs disarm within the run's 15 s after the finish; now and then ArduPilot's land
    // detector takes longer and the run ends first, still in Land (runs through ArduPilot
    // are not bit-reproducible), so the disarm is reported, not required.
    let land = report
        .modes
        .iter()
        .position(|m| m.1 == autopilot::sitl::modes::LAND)
        .expect("Land after the lap");
    let disarmed = report.modes[land..].iter().any(|m| !m.2);
    let last = outcome.trajectory.last().expect("a trajectory");
    eprintln!(
        "landing: disarmed {disarmed}; last sample {:?} at {:.2} m/s, phase {:?}",
        last.position,
        last.velocity.length(),
        last.phase
    );
    assert!(last.velocity.length() < 0.5, "{last:?}");
    assert!(
        matches!(last.phase, FlightPhase::Disarmed | FlightPhase::Landing),
        "{last:?}"
    );
    // Its replay says who flew it, and the sim alone refuses to fly it again.
    let replay = outcome.replay.as_ref().expect("a replay");
    assert!(matches!(
        replay.check_flyable_on(&track, &airframe),
        Err(gazerace::race::ReplayMismatch::OutsideAutopilot(_))
    ));
}

#[test]
fn a_missing_binary_is_a_clear_error_before_anything_starts() {
    let (track, airframe) = field();
    let mut opts = options("missing");
    opts.binary = Some(PathBuf::from("/nonexistent/arducopter"));
    let mut pilot = script(&[]);
    let err = autopilot::fly(&track, &airframe, &mut pilot, cfg(10.0), &opts).unwrap_err();
    assert!(matches!(err, AutopilotError::NotFound { .. }), "{err}");
    assert!(err.to_string().contains("/nonexistent/arducopter"), "{err}");
    let mut low = cfg(10.0);
    low.sim.physics_rate_hz = 400;
    let err = autopilot::fly(&track, &airframe, &mut pilot, low, &options("low")).unwrap_err();
    assert!(matches!(err, AutopilotError::RateTooLow { .. }), "{err}");
}

/// Kills the SITL (found by its working directory) once the drone is flying.
struct Killer {
    dir: PathBuf,
    inner: StepsPilot,
    killed: bool,
}

impl Pilot for Killer {
    fn name(&self) -> &str {
        "killer"
    }
    fn command(&mut self, obs: &Observation) -> Command {
        if obs.phase == FlightPhase::Flying && !self.killed {
            self.killed = true;
            for entry in std::fs::read_dir("/proc").unwrap().flatten() {
                let cwd = std::fs::read_link(entry.path().join("cwd"));
                let dir = std::fs::canonicalize(&self.dir).unwrap();
                if cwd.is_ok_and(|c| c == dir) {
                    let pid = entry.file_name().into_string().unwrap();
                    std::process::Command::new("kill")
                        .args(["-9", &pid])
                        .status()
                        .unwrap();
                }
            }
        }
        self.inner.command(obs)
    }
}

#[test]
fn a_killed_autopilot_is_a_clear_error_not_a_hang() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(_) = binary() else { return };
    let (track, airframe) = field();
    let opts = options("killed");
    let mut pilot = Killer {
        dir: opts.work_dir.clone(),
        inner: script(&[(30.0, Sticks::CENTER)]),
        killed: false,
    };
    let t0 = std::time::Instant::now();
    let err = autopilot::fly(&track, &airframe, &mut pilot, cfg(60.0), &opts).unwrap_err();
    assert!(pilot.killed);
    assert!(
        matches!(
            err,
            AutopilotError::Exited { .. } | AutopilotError::NotAnswering { .. }
        ),
        "{err}"
    );
    assert!(t0.elapsed().as_secs_f64() < 60.0);
    eprintln!("{err}");
}

/// The eyes as a pilot: `raise`, then `wide` (forward) for a while, then the face is lost;
/// commands come from the real failsafes.
struct Eyes {
    failsafe: gazerace::gaze::EyeFailsafe,
    airborne_at: Option<f64>,
    face_lost_at: Option<f64>,
    states: Vec<(f64, gazerace::gaze::EyeState, glam::Vec3)>,
}

impl Pilot for Eyes {
    fn name(&self) -> &str {
        "eyes"
    }
    fn command(&mut self, obs: &Observation) -> Command {
        use gazerace::control::GazeAction;
        let t = obs.t_s;
        if obs.phase == FlightPhase::Flying {
            self.airborne_at.get_or_insert(t);
        }
        let action = match self.airborne_at {
            None if obs.phase == FlightPhase::Disarmed => Some(GazeAction::Raise),
            None => Some(GazeAction::Center),
            Some(a) if t - a < 2.0 => Some(GazeAction::Center),
            Some(a) if t - a < 5.0 => Some(GazeAction::Wide),
            Some(_) => {
                self.face_lost_at.get_or_insert(t);
                None
            }
        };
        self.failsafe.message(t, action);
        let cmd = self.failsafe.command(t, obs.phase, None, false);
        self.states
            .push((t, self.failsafe.state(), obs.state.position));
        cmd
    }
}

#[test]
fn raise_arms_and_a_lost_face_holds_then_lands_through_ardupilot() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(_) = binary() else { return };
    let (track, airframe) = field();
    let tuning = gazerace::tuning::FailsafeTuning::default();
    let mut eyes = Eyes {
        failsafe: gazerace::gaze::EyeFailsafe::new(tuning, Default::default()),
        airborne_at: None,
        face_lost_at: None,
        states: Vec::new(),
    };
    let (outcome, report) =
        autopilot::fly(&track, &airframe, &mut eyes, cfg(40.0), &options("eyes")).unwrap();
    assert!(outcome.crash.is_none());
    let lost = eyes.face_lost_at.expect("the face was lost");
    // ArduPilot armed in Loiter on `raise` …
    assert!(
        report
            .modes
            .iter()
            .any(|m| m.1 == autopilot::sitl::modes::LOITER && m.2)
    );
    // … held while the face was gone (it brakes, then stays within a few metres) …
    let at = |t: f64| eyes.states.iter().find(|s| s.0 >= t).map(|s| s.2).unwrap();
    let drift = (at(lost + tuning.land_after_s - 0.1) - at(lost + 2.0))
        .truncate()
        .length();
    assert!(drift < 1.0, "drifted {drift} m while holding");
    // … and switched to Land once the face had been gone `land_after_s`, then disarmed.
    let land = report
        .modes
        .iter()
        .find(|m| m.1 == autopilot::sitl::modes::LAND)
        .expect("Land");
    assert!(
        land.0 >= lost + tuning.land_after_s - 0.1 && land.0 < lost + tuning.land_after_s + 1.5,
        "Land at {} s, face lost at {lost} s",
        land.0
    );
    assert!(
        report.modes.iter().any(|m| m.0 > land.0 && !m.2),
        "{:?}",
        report.modes
    );
}

#[test]
fn in_the_game_a_killed_autopilot_hands_the_drone_to_the_built_in_controller_which_lands() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(_) = binary() else { return };
    let (track, airframe) = field();
    let opts = options("handover");
    let pilot = Killer {
        dir: opts.work_dir.clone(),
        inner: script(&[(60.0, Sticks::CENTER)]),
        killed: false,
    };
    let mut session = gazerace::game::session::Session::with_ardupilot(
        &track,
        &airframe,
        cfg(60.0),
        Box::new(pilot),
        "tester",
        false,
        &opts,
    )
    .unwrap();
    assert!(session.autopilot_status().unwrap().starts_with("ArduPilot"));
    // 30 s of game time in frames of 1/30 s.
    for _ in 0..900 {
        session.advance(1.0 / 30.0);
    }
    let lost = session.autopilot_lost().expect("ArduPilot was lost");
    assert!(
        lost.contains("stopped") || lost.contains("sent no"),
        "{lost}"
    );
    assert!(
        session
            .autopilot_status()
            .unwrap()
            .contains("built-in controller lands")
    );
    // Landed and disarmed where it was, not crashed.
    assert_eq!(session.phase(), FlightPhase::Disarmed);
    assert!(session.run().sim().crash().is_none());
    assert!(session.run().sim().state().height_m < 0.2);
}

/// ArduPilot SITL with its own physics (`-M quad`) as a stand-in for a real vehicle, at 5×
/// speed; `tcp:127.0.0.1:PORT` reaches it.
struct OwnPhysicsSitl {
    child: std::process::Child,
    port: u16,
}

impl OwnPhysicsSitl {
    fn start(binary: &Path, name: &str) -> Self {
        let dir = options(name).work_dir;
        std::fs::create_dir_all(&dir).unwrap();
        let defaults = binary.with_file_name("copter.parm");
        let mut parm = String::new();
        if defaults.is_file() {
            parm.push_str(&std::fs::read_to_string(&defaults).unwrap());
        }
        parm.push_str("\nFLTMODE1 5\nFLTMODE6 5\nEK3_GPS_CHECK 0\n");
        std::fs::write(dir.join("vehicle.parm"), parm).unwrap();
        let instance = 40 + std::process::id() % 40;
        let child = std::process::Command::new(std::fs::canonicalize(binary).unwrap())
            .current_dir(&dir)
            .args(["-w", "-M", "quad", "--speedup", "5"])
            .arg(format!("-I{instance}"))
            .args([
                "--home",
                "-35.363261,149.165230,584,0",
                "--defaults",
                "vehicle.parm",
            ])
            .stdout(std::fs::File::create(dir.join("console.log")).unwrap())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(500));
        Self {
            child,
            port: 5760 + 10 * instance as u16,
        }
    }
}

impl Drop for OwnPhysicsSitl {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn gazerace_fly_arms_only_when_confirmed_flies_and_lands_on_the_dead_man() {
    use gazerace::autopilot::vehicle::{FlightLimits, LinkSpec, Reading, VehicleLink, fly_vehicle};
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(binary) = binary() else { return };
    let sitl = OwnPhysicsSitl::start(&binary, "vehicle");
    let spec: LinkSpec = format!("tcp:127.0.0.1:{}", sitl.port).parse().unwrap();
    let mut link = None;
    for _ in 0..50 {
        if let Ok(l) = VehicleLink::connect(&spec) {
            link = Some(l);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    let mut link = link.expect("the vehicle's MAVLink port");
    let mut asked = Vec::new();
    let mut confirm = |q: &str| {
        asked.push(q.to_owned());
        // The operator says no the first time, yes the second.
        asked.len() >= 2
    };
    let mut flying_since = None;
    let mut requests = 0;
    let mut input = |t: f64, phase: FlightPhase| -> Reading {
        if t > 90.0 {
            return Reading::Done;
        }
        match phase {
            FlightPhase::Disarmed if flying_since.is_none() => {
                // A held raise, twice a second, until the operator has agreed twice.
                requests += 1;
                // (Refused until the vehicle has a position and has echoed its fence.)
                if requests % 25 == 1 && requests < 3000 {
                    return Reading::Fresh(Command::toggle());
                }
                Reading::Fresh(Command::HOLD)
            }
            FlightPhase::Disarmed => Reading::Done,
            _ => {
                let since = *flying_since.get_or_insert(t);
                if t - since < 6.0 {
                    // Take-off and hold, then forward for a second.
                    let pitch = if t - since > 5.0 { 0.3 } else { 0.0 };
                    Reading::Fresh(Command {
                        sticks: Sticks {
                            pitch,
                            ..Sticks::CENTER
                        },
                        ..Command::HOLD
                    })
                } else {
                    // The face is gone: the dead man lands it after 3 s.
                    Reading::Stale
                }
            }
        }
    };
    let limits = FlightLimits::default();
    let log = fly_vehicle(&mut link, &mut input, &mut confirm, &limits).unwrap();
    eprintln!(
        "{:?} up to {:.2} m, {:.2} m out",
        log.events, log.max_height_m, log.max_distance_m
    );
    let has = |what: &str| log.events.iter().find(|e| e.1.contains(what)).map(|e| e.0);
    assert!(has("arm refused by the operator").is_some());
    assert!(has("fence set (echoed by the vehicle)").is_some());
    let confirmed = has("arm confirmed").expect("confirmed");
    let armed = has("armed").expect("armed");
    assert!(armed >= confirmed);
    assert_eq!(asked.len(), 2, "{asked:?}");
    assert!(asked[1].contains("arm the vehicle"));
    // It took off to about the take-off height and flew forward a little.
    assert!(
        log.max_height_m > 1.0 && log.max_height_m < 3.0,
        "{}",
        log.max_height_m
    );
    assert!(log.max_distance_m > 0.3, "{}", log.max_distance_m);
    let land = has("land (dead man").expect("the dead man landed it");
    let disarmed = has("disarmed").expect("disarmed after landing");
    assert!(disarmed > land);
}
