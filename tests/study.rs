//! Study mode: questionnaire scoring (hand-worked), the Wilcoxon test against SciPy, the
//! best-three rule, resuming, and a simulated study's report.

use gazerace::race::LapMetrics;
use gazerace::study::data::{
    Interface, NextStep, Participant, StudyConfig, best_flights, counterbalanced_order,
};
use gazerace::study::questionnaire::{TlxAnswers, UeqAnswers};
use gazerace::study::stats::{PMethod, wilcoxon};
use gazerace::study::{Answers, Flight, Study, report, simulate};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gazerace-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn nasa_tlx_is_scored_on_0_to_100() {
    let s = TlxAnswers([10, 0, 20, 5, 15, 4]).score().unwrap();
    assert_eq!(s.scales, [50.0, 0.0, 100.0, 25.0, 75.0, 20.0]);
    assert_eq!(s.overall, 45.0);
    let e = TlxAnswers([10, 0, 21, 5, 15, 4]).score().unwrap_err();
    assert!(e.to_string().contains("temporal demand"), "{e}");
}

#[test]
fn ueq_items_are_scored_with_their_polarity() {
    // Always the right-hand term: +3 where the positive term is on the right, −3 elsewhere.
    let right = UeqAnswers([7; 26]).score().unwrap();
    // Attractiveness: items 1, 14, 16 (+3) and 12, 24, 25 (−3).
    assert_eq!(right.scales[0], 0.0);
    // Novelty: 3 and 10 positive on the left (−3), 15 and 26 on the right (+3).
    assert_eq!(right.scales[5], 0.0);
    // Stimulation: 5 and 18 positive left (−3), 6 and 7 right (+3).
    assert_eq!(right.scales[4], 0.0);
    // A respondent who always picks the positive term scores +3 everywhere.
    let left_items = gazerace::study::questionnaire::UEQ_POSITIVE_LEFT;
    let mut ideal = [7u8; 26];
    for i in left_items {
        ideal[i - 1] = 1;
    }
    let s = UeqAnswers(ideal).score().unwrap();
    assert_eq!(s.scales, [3.0; 6]);
    assert_eq!((s.pragmatic, s.hedonic), (3.0, 3.0));
    // Perspicuity by hand: items 2, 4, 13, 21 answered 6, 2, 5, 3 → +2, +2 (reversed), +1, +1 (reversed).
    let mut a = [4u8; 26];
    a[1] = 6;
    a[3] = 2;
    a[12] = 5;
    a[20] = 3;
    let s = UeqAnswers(a).score().unwrap();
    assert_eq!(s.scales[1], 1.5);
    assert_eq!(s.pragmatic, 0.5, "(1.5 + 0 + 0) / 3");
    assert!(
        UeqAnswers([0; 26])
            .score()
            .unwrap_err()
            .to_string()
            .contains("item 1")
    );
}

#[test]
fn wilcoxon_matches_scipy_with_ties_zeros_and_n_from_5_to_30() {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/data/wilcoxon_reference.json").unwrap(),
    )
    .unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    let vec = |x: &serde_json::Value| {
        x.as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect::<Vec<f64>>()
    };
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let w = wilcoxon(&vec(&c["x"]), &vec(&c["y"])).unwrap();
        assert_eq!(w.n as u64, c["n"].as_u64().unwrap(), "{name}: n");
        assert!(
            (w.v - c["v"].as_f64().unwrap()).abs() < 1e-9,
            "{name}: V {} vs {}",
            w.v,
            c["v"]
        );
        let method = if c["method"] == "exact" {
            PMethod::Exact
        } else {
            PMethod::Normal
        };
        assert_eq!(w.method, method, "{name}");
        let p = c["p"].as_f64().unwrap();
        assert!(
            (w.p - p).abs() < 1e-9 + 1e-7 * p,
            "{name}: p {} vs SciPy {p}",
            w.p
        );
    }
    assert!(
        wilcoxon(&[1.0, 2.0], &[1.0, 2.0]).is_none(),
        "no differences"
    );
    assert!(wilcoxon(&[1.0], &[1.0, 2.0]).is_none(), "unpaired");
}

fn flight(index: usize, time: f64, completed: bool, crashed: bool) -> Flight {
    Flight {
        interface: Interface::Eye,
        index,
        lap: LapMetrics {
            lap: 1,
            time_s: time,
            completed,
            crashed,
            ..Default::default()
        },
        seed: index as u64,
        dir: PathBuf::from(format!("eye-{index}")),
    }
}

