//! Track loading and every semantic check of `gazerace track check`.

use gazerace::airframe::Airframe;
use gazerace::plan::shortest_path;
use gazerace::track::{Track, TrackError, TrackProblem};
use std::path::Path;

fn span() -> f32 {
    Airframe::default_iris().span_m()
}

/// A valid two-gate track; `edit` rewrites parts of its text.
fn base() -> String {
    r#"Track(
    name: "T",
    bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),
    start: (position: (0.0, 0.0, 0.0), heading_deg: 0.0),
    gates: [
        (id: "a", center: (5.0, 0.0, 1.5), heading_deg: 0.0),
        (id: "b", center: (12.0, 0.0, 2.0), heading_deg: 0.0),
    ],
    order: [Forward("a"), Forward("b")],
)"#
    .to_string()
}

fn problems(text: &str) -> Vec<TrackProblem> {
    match Track::from_ron_str(text, Path::new("t.ron"), span()) {
        Ok(_) => vec![],
        Err(TrackError::Invalid { problems, .. }) => problems,
        Err(e) => panic!("unexpected error: {e}"),
    }
}

#[test]
fn shipped_tracks_are_valid() {
    for f in ["tracks/gazerace.ron", "tracks/figure-eight.ron"] {
        Track::load(Path::new(f), span()).unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(problems(&base()).is_empty());
}

#[test]
fn gazerace_track_is_the_papers_seven_gates_and_about_58_m() {
    let t = Track::load(Path::new("tracks/gazerace.ron"), span()).unwrap();
    assert_eq!(t.gates.len(), 7);
    assert!(t.gates.iter().all(|g| (g.opening_m - 1.4).abs() < 1e-6));
    let sp = shortest_path(&t, &Airframe::default_iris());
    assert!(
        (55.0..=60.0).contains(&sp.length_m),
        "shortest path {} m",
        sp.length_m
    );
    // Heights and headings vary: all four axes are needed.
    let zs: Vec<f32> = t.gates.iter().map(|g| g.center[2]).collect();
    assert!(
        zs.iter().cloned().fold(f32::MIN, f32::max) - zs.iter().cloned().fold(f32::MAX, f32::min)
            > 1.5
    );
    let turn = t
        .gates
        .windows(2)
        .map(|w| (w[1].heading_deg - w[0].heading_deg).abs())
        .fold(0.0, f32::max);
    assert!(turn >= 45.0);
}

#[test]
fn shortest_path_of_a_straight_line_is_the_distance() {
    // Start at (0,0,1.5) and a gate straight ahead at x = 10: the path is 10 m plus the
    // straight run through the gate.
    let t = base().replace(
        "(0.0, 0.0, 0.0), heading_deg: 0.0)",
        "(0.0, 0.0, 1.5), heading_deg: 0.0)",
    );
    let t = t.replace(
        r#"order: [Forward("a"), Forward("b")]"#,
        r#"order: [Forward("a")]"#,
    );
    let track = Track::from_ron_str(&t, Path::new("t.ron"), span()).unwrap();
    let r = span() / 2.0;
    let sp = shortest_path(&track, &Airframe::default_iris());
    let run = 0.05 + r;
    // The runs keep a centimetre more than the clearance from their own gate.
    assert!((sp.length_m - (5.0 + run)).abs() < 0.03, "{}", sp.length_m);
}

#[test]
fn syntax_error_reports_path_line_col() {
    let text = base().replace(
        "heading_deg: 0.0),\n        (id: \"b\"",
        "heading_deg: 0.0,\n        (id: \"b\"",
    );
    let e = Track::from_ron_str(&text, Path::new("tracks/broken.ron"), span()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(&e, TrackError::Syntax(s) if s.line >= 6), "{msg}");
    assert!(msg.starts_with("tracks/broken.ron:"), "{msg}");
    let parts: Vec<&str> = msg.splitn(4, ':').collect();
    assert!(
        parts[1].parse::<usize>().is_ok() && parts[2].parse::<usize>().is_ok(),
        "{msg}"
    );
}

#[test]
fn unknown_field_is_a_syntax_error() {
    let text = base().replace("name: \"T\",", "name: \"T\", colour: 3,");
    assert!(matches!(
        Track::from_ron_str(&text, Path::new("t.ron"), span()),
        Err(TrackError::Syntax(_))
    ));
}

#[test]
fn missing_file_is_an_io_error() {
    assert!(matches!(
        Track::load(Path::new("tracks/none.ron"), span()),
        Err(TrackError::Io { .. })
    ));
}

#[test]
fn overlapping_gates() {
    let p = problems(&base().replace("(12.0, 0.0, 2.0)", "(5.05, 0.3, 1.6)"));
    assert!(
        p.contains(&TrackProblem::GatesOverlap("a".into(), "b".into())),
        "{p:?}"
    );
}

#[test]
fn start_inside_a_gate() {
    let p = problems(&base().replace(
        "(0.0, 0.0, 0.0), heading_deg",
        "(5.0, 0.0, 0.9), heading_deg",
    ));
    assert!(
        p.contains(&TrackProblem::StartInsideGate("a".into())),
        "{p:?}"
    );
}

#[test]
fn start_outside_bounds() {
    let p = problems(&base().replace(
        "(0.0, 0.0, 0.0), heading_deg",
        "(-9.0, 0.0, 0.0), heading_deg",
    ));
    assert!(p.contains(&TrackProblem::StartOutOfBounds), "{p:?}");
}

#[test]
fn gate_outside_bounds() {
    let p = problems(&base().replace("(12.0, 0.0, 2.0)", "(12.0, 0.0, 5.8)"));
    assert!(
        p.contains(&TrackProblem::GateOutOfBounds("b".into())),
        "{p:?}"
    );
}

#[test]
fn empty_order() {
    let p = problems(&base().replace(r#"order: [Forward("a"), Forward("b")]"#, "order: []"));
    assert!(p.contains(&TrackProblem::EmptyOrder), "{p:?}");
}

#[test]
fn order_names_a_missing_gate() {
    let p = problems(&base().replace(r#"Forward("b")]"#, r#"Reverse("zz")]"#));
    assert!(
        p.contains(&TrackProblem::UnknownGate {
            index: 1,
            id: "zz".into()
        }),
        "{p:?}"
    );
}

#[test]
fn opening_too_small_for_the_airframe() {
    let p = problems(&base().replace(
        "(5.0, 0.0, 1.5), heading_deg: 0.0)",
        "(5.0, 0.0, 1.5), heading_deg: 0.0, opening_m: 0.5)",
    ));
    assert!(
        p.iter()
            .any(|x| matches!(x, TrackProblem::OpeningTooSmall { gate, .. } if gate == "a")),
        "{p:?}"
    );
}

#[test]
fn duplicate_ids_and_bad_numbers() {
    let p = problems(&base().replace(r#"(id: "b""#, r#"(id: "a""#));
    assert!(
        p.contains(&TrackProblem::DuplicateGateId("a".into())),
        "{p:?}"
    );
    let p = problems(&base().replace("max: (20.0, 5.0, 6.0)", "max: (-20.0, 5.0, 6.0)"));
    assert!(
        p.iter().any(|x| matches!(x, TrackProblem::BadNumber(_))),
        "{p:?}"
    );
}

#[test]
fn every_problem_is_reported_with_the_path() {
    let text = base()
        .replace("(12.0, 0.0, 2.0)", "(5.05, 0.3, 1.6)")
        .replace(r#"Forward("b")]"#, r#"Forward("zz")]"#);
    let e = Track::from_ron_str(&text, Path::new("x/t.ron"), span()).unwrap_err();
    let msg = e.to_string();
    assert_eq!(msg.lines().count(), 2, "{msg}");
    assert!(msg.lines().all(|l| l.starts_with("x/t.ron: ")), "{msg}");
}
