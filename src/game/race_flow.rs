//! Attempts, from start to record: who flies ([`PilotKind`] → a [`Pilot`]: a person through
//! [`LiveControls`], the eyes, a bot or a replay), starting one on the selected track, leaving
//! it (recording it once, counting it for a study), the next attempt, and the track file
//! changing under an attempt (it reloads when the attempt is not racing).

use super::app::App;
use super::problem::StartProblem;
use super::records::{self, AttemptEnd};
use super::screen::{RaceView, Screen};
use super::session::{Session, Stage};
use super::study_run::{StudyAttempt, StudyRun};
use super::tracks;
use crate::control::FlightMode;
use crate::input::{HumanPilot, LiveControls};
use crate::pilot::{BotParams, Feel, GazeBot, GazeBotParams, Pilot, PilotKind, PilotRecipe};
use crate::run::{RunConfig, RunOutcome};
use crate::sim::SimConfig;
use crate::study::Interface;
use crate::track::Track;
use crate::virtual_pilot::VIRTUAL_FPS;
use crate::virtual_pilot::eye_bot::{DEFAULT_PROCESSING_S, anticipated_latency_s};
use crate::virtual_pilot::live::LivePilot;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// A pilot ready to fly an attempt: the pilot, the run's settings, the person's controls.
struct Seat {
    pilot: Box<dyn Pilot>,
    cfg: RunConfig,
    controls: Option<LiveControls>,
}

impl App {
    /// Starts an attempt on the selected track flown by `kind` (a replay:
    /// `Replay(<attempt>/replay.json)`), the settings' number of laps.
    pub(super) fn start_race(&mut self, kind: PilotKind) {
        self.start_attempt(kind, self.settings.laps, None);
        // A trial of the editor's track that could not start goes back to the editor.
        if self.trial.is_some() && self.screens.current().race().is_none() {
            self.end_trial();
        }
    }

    /// Starts a race with a live pilot (the menu's Race, `--input`); replays are watched from
    /// the recordings instead.
    pub(super) fn start_live_race(&mut self, kind: PilotKind) {
        if matches!(kind, PilotKind::Replay(_)) {
            self.toast("a replay is watched from the recordings");
            return;
        }
        self.start_race(kind);
    }

    /// Starts a study attempt with `iface`: practice or a counted flight, one lap.
    pub(super) fn start_study_attempt(&mut self, kind: StudyAttempt, iface: Interface) {
        let input = StudyRun::input_for(iface, self.gamepads.active_name().is_some());
        self.start_attempt(input, 1, Some((kind, iface)));
    }

