//! The game: sessions at any frame rate, recordings, settings, track reload, and the real
//! window path under Xvfb.

mod common;

use gazerace::airframe::Airframe;
use gazerace::files::DataDir;
use gazerace::game::records::{self, AttemptEnd, AttemptRecord};
use gazerace::game::session::{Session, Stage};
use gazerace::input::{HumanPilot, LiveControls};
use gazerace::pilot::PilotKind;
use gazerace::pilot::{StickBot, StickBotParams};
use gazerace::run::RunConfig;
use gazerace::settings::Settings;
use gazerace::track::Track;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gazerace-game-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn gazerace_track(a: &Airframe) -> Track {
    Track::load(Path::new("tracks/gazerace.ron"), a.span_m()).unwrap()
}

/// Flies a stick-bot lap through a session advanced in frames of `dt_s`.
fn session_lap(dt_s: f64) -> (Session, usize) {
    let a = Airframe::default_iris();
    let t = gazerace_track(&a);
    let bot = StickBot::new(&t, &a, StickBotParams::default(), 3);
    let mut s = Session::new(&t, &a, RunConfig::default(), Box::new(bot), "bot", true);
    let mut frames = 0;
    while !matches!(s.stage(), Stage::Finished | Stage::Crashed(_)) && frames < 200_000 {
        s.advance(dt_s);
        frames += 1;
    }
    (s, frames)
}

#[test]
fn the_frame_rate_changes_when_steps_run_never_what_they_compute() {
    let (slow, slow_frames) = session_lap(1.0 / 30.0);
    let (fast, fast_frames) = session_lap(1.0 / 240.0);
    assert_eq!(slow.stage(), &Stage::Finished);
    assert!(
        fast_frames > 7 * slow_frames,
        "{fast_frames} vs {slow_frames}"
    );
    let (a, b) = (slow.outcome(), fast.outcome());
    assert!(a.all_laps_completed(1));
    assert_eq!(a.trajectory_hash, b.trajectory_hash);
    assert_eq!(a.laps, b.laps);
    // A frame that took far too long advances at most a quarter second of sim time.
    let (mut s, _) = session_lap(1.0 / 60.0);
    let t0 = s.run().sim().time_s();
    s.advance(10.0);
    assert_eq!(s.run().sim().time_s(), t0, "a finished attempt stays put");
}

#[test]
fn a_human_session_counts_down_then_takes_off_on_the_arm_toggle() {
    let a = Airframe::default_iris();
    let t = gazerace_track(&a);
    let live = LiveControls::new();
    let pilot = HumanPilot::new(live.clone(), "keyboard");
    let mut s = Session::new(&t, &a, RunConfig::default(), Box::new(pilot), "me", true);
    assert!(
        !s.is_racing(),
        "a press now would be ignored: the game only presses while racing"
    );
    s.advance(1.0);
    assert!(matches!(s.stage(), Stage::Countdown { .. }));
    assert_eq!(s.run().sim().step_index(), 0, "no sim during the countdown");
    for _ in 0..3 {
        s.advance(1.0);
    }
    assert_eq!(s.stage(), &Stage::Racing);
    assert!(s.is_racing());
    assert!(!s.run().race().started());
    live.press_arm();
    for _ in 0..120 {
        s.advance(1.0 / 60.0);
    }
    assert!(s.run().race().started(), "take-off starts the lap timer");
    assert_eq!(
        s.outcome()
            .replay
            .expect("a replay")
            .commands
            .iter()
            .filter(|(_, c)| c.toggle_arm)
            .count(),
        1,
        "the press toggled on one step only"
    );
    let st = s.interpolated_state();
    assert!(st.position.z > 0.3, "{st:?}");
}

