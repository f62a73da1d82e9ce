//! Checks the ranges and consistency of parsed parameters and builds the [`Experiment`]. Every
//! error names the dotted key, its value and where it came from.

use super::raw::{RawAgent, RawChanges, RawMaze, RawParams};
use super::tree::ParamSource;
use crate::dyad::belief_update::initial_belief;
use crate::dyad::{AgentSetup, ChangeOfMind, Experiment, NewBelief};
use crate::engine::PrecisionParams;
use crate::error::ConfigError;
use crate::maze::{policies, Cell, DyadPlan, Goal, Grid, Maze, Role, Seat};

/// Builds errors that name a key, its value and its source.
struct Checker<'s> {
    source: &'s dyn Fn(&str) -> ParamSource,
}

impl Checker<'_> {
    fn bad(&self, key: &str, value: &dyn std::fmt::Debug, reason: &str) -> ConfigError {
        ConfigError::Invalid {
            origin: (self.source)(key),
            key: key.to_string(),
            value: format!("{value:?}"),
            reason: reason.to_string(),
        }
    }
}

/// Limits that keep every accepted config within what a run can hold and compute (issue 9):
/// beyond them a run would exhaust memory or take days, so they are errors.
pub mod limits {
    /// Runs of one batch.
    pub const MAX_RUNS: usize = 100_000;
    /// Trials of one run.
    pub const MAX_TRIALS: usize = 100_000;
    /// Runs × trials of one batch (about 1.6 KB of `trials.csv` each).
    pub const MAX_BATCH_TRIALS: usize = 10_000_000;
    /// Open cells of a maze: the model's tables grow with its square.
    pub const MAX_CELLS: usize = 256;
    /// Rows or columns of a maze.
    pub const MAX_SIDE: usize = 32;
    /// Plans in the library.
    pub const MAX_PLANS: usize = 1_000;
    /// Steps per trial.
    pub const MAX_HORIZON: usize = 64;
    /// The precision parameters α and β lie in this range.
    pub const PRECISION_RANGE: (f64, f64) = (1e-3, 1e6);
}

/// Validates `raw` and builds the experiment; `source` says where each dotted key came from.
pub fn validate(raw: &RawParams, source: &dyn Fn(&str) -> ParamSource) -> Result<Experiment, ConfigError> {
    let check = Checker { source };
    schedule(&check, raw)?;
    if raw.experiment.trim().is_empty() {
        return Err(check.bad("experiment", &raw.experiment, "must not be empty"));
    }
    let (maze, plans) = maze_and_plans(&check, &raw.maze)?;
    let joint_goal = match raw.joint_goal.as_str() {
        "none" => None,
        "red" => Some(Goal::Red),
        "blue" => Some(Goal::Blue),
        other => return Err(check.bad("joint_goal", &other, "expected red, blue or none")),
    };
    let agents = [(Seat::White, &raw.white), (Seat::Grey, &raw.grey)]
        .into_iter()
        .map(|(seat, a)| agent(&check, &maze.grid, seat.name(), a, joint_goal))
        .collect::<Result<Vec<_>, _>>()?;
    if joint_goal.is_some() && agents.iter().all(|a| a.role != Role::Leader) {
        return Err(check.bad("joint_goal", &raw.joint_goal, "set, but no agent has role leader"));
    }
    Experiment::check_seats(&agents).map_err(|reason| check.bad("agents", &agents.len(), &reason))?;
    between_trials(&check, raw)?;
    Ok(Experiment {
        name: raw.experiment.clone(),
        seed: raw.seed,
        runs: raw.runs,
        maze,
        plans,
        agents,
        joint_goal,
        variant: raw.variant,
        trials: raw.trials,
        rebuild_every: raw.rebuild_every,
        between_trials: raw.between_trials,
        changes_of_mind: changes_of_mind(&check, raw.changes_of_mind.as_ref(), raw.trials)?,
    })
}

