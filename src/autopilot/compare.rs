//! Our controller against the real one: the same stick sequence (a hover, a full-speed run
//! and its braking, a half-stick step and its braking, a full climb, a full yaw) flown by
//! ArduPilot's Loiter and by the built-in controller, with what each did.

use super::{ArduPilotOptions, AutopilotError};
use crate::airframe::{Airframe, StickResponse};
use crate::control::{Command, FlightPhase, Sticks};
use crate::pilot::{Observation, Pilot};
use crate::run::RunConfig;
use crate::sim::SimConfig;
use crate::track::Track;
use std::path::Path;

/// One step of the sequence: how long, and the sticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSpec {
    /// What it is, for tables.
    pub name: &'static str,
    /// Length, s.
    pub seconds: f64,
    /// The sticks held.
    pub sticks: Sticks,
}

const fn sticks(roll: f32, pitch: f32, yaw: f32, throttle: f32) -> Sticks {
    Sticks {
        roll,
        pitch,
        yaw,
        throttle,
    }
}

/// The sequence, flown once airborne.
pub const SEQUENCE: [StepSpec; 8] = [
    StepSpec {
        name: "hover",
        seconds: 4.0,
        sticks: sticks(0.0, 0.0, 0.0, 0.0),
    },
    StepSpec {
        name: "full forward",
        seconds: 8.0,
        sticks: sticks(0.0, 1.0, 0.0, 0.0),
    },
    StepSpec {
        name: "release (braking)",
        seconds: 8.0,
        sticks: sticks(0.0, 0.0, 0.0, 0.0),
    },
    StepSpec {
        name: "half forward",
        seconds: 5.0,
        sticks: sticks(0.0, 0.5, 0.0, 0.0),
    },
    StepSpec {
        name: "release",
        seconds: 6.0,
        sticks: sticks(0.0, 0.0, 0.0, 0.0),
    },
    StepSpec {
        name: "full climb",
        seconds: 3.0,
        sticks: sticks(0.0, 0.0, 0.0, 1.0),
    },
    StepSpec {
        name: "hold height",
        seconds: 3.0,
        sticks: sticks(0.0, 0.0, 0.0, 0.0),
    },
    StepSpec {
        name: "full yaw left",
        seconds: 4.0,
        sticks: sticks(0.0, 0.0, -1.0, 0.0),
    },
];

/// One sample: time since airborne s, step index, horizontal speed m/s, climb rate m/s,
/// yaw rate deg/s, position m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since the sequence began, s.
    pub t_s: f64,
    /// Index into [`SEQUENCE`].
    pub step: usize,
    /// Horizontal speed, m/s.
    pub speed_mps: f32,
    /// Vertical speed, m/s (+ up).
    pub climb_mps: f32,
    /// Yaw rate, deg/s (+ left).
    pub yaw_dps: f32,
    /// Position, m.
    pub position: glam::Vec3,
}

/// A pilot that arms, plays a list of steps once airborne (each stick held for its time),
/// then lands, recording every step it flies: the controller-steps sequence, and the tests'
/// stick scripts.
pub struct StepsPilot {
    steps: Vec<StepSpec>,
    armed_asked: bool,
    landed_asked: bool,
    start_s: Option<f64>,
    samples: Vec<Sample>,
}

impl StepsPilot {
    /// A pilot for these steps.
    pub fn new(steps: &[StepSpec]) -> Self {
        Self {
            steps: steps.to_vec(),
            armed_asked: false,
            landed_asked: false,
            start_s: None,
            samples: Vec::new(),
        }
    }

    /// What it recorded, one sample per step flown.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// The mean of `f` over the second half of step `step` (once the response has settled).
    pub fn settled_mean(&self, step: usize, f: impl Fn(&Sample) -> f32) -> f32 {
        let start: f64 = self.steps[..step].iter().map(|s| s.seconds).sum();
        let from = start + self.steps[step].seconds / 2.0;
        let v: Vec<f32> = self
            .samples
            .iter()
            .filter(|s| s.step == step && s.t_s > from)
            .map(f)
            .collect();
        v.iter().sum::<f32>() / v.len().max(1) as f32
    }
}