#[test]
fn attempts_are_recorded_and_read_back_as_best_laps_with_a_ghost() {
    let dir = tmp("records");
    let data = DataDir::at(&dir);
    let (s, _) = session_lap(1.0 / 60.0);
    let outcome = s.outcome();
    let t = SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1_797_000_000);
    let save = || {
        records::save_attempt(
            &data,
            &outcome,
            records::AttemptInfo {
                track_file: Path::new("tracks/gazerace.ron"),
                pilot: "Ana",
                input: "stick-bot",
                started: t,
                end: AttemptEnd::Finished,
                latency_ms: None,
            },
        )
        .unwrap()
    };
    let (a, b) = (save(), save());
    assert_ne!(a, b, "same second, two folders");
    assert!(
        a.starts_with(dir.join("recordings/gazerace")),
        "{}",
        a.display()
    );
    assert!(
        a.file_name()
            .unwrap()
            .to_string_lossy()
            .contains("ana_stick-bot")
    );
    for f in ["trajectory.csv", "replay.json", "metrics.json"] {
        assert!(a.join(f).is_file(), "{f}");
    }
    let rec: AttemptRecord =
        serde_json::from_str(&std::fs::read_to_string(a.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(rec.laps[0].gates_passed, 7);
    let best = records::best_laps(&data, "GazeRace", "Ana", 5);
    assert_eq!(best.len(), 2);
    assert!((best[0].time_s - outcome.laps[0].time_s).abs() < 1e-9);
    assert!(
        records::best_laps(&data, "GazeRace", "Bo", 5).is_empty(),
        "per pilot"
    );
    let ghost = records::lap_positions(&best[0]);
    assert!(ghost.len() > 100, "{}", ghost.len());
    // The menu's listing: both watchable.
    let listing = records::listing(&data, "GazeRace");
    assert_eq!(listing.attempts.len(), 2);
    assert!(listing.attempts.iter().all(|a| a.2.is_none()));
    assert!(listing.broken.is_empty());
    // A corrupt replay: still listed, with why it cannot be watched.
    std::fs::write(a.join("replay.json"), "{\"version\": 3, \"seed\": ").unwrap();
    let listing = records::listing(&data, "GazeRace");
    let corrupt = listing.attempts.iter().find(|x| x.0 == a).unwrap();
    let why = corrupt.2.as_deref().expect("not watchable");
    assert!(why.contains("replay.json"), "{why}");
    // A corrupt metrics file is skipped by the best laps, not fatal, and named by the listing.
    std::fs::write(b.join("metrics.json"), "{ not json").unwrap();
    assert_eq!(records::best_laps(&data, "GazeRace", "Ana", 5).len(), 1);
    let listing = records::listing(&data, "GazeRace");
    assert_eq!(listing.attempts.len(), 1);
    assert_eq!(listing.broken.len(), 1);
    assert_eq!(listing.broken[0].0, b);
    assert!(
        listing.broken[0].1.contains("metrics.json"),
        "{}",
        listing.broken[0].1
    );
    // A folder in flight (a journal, no metrics yet) is neither listed nor broken.
    let flying = dir.join("recordings/gazerace/in-flight");
    std::fs::create_dir_all(&flying).unwrap();
    std::fs::write(flying.join(gazerace::race::JOURNAL_FILE), "").unwrap();
    assert_eq!(records::listing(&data, "GazeRace").broken.len(), 1);
}

#[test]
fn settings_round_trip_and_a_broken_file_gives_defaults_and_a_message() {
    let dir = tmp("settings");
    let path = dir.join("settings.ron");
    let (s, err) = Settings::load_or_default(&path);
    assert!(err.is_none(), "a missing file is not an error");
    assert_eq!(s, Settings::default());
    let mut s = Settings {
        pilot_name: "Ana".into(),
        input: PilotKind::Gamepad,
        laps: 3,
        ..Settings::default()
    };
    s.gamepad.axes = gazerace::input::AxisMap::mode1();
    s.gamepad.axes.roll.invert = true;
    s.gamepad.axes.pitch.shaping.expo = 0.55;
    s.save(&path).unwrap();
    let (back, err) = Settings::load_or_default(&path);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(back, s);

    std::fs::write(&path, "(\n  pilot_name: \"Ana\",\n  laps: \"three\",\n)").unwrap();
    let (loaded, err) = Settings::load_or_default(&path);
    assert_eq!(loaded, Settings::default());
    let msg = err.expect("a message").to_string();
    assert!(msg.starts_with(&format!("{}:3:", path.display())), "{msg}");
    // Saving keeps the broken file aside rather than losing the edit.
    loaded.save(&path).unwrap();
    let kept = |dir: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("settings.ron.broken-"))
            .collect();
        v.sort();
        v
    };
    let dir = path.parent().unwrap();
    assert_eq!(kept(dir).len(), 1, "{:?}", kept(dir));
    assert_eq!(Settings::load_or_default(&path).0, Settings::default());
    // A second broken edit is kept beside the first, never over it.
    std::fs::write(&path, "(laps: \"four\")").unwrap();
    loaded.save(&path).unwrap();
    let both = kept(dir);
    assert_eq!(both.len(), 2, "{both:?}");
    let texts: Vec<String> = both
        .iter()
        .map(|n| std::fs::read_to_string(dir.join(n)).unwrap())
        .collect();
    assert!(texts.iter().any(|t| t.contains("three")) && texts.iter().any(|t| t.contains("four")));
}

