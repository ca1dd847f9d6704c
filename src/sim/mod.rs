//! The physics: one quadrotor in a track world, stepped at a fixed rate with rapier3d.
//!
//! Pure and deterministic: no clock, no I/O. The same track, airframe, seed and command
//! sequence give the same trajectory bit for bit on the same machine.

mod wind;

pub use wind::Wind;

use crate::airframe::Airframe;
use crate::control::{
    AcroRates, Command, DroneState, ExternalController, FlightController, FlightEvent, FlightMode,
    FlightPhase, MotorInput,
};
use crate::track::{ObstacleShape, Track};
use glam::{Quat, Vec3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

pub use crate::physics::GRAVITY_MPS2;
/// Default physics and control rate, Hz (ArduPilot's main loop rate).
pub const DEFAULT_PHYSICS_RATE_HZ: u32 = 400;

/// The physics rates the sim supports, Hz: below 400 the controller and the rotor lag are not
/// resolved; above 4000 a run is only slower (and at 10⁹ it never ends). Files and flags
/// outside this range are refused where they come in; [`Sim::new`] clamps as a last guard.
pub const PHYSICS_RATE_RANGE_HZ: std::ops::RangeInclusive<u32> = 400..=4000;
/// Extra margin of the ground slab around the arena, m.
const GROUND_MARGIN_M: f32 = 50.0;
/// Tilt above which a drone touching something counts as flipped over, rad.
const FLIPPED_TILT_RAD: f32 = 1.75;

/// What a collider in the world is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Solid {
    /// The ground plane.
    Ground,
    /// A gate's frame (gate index).
    GateFrame(usize),
    /// A gate's post (gate index).
    GatePost(usize),
    /// A static obstacle (index).
    Obstacle(usize),
}

impl Solid {
    fn encode(self) -> u128 {
        match self {
            Solid::Ground => 1 << 32,
            Solid::GateFrame(i) => (2 << 32) | i as u128,
            Solid::GatePost(i) => (3 << 32) | i as u128,
            Solid::Obstacle(i) => (4 << 32) | i as u128,
        }
    }
    fn decode(v: u128) -> Option<Solid> {
        let i = (v & 0xffff_ffff) as usize;
        match v >> 32 {
            1 => Some(Solid::Ground),
            2 => Some(Solid::GateFrame(i)),
            3 => Some(Solid::GatePost(i)),
            4 => Some(Solid::Obstacle(i)),
            _ => None,
        }
    }
}

/// Why a run ended as a crash.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CrashReason {
    /// Hit something faster than the airframe survives.
    Impact {
        /// Speed just before the contact, m/s.
        speed_mps: f32,
        /// What was hit.
        with: Solid,
    },
    /// Left the arena bounds.
    OutOfBounds,
    /// Upside down on something.
    Flipped,
}

/// What one step produced.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepOutcome {
    /// A collision that began this step and counts (any solid while flying; not the ground
    /// during take-off, landing or while disarmed). At most one is reported per step.
    pub collision: Option<Solid>,
    /// Set on the step the drone crashed.
    pub crash: Option<CrashReason>,
    /// What the flight controller reported.
    pub flight_event: Option<FlightEvent>,
}

/// Settings of a simulation that are not the track or the airframe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Physics and control rate, Hz (within [`PHYSICS_RATE_RANGE_HZ`]).
    pub physics_rate_hz: u32,
    /// How the controller reads sticks.
    pub flight_mode: FlightMode,
    /// Seed for the wind gusts.
    pub seed: u64,
    /// Acro mode's rates and air mode (read only in [`FlightMode::Acro`]; left out of files
    /// at their defaults).
    #[serde(default, skip_serializing_if = "AcroRates::is_default")]
    pub acro: AcroRates,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            physics_rate_hz: DEFAULT_PHYSICS_RATE_HZ,
            flight_mode: FlightMode::PositionHold,
            seed: 0,
            acro: AcroRates::default(),
        }
    }
}

