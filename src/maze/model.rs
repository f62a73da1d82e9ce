//! Building one agent's generative model of the joint maze (MODEL.md §4-5, §9.1).

use super::grid::{Cell, Grid};
use super::likelihoods::{JointGoalCue, OtherPosition, Outcome, OwnPosition, TaskOutcome, WrongMass};
use super::policies::{policy_table, DyadPlan};
use super::roles::{Context, Goal, Role, Seat, N_CONTEXTS, N_JOINT};
use super::salience::{self, CueOwnSalience, SalienceTables};
use crate::engine::numeric::{ln_eps, normalise_with_p0, softmax};
use crate::engine::{
    EngineOptions, GenerativeModel, Likelihood, ModelParts, MoveTransition, PrecisionParams, Transition,
};
use crate::error::ModelError;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Hidden-factor indices of a maze agent, in the code's order.
pub mod factor {
    /// Own position.
    pub const OWN: usize = 0;
    /// Joint-goal context.
    pub const CONTEXT: usize = 1;
    /// Other's position.
    pub const OTHER: usize = 2;
}

/// Modality indices.
pub mod modality {
    /// Own position.
    pub const OWN: usize = 0;
    /// Other's position.
    pub const OTHER: usize = 1;
    /// Joint-goal cue.
    pub const CUE: usize = 2;
    /// Task outcome.
    pub const OUTCOME: usize = 3;
}

/// The cue modality's likelihood (MODEL.md §4.3, §11.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CueKind {
    /// Salience map (interactive inference).
    #[default]
    Salience,
    /// Uniform (the "no interactive inference" control, `NoClue = 1`).
    Uniform,
}

/// Model-level variant switches (MODEL.md §14.2); defaults are the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelVariant {
    /// See [`WrongMass`].
    pub a2_wrong_mass: WrongMass,
    /// See [`CueKind`].
    pub a3: CueKind,
    /// See [`CueOwnSalience`].
    pub a3_own_salience: CueOwnSalience,
    /// See [`crate::engine::EfeTerms`].
    pub efe: crate::engine::EfeTerms,
    /// See [`crate::engine::StatePrior`].
    pub state_prior: crate::engine::StatePrior,
    /// See [`crate::engine::LikelihoodConditioning`].
    pub likelihood_conditioning: crate::engine::LikelihoodConditioning,
    /// See [`crate::engine::PolicyFilter`].
    pub policy_filter: crate::engine::PolicyFilter,
}

impl ModelVariant {
    /// The switches that live in the engine.
    pub fn engine(&self) -> EngineOptions {
        EngineOptions {
            state_prior: self.state_prior,
            likelihood_conditioning: self.likelihood_conditioning,
            policy_filter: self.policy_filter,
            efe: self.efe,
        }
    }
}

/// The environment shared by both agents.
#[derive(Debug, Clone, PartialEq)]
pub struct Maze {
    /// The grid.
    pub grid: Grid,
    /// Red button.
    pub red: Cell,
    /// Blue button.
    pub blue: Cell,
    /// Corridor cells that make a path "short" (MODEL.md M2).
    pub corridor: Vec<Cell>,
}

impl Maze {
    /// The paper's maze: red L10, blue L12, corridor L7, L11, L15.
    pub fn paper() -> Self {
        let grid = Grid::paper();
        let c = Cell::from_index;
        Self { grid, red: c(9), blue: c(11), corridor: vec![c(6), c(10), c(14)] }
    }

    /// The goal at `cell`, if any.
    pub fn goal_at(&self, cell: Cell) -> Option<Goal> {
        if cell == self.red {
            Some(Goal::Red)
        } else if cell == self.blue {
            Some(Goal::Blue)
        } else {
            None
        }
    }

    /// The cell of `goal`.
    pub fn goal_cell(&self, goal: Goal) -> Cell {
        match goal {
            Goal::Red => self.red,
            Goal::Blue => self.blue,
        }
    }
}

/// What a model build depends on (MODEL.md §9.1).
#[derive(Debug, Clone)]
pub struct AgentBuild<'a> {
    /// Which agent.
    pub seat: Seat,
    /// Leader or follower.
    pub role: Role,
    /// The agent's goal: the leader's true goal, a follower's sampled goal.
    pub goal: Goal,
    /// Context belief at build time (sets the salience attenuation).
    pub build_belief: &'a [f64],
    /// The trial's prior context belief `d2`.
    pub prior_belief: &'a [f64],
    /// Own start.
    pub own_start: Cell,
    /// Other's start.
    pub other_start: Cell,
    /// Precision prior.
    pub precision: PrecisionParams,
    /// Plan library.
    pub plans: &'a [DyadPlan],
}

/// A built agent model with its diagnostics.
#[derive(Debug, Clone)]
pub struct AgentModel {
    /// The engine model.
    pub model: GenerativeModel,
    /// Salience tables of this build (shared by the model's clones).
    pub salience: Arc<SalienceTables>,
    /// Normalised priors `D_f`.
    pub priors: Vec<Vec<f64>>,
    /// The agent's private "true" context (BB for blue, RR for red).
    pub true_context: Context,
}

/// `D_f = (d_f + p0)/Σ` for a one-hot or given vector, and its log.
pub fn prior_from(d: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let norm = normalise_with_p0(d);
    let ln = norm.iter().map(|&v| ln_eps(v)).collect();
    (norm, ln)
}

