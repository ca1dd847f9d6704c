//! GazeRace: an eye-controlled drone-racing simulator.
//!
//! Data flow: input (keyboard, gamepad, gaze, bot, replay) → [`control::Command`] →
//! [`sim::Sim`] (fixed step, deterministic) → drone state → [`race::Race`] (gates, timing,
//! metrics, recording). The core — [`track`], [`sim`], [`control`], [`race`] — reads no clock and
//! touches no GPU, window or camera.
//!
//! Flying a lap headless:
//!
//! ```
//! use gazerace::{airframe::Airframe, pilot::{StickBot, StickBotParams}, run::{RunConfig, fly}, track::Track};
//! use std::path::Path;
//!
//! let airframe = Airframe::default_iris();
//! let track = Track::from_ron_str(
//!     r#"Track(
//!         name: "one gate",
//!         bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),
//!         start: (position: (0.0, 0.0, 0.0)),
//!         gates: [(id: "a", center: (8.0, 0.0, 1.8))],
//!         order: [Forward("a")],
//!     )"#,
//!     Path::new("one-gate.ron"),
//!     airframe.span_m(),
//! )?;
//! let mut pilot = StickBot::new(&track, &airframe, StickBotParams::default(), 1);
//! let run = fly(&track, &airframe, &mut pilot, RunConfig::default());
//! assert!(run.all_laps_completed(1));
//! println!("lap: {:.2} s over {:.2} m", run.laps[0].time_s, run.laps[0].path_length_m);
//! # Ok::<(), gazerace::track::TrackError>(())
//! ```

pub mod airframe;
pub mod autopilot;
pub mod bench;
pub mod control;
pub mod figure;
pub mod files;
pub mod game;
pub mod gaze;
pub mod hash;
pub mod input;
pub mod parallel;
pub mod physics;
pub mod pilot;
pub mod plan;
pub mod race;
pub mod render;
pub mod rng;
pub mod run;
pub mod scene;
pub mod settings;
pub mod sim;
pub mod study;
pub mod summary;
pub mod track;
pub mod tuning;
pub mod virtual_pilot;
