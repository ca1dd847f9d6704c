//! The pilot's settings, kept in one RON file per user: name, input, flight mode, camera,
//! gamepad mapping and shaping, keyboard feel, display, eye-control tuning. A missing file
//! gives defaults; a broken one gives defaults and a message (and is kept aside when the
//! settings are next saved); an input that is not one of the menu's live pilots gives the
//! default input and a message.

use crate::control::{AcroRates, FlightMode};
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
    /// This pilot's acro rates (Betaflight actual rates per axis) and air mode.
    pub acro: AcroRates,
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
    /// (any subset may be given, the rest keeps its defaults; a landmark model's fit is given
    /// whole: [`crate::tuning`]).
    pub tuning: Tuning,
    /// Hands-free menus with the eye input: how the eyes confirm, dwell and back times.
    pub hands_free: crate::input::HandsFree,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            pilot_name: "pilot".into(),
            input: PilotKind::Keyboard,
            flight_mode: FlightMode::PositionHold,
            acro: AcroRates::default(),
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
            hands_free: crate::input::HandsFree::default(),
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
    /// Numbers outside their range were clamped into it (a non-number takes the default):
    /// the rest of the file is used as written.
    #[error("{}: {} — clamped", path.display(), fields.join("; "))]
    Clamped {
        /// The file.
        path: PathBuf,
        /// Each field changed: `name value → kept (range)`.
        fields: Vec<String>,
    },
}

/// Clamps `v` into `range` (a non-number takes `default`), noting the change in `out`.
fn clamp_field(
    v: &mut f32,
    range: std::ops::RangeInclusive<f32>,
    default: f32,
    name: &str,
    out: &mut Vec<String>,
) {
    let was = *v;
    let kept = if was.is_finite() {
        was.clamp(*range.start(), *range.end())
    } else {
        default
    };
    if kept != was {
        out.push(format!(
            "{name} {was} → {kept} ({}..={})",
            range.start(),
            range.end()
        ));
        *v = kept;
    }
}

impl Settings {
    /// Whether `input` may be kept as [`Settings::input`]: one of [`PilotKind::MENU`].
    pub fn keeps_input(input: &PilotKind) -> bool {
        PilotKind::MENU.contains(input)
    }