impl Pilot for StepsPilot {
    fn name(&self) -> &str {
        "controller-steps"
    }
    fn command(&mut self, obs: &Observation) -> Command {
        if obs.phase == FlightPhase::Disarmed && !self.armed_asked {
            self.armed_asked = true;
            return Command::toggle();
        }
        if obs.phase != FlightPhase::Flying {
            return Command::HOLD;
        }
        let t0 = *self.start_s.get_or_insert(obs.t_s);
        let t = obs.t_s - t0;
        let mut end = 0.0;
        for (i, step) in self.steps.iter().enumerate() {
            end += step.seconds;
            if t < end {
                let s = obs.state;
                self.samples.push(Sample {
                    t_s: t,
                    step: i,
                    speed_mps: s.velocity.truncate().length(),
                    climb_mps: s.velocity.z,
                    yaw_dps: s.body_rates.z.to_degrees(),
                    position: s.position,
                });
                return Command {
                    sticks: step.sticks,
                    ..Command::HOLD
                };
            }
        }
        if !self.landed_asked {
            self.landed_asked = true;
            return Command::toggle();
        }
        Command::HOLD
    }
}

/// What one controller did with the sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// Which controller.
    pub controller: String,
    /// Every sample.
    pub samples: Vec<Sample>,
    /// Drift of the hover's last half from its start, m.
    pub hover_drift_m: f32,
    /// Top speed at full stick, m/s.
    pub top_speed_mps: f32,
    /// Distance from the release to below 0.2 m/s, m.
    pub braking_distance_m: f32,
    /// Time from the release to below 0.2 m/s, s.
    pub braking_time_s: f64,
    /// Speed at the end of the half-stick step, m/s.
    pub half_stick_speed_mps: f32,
    /// Highest climb rate at full throttle, m/s.
    pub climb_rate_mps: f32,
    /// Mean yaw rate over the full-yaw step's second half, deg/s.
    pub yaw_rate_dps: f32,
}

impl StepResponse {
    fn of(controller: &str, samples: Vec<Sample>) -> Self {
        let step = |i: usize| samples.iter().filter(move |s| s.step == i);
        let hover: Vec<&Sample> = step(0).collect();
        let hover_drift_m = hover
            .iter()
            .skip(hover.len() / 2)
            .map(|s| (s.position - hover[0].position).truncate().length())
            .fold(0.0, f32::max);
        let top_speed_mps = step(1).map(|s| s.speed_mps).fold(0.0, f32::max);
        let release: Vec<&Sample> = step(2).collect();
        let stop = release
            .iter()
            .find(|s| s.speed_mps < 0.2)
            .or(release.last());
        let (braking_distance_m, braking_time_s) = match (release.first(), stop) {
            (Some(a), Some(b)) => ((b.position - a.position).truncate().length(), b.t_s - a.t_s),
            _ => (0.0, 0.0),
        };
        let half_stick_speed_mps = step(3).next_back().map(|s| s.speed_mps).unwrap_or(0.0);
        let climb_rate_mps = step(5).map(|s| s.climb_mps).fold(0.0, f32::max);
        let yaw: Vec<f32> = step(7).map(|s| s.yaw_dps).collect();
        let late = &yaw[yaw.len() / 2..];
        let yaw_rate_dps = late.iter().sum::<f32>() / late.len().max(1) as f32;
        Self {
            controller: controller.to_owned(),
            samples,
            hover_drift_m,
            top_speed_mps,
            braking_distance_m,
            braking_time_s,
            half_stick_speed_mps,
            climb_rate_mps,
            yaw_rate_dps,
        }
    }
}

/// A wide empty field with one far gate: room for a full-speed run.
pub fn field(airframe: &Airframe) -> Track {
    Track::from_ron_str(
        r#"Track(
            name: "controller steps field",
            bounds: (min: (-400.0, -400.0, 0.0), max: (400.0, 400.0, 60.0)),
            start: (position: (0.0, 0.0, 0.0)),
            gates: [(id: "far", center: (0.0, 350.0, 1.8))],
            order: [Forward("far")],
        )"#,
        Path::new("controller-steps.ron"),
        airframe.span_m(),
    )
    .expect("the built-in field is a valid track")
}

fn sequence_s() -> f64 {
    SEQUENCE.iter().map(|s| s.seconds).sum()
}

fn run_config() -> RunConfig {
    RunConfig {
        sim: SimConfig {
            physics_rate_hz: super::SITL_PHYSICS_RATE_HZ,
            ..SimConfig::default()
        },
        max_sim_s: sequence_s() + 25.0,
        stuck_after_s: None,
        ..RunConfig::default()
    }
}

