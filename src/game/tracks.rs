//! The tracks the menu offers: every `.ron` file of the tracks folder (plus one given on the
//! command line), each loaded or with the reason it failed; the selection; the hot-reload of
//! the selected file; and the menu's backdrop (the selected track from above, without the
//! drone: the start moment only places the camera), computed once per selection or reload
//! rather than every frame.

use super::watch::TrackWatcher;
use crate::airframe::Airframe;
use crate::render::{MAX_GATES, RenderError};
use crate::scene::Moment;
use crate::track::{Track, TrackError};
use std::path::{Path, PathBuf};

/// A track the menu offers: its file and, once loaded, the track or why it failed.
pub struct TrackEntry {
    /// The file.
    pub path: PathBuf,
    /// The track, or why it did not load (its message reads `path:line:col: …`).
    pub loaded: Result<Track, TrackError>,
}

/// The menu's tracks, the selection and the file watched for edits.
pub struct Tracks {
    entries: Vec<TrackEntry>,
    selected: usize,
    watcher: Option<TrackWatcher>,
    reload_pending: bool,
    backdrop: Option<Moment>,
}

impl Tracks {
    /// Lists `dir`'s tracks (sorted) and `extra`, selects `want` if it is among them (else
    /// `gazerace.ron`, else the first) and watches the selection.
    pub fn load(
        dir: &Path,
        extra: Option<&Path>,
        want: Option<&Path>,
        airframe: &Airframe,
    ) -> Self {
        let entries = list_tracks(dir, extra, airframe);
        let selected = want
            .and_then(|w| entries.iter().position(|t| same_file(&t.path, w)))
            .or_else(|| {
                entries
                    .iter()
                    .position(|t| t.path.file_stem().is_some_and(|s| s == "gazerace"))
            })
            .unwrap_or(0);
        let watcher = entries.get(selected).map(|t| TrackWatcher::new(&t.path));
        let mut tracks = Self {
            entries,
            selected,
            watcher,
            reload_pending: false,
            backdrop: None,
        };
        tracks.refresh_backdrop(airframe);
        tracks
    }

    /// Every track offered, in menu order.
    pub fn entries(&self) -> &[TrackEntry] {
        &self.entries
    }

    /// The index of the selected track in [`Tracks::entries`].
    pub fn selected_index(&self) -> usize {
        self.selected
    }

    /// The selected track, if it loaded.
    pub fn selected(&self) -> Option<&Track> {
        self.entries
            .get(self.selected)
            .and_then(|t| t.loaded.as_ref().ok())
    }

    /// The selected track's file, if there is any track.
    pub fn selected_path(&self) -> Option<&Path> {
        self.entries.get(self.selected).map(|t| t.path.as_path())
    }

    /// The selected track and its start moment (the drone on its pad), for the menu's
    /// backdrop, which draws the track from above without the drone; `None` when the selected
    /// track did not load.
    pub fn backdrop(&self) -> Option<(&Track, &Moment)> {
        Some((self.selected()?, self.backdrop.as_ref()?))
    }

    /// Selects entry `i`; when it loaded, watches its file and returns the track for the scene.
    pub fn select(&mut self, i: usize, airframe: &Airframe) -> Option<Track> {
        self.selected = i;
        self.refresh_backdrop(airframe);
        let entry = self.entries.get(i)?;
        let track = entry.loaded.as_ref().ok()?.clone();
        self.watcher = Some(TrackWatcher::new(&entry.path));
        Some(track)
    }

    /// Watches `path` from now on (the track an attempt starts on).
    pub fn watch(&mut self, path: &Path) {
        self.watcher = Some(TrackWatcher::new(path));
    }

    /// The watched file's new version (or why it does not load) when it changed since the last
    /// look; files are looked at a few times a second.
    pub fn poll(&mut self, airframe_span_m: f32) -> Option<(PathBuf, Result<Track, TrackError>)> {
        let w = self.watcher.as_mut()?;
        let path = w.path().to_owned();
        w.poll(airframe_span_m).map(|r| (path, r))
    }

