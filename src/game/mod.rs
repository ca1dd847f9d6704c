//! The game: a window, menus, the race flow with its HUD, recordings and replays, the
//! keyboard and gamepad baseline. Built on the core (sessions of [`crate::run::Run`]) and the
//! renderer; nothing in the core knows about it.
//!
//! - [`session`] — one attempt without a window (countdown, fixed steps, interpolation, end).
//! - [`records`] — the data folders, attempt recordings, best laps.
//! - eye input comes from [`crate::gaze`]: the gaze thread ([`crate::gaze::EyeLink`]) and the
//!   eye pilot ([`crate::gaze::EyePilot`]) with its failsafes and latency.
//! - `app` — the winit/wgpu/egui shell: window, surface, input devices, screens, screenshots.
//! - `ui` — the egui screens: menu, HUD, pause, results.

mod app;
pub mod records;
pub mod session;
mod ui;
mod watch;

pub use app::{GameError, PlayOptions, play};
