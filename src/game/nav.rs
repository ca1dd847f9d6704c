//! Hands-free menus: a focus ring over the screens' buttons, moved and confirmed by eye
//! actions, so that a person who has only their eyes can go from the menu through calibration,
//! a race and the results into the next attempt.
//!
//! [`FocusNav`] is plain state with no egui context: each frame the game feeds it the filtered
//! eye action ([`FocusNav::feed`]), the screens register their focusable items and ask whether
//! one was activated ([`NavFrame::item`]), and the frame's items are handed back
//! ([`FocusNav::end_frame`]). Rules:
//! - up / down / left / right move the ring to the nearest item that way (on the screen's
//!   layout, not a list order), once per look (a held look moves once);
//! - a held `raise` (the filter already asks 0.7 s) activates the focused item, or, when the
//!   person chose dwell, resting the eyes at centre on it for `dwell_s`;
//! - `far-left` held for `cancel_hold_s` goes back (results → menu, pause → resume, a question →
//!   no, the calibration → closed);
//! - after every change of screen nothing happens until the eyes were seen at centre, so a
//!   raise still held from landing does not start the next attempt;
//! - a guarded item (the Yes of a question that destroys or ends something) is never
//!   activated by dwell, only by a held raise or a click.

use crate::control::GazeAction;
pub use crate::input::{EyeConfirm, HandsFree};
use std::cell::RefCell;

/// Which screen the ring is on: a change resets the focus to the screen's default item.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NavScreen {
    /// The main menu.
    Menu,
    /// The calibration's report (after the capture), before saving.
    CalibrationReport,
    /// The calibration's test mode: raise is being tried, so only a long far-left leaves.
    CalibrationTest,
    /// The results of an attempt.
    Results,
    /// The pause menu.
    Paused,
    /// The study screen.
    Study,
    /// The track editor (made for a mouse: the ring offers its Close).
    Editor,
    /// A yes / no question over any screen.
    Question,
}

impl NavScreen {
    /// How long far-left is held to go back on this screen, s: three times the usual in the
    /// calibration's test mode, where far-left is one of the actions being tried.
    fn cancel_hold_s(self, hf: &HandsFree) -> f64 {
        match self {
            NavScreen::CalibrationTest => 3.0 * f64::from(hf.cancel_hold_s.max(1.0)),
            _ => f64::from(hf.cancel_hold_s),
        }
    }

    /// Whether raise and dwell activate items here (not in the test mode, where the person is
    /// trying raise out).
    fn activates(self) -> bool {
        self != NavScreen::CalibrationTest
    }
}

/// One focusable item as a screen drew it this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavItem {
    /// The widget's egui id (stable from frame to frame for the same layout).
    pub id: egui::Id,
    /// Where it was drawn, points.
    pub rect: egui::Rect,
    /// Focused when the screen opens.
    pub default: bool,
    /// Never activated by dwell.
    pub guarded: bool,
}

/// A direction the ring moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavDir {
    /// Toward the top of the screen.
    Up,
    /// Toward the bottom.
    Down,
    /// Toward the left.
    Left,
    /// Toward the right.
    Right,
}

/// What the eyes asked for, taken by the game each frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NavRequest {
    /// Go back (far-left held).
    pub cancel: bool,
}

/// The focus ring's state across frames.
#[derive(Debug, Clone, Default)]
pub struct FocusNav {
    screen: Option<NavScreen>,
    items: Vec<NavItem>,
    focused: Option<egui::Id>,
    /// Activate this item in the next frame.
    activate: Option<egui::Id>,
    last: Option<GazeAction>,
    /// The eyes were at centre since the screen opened (or since the last activation).
    ready: bool,
    /// Since when the focus rests (dwell), s.
    rest_since_s: Option<f64>,
    /// Since when far-left is held, s.
    cancel_since_s: Option<f64>,
    request: NavRequest,
    /// Dwell progress on the focused item, 0..1.
    dwell: f32,
}