    /// Starts `laps` laps on the selected track flown by `kind`; says why in a toast when it
    /// cannot (the track did not load, no eye profile, a recording of another track or
    /// airframe).
    fn start_attempt(
        &mut self,
        kind: PilotKind,
        laps: u32,
        study: Option<(StudyAttempt, Interface)>,
    ) {
        // A trial of the editor's track flies it as it stands; else the menu's selection.
        let trial = self
            .trial
            .as_ref()
            .map(|t| (t.track.clone(), t.path.clone()));
        let (Some(track), Some(track_path)) = (match &trial {
            Some((t, p)) => (Some(t.clone()), Some(p.clone())),
            None => (
                self.tracks.selected().cloned(),
                self.tracks.selected_path().map(Path::to_owned),
            ),
        }) else {
            self.toast("this track did not load; pick another");
            return;
        };
        // Eyes give position-hold intents: acro is for sticks.
        let flight_mode = match (&kind, self.settings.flight_mode) {
            // ArduPilot flies Loiter whatever the setting.
            _ if self.opts.autopilot.is_some() => FlightMode::PositionHold,
            (PilotKind::Eye, FlightMode::Acro) => {
                self.toast("the eyes fly position hold: acro is for a gamepad or the keyboard");
                FlightMode::PositionHold
            }
            (_, m) => m,
        };
        let cfg = RunConfig {
            sim: SimConfig {
                flight_mode,
                acro: self.settings.acro,
                seed: self.seed,
                // ArduPilot's IMU needs its own physics rate.
                physics_rate_hz: if self.opts.autopilot.is_some() {
                    crate::autopilot::SITL_PHYSICS_RATE_HZ
                } else {
                    crate::sim::DEFAULT_PHYSICS_RATE_HZ
                },
            },
            laps: laps.max(1),
            ..RunConfig::default()
        };
        let seat = match self.seat(&kind, &track, cfg) {
            Ok(s) => s,
            Err(e) => {
                self.toast(e.to_string());
                return;
            }
        };
        self.seed += 1;
        let best = records::best_laps(&self.data, &track.name, &self.settings.pilot_name, 5);
        let ghost = if self.settings.show_ghost {
            best.first().map(records::lap_positions).unwrap_or_default()
        } else {
            Vec::new()
        };
        let countdown = !kind.is_bot() || self.opts.exit_after_laps.is_none();
        let session = match &self.opts.autopilot {
            None => Session::new(
                &track,
                &self.airframe,
                seat.cfg,
                seat.pilot,
                &self.settings.pilot_name,
                countdown,
            ),
            Some(ap) => {
                let mut ap = ap.clone();
                ap.work_dir = ap
                    .work_dir
                    .join(format!("attempt-seed{}", seat.cfg.sim.seed));
                match Session::with_ardupilot(
                    &track,
                    &self.airframe,
                    seat.cfg,
                    seat.pilot,
                    &self.settings.pilot_name,
                    countdown,
                    &ap,
                ) {
                    Ok(s) => s,
                    Err(e) => {
                        self.toast(format!("ArduPilot cannot fly: {e}"));
                        return;
                    }
                }
            }
        };
        if kind == PilotKind::Eye {
            self.eye.set_step_clock(session.step_clock());
        }
        if trial.is_none() {
            self.settings.last_track = Some(track_path.clone());
            self.tracks.watch(&track_path);
        }
        let started = SystemTime::now();
        let (folder, journal) =
            match self.open_journal(&kind, &track, &track_path, started, &session, study) {
                Some((dir, j)) => (Some(dir), Some(j)),
                None => (None, None),
            };
        self.screens.show(Screen::Race(Box::new(RaceView {
            session,
            track_path,
            pilot: kind,
            controls: seat.controls,
            arm_pressed: false,
            ghost,
            camera: self.settings.camera,
            paused: false,
            started,
            saved: None,
            folder,
            journal,
            best,
            study,
        })));
    }

    /// The pilot for `kind` on `track` and the run's settings (`cfg`, or the replay's own);
    /// why when it cannot fly here.
    fn seat(
        &mut self,
        kind: &PilotKind,
        track: &Track,
        cfg: RunConfig,
    ) -> Result<Seat, StartProblem> {
        match kind {
            PilotKind::Keyboard | PilotKind::Gamepad => {
                let controls = LiveControls::new();
                Ok(Seat {
                    pilot: Box::new(HumanPilot::new(controls.clone(), kind.name())),
                    cfg,
                    controls: Some(controls),
                })
            }
            PilotKind::Eye => {
                let eyes = self.eye.pilot(self.settings.tuning)?;
                // The virtual pilot's eyes do what a gaze bot decides.
                let pilot: Box<dyn Pilot> = match self.eye.virtual_prompter() {
                    Some(prompter) => {
                        let bot = GazeBot::new(
                            track,
                            &self.airframe,
                            GazeBotParams {
                                misclassification_rate: 0.0,
                                // The person allows for the eye link's lag, as the bench's
                                // eye bot does.
                                controller_latency_s: anticipated_latency_s(
                                    &self.settings.tuning,
                                    VIRTUAL_FPS,
                                    DEFAULT_PROCESSING_S,
                                ),
                                // Its feel is of the built-in controller, not ArduPilot.
                                feel: if self.opts.autopilot.is_some() {
                                    Feel::Sight
                                } else {
                                    Feel::PositionHold.within(&self.airframe, &cfg.sim)
                                },
                                ..GazeBotParams::default()
                            },
                            self.seed,
                        );
                        Box::new(LivePilot::new(bot, eyes, prompter))
                    }
                    None => eyes,
                };
                Ok(Seat {
                    pilot,
                    cfg,
                    controls: None,
                })
            }
            PilotKind::EyeBot => Err(StartProblem::EyeBot),
            PilotKind::StickBot | PilotKind::GazeBot | PilotKind::Replay(_) => {
                let mut recipe = PilotRecipe::new(kind, &BotParams::default())?;
                if self.opts.autopilot.is_some() {
                    recipe = recipe.by_sight();
                }
                let cfg = match recipe.replay() {
                    Some(r) => {
                        r.check_flyable_on(track, &self.airframe)?;
                        RunConfig::of_replay(r)
                    }
                    None => cfg,
                };
                Ok(Seat {
                    pilot: recipe.build(track, &self.airframe, self.seed, &cfg.sim),
                    cfg,
                    controls: None,
                })
            }
        }
    }