fn schedule(check: &Checker<'_>, raw: &RawParams) -> Result<(), ConfigError> {
    for (key, value, max) in [
        ("runs", raw.runs, limits::MAX_RUNS),
        ("trials", raw.trials, limits::MAX_TRIALS),
        ("rebuild_every", raw.rebuild_every, usize::MAX),
    ] {
        if value == 0 {
            return Err(check.bad(key, &value, "must be at least 1"));
        }
        if value > max {
            return Err(check.bad(key, &value, &format!("must be at most {max}")));
        }
    }
    if raw.runs * raw.trials > limits::MAX_BATCH_TRIALS {
        let reason = format!(
            "runs × trials = {} is more than {} trials in one batch; split it into batches with other seeds",
            raw.runs * raw.trials,
            limits::MAX_BATCH_TRIALS
        );
        return Err(check.bad("trials", &raw.trials, &reason));
    }
    Ok(())
}

/// [`validate`] of parameters that all came from one file.
pub fn validate_file(file: &std::path::Path, raw: &RawParams) -> Result<Experiment, ConfigError> {
    validate(raw, &|_| ParamSource::File(file.to_path_buf()))
}

fn maze_and_plans(check: &Checker<'_>, m: &RawMaze) -> Result<(Maze, Vec<DyadPlan>), ConfigError> {
    let side = m.rows.len().max(m.rows.iter().map(|r| r.chars().count()).max().unwrap_or(0));
    if side > limits::MAX_SIDE {
        return Err(check.bad("maze.rows", &m.rows.len(), &format!("at most {} rows and columns", limits::MAX_SIDE)));
    }
    let grid = Grid::from_rows(&m.rows).map_err(|e| check.bad("maze.rows", &m.rows, &e))?;
    if grid.n_cells() > limits::MAX_CELLS {
        let reason = format!("{} open cells; at most {}", grid.n_cells(), limits::MAX_CELLS);
        return Err(check.bad("maze.rows", &m.rows.len(), &reason));
    }
    let red = cell(check, &grid, "maze.red_goal", m.red_goal)?;
    let blue = cell(check, &grid, "maze.blue_goal", m.blue_goal)?;
    if red == blue {
        return Err(check.bad("maze.blue_goal", &m.blue_goal, "must differ from maze.red_goal"));
    }
    let corridor = m.corridor.iter().map(|&n| cell(check, &grid, "maze.corridor", n)).collect::<Result<Vec<_>, _>>()?;
    if corridor.is_empty() {
        return Err(check.bad("maze.corridor", &m.corridor, "needs at least one cell (the short route)"));
    }
    if let Some(n) = first_duplicate(&m.corridor) {
        return Err(check.bad("maze.corridor", &m.corridor, &format!("cell {n} is listed twice")));
    }
    if m.horizon == 0 || m.horizon > limits::MAX_HORIZON {
        return Err(check.bad("maze.horizon", &m.horizon, &format!("must be between 1 and {}", limits::MAX_HORIZON)));
    }
    let plans = if m.plans.len() == 1 && m.plans[0] == "paper" {
        if m.horizon != 9 {
            return Err(check.bad("maze.horizon", &m.horizon, "the paper's plans have horizon 9"));
        }
        policies::paper_plans()
    } else if m.plans.is_empty() {
        return Err(check.bad("maze.plans", &m.plans, "needs `paper` or at least one WHITE/GREY plan"));
    } else if m.plans.len() > limits::MAX_PLANS {
        return Err(check.bad("maze.plans", &m.plans.len(), &format!("at most {} plans", limits::MAX_PLANS)));
    } else {
        m.plans
            .iter()
            .enumerate()
            .map(|(i, p)| policies::parse_plan(i as u16 + 1, p, m.horizon))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| check.bad("maze.plans", &m.plans, &e))?
    };
    Ok((Maze { grid, red, blue, corridor }, plans))
}

fn cell(check: &Checker<'_>, grid: &Grid, key: &str, n: usize) -> Result<Cell, ConfigError> {
    grid.cell(n).ok_or_else(|| check.bad(key, &n, &format!("no such cell: the maze has cells 1..{}", grid.n_cells())))
}

