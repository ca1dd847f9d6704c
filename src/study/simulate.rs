//! A simulated study: bots as participants, the gaze bot for the eye interface and the stick
//! bot for the remote controller, each participant with their own skill, questionnaire answers
//! drawn around the paper's Table II. Deterministic for a seed; writes a real study folder.

use super::data::{Answers, Interface, Study, StudyConfig, StudyError, counterbalanced_order};
use super::questionnaire::{TlxAnswers, UEQ_POSITIVE_LEFT, UEQ_SCALES, UeqAnswers};
use crate::airframe::Airframe;
use crate::pilot::{GazeBot, GazeBotParams, Pilot, StickBot, StickBotParams};
use crate::rng::Rng;
use crate::run::{RunConfig, fly};
use crate::sim::SimConfig;
use crate::track::Track;
use std::path::Path;

/// Mean TLX ticks (0..=20) per subscale: (remote controller, eye), from the paper's Table II.
const TLX_MEANS: [(f64, f64); 6] = [
    (7.8, 10.5),
    (6.5, 9.0),
    (9.7, 12.1),
    (12.6, 6.8),
    (9.8, 6.1),
    (9.3, 4.5),
];
/// Mean UEQ scale values (−3..3) per scale: (remote controller, eye), from the paper's Table II.
const UEQ_MEANS: [(f64, f64); 6] = [
    (0.33, 1.03),
    (-0.72, -0.55),
    (1.25, 0.13),
    (0.45, 0.63),
    (0.33, 1.45),
    (-1.22, 1.85),
];

/// Simulates `participants` participants into a new study folder `dir` on `track`.
pub fn simulate(
    dir: &Path,
    config: StudyConfig,
    participants: usize,
    seed: u64,
    threads: usize,
) -> Result<Study, StudyError> {
    let airframe = Airframe::default_iris();
    let track = Track::load(&config.track, airframe.span_m())?;
    let mut study = Study::create(dir, config.clone())?;
    // Fly everything first (in parallel), then record in order.
    struct Job {
        participant: usize,
        interface: Interface,
        seed: u64,
    }
    let mut jobs = Vec::new();
    for p in 1..=participants {
        for interface in counterbalanced_order(p) {
            for index in 1..=config.flights_per_interface {
                jobs.push(Job {
                    participant: p,
                    interface,
                    seed: seed * 1_000_003
                        + (p as u64) * 1000
                        + index as u64 * 10
                        + (interface == Interface::Eye) as u64,
                });
            }
        }
    }
    let fly_one = |j: &Job| {
        // Each participant has a skill: faster or more careful, quicker or slower eyes.
        let mut skill = Rng::fork(seed, &format!("skill of participant {}", j.participant));
        let mut pilot: Box<dyn Pilot> = match j.interface {
            Interface::RemoteController => {
                let mut p = StickBotParams::default();
                p.cruise_speed_mps *= 0.8 + 0.4 * skill.uniform();
                p.stick_noise *= 0.5 + skill.uniform();
                Box::new(StickBot::new(&track, &airframe, p, j.seed))
            }
            Interface::Eye => {
                let mut p = GazeBotParams::default();
                p.reaction_delay_s *= 0.7 + 0.6 * skill.uniform();
                p.misclassification_rate *= 0.5 + skill.uniform();
                Box::new(GazeBot::new(&track, &airframe, p, j.seed))
            }
        };
        let cfg = RunConfig {
            sim: SimConfig {
                seed: j.seed,
                ..SimConfig::default()
            },
            max_sim_s: 240.0,
            ..RunConfig::default()
        };
        fly(&track, &airframe, pilot.as_mut(), cfg)
    };
    let results = crate::parallel::map_in_order(&jobs, threads, fly_one, |_| {});
    for p in 1..=participants {
        let id = format!("P{p:02}");
        study.participant(&id)?;
        for interface in counterbalanced_order(p) {
            study.add_familiarisation(&id, interface, config.familiarisation_s)?;
            for (j, outcome) in jobs.iter().zip(&results) {
                if j.participant == p && j.interface == interface {
                    study.add_flight(&id, interface, outcome)?;
                }
            }
            let mut rng = Rng::fork(
                seed,
                &format!("answers of participant {p} about {}", interface.slug()),
            );
            study.add_answers(&id, simulated_answers(interface, &mut rng))?;
        }
    }
    Ok(study)
}

/// Answers around the paper's means, with a participant's own offsets.
fn simulated_answers(interface: Interface, rng: &mut Rng) -> Answers {
    let pick = |(rc, eye): (f64, f64)| if interface == Interface::Eye { eye } else { rc };
    let mut tlx = [0u8; 6];
    for (k, t) in tlx.iter_mut().enumerate() {
        *t = (pick(TLX_MEANS[k]) + rng.normal() as f64 * 2.5)
            .round()
            .clamp(0.0, 20.0) as u8;
    }
    let mut ueq = [4u8; 26];
    for (k, (_, items, n)) in UEQ_SCALES.iter().enumerate() {
        let scale = pick(UEQ_MEANS[k]) + rng.normal() as f64 * 0.6;
        for &item in &items[..*n] {
            let v = (scale + rng.normal() as f64 * 0.7).round().clamp(-3.0, 3.0);
            let answer = if UEQ_POSITIVE_LEFT.contains(&item) {
                4.0 - v
            } else {
                4.0 + v
            };
            ueq[item - 1] = answer as u8;
        }
    }
    Answers {
        interface,
        tlx: TlxAnswers(tlx),
        ueq: UeqAnswers(ueq),
    }
}
