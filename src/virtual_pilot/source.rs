//! The virtual pilot as a frame source (`--input virtual[:SEED]`): a person filmed at 30
//! frames/s on a clock of its own. Unprompted, they tour the ten actions (each held 1.5 s, in
//! the paper's order, again and again); prompted (a calibration asking for an action), they
//! do what they are asked.

use super::camera::{VIRTUAL_FPS, VirtualCamera};
use super::face::FaceError;
use crate::control::GazeAction;
use crate::gaze::GazeError;
use crate::gaze::source::{FrameSource, TimedFrame};

/// How long each action of the unprompted tour is held, s.
pub const TOUR_HOLD_S: f64 = 1.5;

/// The `virtual[:SEED]` spelling of a source, parsed: `Some(seed)` (1 when none is given).
pub fn parse_virtual(spec: &str) -> Option<u64> {
    match spec.strip_prefix("virtual") {
        Some("") => Some(1),
        Some(rest) => rest.strip_prefix(':')?.parse().ok(),
        None => None,
    }
}

/// A virtual person as a [`FrameSource`].
pub struct VirtualSource {
    camera: VirtualCamera,
    seed: u64,
    frame: u64,
    prompted: Option<GazeAction>,
    frames: Option<u64>,
}

impl VirtualSource {
    /// Person `seed`, endless (`frames: None`) or ending after `frames` frames.
    pub fn new(seed: u64, frames: Option<u64>) -> Result<Self, FaceError> {
        Ok(Self {
            camera: VirtualCamera::new(seed)?,
            seed,
            frame: 0,
            prompted: None,
            frames,
        })
    }

    /// What the person means at `t_s`.
    fn intent(&self, t_s: f64) -> GazeAction {
        self.prompted.unwrap_or_else(|| {
            let k = (t_s / TOUR_HOLD_S) as usize % GazeAction::ALL.len();
            GazeAction::ALL[k]
        })
    }
}

impl FrameSource for VirtualSource {
    fn describe(&self) -> String {
        format!(
            "virtual pilot {} (rendered face, 640×480 at 30 frames/s)",
            self.seed
        )
    }

    fn next_frame(&mut self) -> Option<Result<TimedFrame, GazeError>> {
        if self.frames.is_some_and(|n| self.frame >= n) {
            return None;
        }
        let t_s = self.frame as f64 / VIRTUAL_FPS;
        self.frame += 1;
        Some(Ok(self.camera.capture(t_s, self.intent(t_s)).timed()))
    }

    fn prompt(&mut self, action: GazeAction) {
        self.prompted = Some(action);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn virtual_specs_parse() {
        assert_eq!(parse_virtual("virtual"), Some(1));
        assert_eq!(parse_virtual("virtual:7"), Some(7));
        assert_eq!(parse_virtual("virtual:x"), None);
        assert_eq!(parse_virtual("face.png"), None);
    }

    #[test]
    fn the_source_tours_then_follows_prompts_and_ends() {
        let mut s = VirtualSource::new(2, Some(3)).unwrap();
        assert_eq!(s.intent(0.0), GazeAction::ALL[0]);
        assert_eq!(s.intent(TOUR_HOLD_S + 0.1), GazeAction::ALL[1]);
        s.prompt(GazeAction::Raise);
        assert_eq!(s.intent(0.0), GazeAction::Raise);
        let stamps: Vec<f64> = std::iter::from_fn(|| s.next_frame())
            .map(|f| f.unwrap().t_s)
            .collect();
        assert_eq!(stamps.len(), 3);
        assert!((stamps[1] - 1.0 / VIRTUAL_FPS).abs() < 1e-12);
    }
}