#[test]
fn the_best_three_are_the_fastest_valid_flights() {
    let f = [
        flight(1, 50.0, true, false),
        flight(2, 30.0, false, true),
        flight(3, 45.0, true, false),
        flight(4, 20.0, false, false),
        flight(5, 60.0, true, false),
        flight(6, 40.0, true, false),
    ];
    let refs: Vec<&Flight> = f.iter().collect();
    let best: Vec<usize> = best_flights(&refs, 3).iter().map(|f| f.index).collect();
    assert_eq!(best, vec![6, 3, 1]);
    assert_eq!(
        best_flights(&refs[..2], 3).len(),
        1,
        "fewer valid flights than asked"
    );
}

#[test]
fn participants_are_counterbalanced_and_a_study_resumes_where_it_stopped() {
    assert_eq!(
        counterbalanced_order(1),
        [Interface::RemoteController, Interface::Eye]
    );
    assert_eq!(
        counterbalanced_order(2),
        [Interface::Eye, Interface::RemoteController]
    );
    let dir = tmp("resume");
    let cfg = StudyConfig {
        flights_per_interface: 2,
        keep_best: 1,
        familiarisation_s: 60.0,
        ..StudyConfig::default()
    };
    let mut study = Study::create(&dir, cfg.clone()).unwrap();
    study.participant("P01").unwrap();
    let step = |s: &Study| s.participants[0].next_step(&s.config);
    assert_eq!(
        step(&study),
        NextStep::Familiarise(Interface::RemoteController)
    );
    study
        .add_familiarisation("P01", Interface::RemoteController, 60.0)
        .unwrap();
    assert_eq!(step(&study), NextStep::Fly(Interface::RemoteController, 1));
    let outcome = gazerace::run::RunOutcome {
        pilot: "p".into(),
        seed: 1,
        laps: vec![LapMetrics {
            lap: 1,
            time_s: 33.0,
            completed: true,
            ..Default::default()
        }],
        events: vec![],
        trajectory_hash: Default::default(),
        sim_seconds: 40.0,
        end: gazerace::run::RunEnd::Completed,
        steps: 16000,
        crash: None,
        trajectory: vec![],
        replay: None,
    };
    study
        .add_flight("P01", Interface::RemoteController, &outcome)
        .unwrap();
    // A crash here: reopening the folder gives the same next step.
    let reopened = Study::open(&dir).unwrap();
    assert_eq!(
        step(&reopened),
        NextStep::Fly(Interface::RemoteController, 2)
    );
    let mut study = reopened;
    study
        .add_flight("P01", Interface::RemoteController, &outcome)
        .unwrap();
    assert_eq!(
        step(&study),
        NextStep::Questionnaires(Interface::RemoteController)
    );
    study
        .add_answers(
            "P01",
            Answers {
                interface: Interface::RemoteController,
                tlx: TlxAnswers([5; 6]),
                ueq: UeqAnswers([4; 26]),
            },
        )
        .unwrap();
    assert_eq!(step(&study), NextStep::Familiarise(Interface::Eye));
    assert!(dir.join("p01/remote-controller-2/metrics.json").is_file());
    let p: Participant =
        serde_json::from_str(&std::fs::read_to_string(dir.join("p01/participant.json")).unwrap())
            .unwrap();
    assert_eq!(p.flights.len(), 2);
}

