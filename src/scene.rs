//! What a moment of a run looks like, as data: how each gate looks, the drone's pose and its
//! blades' spin. Built by the run side (the game's session, [`crate::run::film`]) from the core
//! and handed to the renderer, which draws it and flies nothing.

use crate::airframe::Airframe;
use crate::control::DroneState;
use crate::race::{Race, RaceEvent};
use crate::track::Track;
use glam::{Quat, Vec3};

/// How a gate is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GateLook {
    /// Still to come in this lap.
    #[default]
    Upcoming,
    /// The next gate to pass (highlighted).
    Next,
    /// Passed in this lap.
    Passed,
    /// Skipped in this lap.
    Missed,
}

/// Fills `out` (one entry per gate of `track`) from the race: gates passed in the current lap
/// are `Passed`, gates skipped `Missed` (for a gate flown twice, its latest pass decides), the
/// next gate is `Next`, the rest `Upcoming`. Once the race is over, the gates show its last lap
/// and none is `Next`.
pub fn gate_looks(track: &Track, race: &Race, out: &mut Vec<GateLook>) {
    out.clear();
    out.resize(track.gates.len(), GateLook::Upcoming);
    let lap = match race.laps().last() {
        Some(last) if race.finished() => last.lap,
        _ => race.current_lap(),
    };
    let gate_of = |k: usize| {
        track
            .order
            .get(k)
            .and_then(|p| track.gate_index(p.gate_id()))
    };
    for e in race.events() {
        let (look, k) = match e {
            RaceEvent::GatePassed {
                lap: l,
                order_index,
                ..
            } if *l == lap => (GateLook::Passed, *order_index),
            RaceEvent::GateMissed {
                lap: l,
                order_index,
                ..
            } if *l == lap => (GateLook::Missed, *order_index),
            _ => continue,
        };
        if let Some(g) = gate_of(k) {
            out[g] = look;
        }
    }
    if let Some(g) = race.next_gate() {
        out[g] = GateLook::Next;
    }
}

/// The drone as drawn: pose and blade angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DronePose {
    /// Centre of mass, m.
    pub position: Vec3,
    /// Body → world.
    pub attitude: Quat,
    /// Blade angle of each rotor about its hub, rad.
    pub rotor_angles_rad: [f32; 4],
}

/// Visual rotor spin: a blade rate that follows thrust, slow enough (≤ 9 rev/s) to read as
/// rotation at game frame rates rather than alias. Made for one airframe
/// ([`RotorSpin::for_airframe`]): each rotor's direction and the thrust that is full spin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorSpin {
    angles_rad: [f32; 4],
    /// +1 for a CCW rotor, −1 for a CW one.
    spin_signs: [f32; 4],
    /// A rotor's thrust at full spin, N.
    max_thrust_n: f32,
}

/// Visual blade rate at full thrust, rev/s.
const MAX_VISUAL_REV_S: f32 = 9.0;

impl RotorSpin {
    /// Blades at rest on `airframe`: its rotors' directions and its maximum thrust per rotor.
    pub fn for_airframe(airframe: &Airframe) -> Self {
        Self {
            angles_rad: [0.0; 4],
            spin_signs: airframe.rotors.map(|r| -r.spin.body_torque_sign()),
            max_thrust_n: airframe.max_thrust_per_rotor_n,
        }
    }

    /// Advances the blades by `dt_s` at rates set by each rotor's thrust (N) against the
    /// airframe's maximum.
    pub fn advance(&mut self, dt_s: f32, thrusts_n: [f32; 4]) {
        for r in 0..4 {
            let frac = (thrusts_n[r] / self.max_thrust_n.max(1e-6)).clamp(0.0, 1.0);
            let rate = MAX_VISUAL_REV_S * std::f32::consts::TAU * frac.sqrt();
            self.angles_rad[r] =
                (self.angles_rad[r] + self.spin_signs[r] * rate * dt_s) % std::f32::consts::TAU;
        }
    }

    /// The current blade angles, rad.
    pub fn angles_rad(&self) -> [f32; 4] {
        self.angles_rad
    }
}

/// One moment of a run, as the renderer draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct Moment {
    /// Sim time, s.
    pub t_s: f64,
    /// The drone's state.
    pub state: DroneState,
    /// Blade angles, rad.
    pub rotor_angles_rad: [f32; 4],
    /// How each gate looks.
    pub gates: Vec<GateLook>,
    /// How many points of the film's trail had been flown by then.
    pub trail_len: usize,
}

impl Moment {
    /// `start` (the drone on the pad, see [`crate::run::film::start_moment`]) with the drone
    /// moved to hover level at `position` (m) facing `heading_deg` (CCW from +x).
    pub fn hovering(start: &Moment, track: &Track, position: Vec3, heading_deg: f32) -> Self {
        let mut m = start.clone();
        m.state.position = position;
        m.state.attitude = Quat::from_rotation_z(heading_deg.to_radians());
        m.state.height_m = position.z - track.bounds.ground_z();
        m.state.on_ground = false;
        m
    }
}
