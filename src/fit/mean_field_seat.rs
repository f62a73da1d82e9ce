//! A simulated participant that *is* the mean-field agent (decision 0029), so that recovery
//! tests the mean-field likelihood against its own model: one run of an experiment with the
//! world machine, the reference agent in the partner's seat, and the mean-field agent in the
//! fitted seat, which draws its move from its own-move probabilities.
//!
//! Draws: the world and the partner draw from their streams of `exp.seed` as in a simulation
//! (decision 0002); the mean-field seat's stream (the one its seat would have) answers the
//! session's draws (a follower's goal, the failure reset) and one uniform per move, the first
//! own move (in `Move::ALL` order) whose cumulative probability exceeds it.

use super::mean_field::{own_move_probabilities, MeanFieldRuntime};
use super::record::{RecordedTrial, SeatRecord};
use crate::dyad::{is_rebuild_trial, AgentSession, DrawSource, Experiment, SeededDraws, Stream};
use crate::engine::numeric::first_index_below_cumsum;
use crate::engine::{evaluate_policies, Workspace};
use crate::error::SimError;
use crate::maze::{Move, Seat};
use crate::protocol::{
    AgentReply, AgentSeat, Origin, SeatAction, SeatInput, StepState, StepView, TrialEnd, TrialKey, WorldMachine,
    WorldOutput,
};
use std::collections::BTreeMap;

/// The mean-field agent in its seat for one run.
struct MeanFieldSeat<'e> {
    exp: &'e Experiment,
    seat: Seat,
    draws: SeededDraws,
    session: AgentSession,
    playing: Option<(TrialKey, MeanFieldRuntime)>,
    ws: Workspace,
    /// `Σ ln p` of the moves drawn so far.
    log_probability: f64,
}

impl<'e> MeanFieldSeat<'e> {
    fn new(exp: &'e Experiment, seat: Seat, run: u32) -> Result<Self, SimError> {
        let mut draws = SeededDraws::new(exp.seed, Stream::Seat(seat));
        draws.begin_run(run as usize)?;
        Ok(Self {
            exp,
            seat,
            draws,
            session: AgentSession::new(exp, seat),
            playing: None,
            ws: Workspace::default(),
            log_probability: 0.0,
        })
    }

    fn begin(&mut self, key: TrialKey) -> Result<(), SimError> {
        let (exp, trial) = (self.exp, key.trial as usize);
        self.draws.begin_trial(trial)?;
        self.session.apply_changes_of_mind(exp, trial);
        self.session.begin_trial(exp, is_rebuild_trial(exp, trial), &mut self.draws)?;
        let own = exp.agent(self.seat).start;
        let runtime = MeanFieldRuntime::new(self.session.model()?, own, exp.agent(self.seat.other()).start);
        self.playing = Some((key, runtime));
        Ok(())
    }

    fn answer(&mut self, state: &StepState) -> Result<SeatAction, SimError> {
        if self.playing.as_ref().is_none_or(|(key, _)| *key != state.key.trial) {
            self.begin(state.key.trial)?;
        }
        let t = state.key.step as usize - 1;
        let model = self.session.model()?;
        let (_, runtime) = self.playing.as_mut().ok_or_else(|| SimError::Draw(format!("{}: no trial", state.key)))?;
        if t > 0 {
            runtime.observe_and_exchange(model, t, &StepView::of(state, self.seat)?)?;
        }
        let ws = &mut self.ws;
        let decision = runtime
            .decide(model, t, &mut |posterior, allowed| evaluate_policies(&model.model, posterior, t, allowed, ws));
        let p = own_move_probabilities(&model.model, &decision.action_marginal);
        // One uniform of the seat's stream (the draw source's plain uniform).
        let r = self.draws.reset_uniform(self.seat)?;
        // As the reference's categorical draw; with no mass anywhere (never: the default
        // action takes what the marginal lacks) the agent waits.
        let drawn = first_index_below_cumsum(&p, r).or_else(|| p.iter().rposition(|&v| v > 0.0));
        let own = drawn.map_or(Move::Wait, |i| Move::ALL[i]);
        self.log_probability += p[own.index()].ln();
        runtime.commit(model, t, self.exp.horizon(), &decision, own);
        Ok(SeatAction { seat: self.seat, key: state.key, r#move: own, predicted_other: None })
    }

    fn end(&mut self, end: &TrialEnd) -> Result<(), SimError> {
        let last = self.playing.take().and_then(|(_, r)| r.context_posterior().map(<[f64]>::to_vec));
        self.session.end_trial(self.exp, end.result.goal(), last.as_deref(), &mut self.draws)?;
        Ok(())
    }
}

/// Run `run` of `exp` (seed `exp.seed`) with the mean-field agent in `seat` and the
/// reference agent in the other seat, and `seat`'s record of it. Two-seat experiments only.
pub fn simulated_mean_field_record(exp: &Experiment, run: u32, seat: Seat) -> Result<SeatRecord, SimError> {
    Ok(simulated_mean_field_session(exp, run, seat)?.0)
}

/// [`simulated_mean_field_record`] and the log-probability the agent gave the moves it drew
/// (`Σ ln p`, no lapse): for a leader, whose model draws nothing else, the mean-field
/// likelihood of the record with no lapse.
pub fn simulated_mean_field_session(exp: &Experiment, run: u32, seat: Seat) -> Result<(SeatRecord, f64), SimError> {
    if exp.seats().len() != 2 {
        return Err(SimError::Unsupported {
            field: "agents",
            value: exp.seats().len().to_string(),
            why: "the mean-field agent plays two-seat experiments only",
        });
    }
    let (mut world, mut state) = WorldMachine::new(exp, (run, run), SeededDraws::new(exp.seed, Stream::World))?;
    let other = seat.other();
    let mut partner = AgentSeat::new(exp, other, (run, run), SeededDraws::new(exp.seed, Stream::Seat(other)));
    let mut me = MeanFieldSeat::new(exp, seat, run)?;
    let (mut trials, mut states, mut moves) = (Vec::new(), Vec::new(), BTreeMap::new());
    let reject = |a: &SeatAction, w: &WorldMachine<'_, SeededDraws>, r: crate::protocol::Rejection| {
        SimError::Draw(r.describe(a, w.playing()))
    };
    loop {
        states.push(state.clone());
        for &s in exp.seats() {
            if s == seat {
                let action = me.answer(&state)?;
                moves.insert(action.key.step, action.r#move);
                world.on_action(&action, Origin::LOCAL).map_err(|r| reject(&action, &world, r))?;
                continue;
            }
            for reply in partner.on_input(SeatInput::State(state.clone()))? {
                if let AgentReply::Act { action, .. } = reply {
                    world.on_action(&action, Origin::LOCAL).map_err(|r| reject(&action, &world, r))?;
                }
            }
        }
        match world.advance()? {
            WorldOutput::Step(next) => state = next,
            WorldOutput::TrialOver { end, next, .. } => {
                partner.on_input(SeatInput::End(end.clone()))?;
                me.end(&end)?;
                let (states, moves) = (std::mem::take(&mut states), std::mem::take(&mut moves));
                trials.push(RecordedTrial { key: end.key, states, end, moves });
                match next {
                    Some(next) => state = next,
                    None => return Ok((SeatRecord::new(seat, trials), me.log_probability)),
                }
            }
        }
    }
}
