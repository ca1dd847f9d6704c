//! The `gazerace` binary: `track check`, `bench` and `render`, end to end.

use std::path::PathBuf;
use std::process::Command;

fn gazerace() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gazerace"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gazerace-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn track_check_prints_the_shortest_path() {
    let out = gazerace()
        .args(["track", "check", "tracks/gazerace.ron"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("shortest flyable path"), "{text}");
}

#[test]
fn track_check_fails_with_path_line_col() {
    let dir = tmp("broken");
    let f = dir.join("broken.ron");
    std::fs::write(
        &f,
        "Track(\n  name: \"x\",\n  bounds: (min: (0.0, 0.0, 0.0) max: (1.0, 1.0, 1.0)),\n)",
    )
    .unwrap();
    let out = gazerace()
        .arg("track")
        .arg("check")
        .arg(&f)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with(&format!("{}:3:", f.display())), "{err}");
}

#[test]
fn bench_writes_json_csv_and_a_replay_that_replays() {
    let dir = tmp("bench");
    let json = dir.join("bench.json");
    let out = gazerace()
        .args([
            "bench",
            "--track",
            "tracks/gazerace.ron",
            "--pilot",
            "stick-bot",
            "--pilot",
            "gaze-bot",
            "--seeds",
            "2",
        ])
        .arg("--json")
        .arg(&json)
        .arg("--csv")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "pilot: stick-bot",
        "pilot: gaze-bot",
        "Time, s",
        "Path length, m",
        "Maximal velocity, m/s",
        "real time",
    ] {
        assert!(table.contains(needle), "missing {needle}: {table}");
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        for key in [
            "seed",
            "pilot",
            "laps",
            "trajectory_hash",
            "sim_seconds",
            "wall_seconds",
            "realtime_factor",
        ] {
            assert!(!r[key].is_null(), "{key} missing in {r}");
        }
        let lap = &r["laps"][0];
        for key in [
            "time_s",
            "path_length_m",
            "avg_speed_mps",
            "max_speed_mps",
            "gates_passed",
            "gates_missed",
            "collisions",
            "crashed",
        ] {
            assert!(!lap[key].is_null(), "{key} missing in {lap}");
        }
    }
    let csv = std::fs::read_to_string(dir.join("stick-bot-seed1.csv")).unwrap();
    assert!(csv.starts_with("t_s,x_m,y_m,z_m,"));
    assert!(csv.lines().count() > 100);
    // The replay flies again to the same hash; the bench says so and exits 0.
    let replay = dir.join("stick-bot-seed1.replay.json");
    let out = gazerace()
        .args(["bench", "--track", "tracks/gazerace.ron", "--pilot"])
        .arg(format!("replay:{}", replay.display()))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && text.contains("identical"), "{text}");
    // A replay on another track is refused.
    let out = gazerace()
        .args(["bench", "--track", "tracks/figure-eight.ron", "--pilot"])
        .arg(format!("replay:{}", replay.display()))
        .output()
        .unwrap();
    assert!(!out.status.success());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_replays_a_bench_run_into_png_frames() {
    let dir = tmp("render");
    let out = gazerace()
        .args(["bench", "--pilot", "stick-bot", "--seeds", "1", "--csv"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = dir.join("chase.png");
    let out = gazerace()
        .args([
            "render", "--camera", "chase", "--at", "10", "--size", "320x240", "--replay",
        ])
        .arg(dir.join("stick-bot-seed1.replay.json"))
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success()
        && stderr.contains("no graphics adapter")
        && std::env::var_os("CI").is_none()
    {
        eprintln!("skipping: {stderr}");
        return;
    }
    assert!(out.status.success(), "{stderr}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("t = 10.00 s"), "{text}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");

    // Bad input gets a message and exit 1, never a panic.
    for bad in [["--size", "0x240"], ["--pose", "1,2"]] {
        let out = gazerace()
            .arg("render")
            .args(bad)
            .arg("--out")
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{bad:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

#[test]
fn a_sweep_run_as_three_shards_and_merged_is_the_unsharded_run() {
    let dir = tmp("sweep");
    let sweep = dir.join("sweep.ron");
    let tracks = std::env::current_dir().unwrap().join("tracks/gazerace.ron");
    std::fs::write(
        &sweep,
        format!(
            "Sweep(tracks: [{tracks:?}], generated: Some((first_seed: 4, count: 1)), \
             pilots: [\"stick-bot\", \"gaze-bot\"], seeds: 2, misclassification: [0.05, 0.2])"
        ),
    )
    .unwrap();
    let run = |extra: &[&str], json: &PathBuf| {
        let out = gazerace()
            .arg("bench")
            .arg("--sweep")
            .arg(&sweep)
            .args(extra)
            .arg("--json")
            .arg(json)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let whole = dir.join("whole.json");
    let table = run(&[], &whole);
    // 2 tracks × (stick + gaze at 2 rates) × 2 seeds.
    assert!(table.contains("sweep: 12 runs"), "{table}");
    let parts: Vec<PathBuf> = (1..=3)
        .map(|k| dir.join(format!("part-{k}.json")))
        .collect();
    for (k, p) in parts.iter().enumerate() {
        run(&["--shard", &format!("{}/3", k + 1)], p);
    }
    let merged = dir.join("merged.json");
    let merge = |parts: &[&PathBuf]| {
        gazerace()
            .args(["bench", "merge"])
            .arg(&merged)
            .args(parts)
            .output()
            .unwrap()
    };
    let out = merge(&[&parts[2], &parts[0], &parts[1]]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&merged).unwrap(),
        "the merged shards differ from the unsharded run"
    );
    // A missing or doubled shard is refused, saying which.
    let out = merge(&[&parts[0], &parts[1]]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 3/3 missing"));
    let out = merge(&[&parts[0], &parts[0], &parts[1]]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("given twice"));
}

#[test]
fn gaze_exits_non_zero_on_an_input_it_cannot_use_and_zero_on_a_face_it_does_not_find() {
    let dir = std::env::temp_dir().join(format!("gazerace-cli-gaze-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let empty = dir.join("empty.png");
    std::fs::write(&empty, b"").unwrap();
    let truncated = dir.join("truncated.png");
    let png = std::fs::read("tests/data/astronaut.png").unwrap();
    std::fs::write(&truncated, &png[..png.len() / 3]).unwrap();
    let stream = dir.join("stream.json");
    std::fs::write(&stream, r#"[{"t_s": 0.0, "features": null}]"#).unwrap();
    let grey = dir.join("grey.png");
    image::RgbImage::from_pixel(64, 48, image::Rgb([128, 128, 128]))
        .save(&grey)
        .unwrap();
    let run = |p: &std::path::Path| {
        gazerace()
            .args(["gaze", "--engine", "tract", "--input"])
            .arg(p)
            .output()
            .unwrap()
    };
    for bad in [&empty, &truncated] {
        let out = run(bad);
        assert_eq!(out.status.code(), Some(1), "{}", bad.display());
        assert!(String::from_utf8_lossy(&out.stderr).contains("could not be read"));
    }
    let out = run(&stream);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gaze-input"));
    let out = run(&grey);
    assert!(out.status.success(), "no face is a reading, not an error");
    assert!(String::from_utf8_lossy(&out.stdout).contains("no face"));
    std::fs::remove_dir_all(&dir).ok();
}
