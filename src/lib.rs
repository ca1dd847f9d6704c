//! GazeRace: an eye-controlled drone-racing simulator.
//!
//! Data flow: input (keyboard, gamepad, gaze, bot, replay) → [`control::Command`] →
//! [`sim::Sim`] (fixed step, deterministic) → drone state → [`race::Race`] (gates, timing,
//! metrics, recording). The core — [`track`], [`sim`], [`control`], [`race`] — reads no clock and
//! touches no GPU, window or camera.

pub mod airframe;
pub mod bench;
pub mod control;
pub mod pilot;
pub mod race;
pub mod rng;
pub mod run;
pub mod sim;
pub mod track;