    /// Remembers that the watched file changed during an attempt, to reload it when it ends.
    pub fn defer_reload(&mut self) {
        self.reload_pending = true;
    }

    /// The watched file, if a reload was deferred (and no more).
    pub fn take_deferred_reload(&mut self) -> Option<PathBuf> {
        if !std::mem::take(&mut self.reload_pending) {
            return None;
        }
        self.watcher.as_ref().map(|w| w.path().to_owned())
    }

    /// Installs a new version of the track in `path` (its menu entry and the backdrop).
    pub fn install(&mut self, path: &Path, track: Track, airframe: &Airframe) {
        if let Some(entry) = self.entries.iter_mut().find(|t| same_file(&t.path, path)) {
            entry.loaded = Ok(track);
        }
        self.refresh_backdrop(airframe);
    }

    /// A track just saved into `path` (by the editor): its entry updated, or a new entry for
    /// a new file. Returns its index, to select it.
    pub fn saved(&mut self, path: &Path, track: Track, airframe: &Airframe) -> usize {
        let i = match self.entries.iter().position(|t| same_file(&t.path, path)) {
            Some(i) => {
                self.entries[i].loaded = Ok(track);
                i
            }
            None => {
                self.entries.push(TrackEntry {
                    path: path.to_owned(),
                    loaded: Ok(track),
                });
                self.entries.len() - 1
            }
        };
        self.refresh_backdrop(airframe);
        i
    }

    fn refresh_backdrop(&mut self, airframe: &Airframe) {
        self.backdrop = self
            .selected()
            .map(|t| crate::run::film::start_moment(t, airframe));
    }
}

/// Whether the renderer can draw `track` (it holds at most [`MAX_GATES`] gates), with the
/// renderer's own error when it cannot: the game checks before it asks for the switch.
pub fn drawable(track: &Track) -> Result<(), RenderError> {
    if track.gates.len() > MAX_GATES {
        return Err(RenderError::TooManyGates {
            gates: track.gates.len(),
            max: MAX_GATES,
        });
    }
    Ok(())
}

/// A one-gate track the renderer starts with when no track loaded.
pub fn placeholder_track() -> Track {
    Track::from_ron_str(
        r#"Track(name: "empty", bounds: (min: (-10.0, -10.0, 0.0), max: (10.0, 10.0, 6.0)),
           start: (position: (0.0, 0.0, 0.0)), gates: [(id: "a", center: (5.0, 0.0, 1.5))],
           order: [Forward("a")])"#,
        Path::new("placeholder"),
        0.5,
    )
    .expect("the placeholder track is valid")
}

/// True when `a` and `b` name the same file (equal, or equal once made canonical).
pub fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Every `.ron` file in `dir` (sorted) plus `extra`, each loaded (or with its error).
fn list_tracks(dir: &Path, extra: Option<&Path>, airframe: &Airframe) -> Vec<TrackEntry> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "ron"))
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    if let Some(x) = extra
        && !paths.iter().any(|p| same_file(p, x))
    {
        paths.insert(0, x.to_owned());
    }
    paths
        .into_iter()
        .map(|path| TrackEntry {
            loaded: Track::load(&path, airframe.span_m()),
            path,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_named_track_is_selected_and_its_backdrop_computed_once() {
        let a = Airframe::default_iris();
        let t = Tracks::load(Path::new("tracks"), None, None, &a);
        assert_eq!(
            t.selected_path().and_then(|p| p.file_stem()),
            Some(std::ffi::OsStr::new("gazerace")),
            "gazerace.ron by default"
        );
        let (track, moment) = t.backdrop().expect("it loads");
        assert_eq!(track.name, "GazeRace");
        assert_eq!(moment.t_s, 0.0);
        assert!(drawable(track).is_ok() && drawable(&placeholder_track()).is_ok());
    }
}