    /// Every number clamped into the range where it makes sense (a camera behind the drone, a
    /// deadzone below half the stick, …); returns what was changed, empty when nothing was.
    pub fn clamp_ranges(&mut self) -> Vec<String> {
        let d = Settings::default();
        let mut out = Vec::new();
        let (c, dc) = (&mut self.camera_settings, d.camera_settings);
        clamp_field(
            &mut c.fpv_uptilt_deg,
            0.0..=80.0,
            dc.fpv_uptilt_deg,
            "camera_settings.fpv_uptilt_deg",
            &mut out,
        );
        clamp_field(
            &mut c.fpv_fov_deg,
            30.0..=150.0,
            dc.fpv_fov_deg,
            "camera_settings.fpv_fov_deg",
            &mut out,
        );
        clamp_field(
            &mut c.chase_distance_m,
            0.5..=50.0,
            dc.chase_distance_m,
            "camera_settings.chase_distance_m",
            &mut out,
        );
        clamp_field(
            &mut c.chase_height_m,
            -10.0..=20.0,
            dc.chase_height_m,
            "camera_settings.chase_height_m",
            &mut out,
        );
        clamp_field(
            &mut c.chase_fov_deg,
            30.0..=150.0,
            dc.chase_fov_deg,
            "camera_settings.chase_fov_deg",
            &mut out,
        );
        let axes = &mut self.gamepad.axes;
        for (name, a) in [
            ("throttle", &mut axes.throttle),
            ("yaw", &mut axes.yaw),
            ("pitch", &mut axes.pitch),
            ("roll", &mut axes.roll),
        ] {
            let sh = &mut a.shaping;
            clamp_field(
                &mut sh.deadzone,
                0.0..=0.5,
                0.05,
                &format!("gamepad.axes.{name}.deadzone"),
                &mut out,
            );
            clamp_field(
                &mut sh.expo,
                0.0..=1.0,
                0.0,
                &format!("gamepad.axes.{name}.expo"),
                &mut out,
            );
            clamp_field(
                &mut sh.rate,
                0.05..=1.0,
                1.0,
                &format!("gamepad.axes.{name}.rate"),
                &mut out,
            );
        }
        let da = crate::control::AxisRates::BETAFLIGHT_DEFAULT;
        for (name, r) in [
            ("roll", &mut self.acro.roll),
            ("pitch", &mut self.acro.pitch),
            ("yaw", &mut self.acro.yaw),
        ] {
            clamp_field(
                &mut r.center_dps,
                10.0..=2550.0,
                da.center_dps,
                &format!("acro.{name}.center_dps"),
                &mut out,
            );
            clamp_field(
                &mut r.max_dps,
                0.0..=2550.0,
                da.max_dps,
                &format!("acro.{name}.max_dps"),
                &mut out,
            );
            clamp_field(
                &mut r.expo,
                0.0..=1.0,
                da.expo,
                &format!("acro.{name}.expo"),
                &mut out,
            );
        }
        let (h, dh) = (&mut self.hands_free, d.hands_free);
        clamp_field(
            &mut h.dwell_s,
            0.3..=10.0,
            dh.dwell_s,
            "hands_free.dwell_s",
            &mut out,
        );
        clamp_field(
            &mut h.cancel_hold_s,
            0.3..=10.0,
            dh.cancel_hold_s,
            "hands_free.cancel_hold_s",
            &mut out,
        );
        let (k, dk) = (&mut self.keyboard, d.keyboard);
        clamp_field(
            &mut k.deflection,
            0.05..=1.0,
            dk.deflection,
            "keyboard.deflection",
            &mut out,
        );
        clamp_field(
            &mut k.ramp_per_s,
            0.1..=100.0,
            dk.ramp_per_s,
            "keyboard.ramp_per_s",
            &mut out,
        );
        if !(1..=100).contains(&self.laps) {
            out.push(format!(
                "laps {} → {} (1..=100)",
                self.laps,
                self.laps.clamp(1, 100)
            ));
            self.laps = self.laps.clamp(1, 100);
        }
        if self.max_fps > 1000 {
            out.push(format!(
                "max_fps {} → 1000 (0..=1000, 0 = uncapped)",
                self.max_fps
            ));
            self.max_fps = 1000;
        }
        out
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
                Ok(mut s) => {
                    let fields = s.clamp_ranges();
                    let e = (!fields.is_empty()).then(|| SettingsError::Clamped {
                        path: path.to_owned(),
                        fields,
                    });
                    (s, e)
                }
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
    fn numbers_out_of_range_are_clamped_with_a_message_and_defaults_are_in_range() {
        assert_eq!(Settings::default().clamp_ranges(), Vec::<String>::new());
        let mut s = Settings::default();
        s.camera_settings.chase_distance_m = -1e30;
        s.camera_settings.fpv_fov_deg = f32::NAN;
        s.gamepad.axes.roll.shaping.deadzone = 5.0;
        s.laps = 0;
        let changed = s.clamp_ranges();
        assert_eq!(changed.len(), 4, "{changed:?}");
        assert_eq!(s.camera_settings.chase_distance_m, 0.5);
        assert_eq!(
            s.camera_settings.fpv_fov_deg,
            Settings::default().camera_settings.fpv_fov_deg
        );
        assert_eq!(s.gamepad.axes.roll.shaping.deadzone, 0.5);
        assert_eq!(s.laps, 1);
        assert!(changed[0].contains("chase_distance_m") || changed[1].contains("chase_distance_m"));
        // Loaded from a file: the message names the file and the fields; the rest is used.
        let dir =
            std::env::temp_dir().join(format!("gazerace-settings-clamp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("settings.ron");
        std::fs::write(
            &path,
            "(pilot_name: \"Ana\", camera_settings: (chase_distance_m: -1e30))",
        )
        .unwrap();
        let (loaded, err) = Settings::load_or_default(&path);
        assert_eq!(loaded.pilot_name, "Ana");
        assert_eq!(loaded.camera_settings.chase_distance_m, 0.5);
        let msg = err.expect("a message").to_string();
        assert!(
            msg.contains("settings.ron") && msg.contains("chase_distance_m"),
            "{msg}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn only_a_live_input_is_kept_and_another_loads_as_the_default_with_a_message() {
        // A folder of its own: the tests run in parallel, and each removes its folder.
        let dir =
            std::env::temp_dir().join(format!("gazerace-settings-input-{}", std::process::id()));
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
