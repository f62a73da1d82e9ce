//! The active-inference agent as a seat of the lock-step (MODEL.md §7-10): the same machine
//! answers world states in the offline loop and in an agent node. It keeps the agent across
//! trials ([`AgentSession`]: changes of mind, rebuilds, the between-trial update) and within
//! a trial ([`AgentRuntime`]: observe, exchange, act), and draws only from its own stream.
//!
//! Per step after the first it draws, in this order: the private observations of its new
//! state, the exchange resample, the action, the next private states (decision 0002).

use super::messages::{SeatAction, StepState, TrialEnd, TrialKey};
use super::seat_protocol::{SeatInput, SeatProtocol, SeatTurn, WorldSource};
use crate::dyad::agent_runtime::{AgentRuntime, PartnerView};
use crate::dyad::agent_session::{is_rebuild_trial, AgentSession};
use crate::dyad::{AgentMemos, AgentTrial, Decider, DrawSource, Experiment, Memoised, ModelKey, StepRecord};
use crate::engine::Workspace;
use crate::error::SimError;
use crate::maze::model::factor;
use crate::maze::{Cell, Goal, JointAction, Move, Seat};
use std::sync::Arc;

/// What the agent did with an input, in order.
#[derive(Debug, Clone)]
pub enum AgentReply {
    /// Its answer to a step, with the step's record (for diagnostics).
    Act {
        /// The action to send.
        action: SeatAction,
        /// Everything the agent computed for it.
        record: Box<StepRecord>,
        /// The goal of its model in this trial.
        goal: Goal,
        /// Its prior belief `d2` of this trial.
        prior: [f64; 4],
    },
    /// A trial it played ended.
    TrialDone {
        /// Which trial.
        key: TrialKey,
        /// Whether the models were rebuilt before it.
        rebuilt: bool,
        /// The agent's record of the trial.
        record: Box<AgentTrial>,
        /// Its steps.
        steps: Vec<StepRecord>,
    },
}

/// What a world state after step 1 shows one seat: its own cell and observation, and what
/// the exchange hands over from the partner (MODEL.md §8).
#[derive(Debug, Clone, Copy)]
pub struct StepView {
    /// The seat's own cell.
    pub own_cell: Cell,
    /// Its own-position observation.
    pub own_observation: Cell,
    /// The partner's move at the previous step.
    pub partner_move: Move,
    /// The partner's own-position observation, which the exchange hands over (§8).
    pub partner_observation: Cell,
}

impl StepView {
    /// What the world's state `state` (after step 1) shows `seat`.
    pub fn of(state: &StepState, seat: Seat) -> Result<Self, SimError> {
        let (me, partner) = (seat.index(), seat.other().index());
        let cell = |v: &[Cell], i: usize| {
            v.get(i).copied().ok_or_else(|| SimError::Draw(format!("{}: no cell of seat {i}", state.key)))
        };
        let partner_move = state.last_moves.get(partner).copied().flatten().ok_or_else(|| {
            SimError::Draw(format!("{}: no move of {} at the previous step", state.key, seat.other()))
        })?;
        Ok(StepView {
            own_cell: cell(&state.cells, me)?,
            own_observation: cell(&state.observed, me)?,
            partner_move,
            partner_observation: cell(&state.observed, partner)?,
        })
    }
}

/// The trial being played.
#[derive(Debug, Clone)]
struct Playing {
    key: TrialKey,
    runtime: AgentRuntime,
    rebuilt: bool,
    goal: Goal,
    prior: [f64; 4],
}

/// One agent in its seat, across the trials and runs of a session.
#[derive(Debug)]
pub struct AgentSeat<'e, D> {
    exp: &'e Experiment,
    seat: Seat,
    draws: D,
    protocol: SeatProtocol,
    session: AgentSession,
    session_run: u32,
    next_trial: u32,
    playing: Option<Playing>,
    ws: Workspace,
    /// Models and decisions shared with other copies of this agent, and the current model's
    /// key.
    memo: Option<(Arc<AgentMemos>, Option<ModelKey>)>,
}

