//! Recording: the trajectory (CSV), the replay file (seed + full command stream) and the
//! trajectory hash that identifies a run.

use crate::airframe::Airframe;
use crate::control::{AcroRates, Command, DroneState, FlightMode, FlightPhase};
use crate::hash::{AirframeHash, TrackHash, TrajectoryHash};
use crate::rng::Fnv1a;
use crate::track::Track;
use glam::{EulerRot, Vec3};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Version of the replay file format; bumped on incompatible changes.
pub const REPLAY_FORMAT_VERSION: u32 = 1;

/// The most laps a replay may ask for.
pub const MAX_REPLAY_LAPS: u32 = 1000;
/// The longest replayed run, s of sim time (a day).
pub const MAX_REPLAY_S: u64 = 24 * 3600;

/// One row of the trajectory, taken at a fixed rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Sim time, s.
    pub t_s: f64,
    /// Position, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Roll, pitch, yaw (Z-Y-X intrinsic), deg.
    pub attitude_deg: Vec3,
    /// The command applied on this step.
    pub command: Command,
    /// Flight phase after the step.
    pub phase: FlightPhase,
}

impl TrajectorySample {
    /// A sample of the given state and command.
    pub fn new(t_s: f64, s: &DroneState, command: Command, phase: FlightPhase) -> Self {
        let (yaw, pitch, roll) = s.attitude.to_euler(EulerRot::ZYX);
        Self {
            t_s,
            position: s.position,
            velocity: s.velocity,
            attitude_deg: Vec3::new(roll, pitch, yaw) * (180.0 / std::f32::consts::PI),
            command,
            phase,
        }
    }
}

/// Writes samples as CSV with a header row; units are in the column names.
pub fn write_trajectory_csv(path: &Path, samples: &[TrajectorySample]) -> Result<(), RecordError> {
    let io = |source| RecordError::Io {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(
        w,
        "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,speed_mps,roll_deg,pitch_deg,yaw_deg,\
         cmd_roll,cmd_pitch,cmd_yaw,cmd_throttle,cmd_toggle_arm,action,phase"
    )
    .map_err(io)?;
    for s in samples {
        let c = &s.command;
        writeln!(
            w,
            "{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.2},{:.2},{:.2},{:.3},{:.3},{:.3},{:.3},{},{},{}",
            s.t_s,
            s.position.x,
            s.position.y,
            s.position.z,
            s.velocity.x,
            s.velocity.y,
            s.velocity.z,
            s.velocity.length(),
            s.attitude_deg.x,
            s.attitude_deg.y,
            s.attitude_deg.z,
            c.sticks.roll,
            c.sticks.pitch,
            c.sticks.yaw,
            c.sticks.throttle,
            c.toggle_arm as u8,
            c.action.map(|a| a.name()).unwrap_or(""),
            s.phase.name()
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)
}

/// Reads the time (s) and position (m) of every row of a trajectory CSV written by
/// [`write_trajectory_csv`], finding the columns by their header names.
pub fn read_trajectory_positions(path: &Path) -> Result<Vec<(f64, Vec3)>, RecordError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
        path: path.to_owned(),
        source,
    })?;
    let corrupt = |message: String| RecordError::Corrupt {
        path: path.to_owned(),
        message,
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| corrupt(format!("no `{name}` column")))
    };
    let cols = [
        column("t_s")?,
        column("x_m")?,
        column("y_m")?,
        column("z_m")?,
    ];
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        let mut v = [0.0f64; 4];
        for (slot, &c) in v.iter_mut().zip(&cols) {
            *slot = fields.get(c).and_then(|f| f.parse().ok()).ok_or_else(|| {
                corrupt(format!("row {}: not a number in column {}", k + 2, c + 1))
            })?;
        }
        out.push((v[0], Vec3::new(v[1] as f32, v[2] as f32, v[3] as f32)));
    }
    Ok(out)
}

/// Accumulates the bit patterns of every step's state: equal hashes mean equal trajectories.
#[derive(Debug, Clone, Default)]
pub struct TrajectoryHasher(Fnv1a);

impl TrajectoryHasher {
    /// Feeds one step's state.
    pub fn add(&mut self, s: &DroneState) {
        for v in [s.position, s.velocity, s.body_rates] {
            for c in v.to_array() {
                self.0.write_f32(c);
            }
        }
        for c in s.attitude.to_array() {
            self.0.write_f32(c);
        }
    }
    /// The hash of the steps fed so far.
    pub fn finish(&self) -> TrajectoryHash {
        TrajectoryHash(self.0.finish())
    }
}

/// A run that can be replayed bit-identically: its settings and every command change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// [`REPLAY_FORMAT_VERSION`] when written.
    pub version: u32,
    /// The run's seed (wind, bots).
    pub seed: u64,
    /// Who flew (e.g. "gaze-bot").
    pub pilot: String,
    /// Track name, for messages.
    pub track_name: String,
    /// Hash of the track's content: replaying on another track is refused.
    pub track_hash: TrackHash,
    /// Hash of the airframe's content: replaying on another airframe is refused.
    pub airframe_hash: AirframeHash,
    /// Physics rate, Hz.
    pub physics_rate_hz: u32,
    /// Flight mode of the run.
    pub flight_mode: FlightMode,
    /// The acro rates the run was flown with (written only when they matter: acro mode with
    /// rates other than the defaults).
    #[serde(default, skip_serializing_if = "AcroRates::is_default")]
    pub acro: AcroRates,
    /// Laps asked for.
    pub laps: u32,
    /// Number of steps the run took.
    pub steps: u64,
    /// Trajectory hash of the recorded run.
    pub trajectory_hash: TrajectoryHash,
    /// Command changes: (step index, command from that step on). Step 0 is always present.
    pub commands: Vec<(u64, Command)>,
    /// The outside autopilot that flew the drone (e.g. "ArduPilot"), if not the built-in
    /// controller: its commands then tell what the pilot did, but the sim alone cannot fly
    /// them again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub autopilot: Option<String>,
}

