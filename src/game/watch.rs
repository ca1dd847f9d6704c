//! Track hot-reload: polls a track file's modification time and reloads it when it changes.

use crate::track::{Track, TrackError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// How often the file is looked at.
const POLL_EVERY: Duration = Duration::from_millis(400);

/// Watches one track file.
pub struct TrackWatcher {
    path: PathBuf,
    modified: Option<SystemTime>,
    next_poll: Instant,
}

impl TrackWatcher {
    /// Watches `path`, taking its current state as seen.
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_owned(),
            modified: mtime(path),
            next_poll: Instant::now() + POLL_EVERY,
        }
    }

    /// The watched file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// When the file changed since the last look, the result of loading it again.
    pub fn poll(&mut self, airframe_span_m: f32) -> Option<Result<Track, TrackError>> {
        let now = Instant::now();
        if now < self.next_poll {
            return None;
        }
        self.next_poll = now + POLL_EVERY;
        let m = mtime(&self.path);
        if m == self.modified {
            return None;
        }
        self.modified = m;
        Some(Track::load(&self.path, airframe_span_m))
    }
}

fn mtime(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_reloads_and_a_broken_edit_reports_its_position() {
        let dir = std::env::temp_dir().join(format!("gazerace-watch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.ron");
        let good = |x: f32| {
            format!(
                "Track(name: \"t\", bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),\n\
                 start: (position: (0.0, 0.0, 0.0)), gates: [(id: \"a\", center: ({x}, 0.0, 1.5))],\n\
                 order: [Forward(\"a\")])"
            )
        };
        std::fs::write(&path, good(5.0)).unwrap();
        let mut w = TrackWatcher::new(&path);
        w.next_poll = Instant::now();
        assert!(w.poll(0.5).is_none(), "unchanged");
        // Modification times can be coarse: move the file's time on explicitly.
        let later = |secs| {
            let f = std::fs::File::options().write(true).open(&path).unwrap();
            f.set_modified(SystemTime::now() + Duration::from_secs(secs))
                .unwrap();
        };
        std::fs::write(&path, good(8.0)).unwrap();
        later(5);
        w.next_poll = Instant::now();
        let t = w.poll(0.5).expect("changed").expect("valid");
        assert_eq!(t.gates[0].center[0], 8.0);
        std::fs::write(&path, "Track(\n  name: \"t\",\n  bounds: oops,\n)").unwrap();
        later(10);
        w.next_poll = Instant::now();
        let e = w.poll(0.5).expect("changed").expect_err("broken");
        assert!(e.to_string().contains("t.ron:3:"), "{e}");
    }
}