/// The window tests take turns: each runs a game on a software rasteriser, and the eye test
/// follows a recorded stream in real time.
static WINDOW: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Runs `gazerace play ARGS --data-dir DIR` under Xvfb, taking the window turn; `None` (test
/// skipped) when Xvfb is missing outside CI. Fails the test on a non-zero exit.
fn play(dir: &Path, args: &[&std::ffi::OsStr]) -> Option<String> {
    let (ok, stderr) = play_once(dir, args)?;
    assert!(ok, "{stderr}");
    Some(stderr)
}

/// As [`play`], returning whether the game exited with success and its stderr (with the exit
/// code) instead of failing the test.
fn play_once(dir: &Path, args: &[&std::ffi::OsStr]) -> Option<(bool, String)> {
    let _turn = WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    let xvfb = xvfb()?;
    let out = Command::new(xvfb)
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_gazerace"))
        .arg("play")
        .args(args)
        .arg("--data-dir")
        .arg(dir)
        .output()
        .unwrap();
    let stderr = format!(
        "exit {:?}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    Some((out.status.success(), stderr))
}

fn xvfb() -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("xvfb-run"))
            .find(|f| f.is_file())
    });
    if found.is_none() {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but xvfb-run is missing (apt-get install xvfb xauth)");
        }
        eprintln!("skipping: xvfb-run is not installed");
    }
    found
}

#[test]
fn a_scripted_lap_flies_through_the_real_window_and_leaves_a_recording_and_a_screenshot() {
    let dir = tmp("play");
    let shot = dir.join("shot.png");
    let args = [
        "--track",
        "tracks/gazerace.ron",
        "--input",
        "stick-bot",
        "--exit-after-laps",
        "1",
        "--time-scale",
        "4",
        "--screenshot",
    ];
    let mut argv: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    argv.push(shot.as_os_str());
    let Some(stderr) = play(&dir, &argv) else {
        return;
    };

    // The recording: one attempt, every gate passed.
    let attempts = records::attempts(&DataDir::at(&dir), "GazeRace");
    assert_eq!(attempts.len(), 1, "{stderr}");
    let (folder, rec) = &attempts[0];
    assert_eq!(rec.end, AttemptEnd::Finished);
    assert_eq!(rec.input, "stick-bot");
    assert!(rec.laps[0].completed && !rec.laps[0].crashed);
    assert_eq!(rec.laps[0].gates_passed, 7);
    assert_eq!(rec.laps[0].gates_missed, 0);
    assert!(folder.join("replay.json").is_file() && folder.join("trajectory.csv").is_file());

    // The screenshot: a real frame with the scene and the HUD.
    let img = image::open(&shot).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1280, 720));
    let count = |x0: u32, y0: u32, x1: u32, y1: u32, f: &dyn Fn([u32; 3]) -> bool| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| f(img.get_pixel(x, y).0.map(u32::from)))
            .count()
    };
    let sky = count(400, 0, 1100, 60, &|[r, _, b]| b > 150 && b > r + 30);
    let ground = count(0, 620, 1280, 720, &|[r, g, b]| g > r && g > b && g > 60);
    assert!(sky > 10_000, "sky pixels: {sky}");
    assert!(ground > 50_000, "ground pixels: {ground}");
    // HUD: the dark panel at the top left, with light text on it.
    let dark = count(20, 20, 300, 200, &|[r, g, b]| r < 60 && g < 60 && b < 70);
    let text = count(20, 20, 300, 200, &|[r, g, b]| r > 200 && g > 200 && b > 200);
    assert!(dark > 20_000, "HUD panel pixels: {dark}");
    assert!(text > 500, "HUD text pixels: {text}");
}

