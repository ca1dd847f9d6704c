//! Physical constants shared by the airframe, the controller and the simulation: one place
//! for each, so the autopilot and the world never disagree.

/// Standard gravity, m/s².
pub const GRAVITY_MPS2: f32 = 9.81;
