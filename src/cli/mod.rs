//! Subcommands of the research CLI.

/// `print!` to standard output that returns the error (a closed pipe, say) instead of
/// panicking; `main` ends quietly on a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)
    }};
}

/// `println!` that returns the error, as [`out!`].
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
    }};
}

mod analyze;
mod fit;
mod fit_compare;
mod fit_recovery;
mod plot_cmd;
mod policy_values;
mod replay;
mod replay_trace;
mod simulate;
mod study;
mod summarize;

use clap::{Parser, Subcommand};
use interactive_inference::maze::Seat;

/// A `--seat` value: white or grey.
fn parse_seat(s: &str) -> Result<Seat, String> {
    Seat::from_name(s).ok_or_else(|| format!("seat {s:?}: expected white or grey"))
}
use std::path::PathBuf;
use std::process::ExitCode;

/// Interactive inference (Maisto, Donnarumma, Pezzulo): exact engine and paper reproduction.
#[derive(Debug, Parser)]
#[command(name = "interactive_inference", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a seeded batch of an experiment and write trials.csv, manifest.json (and steps.jsonl).
    Simulate(simulate::Args),
    /// Per-trial series of a batch directory (summary.csv and a table).
    Summarize {
        /// Directory written by `simulate`.
        dir: PathBuf,
    },
    /// Policy values at trial 1, step 1 (Fig. S1 / S5), or the leader's signalling sweep (Fig. 7B).
    PolicyValues(policy_values::Args),
    /// Replay a golden trace of the authors' code with its draws forced and compare everything.
    ReplayTrace {
        /// Trace file (format: shared/fixtures/README.md).
        file: PathBuf,
    },
    /// SVG and PNG figures of a batch directory in the style of the paper.
    Plot(plot_cmd::Args),
    /// The per-trial metrics of a bag (as `summarize` computes them for `simulate`).
    Analyze(analyze::Args),
    /// Fit the model to one seat's recorded moves: the per-move likelihood, estimates with
    /// 95% intervals, AIC and BIC (fit.json, moves.csv).
    Fit(fit::Args),
    /// Model comparison per participant: the reference model, `efe: risk_only`, `a3: uniform`
    /// and a model-free distance baseline, by AIC and BIC (comparison.csv, comparison.md).
    FitCompare(fit_compare::Args),
    /// Parameter recovery: simulate participants with parameters drawn over a range, fit each,
    /// and report the correlation of true and recovered values, the bias and the coverage.
    FitRecovery(fit_recovery::Args),
    /// Make a damaged bag complete again (lost MCAP summary or footer, lagging metadata),
    /// keeping every complete record; the originals stay as `*.broken`.
    Repair {
        /// Bag directory (metadata.yaml + .mcap).
        bag: PathBuf,
    },
    /// Replay a bag: republish its topics at the recorded timing (`--speed`, `--topics`), or
    /// play one recorded participant's actions into a live world (`--seat`).
    Replay(replay::Args),
    /// Run a participant's session of a study (conditions in a counterbalanced order, blocks,
    /// practice): the nodes per block, one folder per session; `--resume` after a crash.
    Study(study::Args),
    /// Print the OMG IDL of every message type the nodes publish or read, as DDS sees them
    /// (`pkg::msg::dds_::Name_`), for plain DDS programs (`idlc`, `fastddsgen`).
    Idl,
    /// Record the interaction topics of a live run into a bag (the recorder node):
    /// `record --ros-args --params-file FILE -p out:=DIR`.
    Record {
        /// ROS arguments, as for `recorder_node`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Summarize { dir } => summarize::run(&dir),
        Command::PolicyValues(a) => policy_values::run(a),
        Command::ReplayTrace { file } => replay_trace::run(&file),
        Command::Plot(a) => plot_cmd::run(a),
        Command::Analyze(a) => analyze::run(a),
        Command::Fit(a) => fit::run(a),
        Command::FitRecovery(a) => fit_recovery::run(a),
        Command::FitCompare(a) => fit_compare::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Study(a) => study::run(a),
        Command::Repair { bag } => {
            use interactive_inference::bag::{repair, RepairReport};
            match repair(&bag)? {
                RepairReport::AlreadyComplete { messages } => {
                    outln!("{}: complete, {messages} messages; nothing to do", bag.display())?
                }
                RepairReport::Repaired { messages, truncated, originals } => {
                    let tail = if truncated { ", an incomplete last record dropped" } else { "" };
                    let kept: Vec<String> = originals.iter().map(|p| p.display().to_string()).collect();
                    outln!(
                        "{}: rewritten with {messages} messages{tail}; originals kept as {}",
                        bag.display(),
                        kept.join(", ")
                    )?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Idl => {
            out!("{}", interactive_inference::interface::idl::interface_idl()?)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Record { args } => {
            let parsed = interactive_inference::ros_args::parse(args).map_err(anyhow::Error::msg)?;
            interactive_inference::nodes::recorder::run(&parsed)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}
