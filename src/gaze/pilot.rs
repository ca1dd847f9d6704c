//! The eye as a [`Pilot`]: the gaze link's messages, behind the failsafes, fly the drone step
//! by step like any other pilot. The window owns an [`EyeFeed`] and fills it once per frame
//! (the messages drained from the link, the safety pilot's gamepad); the [`EyePilot`] holds a
//! clone and, on each sim step, takes what arrived since the last one. Everything the pilot
//! decides is timed by sim time, so a paused game neither goes stale nor lands the drone, and
//! the same messages at the same steps give the same flight.
//!
//! The game steps the sim in a batch each frame (as many fixed steps as the frame's time
//! holds). With a [`StepClock`] the game says which wall-clock instant each step of the batch
//! stands for, and a step takes only the messages the gaze thread had sent by then: a message
//! acts at the step of its own arrival, as it would with the sim on a thread of its own, not at
//! the first step of the next frame's batch. Without a clock every waiting message is taken.
//!
//! The capture → command latency (capture instant to the instant of the step that first
//! applies the message's command) is recorded in the feed, for the HUD and the attempt's
//! recording: once per message flown; so is the capture → frame time (to the frame whose
//! batch held that step, when the drone's answer can first be drawn). When several messages
//! arrive between two steps only the newest one's command is applied, so only it is measured.

use super::failsafe::{EyeFailsafe, EyeState};
use super::link::EyeMessage;
use crate::control::{ActionMagnitudes, Command, GazeAction, Sticks};
use crate::pilot::{Observation, Pilot};
use crate::tuning::FailsafeTuning;
use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::Instant;

/// The wall-clock instant the sim step being taken stands for, and the instant of the frame
/// whose batch it is in, set by the game before each step (`None`: now, for both).
pub type StepClock = Rc<Cell<Option<(Instant, Instant)>>>;

/// Capture → command latencies, ms, with percentiles.
#[derive(Debug, Clone, Default)]
pub struct Latency {
    samples: Vec<f64>,
}

impl Latency {
    /// Records one latency, ms.
    pub fn push(&mut self, ms: f64) {
        self.samples.push(ms);
    }

    /// The `p`-th percentile (0..1) of the samples (the nearest rank), ms; `None` with none.
    pub fn percentile(&self, p: f64) -> Option<f64> {
        crate::summary::percentile(&self.samples, p)
    }

    /// Samples so far.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True with no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// `{ "n", "p50", "p95", "max" }` for the recording.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "n": self.samples.len(),
            "p50": self.percentile(0.5),
            "p95": self.percentile(0.95),
            "max": self.percentile(1.0),
        })
    }
}

/// At most this many messages wait for the next step (about 8 s at 30 frames/s: a long pause);
/// older ones are dropped.
const MAX_WAITING: usize = 256;

/// A message as the pilot needs it.
#[derive(Debug, Clone, Copy)]
struct Arrival {
    captured: Instant,
    sent: Instant,
    action: Option<GazeAction>,
}

#[derive(Debug)]
struct Feed {
    waiting: VecDeque<Arrival>,
    action: Option<GazeAction>,
    pad: Option<Sticks>,
    arm_pressed: bool,
    state: EyeState,
    latency: Latency,
    /// Capture → result sent by the gaze thread, ms (the pipeline's share of `latency`).
    pipeline: Latency,
    /// Capture → the frame whose batch applied it, ms.
    to_frame: Latency,
    /// The instant of the step being taken, when the game gives one.
    clock: Option<StepClock>,
}

/// The window's end of the eye pilot: a cheap handle (clones share one feed) that the window
/// fills once per frame and reads for the HUD. Single-threaded, like the game.
#[derive(Debug, Clone)]
pub struct EyeFeed(Rc<RefCell<Feed>>);

impl Default for EyeFeed {
    fn default() -> Self {
        Self::new()
    }
}

impl EyeFeed {
    /// An empty feed: no message yet (the pilot holds), no gamepad, no latency measured.
    pub fn new() -> Self {
        Self(Rc::new(RefCell::new(Feed {
            waiting: VecDeque::new(),
            action: None,
            pad: None,
            arm_pressed: false,
            state: EyeState::NoFace,
            latency: Latency::default(),
            pipeline: Latency::default(),
            to_frame: Latency::default(),
            clock: None,
        })))
    }

