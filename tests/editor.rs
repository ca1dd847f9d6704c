//! The track editor's ops, as the editor screen's mouse and buttons produce them: a scripted
//! sequence builds a track, it is saved as commented RON that loads back identical, the real
//! `gazerace track check` accepts it and `gazerace bench --pilot stick-bot` flies it; undo and
//! redo round-trip; and an existing file is not replaced unasked.

use gazerace::airframe::Airframe;
use gazerace::track::edit::{EditError, EditOp, Item, TrackEditor};
use gazerace::track::{ObstacleShape, Track};
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gazerace-editor-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What a person does in the editor, in the ops its screen sends: three more gates placed by
/// double-click and turned by their handles, one dragged, a pillar, the first gate flown a
/// second time at the end, the start pad turned.
fn script() -> Vec<EditOp> {
    let mut ops = vec![
        EditOp::Rename("Editor loop".into()),
        EditOp::AddGate {
            at: [22.0, 6.0],
            heading_deg: 0.0,
        },
        EditOp::Rotate {
            item: Item::Gate(2),
            heading_deg: 90.0,
        },
        EditOp::AddGate {
            at: [14.0, 12.0],
            heading_deg: 0.0,
        },
        EditOp::Rotate {
            item: Item::Gate(3),
            heading_deg: 180.0,
        },
        EditOp::AddGate {
            at: [3.0, 9.0],
            heading_deg: 0.0,
        },
        EditOp::Rotate {
            item: Item::Gate(4),
            heading_deg: 250.0,
        },
        EditOp::AddObstacle {
            at: [14.0, 6.0],
            shape: ObstacleShape::Pillar {
                radius_m: 0.8,
                height_m: 5.0,
            },
        },
    ];
    // A drag of g2 a little north and up (as the mouse sends it: many small moves).
    for k in 1..=10 {
        ops.push(EditOp::Move {
            item: Item::Gate(1),
            to: [14.0, 0.1 * k as f32, 1.5 + 0.05 * k as f32],
        });
    }
    ops.push(EditOp::Rotate {
        item: Item::Start,
        heading_deg: 5.0,
    });
    ops
}

#[test]
fn a_scripted_track_is_saved_checked_and_flown_by_the_stick_bot() {
    let dir = tmp("flown");
    let a = Airframe::default_iris();
    let mut e = TrackEditor::new_track("x");
    let blank = e.track().clone();
    let mut steps = Vec::new();
    for op in script() {
        e.apply(op).unwrap();
        steps.push(e.track().clone());
    }
    e.end_drag();
    let built = e.track().clone();
    assert_eq!(built.gates.len(), 5);
    assert_eq!(built.gates[1].center, [14.0, 1.0, 2.0]);
    // Undo all the way back and redo all the way forward: the same tracks, in order.
    let mut undone = 0;
    while e.undo() {
        undone += 1;
    }
    assert_eq!(e.track(), &blank);
    // The ten moves of the drag are one step.
    assert_eq!(undone, script().len() - 9);
    while e.redo() {}
    assert_eq!(e.track(), &built);
    assert!(steps.contains(&built));

    // Saved → loaded is identical, the file is commented.
    let path = TrackEditor::file_for(&dir, "editor-loop").unwrap();
    e.save(&path, false).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("// Editor loop — made in the GazeRace track editor"));
    let back = Track::load(&path, a.span_m()).unwrap();
    assert_eq!(back, built);

    // The real command line accepts it and the stick bot flies it.
    let bin = env!("CARGO_BIN_EXE_gazerace");
    let check = Command::new(bin)
        .args(["track", "check"])
        .arg(&path)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&check.stdout).into_owned()
        + &String::from_utf8_lossy(&check.stderr);
    assert!(check.status.success(), "{said}");
    assert!(said.contains("ok: \"Editor loop\", 5 gates"), "{said}");
    let json = dir.join("bench.json");
    let bench = Command::new(bin)
        .args(["bench", "--pilot", "stick-bot", "--seeds", "3", "--track"])
        .arg(&path)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&bench.stdout).into_owned()
        + &String::from_utf8_lossy(&bench.stderr);
    assert!(bench.status.success(), "{said}");
    assert!(said.contains("laps completed: 3/3"), "{said}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn an_existing_file_is_not_replaced_unless_asked() {
    let dir = tmp("replace");
    let path = dir.join("taken.ron");
    std::fs::write(&path, "// someone's track\n").unwrap();
    let mut e = TrackEditor::new_track("mine");
    assert_eq!(e.save(&path, false), Err(EditError::Exists(path.clone())));
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "// someone's track\n"
    );
    e.save(&path, true).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().contains("\"mine\""));
    let _ = std::fs::remove_dir_all(dir);
}