impl FocusNav {
    /// Feeds the filtered eye action at `now_s` (game clock) on `screen` (`None`: no ring on
    /// this screen, e.g. while flying). Moves the ring, arms an activation for the next frame,
    /// or asks to go back ([`FocusNav::take_request`]).
    pub fn feed(
        &mut self,
        now_s: f64,
        screen: Option<NavScreen>,
        action: Option<GazeAction>,
        hf: &HandsFree,
    ) {
        if screen != self.screen {
            self.screen = screen;
            self.items.clear();
            self.focused = None;
            self.ready = false;
            self.rest_since_s = None;
            self.cancel_since_s = None;
            self.last = action;
            self.dwell = 0.0;
        }
        let Some(screen) = screen else { return };
        let changed = action != self.last;
        self.last = action;
        if action == Some(GazeAction::Center) && !self.ready {
            self.ready = true;
            self.rest_since_s = Some(now_s);
        }
        if !self.ready {
            return;
        }
        // Going back: far-left held.
        if action == Some(GazeAction::FarLeft) {
            let since = *self.cancel_since_s.get_or_insert(now_s);
            if now_s - since >= screen.cancel_hold_s(hf) {
                self.request.cancel = true;
                self.cancel_since_s = None;
                self.ready = false;
            }
        } else {
            self.cancel_since_s = None;
        }
        if changed {
            let dir = match action {
                Some(GazeAction::Up) => Some(NavDir::Up),
                Some(GazeAction::Down) => Some(NavDir::Down),
                Some(GazeAction::Left) => Some(NavDir::Left),
                Some(GazeAction::Right) => Some(NavDir::Right),
                _ => None,
            };
            if let Some(d) = dir {
                self.step(d);
                self.rest_since_s = None;
            }
            if action == Some(GazeAction::Raise) && screen.activates() {
                self.activate = self.focused;
                self.ready = false;
            }
            if action == Some(GazeAction::Center) {
                self.rest_since_s = Some(now_s);
            }
        }
        // Dwell: resting at centre on an unguarded item.
        self.dwell = 0.0;
        if hf.confirm == EyeConfirm::Dwell
            && screen.activates()
            && action == Some(GazeAction::Center)
            && let (Some(since), Some(item)) = (self.rest_since_s, self.focused_item().copied())
            && !item.guarded
        {
            let share = (now_s - since) / f64::from(hf.dwell_s.max(0.2));
            self.dwell = share.clamp(0.0, 1.0) as f32;
            if share >= 1.0 {
                self.activate = Some(item.id);
                self.rest_since_s = Some(now_s);
                self.dwell = 0.0;
            }
        }
    }

    /// What the eyes asked for besides activating an item, once.
    pub fn take_request(&mut self) -> NavRequest {
        std::mem::take(&mut self.request)
    }

    /// This frame's view for the screens: the focused item, the one to activate, the dwell
    /// progress; the screens fill in its items.
    pub fn frame(&mut self, enabled: bool) -> NavFrame {
        NavFrame {
            enabled: enabled && self.screen.is_some(),
            focused: self.focused,
            activate: self.activate.take(),
            dwell: self.dwell,
            items: RefCell::new(Vec::new()),
        }
    }

    /// Takes the items the screens drew this frame; keeps the focus on its item, or moves it
    /// to the screen's default item (else the first) when that item is gone.
    pub fn end_frame(&mut self, frame: NavFrame) {
        if !frame.enabled {
            return;
        }
        let mut items = frame.items.into_inner();
        // egui may run a frame twice: the last drawing of an item wins.
        let mut seen = std::collections::HashSet::new();
        items.reverse();
        items.retain(|i| seen.insert(i.id));
        items.reverse();
        self.items = items;
        if self.focused_item().is_none() {
            self.focused = self
                .items
                .iter()
                .find(|i| i.default)
                .or(self.items.first())
                .map(|i| i.id);
            self.rest_since_s = None;
        }
    }

    /// The focused item, if it was drawn last frame.
    pub fn focused_item(&self) -> Option<&NavItem> {
        let f = self.focused?;
        self.items.iter().find(|i| i.id == f)
    }

    /// The screen the ring is on.
    #[cfg(test)]
    pub fn screen(&self) -> Option<NavScreen> {
        self.screen
    }

    /// Moves the focus to the nearest item in `dir`: the one whose centre is that way and
    /// closest, with sideways offset counting double (so a row is walked before jumping to
    /// the next). Stays when there is none.
    pub fn step(&mut self, dir: NavDir) {
        let Some(from) = self.focused_item().map(|i| i.rect.center()) else {
            self.focused = self.items.iter().find(|i| i.default).map(|i| i.id);
            return;
        };
        let best = self
            .items
            .iter()
            .filter_map(|i| {
                let d = i.rect.center() - from;
                let (along, across) = match dir {
                    NavDir::Up => (-d.y, d.x),
                    NavDir::Down => (d.y, d.x),
                    NavDir::Left => (-d.x, d.y),
                    NavDir::Right => (d.x, d.y),
                };
                (along > 1.0).then_some((along + 2.0 * across.abs(), i.id))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, id)) = best {
            self.focused = Some(id);
        }
    }
}