#[test]
fn a_lap_in_the_game_through_ardupilot_is_recorded_with_its_modes() {
    let binary = gazerace::autopilot::sitl::find_binary(None);
    if binary.is_err() && std::env::var_os("CI").is_none() {
        eprintln!("skipped: no ArduPilot SITL");
        return;
    }
    let dir = tmp("play-ardupilot");
    let args = [
        "--track",
        "tracks/gazerace.ron",
        "--input",
        "stick-bot",
        "--exit-after-laps",
        "1",
        "--time-scale",
        "8",
        "--autopilot",
        "ardupilot",
    ];
    let argv: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    // ArduPilot's flights are not reproducible (its own threads and timers): with the other
    // tests of this file loading the cores, one run of this test in three failed here
    // (December 15; alone, five of five passed). One more try, the first one's output shown.
    let mut stderr = String::new();
    for attempt in 1..=2 {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let Some((ok, said)) = play_once(&dir, &argv) else {
            return;
        };
        stderr = said;
        if ok {
            break;
        }
        assert!(attempt < 2, "{stderr}");
        eprintln!("first try did not finish the lap, trying once more:\n{stderr}");
    }
    let attempts = records::attempts(&DataDir::at(&dir), "GazeRace");
    assert_eq!(attempts.len(), 1, "{stderr}");
    let (folder, rec) = &attempts[0];
    assert_eq!(rec.end, AttemptEnd::Finished, "{stderr}");
    assert_eq!(rec.laps[0].gates_passed, 7);
    // ArduPilot's side of it is kept with the recording: armed in Loiter, its texts.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("autopilot.json")).unwrap())
            .unwrap();
    let modes = report["modes"].as_array().unwrap();
    assert!(modes.iter().any(|m| m[1] == 5 && m[2] == true), "{modes:?}");
    assert!(!report["texts"].as_array().unwrap().is_empty());
    // The replay says it was flown through ArduPilot.
    let replay = std::fs::read_to_string(folder.join("replay.json")).unwrap();
    assert!(replay.contains("\"autopilot\":\"ArduPilot\""));
}

/// A synthetic calibration profile and a recorded sample stream: centre, a held brow raise
/// (take off), wide eyes (forward), centre, then the face lost for 5 s.
fn eye_fixture(dir: &Path) -> (PathBuf, PathBuf) {
    let profile = common::synthetic_profile();
    let profile_path = dir.join("profile.json");
    profile.save(&profile_path).unwrap();
    let f = common::feature;
    let mut samples = Vec::new();
    let mut t = 0.0f64;
    while t < 17.0 {
        let features = match t {
            t if t < 4.0 => Some(f(0.5, 0.0, 0.30, 0.50)),
            t if t < 5.2 => Some(f(0.5, 0.0, 0.36, 0.62)),
            t if t < 7.5 => Some(f(0.5, 0.0, 0.30, 0.50)),
            t if t < 10.0 => Some(f(0.5, 0.01, 0.45, 0.53)),
            t if t < 11.0 => Some(f(0.5, 0.0, 0.30, 0.50)),
            _ => None,
        };
        samples.push(serde_json::json!({ "t_s": t, "features": features }));
        t += 1.0 / 30.0;
    }
    let stream = dir.join("stream.json");
    std::fs::write(&stream, serde_json::to_string(&samples).unwrap()).unwrap();
    (profile_path, stream)
}

