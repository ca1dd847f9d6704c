//! `gazerace study report`: the paper's Table I and Table II, its figures (trajectories by
//! interface, NASA-TLX and UEQ bars with 95 % confidence intervals) as SVG and PNG, CSV of
//! everything and a Markdown summary — from a study folder.

use super::data::{Flight, Interface, Study, StudyError, best_flights};
use super::figures::{Series, bars_svg, svg_to_png, trajectory_svg};
use super::questionnaire::{TLX_SCALES, UEQ_RESULTS};
use super::stats::{PMethod, Wilcoxon, ci95, mean, sd, wilcoxon};
use crate::airframe::Airframe;
use crate::track::Track;
use glam::Vec2;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Significance level for Table II.
pub const ALPHA: f64 = 0.05;

/// One row of Table I.
#[derive(Debug, Clone, Serialize)]
pub struct TableOneRow {
    /// Interface.
    pub interface: Interface,
    /// Flights kept (best per participant).
    pub kept_flights: usize,
    /// Mean of the kept flights: time s, path m, average speed m/s, max speed m/s.
    pub mean: [f64; 4],
    /// The best single flight (fastest): the same four.
    pub best: [f64; 4],
}

/// One row of Table II.
#[derive(Debug, Clone, Serialize)]
pub struct TableTwoRow {
    /// `NASA-TLX` or `UEQ`.
    pub questionnaire: &'static str,
    /// The score's name.
    pub score: String,
    /// Mean and sd for the remote controller.
    pub remote_controller: (f64, f64),
    /// Mean and sd for the eye interface.
    pub eye: (f64, f64),
    /// Wilcoxon signed-rank test, remote controller against eye (paired by participant).
    pub wilcoxon: Option<Wilcoxon>,
}

impl TableTwoRow {
    /// True when p < [`ALPHA`].
    pub fn significant(&self) -> bool {
        self.wilcoxon.is_some_and(|w| w.p < ALPHA)
    }
}

/// Everything the report computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Table I, one row per interface.
    pub table1: Vec<TableOneRow>,
    /// Table II.
    pub table2: Vec<TableTwoRow>,
    /// Participants with complete data.
    pub participants: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
}

fn metrics(f: &Flight) -> [f64; 4] {
    [
        f.lap.time_s,
        f.lap.path_length_m,
        f.lap.avg_speed_mps,
        f.lap.max_speed_mps,
    ]
}

/// One participant's scores for one interface: TLX (6 subscales + overall), UEQ (8).
struct Scores {
    id: String,
    tlx: Vec<f64>,
    ueq: Vec<f64>,
}

/// The same participant's scores for (remote controller, eye).
type Pair<'a> = (&'a Scores, &'a Scores);

/// Per participant, per interface: their questionnaire scores.
fn scores(study: &Study, interface: Interface) -> Vec<Scores> {
    study
        .participants
        .iter()
        .filter_map(|p| {
            let a = p.answers_for(interface)?;
            let tlx = a.tlx.score().ok()?;
            let ueq = a.ueq.score().ok()?;
            let mut t = tlx.scales.to_vec();
            t.push(tlx.overall);
            Some(Scores {
                id: p.id.clone(),
                tlx: t,
                ueq: ueq.all().to_vec(),
            })
        })
        .collect()
}