/// One frame of the ring as the screens see it.
#[derive(Debug)]
pub struct NavFrame {
    /// The ring is shown and the eyes work the screen.
    pub enabled: bool,
    /// The focused item.
    pub focused: Option<egui::Id>,
    /// The item to activate this frame.
    pub activate: Option<egui::Id>,
    /// Dwell progress on the focused item, 0..1.
    pub dwell: f32,
    /// The items drawn this frame.
    pub items: RefCell<Vec<NavItem>>,
}

impl NavFrame {
    /// Registers `resp` as focusable, draws the ring when it is focused, and returns true when
    /// it was clicked or the eyes activated it. `default`: focused when the screen opens;
    /// `guarded`: never by dwell.
    pub fn item(&self, ui: &egui::Ui, resp: &egui::Response, default: bool, guarded: bool) -> bool {
        if !self.enabled {
            return resp.clicked();
        }
        if resp.enabled() {
            self.items.borrow_mut().push(NavItem {
                id: resp.id,
                rect: resp.rect,
                default,
                guarded,
            });
        }
        if self.focused == Some(resp.id) {
            // Keep the focused item in view inside a scroll area.
            ui.scroll_to_rect(resp.rect, None);
            let painter = ui.ctx().layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("focus-ring"),
            ));
            let ring = resp.rect.expand(4.0);
            painter.rect_stroke(
                ring,
                6.0,
                egui::Stroke::new(4.0, FOCUS_COLOUR),
                egui::StrokeKind::Outside,
            );
            if self.dwell > 0.0 {
                let bar = egui::Rect::from_min_size(
                    egui::pos2(ring.left(), ring.bottom() + 3.0),
                    egui::vec2(ring.width() * self.dwell, 4.0),
                );
                painter.rect_filled(bar, 1.0, FOCUS_COLOUR);
            }
        }
        resp.clicked() || (resp.enabled() && self.activate == Some(resp.id))
    }

    /// Drops the items drawn so far: a question drawn over the screen takes the ring alone.
    pub fn only_what_follows(&self) {
        self.items.borrow_mut().clear();
    }
}

/// The ring's colour: a saturated yellow that reads on the dark panels and the sky.
pub const FOCUS_COLOUR: egui::Color32 = egui::Color32::from_rgb(255, 214, 0);

#[cfg(test)]
mod tests {
    use super::*;
    use GazeAction::*;

    fn item(n: u64, x: f32, y: f32, default: bool, guarded: bool) -> NavItem {
        NavItem {
            id: egui::Id::unique(n),
            rect: egui::Rect::from_center_size(egui::pos2(x, y), egui::vec2(80.0, 24.0)),
            default,
            guarded,
        }
    }

    /// A screen with a row of three buttons (the middle one default) and one below.
    fn nav_on(screen: NavScreen) -> FocusNav {
        let mut nav = FocusNav::default();
        nav.feed(0.0, Some(screen), None, &HandsFree::default());
        let f = nav.frame(true);
        f.items.borrow_mut().extend([
            item(1, 100.0, 100.0, false, false),
            item(2, 200.0, 100.0, true, false),
            item(3, 300.0, 100.0, false, true),
            item(4, 200.0, 200.0, false, false),
        ]);
        nav.end_frame(f);
        nav
    }

    fn feed(nav: &mut FocusNav, t: f64, a: GazeAction, hf: &HandsFree) -> Option<egui::Id> {
        let screen = nav.screen();
        nav.feed(t, screen, Some(a), hf);
        let f = nav.frame(true);
        let act = f.activate;
        f.items.borrow_mut().extend(nav.items.clone());
        nav.end_frame(f);
        act
    }