    /// Steps take the messages sent by the instant `clock` says they stand for (see the
    /// module's notes).
    pub fn set_step_clock(&self, clock: StepClock) {
        self.0.borrow_mut().clock = Some(clock);
    }

    /// Capture → the frame whose sim batch applied the message, ms: when the drone's answer
    /// can first be drawn (the applied latency plus the wait for that frame).
    pub fn frame_latency(&self) -> Latency {
        self.0.borrow().to_frame.clone()
    }

    /// Hands the pilot one message drained from the link. A problem (no reading) is not a
    /// message for the failsafes: with nothing fresh, the pilot holds and then lands.
    pub fn push(&self, m: &EyeMessage) {
        let mut f = self.0.borrow_mut();
        f.action = m.action;
        if m.error.is_some() {
            return;
        }
        if f.waiting.len() >= MAX_WAITING {
            f.waiting.pop_front();
        }
        f.waiting.push_back(Arrival {
            captured: m.captured,
            sent: m.sent,
            action: m.action,
        });
    }

    /// The safety pilot for the coming steps: the gamepad's sticks (`None`: no gamepad) and
    /// whether its arm button was pressed this frame. A press fires once, on the next step.
    pub fn set_safety_pilot(&self, pad: Option<Sticks>, arm_pressed: bool) {
        let mut f = self.0.borrow_mut();
        f.pad = pad;
        f.arm_pressed |= arm_pressed;
    }

    /// Why the eye is or is not flying, as of the pilot's last step.
    pub fn state(&self) -> EyeState {
        self.0.borrow().state
    }

    /// The capture → command latencies measured so far.
    pub fn latency(&self) -> Latency {
        self.0.borrow().latency.clone()
    }

    /// The same messages' capture → result-sent times: the pipeline's share of
    /// [`Self::latency`] (the rest is the wait for the game's next sim step).
    pub fn pipeline_latency(&self) -> Latency {
        self.0.borrow().pipeline.clone()
    }

    /// The newest message's action (`None`: no face, no profile, or a problem).
    pub fn action(&self) -> Option<GazeAction> {
        self.0.borrow().action
    }
}

/// The eye, flying: the feed's messages through the failsafes, one command per sim step.
#[derive(Debug)]
pub struct EyePilot {
    feed: EyeFeed,
    failsafe: EyeFailsafe,
}

impl EyePilot {
    /// A pilot reading `feed`, with the given failsafes and action magnitudes.
    pub fn new(feed: EyeFeed, failsafe: FailsafeTuning, actions: ActionMagnitudes) -> Self {
        Self {
            feed,
            failsafe: EyeFailsafe::new(failsafe, actions),
        }
    }
}

impl Pilot for EyePilot {
    fn name(&self) -> &str {
        "eye"
    }

