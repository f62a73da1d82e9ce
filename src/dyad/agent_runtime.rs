//! One agent's side of the lock-step protocol (MODEL.md §7.2, §8), as the offline trial loop
//! and an agent node both run it:
//! 1. [`AgentRuntime::observe`]: after the world has moved everyone, draw the private
//!    observations (o2, o3, o4) of the new state;
//! 2. [`AgentRuntime::exchange`] (steps after the first): take the partner's executed move and
//!    own-position observation, and resample the private "other position";
//! 3. [`AgentRuntime::act`]: decide, sample the joint action, advance the private context and
//!    other-position states.
//!
//! Every draw names its purpose and seat, so each agent's draws form one sequence
//! (decision 0002). The model is passed to each call, so that the runtime and the session
//! that owns the model can live side by side in a seat machine.

use super::draws::DrawSource;
use super::memo::Decider;
use super::records::StepRecord;
use crate::engine::numeric::{argmax, softmax};
use crate::engine::Beliefs;
use crate::error::SimError;
use crate::maze::model::{factor, modality};
use crate::maze::{AgentModel, Cell, JointAction, Move, Seat};

/// What the exchange of MODEL.md §8 hands to the receiver.
#[derive(Debug, Clone, Copy)]
pub struct PartnerView {
    /// The move the partner executed at the previous step.
    pub partner_move: Move,
    /// The partner's own-position observation at this step.
    pub partner_observation: Cell,
}

#[derive(Debug, Clone, Default)]
struct Exchanged {
    prev_sampled: usize,
    prev_corrected: usize,
    other_before: usize,
    other_obs_before: usize,
    distribution: Vec<f64>,
}

/// One agent's state within a trial.
#[derive(Debug, Clone)]
pub struct AgentRuntime {
    seat: Seat,
    state: [usize; 3],
    observations: [usize; 4],
    posterior: Option<Beliefs>,
    history: Vec<usize>,
    exchanged: Option<Exchanged>,
    steps: Vec<StepRecord>,
}

impl AgentRuntime {
    /// At the start of a trial: own position, private context, other's position.
    pub fn new(seat: Seat, model: &AgentModel, own: Cell, other: Cell) -> Self {
        let state = [own.index(), model.true_context.index(), other.index()];
        // The reference fills o(1) but never reads it; use the most likely outcomes.
        let mut observations = [0; 4];
        for (g, a) in model.model.likelihoods().iter().enumerate() {
            let mut col = vec![0.0; a.n_outcomes()];
            a.column(&state, &mut col);
            observations[g] = argmax(&col);
        }
        Self { seat, state, observations, posterior: None, history: Vec::new(), exchanged: None, steps: Vec::new() }
    }

    /// Which seat.
    pub fn seat(&self) -> Seat {
        self.seat
    }

    /// Own process position.
    pub fn own_cell(&self) -> Cell {
        Cell::from_index(self.state[factor::OWN])
    }

    /// Own-position observation.
    pub fn own_observation(&self) -> usize {
        self.observations[modality::OWN]
    }

    /// The move the agent executed at its last step.
    pub fn last_move(&self) -> Option<Move> {
        self.history.last().and_then(|&u| JointAction::from_index(u)).map(|j| j.own)
    }

    /// The steps played so far.
    pub fn steps(&self) -> &[StepRecord] {
        &self.steps
    }

    /// Ends the trial and hands back its step records.
    pub fn into_steps(self) -> Vec<StepRecord> {
        self.steps
    }

    /// After the world moved: own position and own-position observation come from the world;
    /// the other observations are drawn from the private process (MODEL.md §7.2(e)).
    pub fn observe(
        &mut self,
        model: &AgentModel,
        t: usize,
        own_cell: Cell,
        own_observation: Cell,
        draws: &mut dyn DrawSource,
    ) -> Result<(), SimError> {
        self.state[factor::OWN] = own_cell.index();
        self.observations[modality::OWN] = own_observation.index();
        for (g, a) in model.model.likelihoods().iter().enumerate().skip(1) {
            let mut col = vec![0.0; a.n_outcomes()];
            a.column(&self.state, &mut col);
            self.observations[g] = draws.observation(self.seat, t, g, &col)?;
        }
        if let Some(last) = self.steps.last_mut() {
            last.next_state = Some(self.state);
            last.next_observations = Some(self.observations);
        }
        Ok(())
    }

    /// MODEL.md §8 EXCHANGE at step `t` > 0.
    pub fn exchange(
        &mut self,
        model: &AgentModel,
        t: usize,
        view: PartnerView,
        draws: &mut dyn DrawSource,
    ) -> Result<(), SimError> {
        let mine = self
            .history
            .last()
            .and_then(|&u| JointAction::from_index(u))
            .ok_or_else(|| SimError::Draw(format!("step {t}: {} has no previous action", self.seat.name())))?;
        let prev_sampled = mine.index();
        let prev_corrected = JointAction { own: mine.own, other: view.partner_move }.index();
        if let Some(last) = self.history.last_mut() {
            *last = prev_corrected;
        }
        let other_obs_before = self.observations[modality::OTHER];
        self.observations[modality::OTHER] = view.partner_observation.index();
        let n = model.model.factor_sizes()[factor::OTHER];
        let mut probe = self.state;
        let v: Vec<f64> = (0..n)
            .map(|j| {
                probe[factor::OTHER] = j;
                crate::engine::decide::log_likelihood_at(&model.model, &self.observations, &probe)
            })
            .collect();
        let distribution = softmax(&v);
        let other_before = self.state[factor::OTHER];
        self.state[factor::OTHER] = draws.exchange(self.seat, t, &distribution)?;
        self.exchanged = Some(Exchanged { prev_sampled, prev_corrected, other_before, other_obs_before, distribution });
        Ok(())
    }

    /// MODEL.md §7.2 (a)-(d) and the private part of (e): decide, sample the joint action,
    /// advance the context and other-position states. Returns the own move.
    pub fn act(
        &mut self,
        model: &AgentModel,
        t: usize,
        horizon: usize,
        draws: &mut dyn DrawSource,
        decider: &mut dyn Decider,
    ) -> Result<Move, SimError> {
        let model = &model.model;
        let input = crate::engine::StepInput {
            t,
            observations: &self.observations,
            process_state: &self.state,
            previous: self.posterior.as_ref(),
            history: &self.history,
        };
        let decision = decider.decide(model, &input);
        let action = draws.action(self.seat, t, &decision.action_marginal, model.default_action())?;
        let (state, observations) = (self.state, self.observations);
        if t + 1 < horizon {
            for (f, b) in model.transitions().iter().enumerate().skip(1) {
                let mut col = vec![0.0; b.size()];
                b.column(action, self.state[f], &mut col);
                self.state[f] = draws.state(self.seat, t, f, &col)?;
            }
        }
        self.history.push(action);
        self.posterior = Some(decision.posterior.clone());
        let ex = self.exchanged.take();
        self.steps.push(StepRecord {
            t,
            state,
            observations,
            prev_sampled: ex.as_ref().map(|e| e.prev_sampled),
            prev_corrected: ex.as_ref().map(|e| e.prev_corrected),
            other_before_exchange: ex.as_ref().map(|e| e.other_before),
            other_obs_before_exchange: ex.as_ref().map(|e| e.other_obs_before),
            exchange_distribution: ex.map(|e| e.distribution),
            decision,
            action,
            next_state: None,
            next_observations: None,
        });
        JointAction::from_index(action)
            .map(|j| j.own)
            .ok_or_else(|| SimError::Draw(format!("action {action} out of range")))
    }
}
