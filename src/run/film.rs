//! Turning a run into pictures: fly a pilot through the deterministic sim and keep the moments
//! to draw (pose, rotor spin, gate looks, trail so far) as [`crate::scene`] data for the
//! renderer. Pure: no GPU, no clock.

use super::{Run, RunConfig, RunOutcome};
use crate::airframe::Airframe;
use crate::pilot::Pilot;
use crate::scene::{GateLook, Moment, RotorSpin, gate_looks};
use crate::sim::Sim;
use crate::track::Track;
use glam::Vec3;

/// The drone sitting disarmed on the start pad, the first gate next.
pub fn start_moment(track: &Track, airframe: &Airframe) -> Moment {
    let sim = Sim::new(track, airframe, Default::default());
    let mut gates = vec![GateLook::Upcoming; track.gates.len()];
    if let Some(g) = track
        .order
        .first()
        .and_then(|p| track.gate_index(p.gate_id()))
    {
        gates[g] = GateLook::Next;
    }
    Moment {
        t_s: 0.0,
        state: *sim.state(),
        rotor_angles_rad: [0.0; 4],
        gates,
        trail_len: 0,
    }
}

/// A filmed run: its moments, its trail (the 50 Hz trajectory positions) and its outcome.
#[derive(Debug, Clone)]
pub struct Film {
    /// Moments, in time order.
    pub moments: Vec<Moment>,
    /// Every trajectory sample's position, m.
    pub trail: Vec<Vec3>,
    /// What the run produced.
    pub outcome: RunOutcome,
}

/// Flies `pilot` on `track` and keeps a moment every `every_steps` physics steps (at least 1),
/// stopping when the run is done or at `until_s`. The first moment is the start and the last
/// the moment it stopped.
pub fn film(
    track: &Track,
    airframe: &Airframe,
    pilot: &mut dyn Pilot,
    cfg: RunConfig,
    every_steps: u64,
    until_s: Option<f64>,
) -> Film {
    let name = pilot.name().to_owned();
    let mut run = Run::new(track, airframe, &name, cfg);
    let mut spin = RotorSpin::for_airframe(airframe);
    let every = every_steps.max(1);
    let mut moments = Vec::new();
    let mut looks = Vec::new();
    let keep =
        |moments: &mut Vec<Moment>, run: &Run, spin: &RotorSpin, looks: &mut Vec<GateLook>| {
            gate_looks(track, run.race(), looks);
            moments.push(Moment {
                t_s: run.sim().time_s(),
                state: *run.sim().state(),
                rotor_angles_rad: spin.angles_rad(),
                gates: looks.clone(),
                trail_len: run.trajectory().len(),
            });
        };
    keep(&mut moments, &run, &spin, &mut looks);
    loop {
        if run.done() || until_s.is_some_and(|u| run.sim().time_s() >= u) {
            break;
        }
        let cmd = pilot.command(&run.observation());
        run.step(cmd);
        spin.advance(run.sim().dt_s(), run.sim().rotor_thrusts_n());
        if run.sim().step_index().is_multiple_of(every) {
            keep(&mut moments, &run, &spin, &mut looks);
        }
    }
    if moments.last().is_some_and(|m| m.t_s < run.sim().time_s()) {
        keep(&mut moments, &run, &spin, &mut looks);
    }
    let trail = run.trajectory().iter().map(|s| s.position).collect();
    Film {
        moments,
        trail,
        outcome: run.finish(&name),
    }
}
