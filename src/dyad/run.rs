//! A run ("repetition"): trials with model rebuilds, follower goal samples, changes of mind
//! and the between-trial update (MODEL.md §9-10).

use super::agent_session::{is_rebuild_trial, AgentSession};
use super::draws::DrawSource;
use super::experiment::Experiment;
use super::trial::{play_trial, TrialOutcome, TrialPlay};
use crate::engine::Workspace;
use crate::error::SimError;
use crate::maze::model::factor;
use crate::maze::salience::SalienceTables;
use crate::maze::{Context, Goal, Seat};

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
    let mut sessions = [AgentSession::new(exp, Seat::White), AgentSession::new(exp, Seat::Grey)];
    let mut ws = Workspace::default();
    let mut records = Vec::with_capacity(exp.trials);
    for trial in 1..=exp.trials {
        draws.begin_trial(trial)?;
        let rebuild = is_rebuild_trial(exp, trial);
        for s in sessions.iter_mut() {
            s.apply_changes_of_mind(exp, trial);
        }
        for s in sessions.iter_mut() {
            s.begin_trial(exp, rebuild, draws)?;
        }
        let starts = [exp.agents[0].start, exp.agents[1].start];
        let play = play_trial(&exp.maze, [sessions[0].model()?, sessions[1].model()?], starts, draws, &mut ws)?;
        let mut agents = Vec::with_capacity(2);
        let mut resets = [0.0; 2];
        for (i, s) in sessions.iter_mut().enumerate() {
            let last = play.steps[i].last().map(|st| st.decision.posterior[factor::CONTEXT].clone());
            let (record, reset) = s.end_trial(exp, play.outcome.goal(), last.as_deref(), draws)?;
            resets[i] = reset.unwrap_or(0.0);
            agents.push(record);
        }
        let reset_draws = (play.outcome == TrialOutcome::Fail).then_some(resets);
        let agents: [AgentTrial; 2] = agents.try_into().map_err(|_| SimError::Draw("two agents expected".into()))?;
        records.push(TrialRecord { trial, rebuild, agents, play, reset_draws });
    }
    Ok(records)
}
