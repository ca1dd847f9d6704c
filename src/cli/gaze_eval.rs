//! `gazerace gaze eval`: the gaze pipeline measured on virtual pilots — each calibrates, then
//! performs a labelled test set; prints and writes the confusion matrices, recall, precision
//! and false raises, raw per frame and filtered.

use super::CliError;
use super::common::write_json;
use super::gaze_source::{open_engine_saying, user_tuning};
use clap::Args;
use gazerace::gaze::EngineChoice;
use gazerace::virtual_pilot::eval::{EvalPlan, evaluate};
use gazerace::virtual_pilot::report::{frames_csv, matrices_svg, table};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gaze eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Virtual persons (seeds FIRST..FIRST+N).
    #[arg(long, default_value_t = 5)]
    persons: u64,
    /// Seed of the first person.
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Frontal blocks per person (each holds every action once, 1.2 s each).
    #[arg(long, default_value_t = 3)]
    frontal_blocks: usize,
    /// Also test with nuisance: head yaw/pitch/roll within ±10°, 35–70 cm, light and noise
    /// varied; reported separately from the frontal blocks.
    #[arg(long)]
    nuisance: bool,
    /// Blocks with nuisance per person (with --nuisance).
    #[arg(long, default_value_t = 6)]
    posed_blocks: usize,
    /// Inference engine: auto (LiteRT with the single face mesh with attention, or with the two models if that cannot be set up; else ONNX Runtime; else tract) | litert-one (that single model) | litert (LiteRT with the face mesh and iris models) | ort | tract.
    #[arg(long, default_value = "auto")]
    engine: EngineChoice,
    /// Write the evaluation (matrices and counts) as JSON here; `bench --confusion` reads it.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Persons evaluated at once (default: all cores), each with its own pipeline.
    #[arg(long)]
    threads: Option<usize>,
    /// Write the four confusion matrices as a PNG picture here.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Write every scored frame as CSV here: the truth it was rendered from, the measured
    /// features, the raw reading and the filtered action.
    #[arg(long)]
    frames: Option<PathBuf>,
}

/// Runs the evaluation and reports it.
pub fn run(a: EvalArgs) -> Result<ExitCode, CliError> {
    let persons: Vec<u64> = (a.first_seed..a.first_seed + a.persons.max(1)).collect();
    let plan = EvalPlan {
        frontal_blocks: a.frontal_blocks,
        posed_blocks: if a.nuisance { a.posed_blocks } else { 0 },
    };
    let t0 = std::time::Instant::now();
    let threads = a
        .threads
        .unwrap_or_else(gazerace::parallel::default_threads);
    drop(open_engine_saying(a.engine)?);
    let e = evaluate(&persons, &user_tuning(), a.engine, plan, threads)?;
    println!("{}", table(&e));
    eprintln!(
        "{} frames in {:.1} s",
        e.all().frames,
        t0.elapsed().as_secs_f64()
    );
    if let Some(path) = &a.json {
        let all = e.all();
        write_json(
            path,
            &serde_json::json!({
                "persons": e.persons,
                "frontal": e.frontal,
                "posed": e.posed,
                "raw": all.raw,
                "filtered": all.filtered,
                "accuracy": {
                    "frontal_raw": e.frontal.raw.accuracy(),
                    "frontal_filtered": e.frontal.filtered.hit_rate(),
                    "posed_raw": e.posed.raw.accuracy(),
                    "posed_filtered": e.posed.filtered.hit_rate(),
                },
                "filtered_false_raises": all.filtered_false_raises,
            }),
        )?;
    }
    if let Some(path) = &a.frames {
        std::fs::write(path, frames_csv(&e.frames)).map_err(|source| CliError::Io {
            path: path.clone(),
            source,
        })?;
        eprintln!("{} frames written to {}", e.frames.len(), path.display());
    }
    if let Some(path) = &a.png {
        gazerace::figure::svg_to_png(&matrices_svg(&e), path)?;
        eprintln!("confusion matrices written to {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
