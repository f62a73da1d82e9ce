//! One agent across the trials of a run (MODEL.md §9-10): changes of mind, model rebuilds with
//! the follower's goal draw, the trial's context prior, and the between-trial update. The
//! offline run loop holds one per seat; an agent node holds its own.

use super::belief_update::{update_belief, AgentOutcomeView};
use super::draws::DrawSource;
use super::experiment::{Experiment, NewBelief};
use super::memo::{AgentMemos, ModelKey};
use super::records::AgentTrial;
use crate::error::SimError;
use crate::maze::model::set_context_prior;
use crate::maze::{build_agent_model, AgentModel, Context, Goal, Role, Seat};
use std::sync::Arc;

/// An agent's state between trials.
#[derive(Debug)]
pub struct AgentSession {
    seat: Seat,
    belief: Vec<f64>,
    built: Option<Built>,
    rebuilt: bool,
    memos: Option<Arc<AgentMemos>>,
}

#[derive(Debug, Clone)]
struct Built {
    model: AgentModel,
    goal: Goal,
    build_belief: Vec<f64>,
}

/// Whether trial `trial` (1-based) rebuilds every agent's model: scheduled, first, or forced by
/// a change of mind of any agent (MODEL.md §9.1, §9.4).
pub fn is_rebuild_trial(exp: &Experiment, trial: usize) -> bool {
    trial == 1 || exp.is_scheduled_rebuild(trial) || exp.changes_of_mind.iter().any(|c| c.trial == trial)
}

impl AgentSession {
    /// Before trial 1.
    pub fn new(exp: &Experiment, seat: Seat) -> Self {
        Self { seat, belief: exp.agent(seat).initial_belief.to_vec(), built: None, rebuilt: false, memos: None }
    }

    /// This session building its models through `memos`, shared with copies of this agent of
    /// the same experiment and seat: a model another copy built from the same goal and belief
    /// is taken from the memo (decision 0026).
    pub fn with_memos(mut self, memos: Arc<AgentMemos>) -> Self {
        self.memos = Some(memos);
        self
    }

    /// Which seat.
    pub fn seat(&self) -> Seat {
        self.seat
    }

    /// The belief `d2` the next trial starts from.
    pub fn belief(&self) -> &[f64] {
        &self.belief
    }

    /// Applies this seat's changes of mind of `trial`.
    pub fn apply_changes_of_mind(&mut self, exp: &Experiment, trial: usize) {
        for change in exp.changes_of_mind.iter().filter(|c| c.trial == trial && c.seat == self.seat) {
            let b = &self.belief;
            self.belief = match change.belief {
                NewBelief::Fixed(v) => v.to_vec(),
                NewBelief::Opposite if b[Context::BB.index()] >= b[Context::RR.index()] => vec![0.0, 0.0, 0.0, 1.0],
                NewBelief::Opposite => vec![1.0, 0.0, 0.0, 0.0],
            };
        }
    }

    /// Rebuilds the model if asked (drawing a follower's goal), then sets the trial's prior.
    pub fn begin_trial(&mut self, exp: &Experiment, rebuild: bool, draws: &mut dyn DrawSource) -> Result<(), SimError> {
        let seat = self.seat;
        if rebuild || self.built.is_none() {
            let cb = self.belief.clone();
            let goal = match exp.agent(seat).role {
                Role::Leader => exp.leader_goal(),
                Role::Follower => Context::ALL
                    .get(draws.goal(seat, &cb)?)
                    .map(|c| c.goals().0)
                    .ok_or_else(|| SimError::Draw("goal draw out of range".into()))?,
            };
            let build = || build_agent_model(&exp.maze, &exp.agent_build(seat, goal, &cb, &cb), &exp.variant);
            let model = match &self.memos {
                Some(memos) => {
                    let mut model = memos.tables.models.get_or_compute(ModelKey::build(seat, goal, &cb), build)?;
                    // Remembered by a fit's likelihood at other parameters, perhaps.
                    model.model.set_precision(exp.agent(seat).precision)?;
                    model
                }
                None => build()?,
            };
            self.built = Some(Built { model, goal, build_belief: cb });
        }
        self.rebuilt = rebuild;
        let belief = &self.belief;
        let built = self.built.as_mut().ok_or_else(|| SimError::Draw("model missing".into()))?;
        set_context_prior(&mut built.model, belief)?;
        Ok(())
    }

    /// A copy of this session (a fit's particle that is resampled): the same model (a clone
    /// shares its likelihoods and transitions), so the copy decides as the original does.
    pub fn duplicate(&self) -> Self {
        Self {
            seat: self.seat,
            belief: self.belief.clone(),
            built: self.built.clone(),
            rebuilt: self.rebuilt,
            memos: self.memos.clone(),
        }
    }

    /// The key of the current model within this experiment and seat (a [`super::DecisionMemo`]'s
    /// name for it).
    pub fn model_key(&self) -> Result<super::ModelKey, SimError> {
        let built = self.built.as_ref().ok_or_else(|| SimError::Draw("no trial has begun".into()))?;
        Ok(ModelKey::new(self.seat, built.goal, &built.build_belief, built.model.model.ln_priors()))
    }

    /// The goal the current model uses.
    pub fn goal(&self) -> Option<Goal> {
        self.built.as_ref().map(|b| b.goal)
    }

    /// The model of the current trial.
    pub fn model(&self) -> Result<&AgentModel, SimError> {
        self.built.as_ref().map(|b| &b.model).ok_or_else(|| SimError::Draw("no trial has begun".into()))
    }

    /// The between-trial update (MODEL.md §10): `reached` is the goal both reached, `None` on a
    /// failure (then this agent's reset uniform is drawn); `last_posterior` is its context
    /// posterior at the last executed step.
    pub fn end_trial(
        &mut self,
        exp: &Experiment,
        reached: Option<Goal>,
        last_posterior: Option<&[f64]>,
        draws: &mut dyn DrawSource,
    ) -> Result<AgentTrial, SimError> {
        let reset = match reached {
            None => Some(draws.reset_uniform(self.seat)?),
            Some(_) => None,
        };
        let built = self.built.as_ref().ok_or_else(|| SimError::Draw("no trial has begun".into()))?;
        let prior = self.belief.clone();
        let next = update_belief(
            &exp.between_trials,
            &AgentOutcomeView {
                role: exp.agent(self.seat).role,
                goal: built.goal,
                belief: &prior,
                last_posterior: last_posterior.unwrap_or(&prior),
            },
            reached,
            reset,
        );
        let record = AgentTrial {
            goal: built.goal,
            build_belief: built.build_belief.clone(),
            prior_belief: prior,
            priors: built.model.priors.clone(),
            ln_preferences: built.model.model.ln_preferences().to_vec(),
            salience: self.rebuilt.then(|| built.model.salience.clone()),
            true_context: built.model.true_context,
            next_belief: next.clone(),
            reset_draw: reset,
        };
        self.belief = next;
        Ok(record)
    }
}