#[test]
fn the_eyes_fly_the_game_take_off_forward_then_a_lost_face_holds_and_lands() {
    let dir = tmp("eye");
    let (profile, stream) = eye_fixture(&dir);
    let shot = dir.join("eye.png");
    let args = [
        "--track",
        "tracks/gazerace.ron",
        "--input",
        "eye",
        "--exit-after-seconds",
        "20",
    ];
    let mut argv: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    for (flag, value) in [
        ("--gaze-input", &stream),
        ("--profile", &profile),
        ("--screenshot", &shot),
    ] {
        argv.push(std::ffi::OsStr::new(flag));
        argv.push(value.as_os_str());
    }
    let Some(stderr) = play(&dir, &argv) else {
        return;
    };
    let attempts = records::attempts(&DataDir::at(&dir), "GazeRace");
    assert_eq!(attempts.len(), 1, "{stderr}");
    let (folder, rec) = &attempts[0];
    assert_eq!(rec.input, "eye");
    assert!(
        rec.events
            .iter()
            .any(|e| matches!(e, gazerace::race::RaceEvent::Started { .. })),
        "took off: {:?}",
        rec.events
    );
    let lat = rec.latency_ms.as_ref().expect("latency figures recorded");
    assert!(lat["n"].as_u64().unwrap() > 100, "{lat}");
    assert!(lat["p50"].as_f64().unwrap().is_finite() && lat["p95"].as_f64().unwrap().is_finite());
    // The pipeline's share (capture → result sent) is part of the whole, never more.
    let share = &lat["pipeline"];
    assert_eq!(share["n"], lat["n"], "{lat}");
    assert!(
        share["p50"].as_f64().unwrap() <= lat["p50"].as_f64().unwrap(),
        "{lat}"
    );

    // The trajectory: the actions are recorded, wide moved the drone forward, and after the
    // face was lost it held, then landed and disarmed.
    let csv = std::fs::read_to_string(folder.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let col = |name: &str| {
        csv.lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap()
    };
    let (x, z, action, phase) = (col("x_m"), col("z_m"), col("action"), col("phase"));
    assert!(rows.iter().any(|r| r[action] == "raise"), "raise recorded");
    assert!(rows.iter().any(|r| r[action] == "wide"), "wide recorded");
    let max_x = rows
        .iter()
        .map(|r| r[x].parse::<f64>().unwrap())
        .fold(f64::MIN, f64::max);
    assert!(max_x > 2.0, "flew forward: max x {max_x}");
    let first_landing = rows
        .iter()
        .position(|r| r[phase] == "landing")
        .expect("landed");
    let last_wide = rows.iter().rposition(|r| r[action] == "wide").unwrap();
    assert!(first_landing > last_wide);
    // Between the last eye action and the landing the commands are hold (face lost).
    let lost = &rows[last_wide + 1..first_landing];
    assert!(
        lost.iter().filter(|r| r[action].is_empty()).count() > 30,
        "a held stretch before landing"
    );
    let last = rows.last().unwrap();
    assert_eq!(last[phase], "disarmed", "landed and disarmed");
    assert!(last[z].parse::<f64>().unwrap() < 0.3);
}

#[test]
fn the_study_screen_opens_at_a_participants_questionnaires() {
    use gazerace::study::{Interface, Study, StudyConfig};
    let dir = tmp("study");
    let sdir = dir.join("study");
    let cfg = StudyConfig {
        flights_per_interface: 1,
        keep_best: 1,
        familiarisation_s: 1.0,
        ..StudyConfig::default()
    };
    let mut study = Study::create(&sdir, cfg).unwrap();
    study.participant("P01").unwrap(); // remote controller first
    study
        .add_familiarisation("P01", Interface::RemoteController, 1.0)
        .unwrap();
    let (s, _) = session_lap(1.0 / 60.0);
    study
        .add_flight("P01", Interface::RemoteController, &s.outcome())
        .unwrap();
    let shot = dir.join("study.png");
    let argv: Vec<&std::ffi::OsStr> = ["--participant", "P01", "--exit-after-seconds", "3"]
        .iter()
        .map(std::ffi::OsStr::new)
        .chain([
            std::ffi::OsStr::new("--study"),
            sdir.as_os_str(),
            std::ffi::OsStr::new("--screenshot"),
            shot.as_os_str(),
        ])
        .collect();
    if play(&dir, &argv).is_none() {
        return;
    }
    let img = image::open(&shot).unwrap().to_rgb8();
    let bright = img
        .pixels()
        .filter(|p| p.0.iter().all(|&c| c > 150))
        .count();
    assert!(
        bright > 2000,
        "the questionnaire's text is drawn ({bright} light pixels)"
    );
    // Still at the questionnaires, nothing lost.
    let reopened = Study::open(&sdir).unwrap();
    let p = &reopened.participants[0];
    assert_eq!(p.flights.len(), 1);
    assert_eq!(
        p.next_step(&reopened.config),
        gazerace::study::NextStep::Questionnaires(Interface::RemoteController)
    );
}

/// The `gazerace` processes below `pid` (xvfb-run runs the game as its child).
fn game_processes_under(pid: u32) -> Vec<u32> {
    let mut found = Vec::new();
    let mut parents = vec![pid];
    while let Some(p) = parents.pop() {
        let Ok(entries) = std::fs::read_dir("/proc") else {
            break;
        };
        for e in entries.filter_map(|e| e.ok()) {
            let Ok(child) = e.file_name().to_string_lossy().parse::<u32>() else {
                continue;
            };
            let Ok(stat) = std::fs::read_to_string(format!("/proc/{child}/stat")) else {
                continue;
            };
            // pid (comm) state ppid …: the comm may hold spaces, so read after its ')'.
            let Some((head, rest)) = stat.rsplit_once(')') else {
                continue;
            };
            let ppid = rest.split_whitespace().nth(1).and_then(|v| v.parse().ok());
            if ppid == Some(p) {
                parents.push(child);
                if head.ends_with("(gazerace") {
                    found.push(child);
                }
            }
        }
    }
    found
}

#[test]
fn a_flight_killed_mid_air_is_recovered_as_interrupted_at_the_next_start() {
    let dir = tmp("kill");
    let Some(xvfb) = ({
        let _turn = WINDOW.lock().unwrap_or_else(|e| e.into_inner());
        xvfb()
    }) else {
        return;
    };
    let turn = WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    let mut child = Command::new(xvfb)
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_gazerace"))
        .args([
            "play",
            "--input",
            "stick-bot",
            "--track",
            "tracks/gazerace.ron",
            // A scripted run prints its gates; 120 s bounds the test if the kill never comes.
            "--exit-after-seconds",
            "120",
        ])
        .arg("--data-dir")
        .arg(&dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read the game's gate lines until the third, then SIGKILL the game itself.
    let stderr = child.stderr.take().unwrap();
    let mut last_gate_s = None;
    let mut seen = String::new();
    for line in std::io::BufRead::lines(std::io::BufReader::new(stderr)) {
        let line = line.unwrap();
        seen += &line;
        seen.push('\n');
        // "gazerace: gate 3/7  9.52 s"
        if let Some(rest) = line.strip_prefix("gazerace: gate ") {
            let t: f64 = rest
                .split_whitespace()
                .nth(1)
                .and_then(|v| v.parse().ok())
                .unwrap();
            last_gate_s = Some(t);
            if rest.starts_with("3/") {
                break;
            }
        }
    }
    let last_gate_s = last_gate_s.unwrap_or_else(|| panic!("no gate 3:\n{seen}"));
    let games = game_processes_under(child.id());
    assert_eq!(games.len(), 1, "one game process: {games:?}");
    let killed = Command::new("kill")
        .args(["-KILL", &games[0].to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let _ = child.kill();
    let _ = child.wait();
    drop(turn);

    // The attempt's folder is there, with its journal and no metrics.
    let data = DataDir::at(&dir);
    let folder = std::fs::read_dir(data.recordings.join("gazerace"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .next()
        .expect("the attempt's folder was made when it started");
    assert!(folder.join("journal.jsonl").is_file());
    assert!(!folder.join("metrics.json").exists());

    // The next start recovers it: listed as interrupted, with every gate flown before the kill.
    let stderr = play(&dir, &["--exit-after-seconds".as_ref(), "1".as_ref()])
        .expect("xvfb was found a moment ago");
    assert!(
        stderr.contains("recovered an interrupted attempt"),
        "{stderr}"
    );
    let attempts = records::attempts(&data, "GazeRace");
    let (path, rec) = attempts.first().expect("listed");
    assert_eq!(path, &folder);
    assert_eq!(rec.end, AttemptEnd::Interrupted);
    let gates = rec
        .events
        .iter()
        .filter(|e| matches!(e, gazerace::race::RaceEvent::GatePassed { .. }))
        .count();
    assert!(gates >= 3, "{gates} gates recovered: {:?}", rec.events);
    assert!(folder.join("replay.json").is_file() && folder.join("trajectory.csv").is_file());
    assert!(!folder.join("journal.jsonl").exists());
    let rows = gazerace::race::read_trajectory_positions(&folder.join("trajectory.csv")).unwrap();
    let flown_s = rows.last().unwrap().0;
    assert!(
        flown_s >= last_gate_s,
        "recovered {flown_s} s, the third gate was at {last_gate_s} s"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The game on the GazeRace track with no input chosen on the command line (the settings in
/// `dir` choose the eyes), eye input from the recorded `stream`, closed after `exit_s` seconds
/// with its last frame in `shot` (see [`play`]).
fn play_eyes(dir: &Path, stream: &Path, exit_s: &str, shot: &Path) -> Option<String> {
    let args: Vec<&std::ffi::OsStr> = vec![
        "--track".as_ref(),
        "tracks/gazerace.ron".as_ref(),
        "--gaze-input".as_ref(),
        stream.as_os_str(),
        "--exit-after-seconds".as_ref(),
        exit_s.as_ref(),
        "--screenshot".as_ref(),
        shot.as_os_str(),
    ];
    play(dir, &args)
}

/// The four classifier values of each action in the synthetic profile (its means).
fn action_features(a: gazerace::control::GazeAction) -> [f32; 4] {
    let p = common::synthetic_profile();
    p.actions.iter().find(|s| s.action == a).unwrap().mean
}

/// A recorded eye stream of a person who only has their eyes: the whole calibration in the
/// order and timing the game asks (timed by `settle_s` / `frames`, a second behind the
/// procedure so that each action is held through its capture however late the game's frames
/// come), then `script` (action, seconds) after it. Each value carries a little noise, as a
/// real eye does. Returns the stream and its length, s.
fn hands_free_stream(
    dir: &Path,
    settle_s: f64,
    frames: usize,
    script: &[(gazerace::control::GazeAction, f64)],
) -> (PathBuf, f64) {
    use gazerace::control::GazeAction;
    use gazerace::gaze::{Calibration, CalibrationStep};
    const FPS: f64 = 30.0;
    const LAG_S: f64 = 1.0;
    // The procedure, fed at the stream's rate: what it asks at each frame.
    let mut cal = Calibration::of(
        None,
        gazerace::tuning::CalibrationTuning {
            settle_s,
            frames_per_action: frames,
        },
    );
    let mut asked = Vec::new();
    let f0 = common::feature(0.5, 0.0, 0.3, 0.5);
    loop {
        let t = asked.len() as f64 / FPS;
        match cal.feed(t, Some(&f0)) {
            CalibrationStep::Done => break,
            s => asked.push(s.action().unwrap_or(GazeAction::Center)),
        }
    }
    let lag = (LAG_S * FPS) as usize;
    let mut actions: Vec<GazeAction> = (0..asked.len() + lag)
        .map(|k| asked[k.saturating_sub(lag).min(asked.len() - 1)])
        .collect();
    for &(a, s) in script {
        actions.extend(std::iter::repeat_n(a, (s * FPS) as usize));
    }
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) as f32 * 0.008
    };
    let samples: Vec<serde_json::Value> = actions
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            let [h, v, o, b] = action_features(a);
            let f = common::feature(h + noise(), v + noise(), o + noise(), b + noise());
            serde_json::json!({ "t_s": k as f64 / FPS, "features": f })
        })
        .collect();
    let stream = dir.join("hands-free-stream.json");
    std::fs::write(&stream, serde_json::to_string(&samples).unwrap()).unwrap();
    (stream, actions.len() as f64 / FPS)
}

#[test]
fn the_eyes_alone_go_from_the_menu_through_calibration_a_race_and_the_results_to_a_second_attempt()
{
    use gazerace::control::GazeAction::*;
    let dir = tmp("hands-free");
    // A person set up once for the eyes: the eye input chosen, no profile yet. Calibration
    // a little slower than the default (a second more to settle), as for a new user.
    std::fs::write(
        dir.join("settings.ron"),
        "(pilot_name: \"eyes\", input: Eye, laps: 1, \
         tuning: (calibration: (settle_s: 3.0, frames_per_action: 15)))",
    )
    .unwrap();
    let script = [
        // The calibration's report: eyes at rest, then a held raise on the focused Save.
        (Center, 2.5),
        (Raise, 1.6),
        // The test mode: far-left held 3 s leaves it (raise is being tried there).
        (Center, 1.5),
        (FarLeft, 4.0),
        // The menu, Race focused: rest, raise.
        (Center, 2.5),
        (Raise, 1.6),
        // The countdown, the take-off raise, the climb, then wide eyes: forward until the drone
        // leaves the arena (a crash, so the results open).
        (Center, 3.5),
        (Raise, 1.6),
        (Center, 3.0),
        (Wide, 20.0),
        // The results, Next attempt focused: rest, raise.
        (Center, 3.0),
        (Raise, 1.6),
        (Center, 6.0),
    ];
    let (stream, length_s) = hands_free_stream(&dir, 3.0, 15, &script);
    let exit = format!("{:.0}", length_s + 2.0);
    let shot = dir.join("second-attempt.png");
    let Some(stderr) = play_eyes(&dir, &stream, &exit, &shot) else {
        return;
    };
    // The calibration was saved as the pilot's profile, by eye.
    let data = DataDir::at(&dir);
    assert!(
        data.profile_file("eyes").is_file(),
        "no profile saved\n{stderr}"
    );
    assert!(stderr.contains("profile saved"), "{stderr}");
    // Two attempts with the eyes: the first flew forward out of the arena (results), the
    // second was started from the results.
    let mut attempts = records::attempts(&data, "GazeRace");
    attempts.sort_by(|a, b| a.1.started_utc.cmp(&b.1.started_utc));
    assert_eq!(attempts.len(), 2, "{stderr}");
    assert!(
        attempts.iter().all(|(_, r)| r.input == "eye"),
        "{attempts:?}"
    );
    assert_eq!(attempts[0].1.end, AttemptEnd::Crashed, "{stderr}");
}

#[test]
fn with_the_eye_input_the_menu_opens_with_the_focus_ring_on_race() {
    use gazerace::control::GazeAction::*;
    let dir = tmp("hands-free-menu");
    std::fs::write(
        dir.join("settings.ron"),
        "(pilot_name: \"eyes\", input: Eye)",
    )
    .unwrap();
    let data = DataDir::at(&dir);
    std::fs::create_dir_all(&data.profiles).unwrap();
    common::synthetic_profile()
        .save(&data.profile_file("eyes"))
        .unwrap();
    // Only the eyes at rest: the menu waits on its default item.
    let samples: Vec<serde_json::Value> = (0..300)
        .map(|k| {
            let [h, v, o, b] = action_features(Center);
            serde_json::json!({ "t_s": k as f64 / 30.0, "features": common::feature(h, v, o, b) })
        })
        .collect();
    let stream = dir.join("centre.json");
    std::fs::write(&stream, serde_json::to_string(&samples).unwrap()).unwrap();
    let shot = dir.join("menu.png");
    let Some(stderr) = play_eyes(&dir, &stream, "4", &shot) else {
        return;
    };
    // No race was started and nothing was recorded: the menu stayed.
    assert!(records::attempts(&data, "GazeRace").is_empty(), "{stderr}");
    // The ring: the focus colour (255, 214, 0) drawn around one button, near the middle of
    // the screen where the menu's buttons are.
    let img = image::open(&shot).unwrap().to_rgb8();
    let ring: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0 == [255, 214, 0])
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(ring.len() > 200, "ring pixels: {}", ring.len());
    let (x0, x1) = (
        ring.iter().map(|p| p.0).min().unwrap(),
        ring.iter().map(|p| p.0).max().unwrap(),
    );
    let (y0, y1) = (
        ring.iter().map(|p| p.1).min().unwrap(),
        ring.iter().map(|p| p.1).max().unwrap(),
    );
    assert!(
        x1 - x0 < 200 && y1 - y0 < 80,
        "one button's ring: {x0}..{x1} × {y0}..{y1}"
    );
    if let Ok(out) = std::env::var("GAZERACE_SHOT_OUT") {
        std::fs::copy(&shot, out).unwrap();
    }
}
