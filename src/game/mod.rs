//! The game: a window, menus, the race flow with its HUD, recordings and replays, the
//! keyboard, gamepad and eye pilots. Built on the core (sessions of [`crate::run::Run`]) and
//! the renderer; nothing in the core knows about it.
//!
//! - [`session`] — one attempt without a window (countdown, fixed steps, interpolation, end).
//! - [`records`] — attempt recordings and best laps, in the data folders
//!   ([`crate::files::DataDir`]).
//! - eye input comes from [`crate::gaze`]: the gaze thread ([`crate::gaze::EyeLink`]) and the
//!   eye pilot ([`crate::gaze::EyePilot`]) with its failsafes and latency; `eye_input` is the
//!   game's glue to them.
//! - `app` — the game's state and the `intent`s applied to it (`race_flow`, `study_run`,
//!   `tracks`, `eye_input`, `calibration_flow` and `notices` hold its parts; `problem` what
//!   keeps an intent from being done).
//! - `screen` — which screen is on, with its state; `screens` — the egui views, one per screen.
//! - `shell` and `gfx` — the winit window, the wgpu surface, egui, the frame, screenshots.

mod app;
#[cfg(test)]
mod app_tests;
mod calibration_flow;
mod editor_flow;
mod eye_input;
mod gfx;
mod hands_free_flow;
mod intent;
mod nav;
mod notices;
mod options;
mod problem;
mod race_flow;
pub mod records;
mod screen;
mod screens;
pub mod session;
mod shell;
mod study_run;
mod tracks;
mod update;
mod watch;

pub use options::{GameError, PlayOptions};
pub use shell::play;
