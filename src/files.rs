//! Where files go and what they are called: the per-user data folders (settings,
//! recordings, calibration profiles), file-name-safe names, and UTC time stamps. Below both
//! the game and the gaze pipeline, so that neither reaches into the other for a path.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// A text file (RON) that does not parse, with where: `path:line:col: message`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{col}: {message}", path.display())]
pub struct SyntaxError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub col: usize,
    /// What the parser says.
    pub message: String,
}

/// Parses RON text into `T`; `path` is for the message.
pub fn parse_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, SyntaxError> {
    ron::from_str(text).map_err(|e: ron::error::SpannedError| SyntaxError {
        path: path.to_owned(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })
}

/// The per-user folders: the settings file, the recordings and the calibration profiles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DataDir {
    /// The settings file.
    pub settings_file: PathBuf,
    /// Root of the recordings.
    pub recordings: PathBuf,
    /// Where calibration profiles are kept, one `<pilot>.profile.json` each.
    pub profiles: PathBuf,
}

impl DataDir {
    /// Everything under one folder (`--data-dir`): `DIR/settings.ron`, `DIR/recordings/`,
    /// `DIR/profiles/`.
    pub fn at(dir: &Path) -> Self {
        Self {
            settings_file: dir.join("settings.ron"),
            recordings: dir.join("recordings"),
            profiles: dir.join("profiles"),
        }
    }

    /// The XDG places: settings in `$XDG_CONFIG_HOME/gazerace/` (else `~/.config/gazerace/`),
    /// recordings and profiles in `$XDG_DATA_HOME/gazerace/{recordings,profiles}/` (else
    /// `~/.local/share/...`). With no home directory at all, `./gazerace-data/`.
    pub fn for_user() -> Self {
        let env = |k: &str| {
            std::env::var_os(k)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
        };
        let home = env("HOME");
        let config = env("XDG_CONFIG_HOME").or_else(|| home.as_ref().map(|h| h.join(".config")));
        let data = env("XDG_DATA_HOME").or_else(|| home.as_ref().map(|h| h.join(".local/share")));
        match (config, data) {
            (Some(c), Some(d)) => Self {
                settings_file: c.join("gazerace/settings.ron"),
                recordings: d.join("gazerace/recordings"),
                profiles: d.join("gazerace/profiles"),
            },
            _ => Self::at(Path::new("gazerace-data")),
        }
    }
}

impl DataDir {
    /// The default calibration profile of `pilot`: `<profiles>/<slug of pilot>.profile.json`.
    pub fn profile_file(&self, pilot: &str) -> PathBuf {
        profile_file_in(&self.profiles, pilot)
    }
}

/// A pilot's calibration profile file in `dir`: `dir/<slug of pilot>.profile.json`.
pub fn profile_file_in(dir: &Path, pilot: &str) -> PathBuf {
    dir.join(format!("{}.profile.json", slug(pilot)))
}

/// A file-name-safe form of `s`: letters, digits, `-` and `_`; the rest become `-`.
pub fn slug(s: &str) -> String {
    let out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let out = out.trim_matches('-').to_owned();
    if out.is_empty() {
        "unnamed".into()
    } else {
        out
    }
}

/// `YYYY-MM-DD HH:MM:SS` (UTC) of a time.
pub fn utc_stamp(t: SystemTime) -> String {
    let secs = t
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The instant a [`utc_stamp`] names (`YYYY-MM-DD HH:MM:SS`, UTC), or `None` for text that is
/// not one.
pub fn parse_utc_stamp(text: &str) -> Option<SystemTime> {
    let num = |r: std::ops::Range<usize>| text.get(r)?.parse::<i64>().ok();
    if text.len() != 19 {
        return None;
    }
    let (y, m, d) = (num(0..4)?, num(5..7)?, num(8..10)?);
    let (hh, mm, ss) = (num(11..13)?, num(14..16)?, num(17..19)?);
    if !(1..=12).contains(&m) || !(1..=31).contains(&d) || hh > 23 || mm > 59 || ss > 60 {
        return None;
    }
    // Days since 1970-01-01 from a civil date (H. Hinnant's algorithm, the inverse of the one
    // in `utc_stamp`).
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = if m > 2 { m - 3 } else { m + 9 };
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let secs = u64::try_from(days * 86_400 + hh * 3600 + mm * 60 + ss).ok()?;
    Some(UNIX_EPOCH + std::time::Duration::from_secs(secs))
}

#[cfg(test)]
mod tests {
    #[test]
    fn stamps_read_back_to_their_instant() {
        for secs in [0u64, 951_782_400, 1_797_311_921, 4_102_444_799] {
            let t = super::UNIX_EPOCH + std::time::Duration::from_secs(secs);
            let stamp = super::utc_stamp(t);
            assert_eq!(super::parse_utc_stamp(&stamp), Some(t), "{stamp}");
        }
        assert_eq!(super::parse_utc_stamp("2026-13-01 00:00:00"), None);
        assert_eq!(super::parse_utc_stamp("yesterday"), None);
    }

    use super::*;

    #[test]
    fn utc_stamps_are_civil_dates() {
        assert_eq!(utc_stamp(UNIX_EPOCH), "1970-01-01 00:00:00");
        let t = UNIX_EPOCH + std::time::Duration::from_secs(1_797_086_829);
        assert_eq!(utc_stamp(t), "2026-12-12 14:47:09");
        let leap = UNIX_EPOCH + std::time::Duration::from_secs(951_782_400);
        assert_eq!(utc_stamp(leap), "2000-02-29 00:00:00");
    }

    #[test]
    fn slugs_are_safe_file_names() {
        assert_eq!(slug("GazeRace"), "gazerace");
        assert_eq!(slug("Ana María / 2"), "ana-mar-a---2");
        assert_eq!(slug("../.."), "unnamed");
    }
}
