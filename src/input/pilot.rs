//! A person at the keyboard or a gamepad as a [`Pilot`]: the window writes the controls once
//! per frame into a [`LiveControls`] handle, and the attempt's [`HumanPilot`] reads them on every
//! sim step, exactly as a bot would be asked. The sticks hold for every step until the next
//! frame writes new ones; an arm press fires on the first step after it, once.

use crate::control::{Command, Sticks};
use crate::pilot::{Observation, Pilot};
use std::cell::RefCell;
use std::rc::Rc;

/// What the person holds now: the sticks and an arm press not yet flown.
#[derive(Debug, Clone, Copy, Default)]
struct Held {
    sticks: Sticks,
    arm_pressed: bool,
}

/// The window's end of a human pilot: a cheap, cloneable handle (the game is single-threaded)
/// shared by the window, which writes, and the [`HumanPilot`], which reads. Starts centred with
/// no press.
#[derive(Debug, Clone, Default)]
pub struct LiveControls(Rc<RefCell<Held>>);

impl LiveControls {
    /// A fresh handle: centred sticks, no press.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the sticks every following step flies with, until the next call.
    pub fn set_sticks(&self, sticks: Sticks) {
        self.0.borrow_mut().sticks = sticks;
    }

    /// Asks for arm + take-off (or land + disarm) on the next step; presses before that step
    /// count once. The caller decides whether a press counts at all (the game ignores one
    /// during the countdown).
    pub fn press_arm(&self) {
        self.0.borrow_mut().arm_pressed = true;
    }

    /// The sticks held now.
    pub fn sticks(&self) -> Sticks {
        self.0.borrow().sticks
    }
}

/// A person flying with the keyboard or a gamepad: on every step, the sticks the window last
/// wrote, and the arm toggle on the first step after a press only.
#[derive(Debug, Clone)]
pub struct HumanPilot {
    controls: LiveControls,
    name: &'static str,
}

impl HumanPilot {
    /// A pilot reading `controls`; `name` is the input's (`keyboard`, `gamepad`).
    pub fn new(controls: LiveControls, name: &'static str) -> Self {
        Self { controls, name }
    }
}

impl Pilot for HumanPilot {
    fn name(&self) -> &str {
        self.name
    }

    fn command(&mut self, _obs: &Observation) -> Command {
        let mut held = self.controls.0.borrow_mut();
        Command {
            sticks: held.sticks,
            toggle_arm: std::mem::take(&mut held.arm_pressed),
            action: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airframe::Airframe;
    use crate::control::FlightPhase;
    use crate::track::Track;

    fn ask(pilot: &mut HumanPilot, track: &Track, step: u64) -> Command {
        let state = crate::run::film::start_moment(track, &Airframe::default_iris()).state;
        pilot.command(&Observation {
            step,
            t_s: step as f64 * 0.0025,
            state: &state,
            phase: FlightPhase::Disarmed,
            next_order_index: Some(0),
            lap: 1,
            track,
        })
    }

    fn track() -> Track {
        Track::from_ron_str(
            r#"Track(name: "t", bounds: (min: (-5.0, -5.0, 0.0), max: (20.0, 5.0, 6.0)),
               start: (position: (0.0, 0.0, 0.0)), gates: [(id: "a", center: (8.0, 0.0, 1.8))],
               order: [Forward("a")])"#,
            std::path::Path::new("t.ron"),
            0.5,
        )
        .unwrap()
    }

    #[test]
    fn the_sticks_hold_for_every_step_until_the_next_frame_writes() {
        let t = track();
        let live = LiveControls::new();
        let mut p = HumanPilot::new(live.clone(), "keyboard");
        assert_eq!(ask(&mut p, &t, 0), Command::HOLD, "starts centred");
        let s = Sticks {
            pitch: 0.6,
            yaw: -0.2,
            ..Sticks::CENTER
        };
        live.set_sticks(s);
        for k in 1..10 {
            assert_eq!(ask(&mut p, &t, k).sticks, s, "step {k}");
        }
        live.set_sticks(Sticks::CENTER);
        assert_eq!(ask(&mut p, &t, 10).sticks, Sticks::CENTER);
        assert_eq!(p.name(), "keyboard");
    }

    #[test]
    fn an_arm_press_fires_on_the_first_step_after_it_only() {
        let t = track();
        let live = LiveControls::new();
        let mut p = HumanPilot::new(live.clone(), "gamepad");
        live.press_arm();
        live.press_arm(); // twice before a step: still one toggle
        let toggles: Vec<bool> = (0..5).map(|k| ask(&mut p, &t, k).toggle_arm).collect();
        assert_eq!(toggles, [true, false, false, false, false]);
        live.press_arm();
        assert!(ask(&mut p, &t, 5).toggle_arm, "a new press fires again");
        assert!(!ask(&mut p, &t, 6).toggle_arm);
    }
}
