//! Mutation fuzzing of every parser a user or another program feeds: a real file of each kind
//! is mutated (bytes flipped, cut, numbers swapped for extremes, fields dropped) and parsed;
//! each must give an error or a value, never panic, and within a bounded time.
//!
//! CI runs `GAZERACE_FUZZ_INPUTS` (default 300) inputs per parser; `scripts/fuzz.sh` runs a
//! million and prints the counts.

mod common;

use gazerace::airframe::Airframe;
use gazerace::gaze::Profile;
use gazerace::gaze::source::load_stream;
use gazerace::pilot::{StickBot, StickBotParams};
use gazerace::race::{Replay, read_journal};
use gazerace::rng::Rng;
use gazerace::run::{RunConfig, fly};
use gazerace::settings::Settings;
use gazerace::track::Track;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The most one input may take to be refused or accepted.
const PER_INPUT: Duration = Duration::from_secs(5);

fn inputs() -> usize {
    std::env::var("GAZERACE_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

/// Extremes a careless or hostile file holds.
const NUMBERS: [&str; 12] = [
    "NaN",
    "inf",
    "-inf",
    "1e30",
    "-1e30",
    "1e+20",
    "0",
    "-1",
    "1e-30",
    "3.4e38",
    "18446744073709551615",
    "1000000000",
];

/// One mutant of `base`: 1–4 edits, each a byte flip, a cut, a number swapped for an extreme,
/// a deleted span or a duplicated span.
fn mutate(base: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = base.to_vec();
    for _ in 0..1 + rng.below(4) {
        if v.is_empty() {
            break;
        }
        let at = rng.below(v.len() as u32) as usize;
        match rng.below(5) {
            0 => v[at] ^= 1 << rng.below(8),
            1 => v.truncate(at),
            2 => {
                // Replace the number starting at or after `at` with an extreme.
                let start = (at..v.len()).find(|&i| v[i].is_ascii_digit());
                if let Some(s) = start {
                    let end = (s..v.len())
                        .find(|&i| !(v[i].is_ascii_digit() || b".eE+-".contains(&v[i])))
                        .unwrap_or(v.len());
                    let n = NUMBERS[rng.below(NUMBERS.len() as u32) as usize];
                    v.splice(s..end, n.bytes());
                }
            }
            3 => {
                let end = (at + 1 + rng.below(40) as usize).min(v.len());
                v.drain(at..end);
            }
            _ => {
                let end = (at + 1 + rng.below(40) as usize).min(v.len());
                let span: Vec<u8> = v[at..end].to_vec();
                v.splice(at..at, span);
            }
        }
    }
    v
}

/// Feeds `n` mutants of `base` to `parse` (given the mutant's file); returns (accepted,
/// refused). Panics (failing the test) on a panic or an input over [`PER_INPUT`].
fn fuzz(
    name: &str,
    base: &[u8],
    n: usize,
    dir: &Path,
    parse: impl Fn(&Path) -> bool,
) -> (usize, usize) {
    // `GAZERACE_FUZZ_ONLY=a,b` fuzzes only those parsers (the others are checked unmutated).
    let only = std::env::var("GAZERACE_FUZZ_ONLY").ok();
    let n = match &only {
        Some(list) if !list.split(',').any(|x| x == name) => 0,
        _ => n,
    };
    let mut rng = Rng::new(0xF022 ^ name.len() as u64);
    let path = dir.join(format!("{name}.in"));
    std::fs::write(&path, base).unwrap();
    assert!(parse(&path), "{name}: the unmutated file is accepted");
    let (mut ok, mut refused) = (0, 0);
    for i in 0..n {
        let input = mutate(base, &mut rng);
        std::fs::write(&path, &input).unwrap();
        let t = Instant::now();
        let accepted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(&path)))
            .unwrap_or_else(|_| {
                let keep = dir.join(format!("{name}-panic-{i}.in"));
                std::fs::write(&keep, &input).unwrap();
                panic!("{name}: input {i} panicked (kept in {})", keep.display())
            });
        assert!(
            t.elapsed() < PER_INPUT,
            "{name}: input {i} took {:?}",
            t.elapsed()
        );
        if accepted {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    eprintln!("fuzz {name}: {n} inputs, {ok} accepted, {refused} refused, 0 panics, 0 hangs");
    (ok, refused)
}

fn temp() -> PathBuf {
    let d = std::env::temp_dir().join(format!("gazerace-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_parser_survives_mutated_files() {
    let dir = temp();
    let n = inputs();
    let airframe = Airframe::default_iris();
    let span = airframe.span_m();
    let track_text = std::fs::read("tracks/gazerace.ron").unwrap();
    let track = Track::load(Path::new("tracks/gazerace.ron"), span).unwrap();
    let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 2);
    let cfg = RunConfig {
        max_sim_s: 3.0,
        ..RunConfig::default()
    };
    let replay = fly(&track, &airframe, &mut bot, cfg).replay.unwrap();
    let replay_text = serde_json::to_vec(&replay).unwrap();
    let mut header = replay.clone();
    header.commands.clear();
    header.steps = 0;
    let mut journal = serde_json::to_vec(&header).unwrap();
    journal.push(b'\n');
    journal.extend(
        serde_json::to_vec(&serde_json::json!({"step": replay.steps, "commands": replay.commands}))
            .unwrap(),
    );
    journal.push(b'\n');
    let stream = br#"[{"t_s":0.0,"features":{"r_horizontal":0.45,"r_vertical":0.5,"horizontal":0.45,"vertical":0.0,"openness":0.3,"brow":0.3,"head_yaw":0.0,"head_pitch":0.2,"head_roll":0.0,"face_scale_px":80.0}},{"t_s":0.033,"features":null}]"#;
    let settings = ron::ser::to_string_pretty(&Settings::default(), Default::default()).unwrap();

    fuzz("track", &track_text, n, &dir, |p| {
        let text = String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned();
        Track::from_ron_str(&text, p, span).is_ok()
    });
    fuzz("replay", &replay_text, n, &dir, |p| {
        Replay::load(p).is_ok_and(|r| r.check_flyable_on(&track, &airframe).is_ok())
    });
    fuzz("journal", &journal, n, &dir, |p| read_journal(p).is_ok());
    fuzz("stream", stream, n, &dir, |p| load_stream(p).is_ok());
    fuzz("settings", settings.as_bytes(), n, &dir, |p| {
        Settings::load_or_default(p).1.is_none()
    });
    let profile_path = dir.join("base.profile.json");
    common::synthetic_profile().save(&profile_path).unwrap();
    let profile = std::fs::read(&profile_path).unwrap();
    assert!(Profile::load(&profile_path).is_ok());
    fuzz("profile", &profile, n, &dir, |p| Profile::load(p).is_ok());

    // A study folder: its design and a participant's record, each mutated in place.
    let study_dir = dir.join("study");
    let cfg = gazerace::study::data::StudyConfig {
        flights_per_interface: 1,
        keep_best: 1,
        familiarisation_s: 0.0,
        ..Default::default()
    };
    let study = gazerace::study::simulate(&study_dir, cfg, 1, 5, 1).unwrap();
    let participant = study
        .participant_dir(&study.participants[0].id)
        .join("participant.json");
    for (name, file) in [
        ("study", study_dir.join("study.json")),
        ("participant", participant),
    ] {
        let base = std::fs::read(&file).unwrap();
        fuzz(name, &base, n, &dir, |p| {
            std::fs::copy(p, &file).unwrap();
            gazerace::study::Study::open(&study_dir).is_ok()
        });
        std::fs::write(&file, base).unwrap();
    }
    // Images for the gaze pipeline: a real PNG (a 96×96 crop of the test face, so a million
    // decode in minutes), mutated: cut, flipped bytes, bad CRCs, chunks dropped or doubled.
    let face = image::open("tests/data/astronaut.png").unwrap().to_rgb8();
    let crop = image::imageops::crop_imm(&face, 150, 80, 96, 96).to_image();
    let small = dir.join("small.png");
    crop.save(&small).unwrap();
    let png = std::fs::read(&small).unwrap();
    let as_png = dir.join("image.png");
    fuzz("image", &png, n, &dir, |p| {
        std::fs::copy(p, &as_png).unwrap();
        gazerace::gaze::source::load_image(&as_png).is_ok()
    });
    // The airframe file.
    let airframe_text = std::fs::read("assets/airframes/iris.ron").unwrap();
    fuzz("airframe", &airframe_text, n, &dir, |p| {
        let text = String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned();
        Airframe::from_ron_str(&text, p).is_ok()
    });
    // A recording's metrics.json, as the menu lists it (and checks its replay).
    let data = gazerace::files::DataDir::at(&dir.join("data"));
    let rec_dir = {
        let mut bot = StickBot::new(&track, &airframe, StickBotParams::default(), 3);
        let short = RunConfig {
            max_sim_s: 3.0,
            ..RunConfig::default()
        };
        let outcome = fly(&track, &airframe, &mut bot, short);
        gazerace::game::records::save_attempt(
            &data,
            &outcome,
            gazerace::game::records::AttemptInfo {
                track_file: Path::new("tracks/gazerace.ron"),
                pilot: "fuzz",
                input: "stick-bot",
                started: std::time::SystemTime::UNIX_EPOCH,
                end: gazerace::game::records::AttemptEnd::Abandoned,
                latency_ms: None,
            },
        )
        .unwrap()
    };
    let metrics_file = rec_dir.join("metrics.json");
    let metrics = std::fs::read(&metrics_file).unwrap();
    fuzz("recording", &metrics, n, &dir, |p| {
        std::fs::copy(p, &metrics_file).unwrap();
        gazerace::game::records::listing(&data, &track.name)
            .broken
            .is_empty()
    });
    std::fs::remove_dir_all(&dir).ok();
}