impl<'e, D: DrawSource> AgentSeat<'e, D> {
    /// `seat`'s agent for runs `runs.0..=runs.1` of `exp`, with its own stream `draws`.
    pub fn new(exp: &'e Experiment, seat: Seat, runs: (u32, u32), draws: D) -> Self {
        Self {
            exp,
            seat,
            draws,
            protocol: SeatProtocol::new(runs, exp.trials as u32),
            session: AgentSession::new(exp, seat),
            session_run: 0,
            next_trial: 1,
            playing: None,
            ws: Workspace::default(),
            memo: None,
        }
    }

    /// This agent building and deciding through `memos`, which it shares with copies of
    /// itself of the same experiment and seat (a fit's particles): a model or a decision whose
    /// inputs another copy already met is taken from the memo, not computed again (decision
    /// 0026).
    pub fn with_memos(mut self, memos: Arc<AgentMemos>) -> Self {
        self.session = self.session.with_memos(Arc::clone(&memos));
        let key = self.session.model_key().ok();
        self.memo = Some((memos, key));
        self
    }

    /// The seat.
    pub fn seat(&self) -> Seat {
        self.seat
    }

    /// Its draw source.
    pub fn draws(&self) -> &D {
        &self.draws
    }

    /// A copy of this agent where it is, drawing from `draws` from now on (a fit's particle
    /// that is resampled, `fit::filter`). The copy has the original's model (sharing its
    /// tables), so it decides as the original would with the same draws.
    pub fn duplicate(&self, draws: D) -> Self {
        Self {
            exp: self.exp,
            seat: self.seat,
            draws,
            protocol: self.protocol.clone(),
            session: self.session.duplicate(),
            session_run: self.session_run,
            next_trial: self.next_trial,
            playing: self.playing.clone(),
            ws: Workspace::default(),
            memo: self.memo.clone(),
        }
    }

    /// The session's last trial has ended.
    pub fn is_done(&self) -> bool {
        self.protocol.is_done()
    }

    /// The trial being played.
    pub fn playing(&self) -> Option<TrialKey> {
        self.protocol.current()
    }

    /// Inputs ignored as stale, duplicate or out of order.
    pub fn ignored(&self) -> usize {
        self.protocol.ignored
    }

    /// Takes a checked state or outcome and returns what the agent did.
    pub fn on_input(&mut self, input: SeatInput) -> Result<Vec<AgentReply>, SimError> {
        self.on_input_from(input, WorldSource::LOCAL)
    }

    /// Inputs refused because another participant than the followed world sent them.
    pub fn foreign(&self) -> usize {
        self.protocol.foreign
    }

    /// [`AgentSeat::on_input`] for an input sent by `from` (the seat follows one world).
    pub fn on_input_from(&mut self, input: SeatInput, from: WorldSource) -> Result<Vec<AgentReply>, SimError> {
        let mut replies = Vec::new();
        for turn in self.protocol.push_from(input, from) {
            match turn {
                SeatTurn::Begin(key) => self.begin(key)?,
                SeatTurn::Answer(state) => replies.push(self.answer(&state)?),
                SeatTurn::End(end) => replies.push(self.end(&end)?),
            }
        }
        Ok(replies)
    }