/// The sequence flown by the built-in controller with `response`.
pub fn built_in(airframe: &Airframe, response: StickResponse) -> StepResponse {
    let mut a = airframe.clone();
    a.controller.stick_response = response;
    let track = field(&a);
    let mut p = StepsPilot::new(&SEQUENCE);
    crate::run::fly(&track, &a, &mut p, run_config());
    let name = match response {
        StickResponse::Velocity => "built-in (velocity)",
        StickResponse::Loiter => "built-in (Loiter model)",
    };
    StepResponse::of(name, p.samples)
}

/// The sequence flown by ArduPilot.
pub fn ardupilot(
    airframe: &Airframe,
    opts: &ArduPilotOptions,
) -> Result<StepResponse, AutopilotError> {
    let track = field(airframe);
    let mut p = StepsPilot::new(&SEQUENCE);
    super::fly(&track, airframe, &mut p, run_config(), opts)?;
    Ok(StepResponse::of("ArduPilot Loiter", p.samples))
}

/// The side-by-side table (Markdown).
pub fn table(rows: &[StepResponse]) -> String {
    let mut t = String::from(
        "| controller | hover drift, m | top speed, m/s | braking from top speed, m / s | half stick after 5 s, m/s | climb rate, m/s | yaw rate, °/s |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        t += &format!(
            "| {} | {:.2} | {:.2} | {:.1} / {:.1} | {:.2} | {:.2} | {:.1} |\n",
            r.controller,
            r.hover_drift_m,
            r.top_speed_mps,
            r.braking_distance_m,
            r.braking_time_s,
            r.half_stick_speed_mps,
            r.climb_rate_mps,
            r.yaw_rate_dps
        );
    }
    t
}

/// Horizontal speed against time for each controller, with the steps marked (SVG).
pub fn plot_svg(rows: &[StepResponse]) -> String {
    let (w, h, left, right, top, bottom) = (900.0, 420.0, 60.0, 20.0, 30.0, 50.0);
    let t_max = sequence_s();
    let v_max = rows
        .iter()
        .flat_map(|r| r.samples.iter().map(|s| s.speed_mps))
        .fold(1.0f32, f32::max)
        .ceil() as f64;
    let x = |t: f64| left + (w - left - right) * t / t_max;
    let y = |v: f64| h - bottom - (h - top - bottom) * v / v_max;
    let mut s = format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' font-family='{}' font-size='12'><rect width='100%' height='100%' fill='white'/>",
        crate::figure::FONT_FAMILY
    );
    let mut t_step = 0.0;
    for step in &SEQUENCE {
        s += &format!(
            "<line x1='{0:.1}' y1='{1}' x2='{0:.1}' y2='{2}' stroke='#ccc'/><text x='{3:.1}' y='{4}' fill='#555' font-size='10'>{5}</text>",
            x(t_step),
            top,
            h - bottom,
            x(t_step) + 3.0,
            top - 8.0,
            step.name
        );
        t_step += step.seconds;
    }
    for k in 0..=(v_max as i32) {
        let yk = y(k as f64);
        s += &format!(
            "<text x='{:.1}' y='{:.1}' text-anchor='end'>{k}</text><line x1='{left}' x2='{:.1}' y1='{yk:.1}' y2='{yk:.1}' stroke='#eee'/>",
            left - 6.0,
            yk + 4.0,
            w - right
        );
    }
    let colors = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"];
    for (i, r) in rows.iter().enumerate() {
        let pts: Vec<String> = r
            .samples
            .iter()
            .step_by(12)
            .map(|p| format!("{:.1},{:.1}", x(p.t_s), y(p.speed_mps as f64)))
            .collect();
        s += &format!(
            "<polyline fill='none' stroke='{}' stroke-width='2' points='{}'/><text x='{}' y='{}' fill='{}'>{}</text>",
            colors[i % colors.len()],
            pts.join(" "),
            w - right - 220.0,
            top + 20.0 + 16.0 * i as f64,
            colors[i % colors.len()],
            r.controller
        );
    }
    s += &format!(
        "<text x='{}' y='{}' text-anchor='middle'>time since airborne, s ({t_max:.0} s in all)</text><text x='16' y='{}' transform='rotate(-90 16 {})' text-anchor='middle'>horizontal speed, m/s</text></svg>",
        (left + w - right) / 2.0,
        h - 15.0,
        h / 2.0,
        h / 2.0
    );
    s
}