/// Why a replay cannot be flown on the track and airframe at hand.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReplayMismatch {
    /// The track's content is not the one the replay was recorded on.
    #[error("this replay was recorded on another track (\"{recorded_on}\")")]
    OtherTrack {
        /// The name of the track it was recorded on.
        recorded_on: String,
    },
    /// The airframe's content is not the one the replay was flown with.
    #[error("this replay was flown with another airframe")]
    OtherAirframe,
    /// An outside autopilot flew it: only that autopilot gives its trajectory again.
    #[error("this replay was flown through {0}, not the built-in controller")]
    OutsideAutopilot(String),
}

impl Replay {
    /// Checks that this replay was recorded on `track` with `airframe`: only then does flying it
    /// again give the same trajectory.
    pub fn check_flyable_on(
        &self,
        track: &Track,
        airframe: &Airframe,
    ) -> Result<(), ReplayMismatch> {
        if self.track_hash != track.content_hash() {
            return Err(ReplayMismatch::OtherTrack {
                recorded_on: self.track_name.clone(),
            });
        }
        if self.airframe_hash != airframe.content_hash() {
            return Err(ReplayMismatch::OtherAirframe);
        }
        if let Some(a) = &self.autopilot {
            return Err(ReplayMismatch::OutsideAutopilot(a.clone()));
        }
        Ok(())
    }

    /// Appends the command of step `step` if it differs from the last one.
    pub fn push(&mut self, step: u64, cmd: Command) {
        if self.commands.last().map(|(_, c)| *c != cmd).unwrap_or(true) {
            self.commands.push((step, cmd));
        }
    }

    /// Writes the replay as JSON.
    pub fn save(&self, path: &Path) -> Result<(), RecordError> {
        let io = |source| RecordError::Io {
            path: path.to_owned(),
            source,
        };
        let text = serde_json::to_string(self).map_err(|e| RecordError::Corrupt {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        std::fs::write(path, text).map_err(io)
    }

    /// Why this replay cannot be flown by the sim, or `Ok`: command steps from 0, increasing,
    /// before `steps`, sticks numbers; a rate within [`crate::sim::PHYSICS_RATE_RANGE_HZ`];
    /// 1..=[`MAX_REPLAY_LAPS`] laps; 1 step up to [`MAX_REPLAY_S`] of sim time.
    pub fn check(&self) -> Result<(), String> {
        let ordered = self.commands.windows(2).all(|w| w[0].0 < w[1].0);
        if self.commands.first().map(|c| c.0) != Some(0) || !ordered {
            return Err("command steps must start at 0 and increase".into());
        }
        let rates = crate::sim::PHYSICS_RATE_RANGE_HZ;
        if !rates.contains(&self.physics_rate_hz) {
            return Err(format!(
                "physics_rate_hz = {} (the sim runs at {}..={} Hz)",
                self.physics_rate_hz,
                rates.start(),
                rates.end()
            ));
        }
        if !(1..=MAX_REPLAY_LAPS).contains(&self.laps) {
            return Err(format!("laps = {} (1..={MAX_REPLAY_LAPS})", self.laps));
        }
        let max_steps = u64::from(self.physics_rate_hz) * MAX_REPLAY_S;
        if self.steps == 0 || self.steps > max_steps {
            return Err(format!(
                "steps = {} (1..={max_steps}: at most {MAX_REPLAY_S} s at {} Hz)",
                self.steps, self.physics_rate_hz
            ));
        }
        if let Some((step, _)) = self.commands.iter().find(|(s, _)| *s >= self.steps) {
            return Err(format!(
                "a command at step {step}, after the run's {} steps",
                self.steps
            ));
        }
        if let Some((step, c)) = self.commands.iter().find(|(_, c)| !c.sticks.is_finite()) {
            return Err(format!(
                "step {step}: sticks {:?} are not numbers",
                c.sticks
            ));
        }
        Ok(())
    }

    /// Reads a replay file, checking its version and structure ([`Replay::check`]).
    pub fn load(path: &Path) -> Result<Self, RecordError> {
        let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
            path: path.to_owned(),
            source,
        })?;
        let r: Replay = serde_json::from_str(&text).map_err(|e| RecordError::Corrupt {
            path: path.to_owned(),
            message: format!("line {} column {}: {e}", e.line(), e.column()),
        })?;
        if r.version != REPLAY_FORMAT_VERSION {
            return Err(RecordError::Version {
                path: path.to_owned(),
                found: r.version,
            });
        }
        r.check().map_err(|message| RecordError::Corrupt {
            path: path.to_owned(),
            message,
        })?;
        Ok(r)
    }
}

/// Errors reading or writing recordings.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// File system error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not a valid recording.
    #[error("{path}: corrupt recording: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Written by an incompatible version.
    #[error(
        "{path}: replay format version {found} is not supported (expected {REPLAY_FORMAT_VERSION})"
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: u32,
    },
}
