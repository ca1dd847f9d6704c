//! Study mode: the paper's experiment as something any lab can run — participants in
//! counterbalanced order, five flights per interface (best three kept), NASA-TLX and UEQ, and a
//! report with Table I, Table II (Wilcoxon signed-rank) and the figures. A simulated study
//! (bots as participants) produces the whole report headless.

pub mod data;
mod figures;
pub mod questionnaire;
pub mod report;
pub mod simulate;
pub mod stats;

pub use data::{
    Answers, Flight, Interface, NextStep, Participant, Study, StudyConfig, StudyError, best_flights,
};
pub use report::{Report, report};
pub use simulate::simulate;