fn agent(
    check: &Checker<'_>,
    grid: &Grid,
    name: &str,
    a: &RawAgent,
    joint_goal: Option<Goal>,
) -> Result<AgentSetup, ConfigError> {
    let key = |k: &str| format!("{name}.{k}");
    let start = cell(check, grid, &key("start"), a.start)?;
    let (lo, hi) = limits::PRECISION_RANGE;
    for (k, v) in [("alpha", a.alpha), ("beta", a.beta)] {
        if !(lo..=hi).contains(&v) {
            return Err(check.bad(&key(k), &v, &format!("must be a positive number in [{lo:e}, {hi:e}]")));
        }
    }
    if !(0.0..=1.0).contains(&a.lambda) {
        return Err(check.bad(&key("lambda"), &a.lambda, "must be in [0, 1]"));
    }
    if a.precision_iterations == 0 || a.precision_iterations > 1000 {
        return Err(check.bad(&key("precision_iterations"), &a.precision_iterations, "must be in 1..=1000"));
    }
    if a.role == Role::Leader && joint_goal.is_none() {
        return Err(check.bad(&key("role"), &"leader", "a leader needs joint_goal red or blue"));
    }
    let initial = match &a.initial_belief {
        None => initial_belief(a.role, joint_goal.unwrap_or(Goal::Red)),
        Some(v) => {
            let arr: [f64; 4] = v
                .clone()
                .try_into()
                .map_err(|_| check.bad(&key("initial_belief"), v, "needs 4 entries (BB, BR, RB, RR)"))?;
            let total: f64 = arr.iter().sum();
            if arr.iter().any(|x| !x.is_finite() || *x < 0.0) || (total - 1.0).abs() > 1e-9 {
                return Err(check.bad(&key("initial_belief"), v, "entries must be ≥ 0 and sum to 1"));
            }
            arr
        }
    };
    let precision =
        PrecisionParams { alpha: a.alpha, beta: a.beta, lambda: a.lambda, iterations: a.precision_iterations };
    Ok(AgentSetup { role: a.role, start, precision, initial_belief: initial })
}

fn between_trials(check: &Checker<'_>, raw: &RawParams) -> Result<(), ConfigError> {
    let b = &raw.between_trials;
    if !(0.0..=1.0).contains(&b.eta) {
        return Err(check.bad("between_trials.eta", &b.eta, "must be in [0, 1]"));
    }
    if !(0.25..=1.0).contains(&b.cap) {
        return Err(check.bad("between_trials.cap", &b.cap, "must be in [0.25, 1]"));
    }
    if !(0.0..=1.0).contains(&b.reset_threshold) {
        return Err(check.bad("between_trials.reset_threshold", &b.reset_threshold, "must be in [0, 1]"));
    }
    Ok(())
}

fn changes_of_mind(
    check: &Checker<'_>,
    c: Option<&RawChanges>,
    trials: usize,
) -> Result<Vec<ChangeOfMind>, ConfigError> {
    let Some(c) = c else { return Ok(Vec::new()) };
    let belief = match c.belief.as_str() {
        "opposite" => NewBelief::Opposite,
        "blue" => NewBelief::Fixed([1.0, 0.0, 0.0, 0.0]),
        "red" => NewBelief::Fixed([0.0, 0.0, 0.0, 1.0]),
        other => return Err(check.bad("changes_of_mind.belief", &other, "expected opposite, blue or red")),
    };
    if let Some(t) = first_duplicate(&c.trials) {
        return Err(check.bad("changes_of_mind.trials", &c.trials, &format!("trial {t} is listed twice")));
    }
    c.trials
        .iter()
        .map(|&trial| {
            if trial == 0 || trial > trials {
                return Err(check.bad("changes_of_mind.trials", &trial, &format!("must be in 1..={trials}")));
            }
            Ok(ChangeOfMind { trial, seat: c.agent, belief })
        })
        .collect()
}

/// The first value listed twice.
fn first_duplicate(values: &[usize]) -> Option<usize> {
    let mut seen = std::collections::BTreeSet::new();
    values.iter().copied().find(|v| !seen.insert(*v))
}