    #[test]
    fn looks_move_the_ring_on_the_layout_and_a_held_raise_activates_once() {
        let hf = HandsFree::default();
        let mut nav = nav_on(NavScreen::Menu);
        assert_eq!(
            nav.focused,
            Some(egui::Id::unique(2)),
            "the default item first"
        );
        // Nothing happens before the eyes are seen at centre.
        assert_eq!(feed(&mut nav, 0.1, Raise, &hf), None);
        feed(&mut nav, 0.2, Left, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(2)));
        feed(&mut nav, 0.3, Center, &hf);
        feed(&mut nav, 0.4, Left, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(1)));
        // A held look moves once.
        feed(&mut nav, 0.5, Left, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(1)));
        feed(&mut nav, 0.6, Center, &hf);
        feed(&mut nav, 0.7, Right, &hf);
        feed(&mut nav, 0.8, Center, &hf);
        feed(&mut nav, 0.9, Down, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(4)));
        feed(&mut nav, 1.0, Up, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(2)));
        assert_eq!(feed(&mut nav, 1.1, Raise, &hf), Some(egui::Id::unique(2)));
        // Held on: no second activation until the eyes come back to centre.
        assert_eq!(feed(&mut nav, 1.5, Raise, &hf), None);
        feed(&mut nav, 1.6, Center, &hf);
        assert_eq!(feed(&mut nav, 1.7, Raise, &hf), Some(egui::Id::unique(2)));
    }

    #[test]
    fn dwell_activates_after_its_time_but_never_a_guarded_item() {
        let hf = HandsFree {
            confirm: EyeConfirm::Dwell,
            dwell_s: 1.0,
            ..HandsFree::default()
        };
        let mut nav = nav_on(NavScreen::Results);
        assert_eq!(feed(&mut nav, 0.0, Center, &hf), None);
        assert_eq!(feed(&mut nav, 0.6, Center, &hf), None);
        assert!(nav.dwell > 0.5);
        assert_eq!(feed(&mut nav, 1.01, Center, &hf), Some(egui::Id::unique(2)));
        // To the guarded item: resting there never activates it; a raise does.
        feed(&mut nav, 1.1, Right, &hf);
        assert_eq!(nav.focused, Some(egui::Id::unique(3)));
        for k in 0..40 {
            assert_eq!(feed(&mut nav, 1.2 + k as f64 * 0.1, Center, &hf), None);
        }
        assert_eq!(feed(&mut nav, 6.0, Raise, &hf), Some(egui::Id::unique(3)));
    }

    #[test]
    fn far_left_held_goes_back_and_the_test_mode_wants_it_longer_and_no_raise() {
        let hf = HandsFree::default();
        let mut nav = nav_on(NavScreen::Results);
        feed(&mut nav, 0.0, Center, &hf);
        feed(&mut nav, 0.1, FarLeft, &hf);
        feed(&mut nav, 0.6, FarLeft, &hf);
        assert!(!nav.take_request().cancel, "not held long enough");
        feed(&mut nav, 1.2, FarLeft, &hf);
        assert!(nav.take_request().cancel);
        assert!(!nav.take_request().cancel, "taken once");

        let mut nav = nav_on(NavScreen::CalibrationTest);
        feed(&mut nav, 0.0, Center, &hf);
        assert_eq!(
            feed(&mut nav, 0.1, Raise, &hf),
            None,
            "raise is being tried"
        );
        feed(&mut nav, 0.2, FarLeft, &hf);
        feed(&mut nav, 1.5, FarLeft, &hf);
        assert!(!nav.take_request().cancel);
        feed(&mut nav, 3.3, FarLeft, &hf);
        assert!(nav.take_request().cancel);
    }

    #[test]
    fn a_new_screen_focuses_its_default_and_waits_for_centre() {
        let hf = HandsFree::default();
        let mut nav = nav_on(NavScreen::Menu);
        feed(&mut nav, 0.0, Center, &hf);
        feed(&mut nav, 0.1, Left, &hf);
        // The raise that lands the drone is still held when the results open.
        nav.feed(0.2, Some(NavScreen::Results), Some(Raise), &hf);
        let f = nav.frame(true);
        assert_eq!(f.activate, None);
        f.items.borrow_mut().extend([
            item(7, 100.0, 100.0, true, false),
            item(8, 200.0, 100.0, false, false),
        ]);
        nav.end_frame(f);
        assert_eq!(nav.focused, Some(egui::Id::unique(7)));
        assert_eq!(feed(&mut nav, 0.5, Raise, &hf), None);
        feed(&mut nav, 0.6, Center, &hf);
        assert_eq!(feed(&mut nav, 0.7, Raise, &hf), Some(egui::Id::unique(7)));
    }
}
