//! Figures of a batch directory in the style of the paper (Fig. 3-7, S1-S7), as SVG and PNG,
//! drawn with plotters. Inputs are the files `simulate` writes; nothing is recomputed.

mod figures;
mod recovery;

pub use recovery::recovery_figures;

use crate::analysis::summary::{run_summaries, summarize, RunSummary, TrialRow, TrialSummary};
use crate::error::PlotError;
use crate::output::trials_csv;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Font bundled with the crate (DejaVu Sans, Bitstream Vera licence, `assets/fonts`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// One policy's first-step value, from `first_step_values.csv`.
#[derive(Debug, Clone)]
pub struct PolicyBar {
    /// `white` or `grey`.
    pub agent: String,
    /// Original policy number.
    pub policy: u16,
    /// Plan class name.
    pub class: String,
    /// G.
    pub g: f64,
}

/// Everything the figures read.
#[derive(Debug, Clone)]
pub struct PlotData {
    /// Experiment name (title).
    pub name: String,
    /// Rows of trials.csv.
    pub rows: Vec<TrialRow>,
    /// Per-trial series.
    pub trials: Vec<TrialSummary>,
    /// Per-run statistics.
    pub runs: Vec<RunSummary>,
    /// First-step policy values (may be empty).
    pub bars: Vec<PolicyBar>,
    /// Trials with a scheduled change of mind (Fig. 3's green bars).
    pub changes_of_mind: Vec<usize>,
    /// The leader's signalling sweep: (a, entropy, Σ softmax long, posterior long).
    pub sweep: Vec<[f64; 4]>,
}

fn register_font() -> Result<(), PlotError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| PlotError::Input("the bundled font could not be loaded".into()))
}

fn read(path: &Path) -> Result<String, PlotError> {
    std::fs::read_to_string(path).map_err(|e| PlotError::Input(format!("reading {}: {e}", path.display())))
}

/// Reads a batch directory.
pub fn load(dir: &Path) -> Result<PlotData, PlotError> {
    let path = dir.join("trials.csv");
    let text = read(&path)?;
    let rows = trials_csv::parse(&text, &path.display().to_string()).map_err(PlotError::Input)?;
    let manifest = std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .unwrap_or_default();
    let name = manifest["config"]["experiment"].as_str().map_or_else(|| dir.display().to_string(), str::to_string);
    let changes_of_mind = manifest["experiment"]["changes_of_mind"]
        .as_array()
        .map(|v| v.iter().filter_map(|c| c["trial"].as_u64()).map(|t| t as usize).collect())
        .unwrap_or_default();
    let mut bars = Vec::new();
    if let Ok(t) = std::fs::read_to_string(dir.join("first_step_values.csv")) {
        for (i, line) in t.lines().enumerate().skip(1) {
            let c: Vec<&str> = line.split(',').collect();
            let parsed = (c.len() >= 4).then(|| (c[1].parse::<u16>(), c[3].parse::<f64>()));
            match parsed {
                Some((Ok(policy), Ok(g))) => {
                    bars.push(PolicyBar { agent: c[0].to_string(), policy, class: c[2].to_string(), g })
                }
                _ => {
                    return Err(PlotError::Input(format!("first_step_values.csv line {}: malformed: {line:?}", i + 1)))
                }
            }
        }
    }
    let mut sweep = Vec::new();
    if let Ok(t) = std::fs::read_to_string(dir.join("signalling_sweep.csv")) {
        for (i, line) in t.lines().enumerate().skip(1) {
            let v: Vec<f64> = line.split(',').take(4).filter_map(|c| c.parse().ok()).collect();
            let row: [f64; 4] = v
                .try_into()
                .map_err(|_| PlotError::Input(format!("signalling_sweep.csv line {}: malformed: {line:?}", i + 1)))?;
            sweep.push(row);
        }
    }
    Ok(PlotData { name, trials: summarize(&rows), runs: run_summaries(&rows), rows, bars, changes_of_mind, sweep })
}

/// Writes every figure as `NAME.svg` and `NAME.png` into `out`; returns the files written.
pub fn plot_dir(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let data = load(dir)?;
    register_font()?;
    std::fs::create_dir_all(out).map_err(|e| PlotError::Input(format!("creating {}: {e}", out.display())))?;
    let draw_err =
        |file: &Path, e: &dyn std::fmt::Display| PlotError::Draw { file: file.to_path_buf(), message: e.to_string() };
    let mut written = Vec::new();
    macro_rules! both {
        ($name:expr, $w:expr, $h:expr, $f:path) => {{
            let svg = out.join(format!("{}.svg", $name));
            {
                let root = SVGBackend::new(&svg, ($w, $h)).into_drawing_area();
                $f(&root, &data).map_err(|e| draw_err(&svg, &e))?;
                root.present().map_err(|e| draw_err(&svg, &e))?;
            }
            let png = out.join(format!("{}.png", $name));
            {
                let root = BitMapBackend::new(&png, ($w, $h)).into_drawing_area();
                $f(&root, &data).map_err(|e| draw_err(&png, &e))?;
                root.present().map_err(|e| draw_err(&png, &e))?;
            }
            written.push(svg);
            written.push(png);
        }};
    }
    both!("beliefs", 1000, 760, figures::beliefs);
    both!("outcomes", 1000, 420, figures::outcomes);
    both!("kl", 1000, 420, figures::kl);
    both!("strategies", 1000, 420, figures::strategies);
    both!("success_histogram", 800, 420, figures::success_histogram);
    both!("outcome_grid", 1000, 600, figures::outcome_grid);
    both!("epistemic_vs_pragmatic", 1000, 420, figures::epistemic_vs_pragmatic);
    if !data.bars.is_empty() {
        both!("policy_values", 1000, 760, figures::policy_values);
    }
    if !data.sweep.is_empty() {
        both!("signalling_sweep", 900, 480, figures::signalling_sweep);
    }
    Ok(written)
}
