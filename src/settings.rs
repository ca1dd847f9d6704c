//! The pilot's settings, kept in one RON file per user: name, input, flight mode, camera,
//! gamepad mapping and shaping, keyboard feel, display, eye-control tuning. A missing file
//! gives defaults; a broken one gives defaults and a message (and is kept aside when the
//! settings are next saved); an input that is not one of the menu's live pilots gives the
//! default input and a message.

use crate::control::FlightMode;
use crate::input::{GamepadSettings, KeyboardSettings};
use crate::pilot::PilotKind;
use crate::render::{CameraKind, CameraSettings};
use crate::tuning::Tuning;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// All settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Pilot name: recordings and best laps are kept per pilot.
    pub pilot_name: String,
    /// The input last chosen: one of the menu's live pilots ([`PilotKind::MENU`]; never a
    /// replay or the eye bot, see [`Settings::keeps_input`]).
    pub input: PilotKind,
    /// Flight mode.
    pub flight_mode: FlightMode,
    /// Camera at the start of a race.
    pub camera: CameraKind,
    /// FPV up-tilt, fields of view, chase distance.
    pub camera_settings: CameraSettings,
    /// Laps per race.
    pub laps: u32,
    /// Show the ghost of this pilot's best lap.
    pub show_ghost: bool,
    /// Gamepad mapping and shaping.
    pub gamepad: GamepadSettings,
    /// Keyboard stick feel.
    pub keyboard: KeyboardSettings,
    /// Wait for the display's refresh (no tearing; frame rate = refresh rate).
    pub vsync: bool,
    /// Cap on frames per second when vsync is off (0 = none).
    pub max_fps: u32,
    /// The track file last raced.
    pub last_track: Option<PathBuf>,
    /// Eye-control tuning: classifier, filter, failsafes, action magnitudes, calibration
    /// (any subset may be given; the rest keeps its defaults).
    pub tuning: Tuning,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            pilot_name: "pilot".into(),
            input: PilotKind::Keyboard,
            flight_mode: FlightMode::PositionHold,
            camera: CameraKind::Fpv,
            camera_settings: CameraSettings::default(),
            laps: 1,
            show_ghost: true,
            gamepad: GamepadSettings::default(),
            keyboard: KeyboardSettings::default(),
            vsync: true,
            max_fps: 0,
            last_track: None,
            tuning: Tuning::default(),
        }
    }
}

/// Reading or writing the settings file failed.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid RON for the schema (`path:line:col: message`).
    #[error(transparent)]
    Syntax(#[from] crate::files::SyntaxError),
    /// The file's input is not one the settings keep (a replay, the eye bot): the rest of the
    /// file is used, with the default input.
    #[error(
        "{}: input `{input}` is not one of the menu's pilots — using {}",
        path.display(),
        PilotKind::default()
    )]
    Input {
        /// The file.
        path: PathBuf,
        /// The input it named.
        input: PilotKind,
    },
}

impl Settings {
    /// Whether `input` may be kept as [`Settings::input`]: one of [`PilotKind::MENU`].
    pub fn keeps_input(input: &PilotKind) -> bool {
        PilotKind::MENU.contains(input)
    }

    /// Parses settings text (RON); `path` is for messages.
    pub fn from_ron_str(text: &str, path: &Path) -> Result<Self, SettingsError> {
        Ok(crate::files::parse_ron(text, path)?)
    }

    /// Loads the settings: defaults when the file does not exist; defaults and the error when
    /// it cannot be read or parsed; the file's settings with the default input, and
    /// [`SettingsError::Input`], when its input is not one the settings keep. Never fails.
    pub fn load_or_default(path: &Path) -> (Self, Option<SettingsError>) {
        match std::fs::read_to_string(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => (Self::default(), None),
            Err(source) => (
                Self::default(),
                Some(SettingsError::Io {
                    path: path.to_owned(),
                    source,
                }),
            ),
            Ok(text) => match Self::from_ron_str(&text, path) {
                Ok(s) if !Self::keeps_input(&s.input) => {
                    let input = s.input.clone();
                    let s = Self {
                        input: PilotKind::default(),
                        ..s
                    };
                    let e = SettingsError::Input {
                        path: path.to_owned(),
                        input,
                    };
                    (s, Some(e))
                }
                Ok(s) => (s, None),
                Err(e) => (Self::default(), Some(e)),
            },
        }
    }

    /// Writes the settings (creating the folder); an input the settings do not keep
    /// ([`Settings::keeps_input`]) is written as the default. A file there that does not parse
    /// is first renamed to `settings.ron.broken-<UTC date>-<time>` (never over an earlier
    /// one), so a hand edit is never silently lost.
    pub fn save(&self, path: &Path) -> Result<(), SettingsError> {
        let io = |source| SettingsError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        if let Ok(old) = std::fs::read_to_string(path)
            && Self::from_ron_str(&old, path).is_err()
        {
            std::fs::rename(path, broken_name(path)).map_err(io)?;
        }
        let kept;
        let settings = if Self::keeps_input(&self.input) {
            self
        } else {
            kept = Self {
                input: PilotKind::default(),
                ..self.clone()
            };
            &kept
        };
        let text = ron::ser::to_string_pretty(settings, ron::ser::PrettyConfig::default())
            .expect("settings always serialise");
        std::fs::write(path, text).map_err(io)
    }
}

/// A free name for a broken settings file beside `path`: `NAME.broken-YYYY-MM-DD-HH-MM-SS`,
/// with `-2`, `-3`… when that is taken.
fn broken_name(path: &Path) -> PathBuf {
    let stamp = crate::files::utc_stamp(std::time::SystemTime::now()).replace([' ', ':'], "-");
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "settings.ron".into());
    let base = path.with_file_name(format!("{name}.broken-{stamp}"));
    let mut candidate = base.clone();
    let mut k = 2;
    while candidate.exists() {
        candidate = path.with_file_name(format!("{name}.broken-{stamp}-{k}"));
        k += 1;
    }
    candidate
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_live_input_is_kept_and_another_loads_as_the_default_with_a_message() {
        let dir = std::env::temp_dir().join(format!("gazerace-settings-{}", std::process::id()));
        let path = dir.join("settings.ron");
        for input in [PilotKind::EyeBot, PilotKind::Replay("r.json".into())] {
            let s = Settings {
                pilot_name: "Ana".into(),
                input: input.clone(),
                ..Settings::default()
            };
            s.save(&path).unwrap();
            let (back, err) = Settings::load_or_default(&path);
            assert_eq!(back.input, PilotKind::Keyboard, "written as the default");
            assert_eq!(back.pilot_name, "Ana");
            assert!(err.is_none(), "{err:?}");

            let text = std::fs::read_to_string(&path).unwrap();
            let ron_input = ron::to_string(&input).unwrap();
            std::fs::write(&path, text.replace("Keyboard", &ron_input)).unwrap();
            let (back, err) = Settings::load_or_default(&path);
            assert_eq!(back.input, PilotKind::Keyboard);
            assert_eq!(back.pilot_name, "Ana", "the rest of the file is kept");
            let msg = err.expect("a message").to_string();
            assert!(msg.contains(&format!("input `{input}`")), "{msg}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