    /// Records the attempt on screen (once), as it stands: for a finished or crashed one.
    pub(super) fn record(&mut self, end: AttemptEnd) {
        let Some(race) = self.screens.current_mut().race_mut() else {
            return;
        };
        if race.saved.is_some() {
            return;
        }
        let outcome = race.session.outcome();
        let autopilot = race.session.autopilot_report();
        let (path, pilot, started) = (race.track_path.clone(), race.pilot.clone(), race.started);
        let folder = race.folder.clone();
        let journal = race.journal.take();
        let saved = self.save_outcome(&path, &pilot, started, end, &outcome, folder, journal);
        self.save_autopilot_report(saved.as_deref(), autopilot);
        if let Some(r) = self.screens.current_mut().race_mut() {
            r.saved = saved;
        }
    }

    /// The folder and journal of a new attempt (none for a replay, which is not recorded):
    /// from the first step on, the flight is on the disk within half a second.
    fn open_journal(
        &mut self,
        kind: &PilotKind,
        track: &Track,
        track_path: &Path,
        started: SystemTime,
        session: &crate::game::session::Session,
        study: Option<(StudyAttempt, Interface)>,
    ) -> Option<(PathBuf, crate::race::Journal)> {
        if matches!(kind, PilotKind::Replay(_)) {
            return None;
        }
        let info = records::AttemptInfo {
            track_file: track_path,
            pilot: &self.settings.pilot_name,
            input: kind.name(),
            started,
            end: AttemptEnd::Interrupted,
            latency_ms: None,
        };
        let header = session.run().outcome("").replay?;
        // A counted study flight says which one it is, for a recovery after a kill.
        let study = match (study, &self.study) {
            (Some((StudyAttempt::Flight, iface)), Some(run)) => {
                run.record().map(|p| records::StudyFlightRef {
                    study_dir: run.study.dir.clone(),
                    participant: p.id.clone(),
                    interface: iface,
                    index: p.flights_with(iface).len() + 1,
                })
            }
            _ => None,
        };
        let opened = records::create_attempt_dir(&self.data, &track.name, &info, study.as_ref())
            .and_then(|dir| {
                let j = crate::race::Journal::create(&dir, &header)?;
                Ok((dir, j))
            });
        match opened {
            Ok(j) => Some(j),
            Err(e) => {
                self.show_problem(format!(
                    "the attempt is not journalled as it flies (it is saved at its end): {e}"
                ));
                None
            }
        }
    }

    /// Writes an attempt's folder; replays and attempts that never stepped are not recorded.
    fn save_outcome(
        &mut self,
        track_path: &Path,
        pilot: &PilotKind,
        started: SystemTime,
        end: AttemptEnd,
        outcome: &RunOutcome,
        folder: Option<PathBuf>,
        journal: Option<crate::race::Journal>,
    ) -> Option<PathBuf> {
        // The journal's file stays on the disk until the attempt is saved; the open handle
        // (and its lock) goes now.
        drop(journal);
        if matches!(pilot, PilotKind::Replay(_)) || outcome.steps == 0 {
            // Nothing flew: the folder made at the start goes.
            if let Some(dir) = folder {
                std::fs::remove_dir_all(&dir).ok();
            }
            return None;
        }
        let latency = if *pilot == PilotKind::Eye {
            self.eye.latency_json()
        } else {
            None
        };
        let info = records::AttemptInfo {
            track_file: track_path,
            pilot: &self.settings.pilot_name,
            input: pilot.name(),
            started,
            end,
            latency_ms: latency,
        };
        let saved = match folder {
            Some(dir) => records::save_attempt_in(&dir, outcome, info).map(|()| {
                // Saved whole: the journal is no longer needed.
                std::fs::remove_file(dir.join(crate::race::JOURNAL_FILE)).ok();
                dir
            }),
            None => records::save_attempt(&self.data, outcome, info),
        };
        match saved {
            Ok(dir) => {
                eprintln!("gazerace: attempt recorded in {}", dir.display());
                Some(dir)
            }
            Err(e) => {
                let msg = format!("could not record the attempt: {e}");
                eprintln!("{msg}");
                self.show_problem(msg);
                None
            }
        }
    }