/// Computes the tables and writes everything into `out`.
pub fn report(study: &Study, out: &Path) -> Result<Report, StudyError> {
    std::fs::create_dir_all(out).map_err(|source| StudyError::Io {
        path: out.to_owned(),
        source,
    })?;
    let keep = study.config.keep_best;
    let mut files = Vec::new();
    let write = |files: &mut Vec<PathBuf>, name: &str, text: String| -> Result<(), StudyError> {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|source| StudyError::Io {
            path: path.clone(),
            source,
        })?;
        files.push(path);
        Ok(())
    };

    // Flights: all, with the kept ones marked.
    let mut flights_csv = String::from(
        "participant,interface,flight,kept,completed,crashed,time_s,path_length_m,avg_speed_mps,max_speed_mps,gates_passed,gates_missed,collisions\n",
    );
    let mut kept: Vec<(Interface, String, Flight)> = Vec::new();
    for p in &study.participants {
        for iface in Interface::BOTH {
            let all = p.flights_with(iface);
            let best = best_flights(&all, keep);
            for f in &all {
                let is_kept = best.iter().any(|b| b.index == f.index);
                let l = &f.lap;
                let _ = writeln!(
                    flights_csv,
                    "{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.3},{},{},{}",
                    p.id,
                    iface.slug(),
                    f.index,
                    is_kept,
                    l.completed,
                    l.crashed,
                    l.time_s,
                    l.path_length_m,
                    l.avg_speed_mps,
                    l.max_speed_mps,
                    l.gates_passed,
                    l.gates_missed,
                    l.collisions
                );
            }
            kept.extend(best.into_iter().map(|f| (iface, p.id.clone(), f.clone())));
        }
    }
    write(&mut files, "flights.csv", flights_csv)?;

    // Table I.
    let mut table1 = Vec::new();
    for iface in [Interface::Eye, Interface::RemoteController] {
        let fl: Vec<&Flight> = kept
            .iter()
            .filter(|(i, _, _)| *i == iface)
            .map(|(_, _, f)| f)
            .collect();
        let col = |k: usize| fl.iter().map(|f| metrics(f)[k]).collect::<Vec<f64>>();
        let best = fl
            .iter()
            .min_by(|a, b| a.lap.time_s.total_cmp(&b.lap.time_s))
            .map(|f| metrics(f))
            .unwrap_or([f64::NAN; 4]);
        table1.push(TableOneRow {
            interface: iface,
            kept_flights: fl.len(),
            mean: [mean(&col(0)), mean(&col(1)), mean(&col(2)), mean(&col(3))],
            best,
        });
    }
    let mut t1 = String::from(
        "interface,kept_flights,statistic,time_s,path_length_m,avg_speed_mps,max_speed_mps\n",
    );
    for r in &table1 {
        for (stat, v) in [("mean", r.mean), ("best", r.best)] {
            let _ = writeln!(
                t1,
                "{},{},{stat},{:.3},{:.3},{:.3},{:.3}",
                r.interface.slug(),
                r.kept_flights,
                v[0],
                v[1],
                v[2],
                v[3]
            );
        }
    }
    write(&mut files, "table1.csv", t1)?;

    // Table II, paired by participant (those who answered both).
    let (rc, eye) = (
        scores(study, Interface::RemoteController),
        scores(study, Interface::Eye),
    );
    let paired: Vec<Pair> = rc
        .iter()
        .filter_map(|a| eye.iter().find(|b| b.id == a.id).map(|b| (a, b)))
        .collect();
    let mut table2 = Vec::new();
    let names: Vec<(&'static str, String, usize, bool)> = TLX_SCALES
        .iter()
        .map(|s| s.to_string())
        .chain(std::iter::once("overall".to_string()))
        .enumerate()
        .map(|(k, s)| ("NASA-TLX", s, k, true))
        .chain(
            UEQ_RESULTS
                .iter()
                .enumerate()
                .map(|(k, s)| ("UEQ", s.to_string(), k, false)),
        )
        .collect();
    let mut q_csv = String::from("participant,interface,");
    q_csv += &TLX_SCALES
        .iter()
        .map(|s| format!("tlx {s}"))
        .chain(std::iter::once("tlx overall".into()))
        .chain(UEQ_RESULTS.iter().map(|s| format!("ueq {s}")))
        .collect::<Vec<_>>()
        .join(",");
    q_csv.push('\n');
    for (iface, list) in [(Interface::RemoteController, &rc), (Interface::Eye, &eye)] {
        for sc in list.iter() {
            let vals: Vec<String> = sc
                .tlx
                .iter()
                .chain(sc.ueq.iter())
                .map(|v| format!("{v:.3}"))
                .collect();
            let _ = writeln!(q_csv, "{},{},{}", sc.id, iface.slug(), vals.join(","));
        }
    }
    write(&mut files, "questionnaires.csv", q_csv)?;
    for (q, name, k, is_tlx) in names {
        let pick = |s: &Scores| if is_tlx { s.tlx[k] } else { s.ueq[k] };
        let a: Vec<f64> = paired.iter().map(|(r, _)| pick(r)).collect();
        let b: Vec<f64> = paired.iter().map(|(_, e)| pick(e)).collect();
        table2.push(TableTwoRow {
            questionnaire: q,
            score: name,
            remote_controller: (mean(&a), sd(&a)),
            eye: (mean(&b), sd(&b)),
            wilcoxon: wilcoxon(&a, &b),
        });
    }
    let mut t2 = String::from(
        "questionnaire,score,rc_mean,rc_sd,eye_mean,eye_sd,n,V,p,method,significant\n",
    );
    for r in &table2 {
        let (n, v, p, m) = match r.wilcoxon {
            Some(w) => (
                w.n.to_string(),
                format!("{:.1}", w.v),
                format!("{:.4}", w.p),
                format!("{:?}", w.method),
            ),
            None => ("0".into(), String::new(), String::new(), String::new()),
        };
        let _ = writeln!(
            t2,
            "{},{},{:.3},{:.3},{:.3},{:.3},{n},{v},{p},{m},{}",
            r.questionnaire,
            r.score,
            r.remote_controller.0,
            r.remote_controller.1,
            r.eye.0,
            r.eye.1,
            r.significant()
        );
    }
    write(&mut files, "table2.csv", t2)?;

    // Figures.
    let airframe = Airframe::default_iris();
    let track_path = if study.config.track.is_absolute() || study.config.track.exists() {
        study.config.track.clone()
    } else {
        study.dir.join(&study.config.track)
    };
    let track = Track::load(&track_path, airframe.span_m())?;
    let mut trajectories: Vec<(Interface, Vec<Vec2>)> = Vec::new();
    for (iface, id, f) in &kept {
        let csv = study
            .participant_dir(id)
            .join(&f.dir)
            .join("trajectory.csv");
        trajectories.push((*iface, read_xy(&csv)));
    }
    let figs = [
        ("fig5_trajectories", trajectory_svg(&track, &trajectories)),
        (
            "nasa_tlx",
            bars_svg(
                "NASA-TLX (unweighted), mean with 95 % CI",
                &tlx_series(&paired),
                0.0,
                100.0,
                None,
            ),
        ),
        (
            "ueq",
            bars_svg(
                "UEQ scales, mean with 95 % CI",
                &ueq_series(&paired),
                -3.0,
                3.0,
                Some(0.8),
            ),
        ),
    ];
    for (name, svg) in figs {
        write(&mut files, &format!("{name}.svg"), svg.clone())?;
        let png = out.join(format!("{name}.png"));
        svg_to_png(&svg, &png)?;
        files.push(png);
    }

    // Markdown summary.
    let mut md = format!(
        "# {}\n\n{} participants, {} flights per interface, best {} kept. Generated by `gazerace study report`.\n\n",
        study.config.name,
        paired.len(),
        study.config.flights_per_interface,
        keep
    );
    md += "## Table I: flights (mean of the kept flights, and the best one)\n\n| | metric | Eye-tracking interface | Remote controller |\n|---|---|---|---|\n";
    let labels = [
        "Time, s",
        "Path length, m",
        "Average velocity, m/s",
        "Maximal velocity, m/s",
    ];
    for (stat, pick) in [("mean of kept", 0usize), ("best", 1)] {
        for (k, l) in labels.iter().enumerate() {
            let v = |r: &TableOneRow| if pick == 0 { r.mean[k] } else { r.best[k] };
            let _ = writeln!(
                md,
                "| {stat} | {l} | {:.2} | {:.2} |",
                v(&table1[0]),
                v(&table1[1])
            );
        }
    }
    md += "\n## Table II: questionnaires (Wilcoxon signed-rank, paired; **p < 0.05**)\n\n| | score | Remote controller | Eye-tracking interface | Wilcoxon |\n|---|---|---|---|---|\n";
    for r in &table2 {
        let w = match r.wilcoxon {
            Some(w) => {
                let s = format!(
                    "V={:.1}, p={:.3}{}",
                    w.v,
                    w.p,
                    if w.method == PMethod::Normal {
                        " (normal approx.)"
                    } else {
                        ""
                    }
                );
                if r.significant() {
                    format!("**{s}**")
                } else {
                    s
                }
            }
            None => "no differences".into(),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} ± {:.2} | {:.2} ± {:.2} | {w} |",
            r.questionnaire,
            r.score,
            r.remote_controller.0,
            r.remote_controller.1,
            r.eye.0,
            r.eye.1
        );
    }
    md += "\n![Trajectories](fig5_trajectories.png)\n\n![NASA-TLX](nasa_tlx.png)\n\n![UEQ](ueq.png)\n";
    write(&mut files, "summary.md", md)?;
    Ok(Report {
        table1,
        table2,
        participants: paired.len(),
        files,
    })
}

fn read_xy(csv: &Path) -> Vec<Vec2> {
    crate::race::read_trajectory_positions(csv)
        .map(|rows| rows.into_iter().map(|(_, p)| p.truncate()).collect())
        .unwrap_or_default()
}

fn series(paired: &[Pair], names: &[&str], tlx: bool) -> Series {
    names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let pick = |s: &Scores| if tlx { s.tlx[k] } else { s.ueq[k] };
            let a: Vec<f64> = paired.iter().map(|(r, _)| pick(r)).collect();
            let b: Vec<f64> = paired.iter().map(|(_, e)| pick(e)).collect();
            (n.to_string(), [(mean(&a), ci95(&a)), (mean(&b), ci95(&b))])
        })
        .collect()
}

fn tlx_series(paired: &[Pair]) -> Series {
    series(paired, &TLX_SCALES, true)
}

fn ueq_series(paired: &[Pair]) -> Series {
    series(paired, &UEQ_RESULTS[..6], false)
}
