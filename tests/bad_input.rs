//! Files a careless or hostile user hands in: each nonsensical case is refused with a message
//! that names the file and what is wrong, never a panic, a hang or a silent default.

mod common;

use gazerace::airframe::Airframe;
use gazerace::gaze::GazeError;
use gazerace::gaze::source::load_stream;
use gazerace::pilot::{StickBot, StickBotParams};
use gazerace::race::{RecordError, Replay, ReplayMismatch};
use gazerace::run::{RunConfig, fly};
use gazerace::track::Track;
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gazerace-bad-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const FEATURES: &str = r#"{"r_horizontal":0.45,"r_vertical":0.5,"horizontal":0.45,"vertical":0.0,"openness":0.3,"brow":0.3,"head_yaw":0.0,"head_pitch":0.2,"head_roll":0.0,"face_scale_px":80.0}"#;

#[test]
fn sample_streams_with_impossible_times_or_features_are_refused() {
    let dir = temp("streams");
    let good = format!(r#"[{{"t_s":0.0,"features":{FEATURES}}},{{"t_s":0.033,"features":null}}]"#);
    let path = dir.join("good.json");
    std::fs::write(&path, &good).unwrap();
    assert_eq!(load_stream(&path).unwrap().len(), 2);
    let cases = [
        (
            "huge-time",
            r#"[{"t_s": 1e+20, "features": null}]"#.to_string(),
            "t_s",
        ),
        (
            "negative-time",
            r#"[{"t_s": -1e30, "features": null}]"#.to_string(),
            "t_s",
        ),
        ("empty", "[]".to_string(), "no samples"),
        (
            "no-features-key",
            r#"[{"t_s": 0.0}]"#.to_string(),
            "features",
        ),
        (
            "back-in-time",
            r#"[{"t_s": 1.0, "features": null}, {"t_s": 0.5, "features": null}]"#.to_string(),
            "goes back",
        ),
        (
            "huge-feature",
            format!(
                r#"[{{"t_s":0.0,"features":{}}}]"#,
                FEATURES.replace("0.45,\"r_v", "1e30,\"r_v")
            ),
            "r_horizontal",
        ),
        (
            "huge-head",
            format!(
                r#"[{{"t_s":0.0,"features":{}}}]"#,
                FEATURES.replace("\"head_yaw\":0.0", "\"head_yaw\":1e30")
            ),
            "head_yaw",
        ),
        (
            "beyond-f32",
            format!(
                r#"[{{"t_s":0.0,"features":{}}}]"#,
                FEATURES.replace("\"head_yaw\":0.0", "\"head_yaw\":1e39")
            ),
            "out of range",
        ),
        (
            "no-face-size",
            format!(
                r#"[{{"t_s":0.0,"features":{}}}]"#,
                FEATURES.replace("80.0", "0.0")
            ),
            "face_scale_px",
        ),
    ];
    for (name, text, says) in cases {
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, &text).unwrap();
        match load_stream(&path) {
            Err(e @ GazeError::Stream { .. }) => {
                let m = e.to_string();
                assert!(m.contains(says) && m.contains(name), "{name}: {m}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A real replay of a short run, as JSON.
fn replay_json() -> (serde_json::Value, Track, Airframe) {
    let a = Airframe::default_iris();
    let t = Track::load(Path::new("tracks/gazerace.ron"), a.span_m()).unwrap();
    let mut bot = StickBot::new(&t, &a, StickBotParams::default(), 3);
    let cfg = RunConfig {
        max_sim_s: 4.0,
        ..RunConfig::default()
    };
    let replay = fly(&t, &a, &mut bot, cfg).replay.unwrap();
    (serde_json::to_value(&replay).unwrap(), t, a)
}

#[test]
fn replays_with_rates_steps_or_laps_the_sim_cannot_run_are_refused() {
    let dir = temp("replays");
    let (good, track, airframe) = replay_json();
    let path = dir.join("good.replay.json");
    std::fs::write(&path, good.to_string()).unwrap();
    let loaded = Replay::load(&path).unwrap();
    assert_eq!(loaded.check_flyable_on(&track, &airframe), Ok(()));
    let last_step = loaded.commands.last().unwrap().0;
    let cases: Vec<(&str, serde_json::Value, &str)> = vec![
        (
            "rate-1e9",
            serde_json::json!(1_000_000_000u32),
            "physics_rate_hz",
        ),
        ("rate-0", serde_json::json!(0), "physics_rate_hz"),
        ("rate-399", serde_json::json!(399), "physics_rate_hz"),
    ];
    let mut all = Vec::new();
    for (name, v, says) in cases {
        let mut j = good.clone();
        j["physics_rate_hz"] = v;
        all.push((name, j, says));
    }
    for (name, v) in [("steps-0", 0u64), ("steps-max", u64::MAX - 1)] {
        let mut j = good.clone();
        j["steps"] = serde_json::json!(v);
        all.push((name, j, "steps"));
    }
    let mut j = good.clone();
    j["steps"] = serde_json::json!(last_step);
    all.push(("commands-after-the-end", j, "after the run"));
    let mut j = good.clone();
    j["laps"] = serde_json::json!(0);
    all.push(("laps-0", j, "laps"));
    for (name, j, says) in all {
        let path = dir.join(format!("{name}.replay.json"));
        std::fs::write(&path, j.to_string()).unwrap();
        match Replay::load(&path) {
            Err(e @ RecordError::Corrupt { .. }) => {
                let m = e.to_string();
                assert!(m.contains(says) && m.contains(name), "{name}: {m}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    // A zeroed airframe hash loads (it is a well-formed file) but is refused for flying.
    let mut j = good.clone();
    j["airframe_hash"] = serde_json::json!("0000000000000000");
    let path = dir.join("zero-airframe.replay.json");
    std::fs::write(&path, j.to_string()).unwrap();
    let r = Replay::load(&path).unwrap();
    assert_eq!(
        r.check_flyable_on(&track, &airframe),
        Err(ReplayMismatch::OtherAirframe)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tracks_with_numbers_outside_their_physical_range_are_refused_by_field() {
    let base = std::fs::read_to_string("tracks/gazerace.ron").unwrap();
    let span = Airframe::default_iris().span_m();
    assert!(Track::from_ron_str(&base, Path::new("base.ron"), span).is_ok());
    let tower = r#"(name: "tower", center: (11.0, 9.0, 3.0), shape: Pillar(radius_m: 1.0, height_m: 6.0)),"#;
    let with_wind = |w: &str| {
        base.replace(
            "    obstacles: [",
            &format!("    wind: Some({w}),\n    obstacles: ["),
        )
    };
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "wind-nan",
            with_wind("(mean_mps: (NaN, 0.0, 0.0))"),
            "mean_mps",
        ),
        (
            "wind-huge",
            with_wind("(mean_mps: (1e30, 0.0, 0.0))"),
            "mean_mps",
        ),
        ("gust-inf", with_wind("(gust_sd_mps: inf)"), "gust_sd_mps"),
        (
            "gust-negative",
            with_wind("(gust_sd_mps: -1.0)"),
            "gust_sd_mps",
        ),
        (
            "gust-time-0",
            with_wind("(gust_sd_mps: 1.0, gust_time_s: 0.0)"),
            "gust_time_s",
        ),
        (
            "gust-time-neg",
            with_wind("(gust_sd_mps: 1.0, gust_time_s: -2.0)"),
            "gust_time_s",
        ),
        (
            "bounds-max",
            base.replace("max: (30.0, 26.0, 8.0)", "max: (3.4e38, 26.0, 8.0)"),
            "bounds",
        ),
        (
            "bounds-1e30",
            base.replace("min: (-8.0, -8.0, 0.0)", "min: (-1e30, -8.0, 0.0)"),
            "bounds",
        ),
        (
            "start-at-ceiling",
            base.replace("position: (0.0, 0.0, 0.0)", "position: (0.0, 0.0, 8.0)"),
            "ceiling",
        ),
        (
            "obstacle-far",
            base.replace(
                tower,
                &tower.replace("(11.0, 9.0, 3.0)", "(1e30, 9.0, 3.0)"),
            ),
            "tower",
        ),
        (
            "obstacle-underground",
            base.replace(
                tower,
                &tower.replace("(11.0, 9.0, 3.0)", "(11.0, 9.0, -50.0)"),
            ),
            "above the ground",
        ),
        (
            "obstacle-outside",
            base.replace(
                tower,
                &tower.replace("(11.0, 9.0, 3.0)", "(100.0, 9.0, 3.0)"),
            ),
            "inside the bounds",
        ),
        (
            "obstacle-tiny",
            base.replace(tower, &tower.replace("radius_m: 1.0", "radius_m: 1e-30")),
            "sizes",
        ),
        (
            "obstacle-nan-heading",
            base.replace(
                tower,
                &tower.replace(
                    "center: (11.0, 9.0, 3.0),",
                    "center: (11.0, 9.0, 3.0), heading_deg: NaN,",
                ),
            ),
            "heading",
        ),
        (
            "gate-thin",
            base.replace(
                "(id: \"g1\", center: (6.0, 0.0, 1.5), heading_deg: 0.0)",
                "(id: \"g1\", center: (6.0, 0.0, 1.5), heading_deg: 0.0, depth_m: 1e-30)",
            ),
            "depth",
        ),
        (
            "gate-heading",
            base.replace("heading_deg: 10.0", "heading_deg: 1e30"),
            "heading",
        ),
        (
            "gate-no-id",
            base.replace("(id: \"g7\"", "(id: \"\"")
                .replace("Forward(\"g7\")", "Forward(\"\")"),
            "id must not be empty",
        ),
        (
            "no-name",
            base.replace("name: \"GazeRace\"", "name: \"\""),
            "name",
        ),
    ];
    for (name, text, says) in cases {
        assert_ne!(text, base, "{name}: the mutation applies");
        match Track::from_ron_str(&text, Path::new(&format!("{name}.ron")), span) {
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains(says) && m.contains(name), "{name}: {m}");
            }
            Ok(_) => panic!("{name}: accepted"),
        }
    }
}

#[test]
fn profiles_that_cannot_fly_are_refused_by_action_and_field() {
    use gazerace::control::GazeAction;
    use gazerace::gaze::Profile;
    let dir = temp("profiles");
    let good = common::synthetic_profile();
    let path = dir.join("good.profile.json");
    good.save(&path).unwrap();
    assert!(Profile::load(&path).is_ok());
    type Edit = Box<dyn Fn(&mut Profile)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "no-raise",
            Box::new(|p| p.actions.retain(|s| s.action != GazeAction::Raise)),
            "no `raise`",
        ),
        (
            "duplicate",
            Box::new(|p| {
                let left = p.actions[1].clone();
                p.actions.push(left);
            }),
            "`left` appears twice",
        ),
        (
            "zero-sd",
            Box::new(|p| p.actions[2].sd = [0.0; 4]),
            "every frame was the same",
        ),
        (
            "negative-sd",
            Box::new(|p| p.actions[2].sd[1] = -0.01),
            "sd -0.01",
        ),
        (
            "huge-mean",
            Box::new(|p| p.actions[0].mean[0] = 1e30),
            "mean 1000000000000000000",
        ),
        (
            "zero-frames",
            Box::new(|p| p.actions[3].frames = 0),
            "frames 0",
        ),
        (
            "face-scale",
            Box::new(|p| p.face_scale_px = -5.0),
            "face_scale_px -5",
        ),
        (
            "pose",
            Box::new(|p| p.neutral_head_rad[0] = 10.0),
            "neutral_head 10 rad",
        ),
        (
            "all-the-same",
            Box::new(|p| {
                let m = p.actions[0].mean;
                for s in &mut p.actions {
                    s.mean = m;
                }
            }),
            "all look the same",
        ),
    ];
    for (name, edit, want) in cases {
        let mut p = good.clone();
        edit(&mut p);
        let path = dir.join(format!("{name}.profile.json"));
        p.save(&path).unwrap();
        let err = Profile::load(&path).expect_err(name).to_string();
        assert!(
            err.contains(&format!("{name}.profile.json")),
            "{name}: {err}"
        );
        assert!(err.contains(want), "{name}: {err}");
    }
    // A head pose of 1e39 in the file (beyond f32) is refused too.
    let text = std::fs::read_to_string(&path).unwrap();
    let huge = dir.join("huge-pose.profile.json");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut v = v;
    v["neutral_head"] = serde_json::json!([1e39, 0.0, 0.0]);
    std::fs::write(&huge, v.to_string()).unwrap();
    assert!(Profile::load(&huge).is_err());
}

#[test]
fn a_calibration_on_identical_frames_is_not_saved_and_exits_non_zero() {
    let dir = temp("identical");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let image = std::fs::read("tests/data/astronaut.png").unwrap();
    for k in 0..60 {
        std::fs::write(frames.join(format!("f{k:02}.png")), &image).unwrap();
    }
    let profiles = dir.join("profiles");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gazerace"))
        .args([
            "calibrate",
            "--user",
            "still",
            "--engine",
            "tract",
            "--settle",
            "0",
        ])
        .args(["--frames-per-action", "5", "--input"])
        .arg(&frames)
        .arg("--profiles")
        .arg(&profiles)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("calibration not saved") && stderr.contains("all look the same"),
        "{stderr}"
    );
    assert!(!profiles.join("still.profile.json").exists());
}