#[test]
fn a_simulated_study_reports_tables_that_match_its_flights_and_draws_its_figures() {
    let dir = tmp("simulated");
    let cfg = StudyConfig {
        name: "test".into(),
        flights_per_interface: 3,
        keep_best: 2,
        ..StudyConfig::default()
    };
    let study = simulate(&dir, cfg, 4, 7, 2).unwrap();
    assert_eq!(study.participants.len(), 4);
    for p in &study.participants {
        assert_eq!(p.next_step(&study.config), NextStep::Done, "{}", p.id);
        assert_eq!(p.flights.len(), 6);
    }
    let out = dir.join("report");
    let r = report(&study, &out).unwrap();
    for f in [
        "table1.csv",
        "table2.csv",
        "flights.csv",
        "questionnaires.csv",
        "summary.md",
        "fig5_trajectories.svg",
        "fig5_trajectories.png",
        "nasa_tlx.svg",
        "nasa_tlx.png",
        "ueq.svg",
        "ueq.png",
    ] {
        let path = out.join(f);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 200, "{f} is empty");
        if f.ends_with(".png") {
            assert_eq!(&bytes[1..4], b"PNG", "{f}");
            let img = image::load_from_memory(&bytes).unwrap().to_rgb8();
            let colors: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
            assert!(colors.len() > 20, "{f}: a blank figure");
        }
    }
    // Table I equals the stored flights' best-two means, per interface.
    let reopened = Study::open(&dir).unwrap();
    for row in &r.table1 {
        let mut times = Vec::new();
        for p in &reopened.participants {
            let fl = p.flights_with(row.interface);
            times.extend(best_flights(&fl, 2).iter().map(|f| f.lap.time_s));
        }
        let m = times.iter().sum::<f64>() / times.len() as f64;
        assert_eq!(row.kept_flights, times.len());
        assert!(
            (row.mean[0] - m).abs() < 1e-9,
            "{:?}: {} vs {m}",
            row.interface,
            row.mean[0]
        );
    }
    // Table II: 7 NASA-TLX rows and 8 UEQ rows; the frustration test recomputed from the answers.
    assert_eq!(r.table2.len(), 15);
    let frus = |i: Interface| {
        reopened
            .participants
            .iter()
            .map(|p| p.answers_for(i).unwrap().tlx.score().unwrap().scales[5])
            .collect::<Vec<f64>>()
    };
    let w = wilcoxon(&frus(Interface::RemoteController), &frus(Interface::Eye));
    let row = r.table2.iter().find(|t| t.score == "frustration").unwrap();
    assert_eq!(row.wilcoxon, w);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("Table I") && md.contains("Table II") && md.contains("frustration"));
}

#[test]
fn study_files_with_nonsense_are_refused_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("gazerace-study-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = gazerace::study::data::StudyConfig {
        flights_per_interface: 2,
        keep_best: 1,
        familiarisation_s: 0.0,
        ..Default::default()
    };
    let study = simulate(&dir, cfg, 2, 3, 2).unwrap();
    assert!(Study::open(&dir).is_ok());
    let pfile = study
        .participant_dir(&study.participants[0].id)
        .join("participant.json");
    let original_p = std::fs::read_to_string(&pfile).unwrap();
    let original_s = std::fs::read_to_string(dir.join("study.json")).unwrap();
    let refused = |what: &str, want: &str| {
        let err = Study::open(&dir).expect_err(what).to_string();
        assert!(err.contains(want), "{what}: {err}");
    };
    let edit_p = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&original_p).unwrap();
        f(&mut v);
        std::fs::write(&pfile, v.to_string()).unwrap();
    };
    let edit_s = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&original_s).unwrap();
        f(&mut v);
        std::fs::write(dir.join("study.json"), v.to_string()).unwrap();
    };
    edit_p(&|v| v["flights"][0]["lap"]["time_s"] = serde_json::json!(-30.0));
    refused("negative lap", "lap time -30");
    edit_p(&|v| v["flights"][0]["lap"]["time_s"] = serde_json::json!(1e308));
    refused("huge lap", "within 3600 s");
    edit_p(&|v| v["order"] = serde_json::json!(["Eye", "Eye"]));
    refused("same interface twice", "two different interfaces");
    edit_p(&|_| {});
    edit_s(&|v| v["keep_best"] = serde_json::json!(0));
    refused("keep none", "keep_best = 0");
    edit_s(&|v| v["keep_best"] = serde_json::json!(10));
    refused("keep more than flown", "keep_best = 10");
    edit_s(&|v| v["flights_per_interface"] = serde_json::json!(0));
    refused("no flights", "flights_per_interface = 0");
    edit_s(&|_| {});
    // A flight's metrics.json gone.
    let flight_dir = pfile.parent().unwrap().join("eye-1");
    let metrics = flight_dir.join("metrics.json");
    let kept = std::fs::read(&metrics).unwrap();
    std::fs::remove_file(&metrics).unwrap();
    refused("missing metrics", "metrics.json is missing");
    std::fs::write(&metrics, kept).unwrap();
    // A participant file deleted: not silently one participant fewer.
    std::fs::remove_file(&pfile).unwrap();
    refused("deleted participant", "participant.json");
    std::fs::write(&pfile, &original_p).unwrap();
    assert!(Study::open(&dir).is_ok());
}