    /// Through ArduPilot: its modes, armed changes and texts go into the attempt's folder as
    /// `autopilot.json`.
    fn save_autopilot_report(
        &mut self,
        dir: Option<&Path>,
        report: Option<crate::autopilot::AutopilotReport>,
    ) {
        let (Some(dir), Some(report)) = (dir, report) else {
            return;
        };
        let written = serde_json::to_string_pretty(&report)
            .map_err(std::io::Error::other)
            .and_then(|text| std::fs::write(dir.join("autopilot.json"), text));
        if let Err(e) = written {
            self.show_problem(format!("could not record ArduPilot's log: {e}"));
        }
    }

    /// Leaves the attempt on screen, recording it if it was not (an unfinished lap is kept as
    /// not completed) and counting it for a study, then goes home (the menu or the study
    /// screen). Installs a track edit that waited, and saves the settings.
    pub(super) fn leave_race(&mut self) {
        if self.screens.current().race().is_some()
            && let Screen::Race(race) = self.screens.home()
        {
            let RaceView {
                session,
                track_path,
                pilot,
                started,
                saved,
                study,
                folder,
                journal,
                ..
            } = *race;
            let end = match session.stage() {
                Stage::Finished => AttemptEnd::Finished,
                Stage::Crashed(_) => AttemptEnd::Crashed,
                _ => AttemptEnd::Abandoned,
            };
            let autopilot = session.autopilot_report();
            let outcome = session.finish();
            if saved.is_none() {
                let dir =
                    self.save_outcome(&track_path, &pilot, started, end, &outcome, folder, journal);
                self.save_autopilot_report(dir.as_deref(), autopilot);
            }
            if let (Some((kind, iface)), Some(run)) = (study, self.study.as_mut())
                && let Err(e) = run.count_attempt(kind, iface, &outcome, started)
            {
                self.show_problem(format!("study not updated: {e}"));
            }
        }
        if let Some(path) = self.tracks.take_deferred_reload() {
            match Track::load(&path, self.airframe.span_m()) {
                Ok(track) => self.install_track(&path, track),
                Err(e) => self.show_problem(format!("{e}\n(keeping the last good version)")),
            }
        }
        self.save_settings();
    }

    /// Records the attempt on screen and starts the next one with the same pilot (in a study
    /// the study screen says what comes next instead).
    pub(super) fn next_attempt(&mut self) {
        let Some(race) = self.screens.current().race() else {
            return;
        };
        let again = race.study.is_none().then(|| race.pilot.clone());
        self.leave_race();
        if let Some(kind) = again {
            self.start_race(kind);
        }
    }

    /// Looks at the watched track file: a broken edit shows its error, a good one is installed
    /// at once unless an attempt is racing on it (then when the attempt ends).
    pub(super) fn poll_track_file(&mut self) {
        match self.tracks.poll(self.airframe.span_m()) {
            None => {}
            Some((_, Err(e))) => self.show_problem(format!("{e}\n(keeping the last good version)")),
            Some((path, Ok(track))) => {
                let racing = self
                    .screens
                    .current()
                    .race()
                    .is_some_and(|r| r.session.is_racing() && r.replay_of().is_none());
                if racing {
                    self.tracks.defer_reload();
                    self.toast("the track file changed: it reloads when this attempt ends");
                } else {
                    self.install_track(&path, track);
                }
            }
        }
    }

    /// Installs a new version of the track in `path`: the menu's entry, the scene, and an
    /// attempt still counting down restarts on it.
    fn install_track(&mut self, path: &Path, track: Track) {
        self.tracks.install(path, track.clone(), &self.airframe);
        if let Err(e) = tracks::drawable(&track) {
            self.show_problem(e.to_string());
            return;
        }
        self.scene_track = Some(track);
        self.notices.banner = None;
        self.toast(format!("track reloaded: {}", path.display()));
        if let Some(race) = self.screens.current().race()
            && matches!(race.session.stage(), Stage::Countdown { .. })
        {
            let (kind, laps, study) = (
                race.pilot.clone(),
                race.session.run().config().laps,
                race.study,
            );
            self.start_attempt(kind, laps, study);
        }
    }
}