/// The simulated world: physics bodies, the drone's motors and its flight controller.
pub struct Sim {
    world: PhysicsWorld,
    drone: RigidBodyHandle,
    drone_collider: ColliderHandle,
    airframe: Airframe,
    rotors: [Vec3; 4],
    torque_signs: [f32; 4],
    fc: FlightController,
    /// Set when an outside autopilot drives the motors ([`Sim::with_external_autopilot`]).
    external: Option<(ExternalController, MotorInput)>,
    thrust_n: [f32; 4],
    motor_alpha: f32,
    wind: Wind,
    bounds: crate::track::Bounds,
    ground_z: f32,
    dt_s: f32,
    step: u64,
    touching: Vec<ColliderHandle>,
    touching_now: Vec<ColliderHandle>,
    crashed: Option<CrashReason>,
    state: DroneState,
}

impl Sim {
    /// Builds the world for a checked track. The drone sits disarmed on the start pad.
    pub fn new(track: &Track, airframe: &Airframe, cfg: SimConfig) -> Self {
        let rate = cfg
            .physics_rate_hz
            .clamp(*PHYSICS_RATE_RANGE_HZ.start(), *PHYSICS_RATE_RANGE_HZ.end());
        let dt_s = 1.0 / rate as f32;
        let mut world = PhysicsWorld::default();
        world.gravity = Vector::new(0.0, 0.0, -GRAVITY_MPS2);
        world.integration_parameters.dt = dt_s;
        world.integration_parameters.min_ccd_dt = dt_s / 100.0;
        world.integration_parameters.num_solver_iterations = 1;

        let ground_z = track.bounds.ground_z();
        let (lo, hi) = (Vec3::from(track.bounds.min), Vec3::from(track.bounds.max));
        let mid = (lo + hi) / 2.0;
        let half = (hi - lo) / 2.0 + Vec3::splat(GROUND_MARGIN_M);
        let ground = ColliderBuilder::cuboid(half.x, half.y, 1.0)
            .translation(Vector::new(mid.x, mid.y, ground_z - 1.0))
            .friction(0.8)
            .user_data(Solid::Ground.encode())
            .build();
        world.insert_collider(ground, None);
        for (gi, g) in track.gates.iter().enumerate() {
            let rot = g.rotation();
            for (c, h) in g.frame_boxes() {
                world.insert_collider(fixed_box(c, rot, h, Solid::GateFrame(gi)), None);
            }
            for (c, h) in g.post_boxes(ground_z) {
                world.insert_collider(fixed_box(c, rot, h, Solid::GatePost(gi)), None);
            }
        }
        for (oi, o) in track.obstacles.iter().enumerate() {
            let rot = Quat::from_rotation_z(o.heading_deg.to_radians());
            let b = match o.shape {
                ObstacleShape::Box { size_m } => {
                    ColliderBuilder::cuboid(size_m[0] / 2.0, size_m[1] / 2.0, size_m[2] / 2.0)
                }
                ObstacleShape::Pillar { radius_m, height_m } => ColliderBuilder::cylinder(
                    height_m / 2.0,
                    radius_m,
                )
                .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0)),
            };
            let c = b.user_data(Solid::Obstacle(oi).encode()).build();
            let parent = Pose::from_parts(Vec3::from(o.center), rot);
            let mut c = c;
            c.set_position(parent * *c.position());
            world.insert_collider(c, None);
        }

        let half_body = Vec3::from(airframe.body_size_m) / 2.0;
        let start = track.start_position() + Vec3::Z * half_body.z;
        let yaw = track.start.heading_deg.to_radians();
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(start, Quat::from_rotation_z(yaw)))
            .can_sleep(false)
            .build();
        let drone = world.insert_body(body);
        let collider = ColliderBuilder::cuboid(half_body.x, half_body.y, half_body.z)
            .density(0.0)
            .friction(0.8)
            .active_events(ActiveEvents::empty())
            .build();
        let drone_collider = world.insert_collider(collider, Some(drone));
        world.bodies[drone].set_additional_mass_properties(
            MassProperties::new(
                Vector::ZERO,
                airframe.mass_kg,
                Vector::from(airframe.inertia_kgm2),
            ),
            true,
        );

        let fc = FlightController::new(airframe, cfg.flight_mode).with_acro_rates(cfg.acro);
        let mut sim = Self {
            world,
            drone,
            drone_collider,
            airframe: airframe.clone(),
            rotors: airframe.rotor_positions(),
            torque_signs: airframe
                .rotors
                .map(|r| r.spin.body_torque_sign() * airframe.yaw_moment_per_thrust_m),
            fc,
            external: None,
            thrust_n: [0.0; 4],
            motor_alpha: 1.0 - (-dt_s / airframe.motor_time_constant_s).exp(),
            wind: Wind::new(track.wind, cfg.seed),
            bounds: track.bounds,
            ground_z,
            dt_s,
            step: 0,
            touching: Vec::with_capacity(8),
            touching_now: Vec::with_capacity(8),
            crashed: None,
            state: DroneState {
                position: start,
                velocity: Vec3::ZERO,
                attitude: Quat::from_rotation_z(yaw),
                body_rates: Vec3::ZERO,
                height_m: start.z - ground_z,
                on_ground: true,
            },
        };
        // Settle contacts so the first step already knows the drone stands on the ground.
        sim.world.detect_collisions(&(), &());
        sim.refresh_state();
        sim
    }

    /// As [`Sim::new`], for a drone whose motors an outside autopilot drives: each step then
    /// uses the last [`Sim::set_motor_input`] and ignores the command's sticks and arming
    /// (the autopilot reads those itself). The built-in controller is not run.
    pub fn with_external_autopilot(track: &Track, airframe: &Airframe, cfg: SimConfig) -> Self {
        let mut sim = Self::new(track, airframe, cfg);
        sim.external = Some((
            ExternalController::new(airframe.controller.takeoff_height_m),
            MotorInput::default(),
        ));
        sim
    }

    /// The motor commands for the next steps, from an outside autopilot; ignored by a sim
    /// made with [`Sim::new`].
    pub fn set_motor_input(&mut self, input: MotorInput) {
        if let Some((_, held)) = &mut self.external {
            *held = input;
        }
    }

    /// Hands the drone from the outside autopilot to the built-in controller (the autopilot
    /// stopped answering): a drone in the air is landed where it is. Returns the landing's
    /// event, if it lands; nothing for a sim without an outside autopilot.
    pub fn hand_over_to_builtin(&mut self) -> Option<FlightEvent> {
        let (ext, _) = self.external.take()?;
        self.fc.take_over(&self.state, ext.phase())
    }

    /// True when an outside autopilot drives the motors.
    pub fn is_externally_controlled(&self) -> bool {
        self.external.is_some()
    }

    /// Advances one fixed step with this command.
    pub fn step(&mut self, cmd: &Command) -> StepOutcome {
        let mut out = StepOutcome::default();
        let state = self.state;
        let (world, drone) = (&self.world, self.drone);
        let (targets, ev) = match &mut self.external {
            Some((ext, input)) => ext.update(input, &state),
            None => self
                .fc
                .update(cmd, &state, self.dt_s, || headroom(world, drone, &state)),
        };
        out.flight_event = ev;
        for (t, c) in self.thrust_n.iter_mut().zip(targets) {
            *t += (c - *t) * self.motor_alpha;
        }
        let wind = self.wind.step(self.dt_s);
        let q = state.attitude;
        let body_z = q * Vec3::Z;
        let rb = &mut self.world.bodies[self.drone];
        rb.reset_forces(false);
        rb.reset_torques(false);
        let mut yaw_torque = 0.0;
        for i in 0..4 {
            let point = state.position + q * self.rotors[i];
            rb.add_force_at_point(body_z * self.thrust_n[i], point, false);
            yaw_torque += self.torque_signs[i] * self.thrust_n[i];
        }
        let v_air_body = q.inverse() * (state.velocity - wind);
        let drag = -Vec3::from(self.airframe.drag_n_per_mps2) * v_air_body * v_air_body.abs();
        rb.add_force(q * drag, false);
        let ang_drag = -state.body_rates * self.airframe.angular_drag_nm_per_radps;
        rb.add_torque(q * (Vec3::Z * yaw_torque + ang_drag), true);

        self.world.step();
        self.step += 1;
        self.refresh_state();
        self.after_step(&state, &mut out);
        out
    }

    fn refresh_state(&mut self) {
        let rb = &self.world.bodies[self.drone];
        let q = *rb.rotation();
        let position = rb.translation();
        self.touching_now.clear();
        let mut on_ground = false;
        for pair in self
            .world
            .narrow_phase
            .contact_pairs_with(self.drone_collider)
        {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == self.drone_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            if let Some(c) = self.world.colliders.get(other) {
                if Solid::decode(c.user_data) == Some(Solid::Ground) {
                    on_ground = true;
                }
            }
            self.touching_now.push(other);
        }
        self.state = DroneState {
            position,
            velocity: rb.linvel(),
            attitude: q,
            body_rates: q.inverse() * rb.angvel(),
            height_m: position.z - self.ground_z,
            on_ground,
        };
    }

    fn after_step(&mut self, before: &DroneState, out: &mut StepOutcome) {
        let phase = self.phase();
        let impact_speed = before.velocity.length();
        for &h in &self.touching_now {
            if self.touching.contains(&h) {
                continue;
            }
            let Some(solid) = self
                .world
                .colliders
                .get(h)
                .and_then(|c| Solid::decode(c.user_data))
            else {
                continue;
            };
            let counts = solid != Solid::Ground || phase == FlightPhase::Flying;
            if counts && out.collision.is_none() {
                out.collision = Some(solid);
            }
            if impact_speed > self.airframe.crash_speed_mps && self.crashed.is_none() {
                self.crashed = Some(CrashReason::Impact {
                    speed_mps: impact_speed,
                    with: solid,
                });
                out.crash = self.crashed;
            }
        }
        std::mem::swap(&mut self.touching, &mut self.touching_now);
        if self.crashed.is_none() {
            if !self.bounds.contains(self.state.position) {
                self.crashed = Some(CrashReason::OutOfBounds);
            } else if !self.touching.is_empty() && self.state.tilt() > FLIPPED_TILT_RAD {
                self.crashed = Some(CrashReason::Flipped);
            }
            out.crash = self.crashed;
        }
        if out.crash.is_some() {
            let ev = match &mut self.external {
                Some((ext, _)) => ext.crash(),
                None => self.fc.crash(),
            };
            if let Some(ev) = ev {
                out.flight_event = out.flight_event.or(Some(ev));
            }
        }
    }

    /// The drone's current state.
    pub fn state(&self) -> &DroneState {
        &self.state
    }
    /// Simulated time since the start, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.dt_s as f64
    }
    /// Steps taken so far.
    pub fn step_index(&self) -> u64 {
        self.step
    }
    /// Fixed step length, s.
    pub fn dt_s(&self) -> f32 {
        self.dt_s
    }
    /// Flight phase.
    pub fn phase(&self) -> FlightPhase {
        match &self.external {
            Some((ext, _)) => ext.phase(),
            None => self.fc.phase(),
        }
    }
    /// The flight controller (read-only).
    pub fn controller(&self) -> &FlightController {
        &self.fc
    }
    /// Current thrust of each rotor, N.
    pub fn rotor_thrusts_n(&self) -> [f32; 4] {
        self.thrust_n
    }
    /// The crash, if the drone crashed.
    pub fn crash(&self) -> Option<CrashReason> {
        self.crashed
    }
    /// The airframe being simulated.
    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }
    /// Current wind velocity, m/s.
    pub fn wind_mps(&self) -> Vec3 {
        self.wind.current()
    }
}

fn fixed_box(center: Vec3, rot: Quat, half: Vec3, solid: Solid) -> Collider {
    ColliderBuilder::cuboid(half.x, half.y, half.z)
        .position(Pose::from_parts(center, rot))
        .user_data(solid.encode())
        .build()
}

/// Free height above the drone's centre, m (infinite when nothing is above within 100 m).
fn headroom(world: &PhysicsWorld, drone: RigidBodyHandle, s: &DroneState) -> f32 {
    let filter = QueryFilter::default().exclude_rigid_body(drone);
    let ray = Ray::new(s.position, Vector::Z);
    world
        .cast_ray(&ray, 100.0, true, filter)
        .map(|(_, toi)| toi)
        .unwrap_or(f32::INFINITY)
}
