//! What the game tells the person besides the screens: short toasts that fade after a few
//! seconds (at most five, newest last) and one banner for a lasting problem (a broken track
//! edit, a settings file that would not load).

use std::time::{Duration, Instant};

/// How long a toast stays up.
pub const TOAST_FOR: Duration = Duration::from_secs(4);
/// At most this many toasts are kept; older ones go first.
pub const MAX_TOASTS: usize = 5;

/// The toasts and the banner.
#[derive(Debug, Default)]
pub struct Notices {
    toasts: Vec<(String, Instant)>,
    /// A lasting problem to show until it is solved, if there is one.
    pub banner: Option<String>,
    /// Also write every toast to stderr (a scripted run has nobody watching the screen).
    echo: bool,
}

impl Notices {
    /// No notices yet; `echo` writes each toast to stderr too.
    pub fn new(echo: bool, banner: Option<String>) -> Self {
        Self {
            toasts: Vec::new(),
            banner,
            echo,
        }
    }

    /// Shows a short message (the oldest goes when there are more than [`MAX_TOASTS`]).
    pub fn toast(&mut self, msg: impl Into<String>) {
        let msg = msg.into();
        if self.echo {
            eprintln!("gazerace: {msg}");
        }
        self.toasts.push((msg, Instant::now()));
        if self.toasts.len() > MAX_TOASTS {
            self.toasts.remove(0);
        }
    }

    /// Drops the toasts older than [`TOAST_FOR`].
    pub fn expire(&mut self) {
        self.toasts.retain(|(_, t)| t.elapsed() < TOAST_FOR);
    }

    /// The toasts on show, oldest first.
    pub fn toasts(&self) -> impl Iterator<Item = &str> {
        self.toasts.iter().map(|(t, _)| t.as_str())
    }

    /// True when no toast is on show.
    pub fn no_toasts(&self) -> bool {
        self.toasts.is_empty()
    }
}