    /// Takes the messages that arrived since the last step (stamped with this step's sim
    /// time), and returns the failsafes' command: the eye's action, hold, a landing, or the
    /// safety pilot's sticks. The newest message's latency is recorded.
    fn command(&mut self, obs: &Observation) -> Command {
        let (arrived, pad, arm, at, frame) = {
            let mut f = self.feed.0.borrow_mut();
            let arm = std::mem::take(&mut f.arm_pressed);
            let (at, frame) = f
                .clock
                .as_ref()
                .and_then(|c| c.get())
                .unwrap_or_else(|| (Instant::now(), Instant::now()));
            // The messages sent by this step's instant; later ones wait for a later step.
            let due = f.waiting.iter().take_while(|a| a.sent <= at).count();
            let arrived: VecDeque<Arrival> = f.waiting.drain(..due).collect();
            (arrived, f.pad, arm, at, frame)
        };
        for a in &arrived {
            self.failsafe.message(obs.t_s, a.action);
        }
        let cmd = self.failsafe.command(obs.t_s, obs.phase, pad, arm);
        let mut f = self.feed.0.borrow_mut();
        f.state = self.failsafe.state();
        if let Some(newest) = arrived.back() {
            let ms = |later: Instant| {
                later
                    .saturating_duration_since(newest.captured)
                    .as_secs_f64()
                    * 1e3
            };
            f.latency.push(ms(at));
            f.to_frame.push(ms(frame));
            f.pipeline.push(
                newest
                    .sent
                    .saturating_duration_since(newest.captured)
                    .as_secs_f64()
                    * 1e3,
            );
        }
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{DroneState, FlightPhase};
    use crate::gaze::link::LinkProblem;
    use crate::track::Track;
    use glam::{Quat, Vec3};

    fn message(action: Option<GazeAction>) -> EyeMessage {
        EyeMessage {
            captured: Instant::now(),
            sent: Instant::now(),
            t_s: 0.0,
            features: None,
            action,
            raw: None,
            eyes_closed: false,
            thumbnail: None,
            error: None,
            process_ms: 0.0,
        }
    }

    /// Steps a pilot at sim times, in a flying phase, on a one-gate track.
    struct Rig {
        track: Track,
        state: DroneState,
        step: u64,
    }

    impl Rig {
        fn new() -> Self {
            let track = Track::from_ron_str(
                r#"Track(
                    name: "one gate",
                    bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),
                    start: (position: (0.0, 0.0, 0.0)),
                    gates: [(id: "a", center: (8.0, 0.0, 1.8))],
                    order: [Forward("a")],
                )"#,
                std::path::Path::new("one-gate.ron"),
                0.5,
            )
            .unwrap();
            let state = DroneState {
                position: Vec3::new(0.0, 0.0, 1.0),
                velocity: Vec3::ZERO,
                attitude: Quat::IDENTITY,
                body_rates: Vec3::ZERO,
                height_m: 1.0,
                on_ground: false,
            };
            Self {
                track,
                state,
                step: 0,
            }
        }

