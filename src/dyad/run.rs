//! A run ("repetition"): trials with model rebuilds, follower goal samples, changes of mind
//! and the between-trial update (MODEL.md §9-10).

use super::belief_update::{update_belief, AgentOutcomeView};
use super::draws::DrawSource;
use super::experiment::{Experiment, NewBelief};
use super::trial::{play_trial, TrialOutcome, TrialPlay};
use crate::engine::Workspace;
use crate::error::SimError;
use crate::maze::model::{factor, set_context_prior};
use crate::maze::salience::SalienceTables;
use crate::maze::{build_agent_model, AgentModel, Context, Goal, Role, Seat};

/// One agent's side of a trial.
#[derive(Debug, Clone)]
pub struct AgentTrial {
    /// Goal used by the model (leader's goal or follower's sample).
    pub goal: Goal,
    /// Belief used at the last model build.
    pub build_belief: Vec<f64>,
    /// The trial's raw prior belief `d2`.
    pub prior_belief: Vec<f64>,
    /// Normalised priors `D_f` of this trial.
    pub priors: Vec<Vec<f64>>,
    /// `ln C_g` of the model.
    pub ln_preferences: Vec<Vec<f64>>,
    /// Salience tables, on rebuild trials.
    pub salience: Option<SalienceTables>,
    /// Private "true" context.
    pub true_context: Context,
    /// Belief handed to the next trial.
    pub next_belief: Vec<f64>,
}

/// Everything recorded about a trial.
#[derive(Debug, Clone)]
pub struct TrialRecord {
    /// 1-based trial number.
    pub trial: usize,
    /// Whether the models were rebuilt before it.
    pub rebuild: bool,
    /// Per agent, in seat order.
    pub agents: [AgentTrial; 2],
    /// The play.
    pub play: TrialPlay,
    /// Failure-reset uniforms (after failures only).
    pub reset_draws: Option<[f64; 2]>,
}

/// Runs `exp.trials` trials with the given draws.
pub fn run_trials(exp: &Experiment, draws: &mut dyn DrawSource) -> Result<Vec<TrialRecord>, SimError> {
    let mut beliefs: [Vec<f64>; 2] = [0, 1].map(|i| exp.agents[i].initial_belief.to_vec());
    let mut built: [Option<(AgentModel, Goal, Vec<f64>)>; 2] = [None, None];
    let mut ws = Workspace::default();
    let mut records = Vec::with_capacity(exp.trials);
    for trial in 1..=exp.trials {
        draws.begin_trial(trial)?;
        let mut forced = false;
        for change in exp.changes_of_mind.iter().filter(|c| c.trial == trial) {
            let b = &mut beliefs[change.seat.index()];
            *b = match change.belief {
                NewBelief::Fixed(v) => v.to_vec(),
                NewBelief::Opposite if b[Context::BB.index()] >= b[Context::RR.index()] => vec![0.0, 0.0, 0.0, 1.0],
                NewBelief::Opposite => vec![1.0, 0.0, 0.0, 0.0],
            };
            forced = true;
        }
        let rebuild = forced || exp.is_scheduled_rebuild(trial) || built.iter().any(Option::is_none);
        if rebuild {
            for seat in Seat::BOTH {
                let setup = exp.agent(seat);
                let cb = beliefs[seat.index()].clone();
                let goal = match setup.role {
                    Role::Leader => exp.leader_goal(),
                    Role::Follower => Context::ALL
                        .get(draws.goal(seat, &cb)?)
                        .map(|c| c.goals().0)
                        .ok_or_else(|| SimError::Draw("goal draw out of range".into()))?,
                };
                let model = build_agent_model(&exp.maze, &exp.agent_build(seat, goal, &cb, &beliefs[seat.index()]), &exp.variant)?;
                built[seat.index()] = Some((model, goal, cb));
            }
        }
        for (slot, belief) in built.iter_mut().zip(&beliefs) {
            if let Some((model, _, _)) = slot.as_mut() {
                set_context_prior(model, belief)?;
            }
        }
        let (Some(white), Some(grey)) = (built[0].as_ref(), built[1].as_ref()) else {
            return Err(SimError::Draw("model missing".into()));
        };
        let starts = [exp.agents[0].start, exp.agents[1].start];
        let play = play_trial(&exp.maze, [&white.0, &grey.0], starts, draws, &mut ws)?;
        let reset_draws = match play.outcome {
            TrialOutcome::Fail => Some(draws.reset_uniforms()?),
            TrialOutcome::Success(_) => None,
        };
        let agents = [(Seat::White, white), (Seat::Grey, grey)].map(|(seat, (model, goal, cb))| {
            let i = seat.index();
            let last = play.steps[i].last().map(|s| s.decision.posterior[factor::CONTEXT].clone());
            let setup = exp.agent(seat);
            let prior = beliefs[i].clone();
            let next = update_belief(
                &exp.between_trials,
                &AgentOutcomeView {
                    role: setup.role,
                    goal: *goal,
                    belief: &prior,
                    last_posterior: last.as_deref().unwrap_or(&prior),
                },
                play.outcome.goal(),
                reset_draws.map(|r| r[i]),
            );
            AgentTrial {
                goal: *goal,
                build_belief: cb.clone(),
                prior_belief: prior,
                priors: model.priors.clone(),
                ln_preferences: model.model.ln_preferences().to_vec(),
                salience: rebuild.then(|| model.salience.clone()),
                true_context: model.true_context,
                next_belief: next,
            }
        });
        for (i, a) in agents.iter().enumerate() {
            beliefs[i] = a.next_belief.clone();
        }
        records.push(TrialRecord { trial, rebuild, agents, play, reset_draws });
    }
    Ok(records)
}
