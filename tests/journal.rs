//! Flights written as they happen: a run cut off mid-flight is rebuilt from its journal, the
//! same trajectory up to the last flush, with at most half a second lost.

use gazerace::airframe::Airframe;
use gazerace::pilot::{Pilot, StickBot, StickBotParams};
use gazerace::race::{JOURNAL_FILE, Journal, RaceEvent, read_journal};
use gazerace::run::{Run, RunConfig, refly};
use gazerace::track::Track;
use std::path::Path;

#[test]
fn a_run_cut_off_mid_flight_is_rebuilt_from_its_journal() {
    let airframe = Airframe::default_iris();
    let track = Track::load(Path::new("tracks/gazerace.ron"), airframe.span_m()).unwrap();
    let dir = std::env::temp_dir().join(format!("gazerace-journal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = RunConfig::default();
    let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 5);
    let mut run = Run::new(&track, &airframe, "stick-bot", cfg);
    let header = run.outcome("stick-bot").replay.unwrap();
    let mut journal = Journal::create(&dir, &header).unwrap();
    // Fly 12.3 s (past a few gates), journalling as the game does, then stop without
    // finishing: what a kill leaves.
    let cut = (12.3 * 400.0) as u64;
    let mut gates_seen = 0;
    while run.steps() < cut {
        let before = run.race().events().len();
        let cmd = bot.command(&run.observation());
        run.step(cmd);
        let event = run.race().events().len() > before;
        journal.update(run.commands(), run.steps(), event).unwrap();
        gates_seen = run
            .race()
            .events()
            .iter()
            .filter(|e| matches!(e, RaceEvent::GatePassed { .. }))
            .count();
    }
    let path = dir.join(JOURNAL_FILE);
    assert!(
        gazerace::race::journal::is_in_use(&path),
        "an open journal is locked"
    );
    drop(journal);
    assert!(!gazerace::race::journal::is_in_use(&path));
    // A torn last line (a kill mid-write) is ignored.
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("{\"step\": 99999, \"comm");
    std::fs::write(&path, text).unwrap();

    let replay = read_journal(&path).unwrap();
    assert!(
        gates_seen >= 2,
        "the cut comes after some gates ({gates_seen})"
    );
    assert!(replay.steps <= cut, "{} > {cut}", replay.steps);
    assert!(
        cut - replay.steps <= 200,
        "at most half a second lost: {} steps",
        cut - replay.steps
    );
    let recovered = refly(&track, &airframe, &replay);
    assert_eq!(recovered.steps, replay.steps);
    // The same flight as the original, to the step: the trajectory hash of a run flown to
    // exactly that step.
    let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 5);
    let mut again = Run::new(&track, &airframe, "stick-bot", cfg);
    while again.steps() < replay.steps {
        let cmd = bot.command(&again.observation());
        again.step(cmd);
    }
    let straight = again.finish("stick-bot");
    assert_eq!(recovered.trajectory_hash, straight.trajectory_hash);
    let passed = |events: &[RaceEvent]| {
        events
            .iter()
            .filter(|e| matches!(e, RaceEvent::GatePassed { .. }))
            .count()
    };
    assert_eq!(
        passed(&recovered.events),
        gates_seen,
        "every gate seen was journalled"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_study_flight_cut_short_is_recorded_as_interrupted_and_flown_again() {
    use gazerace::files::DataDir;
    use gazerace::game::records::{self, AttemptEnd, AttemptInfo, StudyFlightRef};
    use gazerace::study::{NextStep, Study, StudyConfig};
    let airframe = Airframe::default_iris();
    let track_file = Path::new("tracks/gazerace.ron");
    let track = Track::load(track_file, airframe.span_m()).unwrap();
    let root = std::env::temp_dir().join(format!("gazerace-study-journal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let cfg = StudyConfig {
        flights_per_interface: 2,
        keep_best: 1,
        familiarisation_s: 0.0,
        ..StudyConfig::default()
    };
    let mut study = Study::create(&root.join("study"), cfg.clone()).unwrap();
    let p = study.participant("P01").unwrap().clone();
    let iface = p.order[0];
    assert_eq!(p.next_step(&cfg), NextStep::Fly(iface, 1));
    // The game starts study flight 1: its folder says which flight it is.
    let data = DataDir::at(&root.join("data"));
    let info = AttemptInfo {
        track_file,
        pilot: "P01",
        input: "stick-bot",
        started: std::time::SystemTime::now(),
        end: AttemptEnd::Interrupted,
        latency_ms: None,
    };
    let flight = StudyFlightRef {
        study_dir: study.dir.clone(),
        participant: "P01".into(),
        interface: iface,
        index: 1,
    };
    let dir = records::create_attempt_dir(&data, &track.name, &info, Some(&flight)).unwrap();
    let mut run = Run::new(&track, &airframe, "stick-bot", RunConfig::default());
    let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 2);
    let mut journal = Journal::create(&dir, &run.outcome("").replay.unwrap()).unwrap();
    while run.steps() < 4000 {
        let cmd = bot.command(&run.observation());
        run.step(cmd);
        journal.update(run.commands(), run.steps(), false).unwrap();
    }
    drop(journal); // the kill
    // The next start recovers it, and the study records it as interrupted.
    let said = records::recover_interrupted(&data, &airframe);
    assert!(
        said.iter().any(|m| m.contains("recorded as interrupted")),
        "{said:?}"
    );
    let study = Study::open(&study.dir).unwrap();
    let p = &study.participants[0];
    assert_eq!(p.interrupted.len(), 1);
    assert_eq!(
        (p.interrupted[0].interface, p.interrupted[0].index),
        (iface, 1)
    );
    assert!(p.interrupted[0].flown_s > 9.0);
    assert!(p.flights.is_empty(), "an interrupted flight does not count");
    // The experimenter flies it again: the same flight number is next.
    assert_eq!(p.next_step(&cfg), NextStep::Fly(iface, 1));
}