        fn at(&mut self, p: &mut EyePilot, t_s: f64, phase: FlightPhase) -> Command {
            self.step += 1;
            p.command(&Observation {
                step: self.step,
                t_s,
                state: &self.state,
                phase,
                next_order_index: Some(0),
                lap: 1,
                track: &self.track,
            })
        }
    }

    fn pilot() -> (EyeFeed, EyePilot) {
        let feed = EyeFeed::new();
        let p = EyePilot::new(
            feed.clone(),
            FailsafeTuning::default(),
            ActionMagnitudes::default(),
        );
        (feed, p)
    }

    #[test]
    fn a_lost_face_holds_then_lands_once() {
        let (feed, mut p) = pilot();
        let mut rig = Rig::new();
        feed.push(&message(Some(GazeAction::Wide)));
        assert!(rig.at(&mut p, 0.0, FlightPhase::Flying).sticks.pitch > 0.0);
        assert_eq!(feed.state(), EyeState::Flying);
        let mut toggles = 0;
        let mut t = 0.0;
        while t < 6.0 {
            t += 0.01;
            feed.push(&message(None));
            let cmd = rig.at(&mut p, t, FlightPhase::Flying);
            if t < 2.9 {
                assert_eq!(cmd, Command::HOLD, "holds at once, at {t}");
                assert_eq!(feed.state(), EyeState::NoFace);
            }
            toggles += cmd.toggle_arm as u32;
        }
        assert_eq!(toggles, 1, "lands once");
        assert_eq!(feed.state(), EyeState::Landing);
        assert_eq!(feed.action(), None);
    }

    #[test]
    fn with_a_step_clock_a_message_acts_at_the_step_of_its_arrival() {
        use std::time::Duration;
        let (feed, mut p) = pilot();
        let clock = StepClock::default();
        feed.set_step_clock(clock.clone());
        let mut rig = Rig::new();
        let t0 = Instant::now();
        let ms = |n: u64| t0 + Duration::from_millis(n);
        // Two messages drained in one frame: wide sent at +10 ms, far-left at +30 ms, both
        // captured at +0 ms; the frame's batch steps through +0 … +40 ms.
        for (sent, a) in [(10, GazeAction::Wide), (30, GazeAction::FarLeft)] {
            let mut m = message(Some(a));
            (m.captured, m.sent) = (ms(0), ms(sent));
            feed.push(&m);
        }
        let frame = ms(40);
        clock.set(Some((ms(5), frame)));
        assert_eq!(
            rig.at(&mut p, 0.0, FlightPhase::Flying),
            Command::HOLD,
            "nothing sent yet"
        );
        clock.set(Some((ms(15), frame)));
        assert!(
            rig.at(&mut p, 0.01, FlightPhase::Flying).sticks.pitch > 0.0,
            "wide, at +15"
        );
        clock.set(Some((ms(25), frame)));
        assert!(rig.at(&mut p, 0.02, FlightPhase::Flying).sticks.pitch > 0.0);
        clock.set(Some((ms(35), frame)));
        assert!(
            rig.at(&mut p, 0.03, FlightPhase::Flying).sticks.yaw < 0.0,
            "far-left, at +35"
        );
        // Each is measured to its own step, and to the frame.
        let l = feed.latency();
        assert_eq!(l.len(), 2);
        assert!((l.percentile(0.0).unwrap() - 15.0).abs() < 0.5, "{l:?}");
        assert!((l.percentile(1.0).unwrap() - 35.0).abs() < 0.5, "{l:?}");
        assert!((feed.frame_latency().percentile(1.0).unwrap() - 40.0).abs() < 0.5);
    }

    #[test]
    fn a_stale_feed_holds_and_problems_are_not_messages() {
        let (feed, mut p) = pilot();
        let mut rig = Rig::new();
        feed.push(&message(Some(GazeAction::FarLeft)));
        assert!(rig.at(&mut p, 0.0, FlightPhase::Flying).sticks.yaw < 0.0);
        assert!(rig.at(&mut p, 0.4, FlightPhase::Flying).sticks.yaw < 0.0);
        let mut problem = message(None);
        problem.error = Some(LinkProblem::Frame {
            message: "camera gone".into(),
        });
        feed.push(&problem);
        assert_eq!(rig.at(&mut p, 0.6, FlightPhase::Flying), Command::HOLD);
        assert_eq!(feed.state(), EyeState::NoFace);
        assert_eq!(feed.latency().len(), 1, "a problem carries no command");
        // A fresh message flies again at once.
        feed.push(&message(Some(GazeAction::FarLeft)));
        assert!(rig.at(&mut p, 0.61, FlightPhase::Flying).sticks.yaw < 0.0);
    }

    #[test]
    fn the_safety_pilot_takes_over_and_its_arm_press_fires_once() {
        let (feed, mut p) = pilot();
        let mut rig = Rig::new();
        let pad = Sticks {
            pitch: -0.8,
            ..Sticks::CENTER
        };
        feed.push(&message(Some(GazeAction::FarLeft)));
        feed.set_safety_pilot(Some(pad), false);
        assert_eq!(rig.at(&mut p, 0.0, FlightPhase::Flying).sticks, pad);
        assert_eq!(feed.state(), EyeState::SafetyPilot);
        feed.set_safety_pilot(Some(Sticks::CENTER), true);
        assert!(rig.at(&mut p, 0.1, FlightPhase::Flying).toggle_arm);
        assert!(!rig.at(&mut p, 0.11, FlightPhase::Flying).toggle_arm);
        // Sticks centred for longer than the hold: the eye flies again.
        feed.set_safety_pilot(Some(Sticks::CENTER), false);
        feed.push(&message(Some(GazeAction::FarLeft)));
        assert!(rig.at(&mut p, 2.5, FlightPhase::Flying).sticks.yaw < 0.0);
        assert_eq!(feed.state(), EyeState::Flying);
    }

    #[test]
    fn latency_is_recorded_once_per_message() {
        let (feed, mut p) = pilot();
        let mut rig = Rig::new();
        let old = message(Some(GazeAction::Center));
        std::thread::sleep(std::time::Duration::from_millis(30));
        feed.push(&old);
        feed.push(&message(Some(GazeAction::Center)));
        rig.at(&mut p, 0.0, FlightPhase::Flying);
        let l = feed.latency();
        assert_eq!(l.len(), 1, "only the newest message's command is applied");
        assert!(
            l.percentile(1.0).unwrap() < 30.0,
            "and it is the one measured"
        );
        rig.at(&mut p, 0.01, FlightPhase::Flying);
        assert_eq!(feed.latency().len(), 1, "a message is applied once");
        feed.push(&message(Some(GazeAction::Center)));
        rig.at(&mut p, 0.02, FlightPhase::Flying);
        let l = feed.latency();
        assert_eq!(l.len(), 2);
        assert!(l.percentile(0.5).is_some_and(|ms| ms >= 0.0));
        assert_eq!(l.to_json()["n"], 2);
    }
}
