//! The two questionnaires of the paper's study, and how they are scored.
//!
//! - **NASA-TLX, unweighted** ("raw TLX"): six subscales, each answered on a 21-point scale
//!   (0..=20 ticks), reported on 0–100 (tick × 5). Lower is better on every subscale
//!   (performance runs from "perfect" to "failure").
//! - **UEQ**: 26 seven-point semantic-differential items (answers 1..=7), each turned into
//!   −3..+3 with the item's polarity (13 items have the positive term on the left), and
//!   averaged into six scales; pragmatic quality is the mean of perspicuity, efficiency and
//!   dependability, hedonic quality of stimulation and novelty (Schrepp, UEQ handbook).

use serde::{Deserialize, Serialize};

/// The NASA-TLX subscales, in the standard order.
pub const TLX_SCALES: [&str; 6] = [
    "mental demand",
    "physical demand",
    "temporal demand",
    "performance",
    "effort",
    "frustration",
];

/// The UEQ items as (left term, right term), item 1 first.
pub const UEQ_ITEMS: [(&str, &str); 26] = [
    ("annoying", "enjoyable"),
    ("not understandable", "understandable"),
    ("creative", "dull"),
    ("easy to learn", "difficult to learn"),
    ("valuable", "inferior"),
    ("boring", "exciting"),
    ("not interesting", "interesting"),
    ("unpredictable", "predictable"),
    ("fast", "slow"),
    ("inventive", "conventional"),
    ("obstructive", "supportive"),
    ("good", "bad"),
    ("complicated", "easy"),
    ("unlikable", "pleasing"),
    ("usual", "leading edge"),
    ("unpleasant", "pleasant"),
    ("secure", "not secure"),
    ("motivating", "demotivating"),
    ("meets expectations", "does not meet expectations"),
    ("inefficient", "efficient"),
    ("clear", "confusing"),
    ("impractical", "practical"),
    ("organized", "cluttered"),
    ("attractive", "unattractive"),
    ("friendly", "unfriendly"),
    ("conservative", "innovative"),
];

/// Items (1-based) whose positive term is on the left: their answers are reversed.
pub const UEQ_POSITIVE_LEFT: [usize; 13] = [3, 4, 5, 9, 10, 12, 17, 18, 19, 21, 23, 24, 25];

/// The UEQ scales and their items (1-based).
pub const UEQ_SCALES: [(&str, [usize; 6], usize); 6] = [
    ("attractiveness", [1, 12, 14, 16, 24, 25], 6),
    ("perspicuity", [2, 4, 13, 21, 0, 0], 4),
    ("efficiency", [9, 20, 22, 23, 0, 0], 4),
    ("dependability", [8, 11, 17, 19, 0, 0], 4),
    ("stimulation", [5, 6, 7, 18, 0, 0], 4),
    ("novelty", [3, 10, 15, 26, 0, 0], 4),
];

/// A questionnaire answer out of range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AnswerError {
    /// A TLX tick beyond 20.
    #[error("NASA-TLX {scale}: {value} is not on the 21-point scale (0..=20)")]
    Tlx {
        /// The subscale.
        scale: &'static str,
        /// The answer.
        value: u8,
    },
    /// A UEQ answer outside 1..=7.
    #[error("UEQ item {item}: {value} is not on the 7-point scale (1..=7)")]
    Ueq {
        /// 1-based item.
        item: usize,
        /// The answer.
        value: u8,
    },
}

/// One NASA-TLX form: the tick (0..=20) of each subscale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TlxAnswers(pub [u8; 6]);

/// NASA-TLX scores, 0–100.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TlxScores {
    /// Per subscale, in [`TLX_SCALES`] order.
    pub scales: [f64; 6],
    /// Unweighted mean of the six.
    pub overall: f64,
}

impl TlxAnswers {
    /// Scores the form.
    pub fn score(&self) -> Result<TlxScores, AnswerError> {
        let mut scales = [0.0; 6];
        for (k, &v) in self.0.iter().enumerate() {
            if v > 20 {
                return Err(AnswerError::Tlx {
                    scale: TLX_SCALES[k],
                    value: v,
                });
            }
            scales[k] = v as f64 * 5.0;
        }
        Ok(TlxScores {
            scales,
            overall: scales.iter().sum::<f64>() / 6.0,
        })
    }
}

/// One UEQ form: the answer (1..=7, left to right) to each item.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct UeqAnswers(pub [u8; 26]);

/// UEQ scores, −3..+3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UeqScores {
    /// Per scale, in [`UEQ_SCALES`] order.
    pub scales: [f64; 6],
    /// Mean of perspicuity, efficiency and dependability.
    pub pragmatic: f64,
    /// Mean of stimulation and novelty.
    pub hedonic: f64,
}

/// Names of the UEQ results in [`UeqScores::all`] order.
pub const UEQ_RESULTS: [&str; 8] = [
    "attractiveness",
    "perspicuity",
    "efficiency",
    "dependability",
    "stimulation",
    "novelty",
    "pragmatic quality",
    "hedonic quality",
];

impl UeqScores {
    /// The six scales then pragmatic and hedonic quality.
    pub fn all(&self) -> [f64; 8] {
        let s = self.scales;
        [
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            self.pragmatic,
            self.hedonic,
        ]
    }
}

impl UeqAnswers {
    /// The −3..+3 value of item `item` (1-based), positive = the positive term.
    pub fn item_value(&self, item: usize) -> Result<f64, AnswerError> {
        let a = self.0[item - 1];
        if !(1..=7).contains(&a) {
            return Err(AnswerError::Ueq { item, value: a });
        }
        let v = a as f64 - 4.0;
        Ok(if UEQ_POSITIVE_LEFT.contains(&item) {
            -v
        } else {
            v
        })
    }

    /// Scores the form.
    pub fn score(&self) -> Result<UeqScores, AnswerError> {
        let mut scales = [0.0; 6];
        for (k, (_, items, n)) in UEQ_SCALES.iter().enumerate() {
            let mut sum = 0.0;
            for &i in &items[..*n] {
                sum += self.item_value(i)?;
            }
            scales[k] = sum / *n as f64;
        }
        Ok(UeqScores {
            scales,
            pragmatic: (scales[1] + scales[2] + scales[3]) / 3.0,
            hedonic: (scales[4] + scales[5]) / 2.0,
        })
    }
}