    /// A new trial: a fresh session (and stream) for a new run, the changes of mind of trials
    /// this seat missed, then the trial's model (MODEL.md §9).
    fn begin(&mut self, key: TrialKey) -> Result<(), SimError> {
        let exp = self.exp;
        if key.run != self.session_run {
            self.session_run = key.run;
            let fresh = AgentSession::new(exp, self.seat);
            self.session = match &self.memo {
                Some((memos, _)) => fresh.with_memos(Arc::clone(memos)),
                None => fresh,
            };
            self.draws.begin_run(key.run as usize)?;
            self.next_trial = 1;
        }
        if key.trial != self.next_trial {
            log::warn!("{} joins at {key} (expected trial {})", self.seat, self.next_trial);
        }
        for skipped in self.next_trial as usize..key.trial as usize {
            self.session.apply_changes_of_mind(exp, skipped);
        }
        let trial = key.trial as usize;
        self.draws.begin_trial(trial)?;
        self.session.apply_changes_of_mind(exp, trial);
        let rebuilt = is_rebuild_trial(exp, trial);
        self.session.begin_trial(exp, rebuilt, &mut self.draws)?;
        let model = self.session.model()?;
        let goal = self.session.goal().ok_or_else(|| SimError::Draw("no goal after the model build".into()))?;
        let mut prior = [0.0; 4];
        prior.iter_mut().zip(self.session.belief()).for_each(|(p, b)| *p = *b);
        let own = exp.agent(self.seat).start;
        let runtime = AgentRuntime::new(self.seat, model, own, exp.agent(self.seat.other()).start);
        if let Some((_, key)) = &mut self.memo {
            *key = Some(self.session.model_key()?);
        }
        self.playing = Some(Playing { key, runtime, rebuilt, goal, prior });
        Ok(())
    }

    /// Step 1: act. Later steps: observe the new state, exchange with the partner, act.
    fn answer(&mut self, state: &StepState) -> Result<AgentReply, SimError> {
        let (exp, seat) = (self.exp, self.seat);
        let playing = self.playing.as_mut().ok_or_else(|| SimError::Draw(format!("{}: no trial begun", state.key)))?;
        let model = self.session.model()?;
        let t = state.key.step as usize - 1;
        if t > 0 {
            let view = StepView::of(state, seat)?;
            playing.runtime.observe(model, t - 1, view.own_cell, view.own_observation, &mut self.draws)?;
            let partner =
                PartnerView { partner_move: view.partner_move, partner_observation: view.partner_observation };
            playing.runtime.exchange(model, t, partner, &mut self.draws)?;
        }
        let mut memoised;
        let decider: &mut dyn Decider = match &self.memo {
            Some((memos, Some(key))) => {
                memoised = Memoised { memos, key, ws: &mut self.ws };
                &mut memoised
            }
            _ => &mut self.ws,
        };
        playing.runtime.act(model, t, exp.horizon(), &mut self.draws, decider)?;
        let record =
            playing.runtime.steps().last().cloned().ok_or_else(|| SimError::Draw("no step recorded".into()))?;
        let joint = JointAction::from_index(record.action).unwrap_or(JointAction::WAIT);
        let action = SeatAction { seat, key: state.key, r#move: joint.own, predicted_other: Some(joint.other) };
        Ok(AgentReply::Act { action, record: Box::new(record), goal: playing.goal, prior: playing.prior })
    }

    /// The trial's end: observe where it ended (when the world moved everyone after the last
    /// decision), then the between-trial update (MODEL.md §10).
    fn end(&mut self, end: &TrialEnd) -> Result<AgentReply, SimError> {
        let exp = self.exp;
        let mut playing = self.playing.take().ok_or_else(|| SimError::Draw(format!("{}: no trial begun", end.key)))?;
        let model = self.session.model()?;
        let acted = playing.runtime.steps().len();
        if end.steps < exp.horizon() && end.reason.is_none() && acted > 0 {
            if let Some(&cell) = end.final_cells.get(self.seat.index()) {
                playing.runtime.observe(model, acted - 1, cell, cell, &mut self.draws)?;
            }
        }
        let last = playing.runtime.steps().last().map(|s| s.decision.posterior[factor::CONTEXT].clone());
        let record = self.session.end_trial(exp, end.result.goal(), last.as_deref(), &mut self.draws)?;
        self.next_trial = end.key.trial + 1;
        Ok(AgentReply::TrialDone {
            key: playing.key,
            rebuilt: playing.rebuilt,
            record: Box::new(record),
            steps: playing.runtime.into_steps(),
        })
    }
}