fn one_hot(n: usize, i: usize) -> Vec<f64> {
    (0..n).map(|j| if j == i { 1.0 } else { 0.0 }).collect()
}

/// Log-preferences `ln C_g` (MODEL.md §5.2).
pub fn ln_preferences(n_cells: usize, role: Role, goal: Goal) -> Vec<Vec<f64>> {
    let ln = |raw: Vec<f64>| normalise_with_p0(&raw).iter().map(|&v| ln_eps(v)).collect::<Vec<f64>>();
    let uniform = vec![1.0 / n_cells as f64; n_cells];
    let cue = match role {
        Role::Follower => vec![0.5, 0.0, 0.0, 0.5],
        Role::Leader => one_hot(N_CONTEXTS, goal.shared_context().index()),
    };
    vec![ln(uniform.clone()), ln(uniform), ln(cue), ln(softmax(&[-6.0, 5.0, 6.0]))]
}

/// A4 columns for a role and goal (MODEL.md §4.4).
fn task_outcome(maze: &Maze, role: Role, goal: Goal) -> TaskOutcome {
    let defaults =
        maze.grid.cells().map(|c| if maze.goal_at(c).is_some() { Outcome::Lose } else { Outcome::Neutral }).collect();
    let shared = |g: Goal, ctx: Context| {
        let cell = maze.goal_cell(g).index();
        (cell, ctx.index(), cell)
    };
    let wins = match role {
        Role::Follower => {
            [Goal::Red, Goal::Blue].iter().flat_map(|&g| [shared(g, Context::BB), shared(g, Context::RR)]).collect()
        }
        Role::Leader => vec![shared(goal, goal.shared_context())],
    };
    TaskOutcome::new(defaults, wins)
}

/// Builds the agent's full generative model (also its private generative process).
pub fn build_agent_model(
    maze: &Maze,
    build: &AgentBuild<'_>,
    variant: &ModelVariant,
) -> Result<AgentModel, ModelError> {
    let n = maze.grid.n_cells();
    if build.build_belief.len() != N_CONTEXTS || build.prior_belief.len() != N_CONTEXTS {
        return Err(ModelError::Invalid("context beliefs need 4 entries".into()));
    }
    let mut sal =
        salience::tables(&maze.grid, maze.red, maze.blue, build.build_belief, build.goal, variant.a3_own_salience);
    if variant.a3 == CueKind::Uniform {
        // Raw A3 is all zeros in the control (`NoClue`); report the map the model uses.
        sal.kappa.iter_mut().flatten().flatten().for_each(|k| *k = 0.0);
    }
    let likelihoods: Vec<Arc<dyn Likelihood>> = vec![
        Arc::new(OwnPosition::new(n)),
        Arc::new(OtherPosition::new(&sal.val, variant.a2_wrong_mass)),
        Arc::new({
            let main = match variant.a3_own_salience {
                CueOwnSalience::CodeQuirk => sal.xi_sharp.clone(),
                CueOwnSalience::Unsharpened => sal.xi_att.clone(),
            };
            let goals = Context::ALL.iter().map(|c| (c.goals().0.index(), c.goals().1.index())).collect();
            JointGoalCue::new(&sal.kappa, variant.a3 == CueKind::Uniform).with_rank_one(
                main,
                sal.xi_att.clone(),
                sal.xi_att.clone(),
                goals,
            )
        }),
        Arc::new(task_outcome(maze, build.role, build.goal)),
    ];
    let moves = maze.grid.move_table();
    let dest = |own: bool| -> Vec<Vec<usize>> {
        (0..N_JOINT)
            .map(|u| {
                let mv = if own { u / 5 } else { u % 5 };
                moves[mv].iter().map(|c| c.index()).collect()
            })
            .collect()
    };
    let transitions: Vec<Arc<dyn Transition>> = vec![
        Arc::new(MoveTransition::new(n, &dest(true))),
        Arc::new(MoveTransition::identity(N_CONTEXTS, N_JOINT)),
        Arc::new(MoveTransition::new(n, &dest(false))),
    ];
    let (d_own, ln_own) = prior_from(&one_hot(n, build.own_start.index()));
    let (d_ctx, ln_ctx) = prior_from(build.prior_belief);
    let (d_other, ln_other) = prior_from(&one_hot(n, build.other_start.index()));
    let model = GenerativeModel::new(ModelParts {
        factor_sizes: vec![n, N_CONTEXTS, n],
        likelihoods,
        transitions,
        ln_preferences: ln_preferences(n, build.role, build.goal),
        ln_priors: vec![ln_own, ln_ctx, ln_other],
        policies: policy_table(
            &super::policies::planning_library(
                build.plans,
                variant.policy_filter == crate::engine::PolicyFilter::RecedingHorizon,
            ),
            build.seat,
        )?,
        n_actions: N_JOINT,
        default_action: super::roles::JointAction::WAIT.index(),
        precision: build.precision,
        options: variant.engine(),
    })?;
    Ok(AgentModel {
        model,
        salience: Arc::new(sal),
        priors: vec![d_own, d_ctx, d_other],
        true_context: build.goal.shared_context(),
    })
}

/// Sets the trial's context prior `D2` on a built model (MODEL.md §9.1: every trial).
pub fn set_context_prior(agent: &mut AgentModel, d2: &[f64]) -> Result<(), ModelError> {
    let (d, ln) = prior_from(d2);
    agent.model.set_ln_prior(factor::CONTEXT, ln)?;
    agent.priors[factor::CONTEXT] = d;
    Ok(())
}
