//! How often each intended eye action is read as each action: a confusion matrix, as measured
//! by `gazerace gaze eval` on the virtual pilot, and used by the gaze bot to misread actions
//! at the measured rates instead of a guessed one.

use super::GazeAction;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Counts of (intended, read) pairs over the ten actions, in [`GazeAction::ALL`] order.
/// `none[i]` counts frames of intent `i` with no reading at all (no face, eyes closed).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Confusion {
    /// `counts[intended][read]`.
    pub counts: [[u64; 10]; 10],
    /// Frames per intent that gave no reading.
    pub none: [u64; 10],
}

/// A confusion file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfusionError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not a confusion matrix.
    #[error("{path}: not a confusion matrix: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Index of an action in [`GazeAction::ALL`].
pub fn action_index(a: GazeAction) -> usize {
    GazeAction::ALL
        .iter()
        .position(|&x| x == a)
        .expect("every action is in ALL")
}

impl Confusion {
    /// Counts one frame: `intended` was read as `read` (`None`: no reading).
    pub fn add(&mut self, intended: GazeAction, read: Option<GazeAction>) {
        let i = action_index(intended);
        match read {
            Some(r) => self.counts[i][action_index(r)] += 1,
            None => self.none[i] += 1,
        }
    }

    /// Frames counted (with a reading).
    pub fn total(&self) -> u64 {
        self.counts.iter().flatten().sum()
    }

    /// Share of frames with a reading that were read as intended (0 with none).
    pub fn accuracy(&self) -> f64 {
        let right: u64 = (0..10).map(|i| self.counts[i][i]).sum();
        right as f64 / self.total().max(1) as f64
    }

    /// Share of all frames read as intended, a frame with no reading counting as a miss: for
    /// the filtered action, where no reading means the drone holds instead of doing as meant.
    pub fn hit_rate(&self) -> f64 {
        let right: u64 = (0..10).map(|i| self.counts[i][i]).sum();
        let none: u64 = self.none.iter().sum();
        right as f64 / (self.total() + none).max(1) as f64
    }

    /// Share of `a`'s frames (with a reading) read as `a`.
    pub fn recall(&self, a: GazeAction) -> f64 {
        let i = action_index(a);
        self.counts[i][i] as f64 / self.counts[i].iter().sum::<u64>().max(1) as f64
    }

    /// Share of readings of `a` that were meant as `a`.
    pub fn precision(&self, a: GazeAction) -> f64 {
        let j = action_index(a);
        let read: u64 = (0..10).map(|i| self.counts[i][j]).sum();
        self.counts[j][j] as f64 / read.max(1) as f64
    }

    /// Readings of `raise` that were meant as something else.
    pub fn false_raises(&self) -> u64 {
        let j = action_index(GazeAction::Raise);
        (0..10).filter(|&i| i != j).map(|i| self.counts[i][j]).sum()
    }

    /// Adds another matrix's counts.
    pub fn merge(&mut self, other: &Confusion) {
        for i in 0..10 {
            for j in 0..10 {
                self.counts[i][j] += other.counts[i][j];
            }
            self.none[i] += other.none[i];
        }
    }

    /// What `intended` is read as, drawn at the measured rates (an intent never measured is
    /// read as itself).
    pub fn misread(&self, intended: GazeAction, rng: &mut Rng) -> GazeAction {
        let row = &self.counts[action_index(intended)];
        let n: u64 = row.iter().sum();
        if n == 0 {
            return intended;
        }
        let mut k = (rng.uniform() as f64 * n as f64) as u64;
        for (j, &c) in row.iter().enumerate() {
            if k < c {
                return GazeAction::ALL[j];
            }
            k -= c;
        }
        intended
    }

    /// Reads a confusion matrix: the JSON `gaze eval` writes (its `filtered` matrix, or a bare
    /// matrix).
    pub fn load(path: &Path) -> Result<Self, ConfusionError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfusionError::Io {
            path: path.to_owned(),
            source,
        })?;
        let corrupt = |message: String| ConfusionError::Corrupt {
            path: path.to_owned(),
            message,
        };
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
        let m = v.get("filtered").cloned().unwrap_or(v);
        serde_json::from_value(m).map_err(|e| corrupt(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_give_accuracy_recall_precision_and_false_raises() {
        let mut c = Confusion::default();
        for _ in 0..8 {
            c.add(GazeAction::Left, Some(GazeAction::Left));
        }
        c.add(GazeAction::Left, Some(GazeAction::FarLeft));
        c.add(GazeAction::Wide, Some(GazeAction::Raise));
        c.add(GazeAction::Wide, None);
        assert_eq!(c.total(), 10);
        assert!((c.accuracy() - 0.8).abs() < 1e-9);
        assert!((c.recall(GazeAction::Left) - 8.0 / 9.0).abs() < 1e-9);
        assert!((c.precision(GazeAction::Left) - 1.0).abs() < 1e-9);
        assert_eq!(c.false_raises(), 1);
        assert_eq!(c.none[action_index(GazeAction::Wide)], 1);
    }

    #[test]
    fn misreads_follow_the_measured_rates() {
        let mut c = Confusion::default();
        for _ in 0..3 {
            c.add(GazeAction::Up, Some(GazeAction::Up));
        }
        c.add(GazeAction::Up, Some(GazeAction::Center));
        let mut rng = Rng::new(7);
        let n = 20_000;
        let center = (0..n)
            .filter(|_| c.misread(GazeAction::Up, &mut rng) == GazeAction::Center)
            .count();
        assert!((center as f64 / n as f64 - 0.25).abs() < 0.02, "{center}");
        assert_eq!(c.misread(GazeAction::Down, &mut rng), GazeAction::Down);
    }
}
