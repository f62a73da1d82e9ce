//! The wire boundary: the only place where messages from peers (or from a bag) become the
//! protocol's checked values, and where those become messages again. Anything a peer can send
//! is checked here against the session ([`Session`]: its seats, maze and schedule); what passes
//! cannot hold a cell outside the maze, a move that is not a move, a list of the wrong length or
//! a run, trial or step outside the schedule. Rejections name the field and the value.

use super::{AgentAction, AgentDiagnostics, Time, TrialOutcome, WorldState};
use crate::dyad::{Experiment, TrialResult};
use crate::error::InterfaceError;
use crate::maze::{Cell, Goal, Maze, Move, Seat};
use crate::protocol::{FailReason, SeatAction, StepKey, StepState, TrialEnd, TrialKey};

/// What incoming messages are checked against.
#[derive(Debug, Clone, Copy)]
pub struct Session<'e> {
    seats: &'e [Seat],
    maze: &'e Maze,
    horizon: usize,
    runs: usize,
    trials: usize,
}

impl<'e> Session<'e> {
    /// The session of `exp`: its seats, maze, horizon, runs and trials.
    pub fn of(exp: &'e Experiment) -> Self {
        Self { seats: exp.seats(), maze: &exp.maze, horizon: exp.horizon(), runs: exp.runs, trials: exp.trials }
    }

    /// The seats, in order.
    pub fn seats(&self) -> &'e [Seat] {
        self.seats
    }

    /// The seat named `name`.
    pub fn seat(&self, name: &str) -> Result<Seat, InterfaceError> {
        Seat::from_name(name)
            .filter(|s| self.seats.contains(s))
            .ok_or_else(|| reject(format!("agent {name:?} is not a seat ({})", self.seat_names())))
    }

    fn seat_names(&self) -> String {
        self.seats.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ")
    }

    fn trial_key(&self, run: u32, trial: u32) -> Result<TrialKey, InterfaceError> {
        if run == 0 || run as usize > self.runs {
            return Err(reject(format!("run {run} is not 1..{}", self.runs)));
        }
        if trial == 0 || trial as usize > self.trials {
            return Err(reject(format!("trial {trial} is not 1..{}", self.trials)));
        }
        Ok(TrialKey::new(run, trial))
    }

    fn step_key(&self, run: u32, trial: u32, step: u32) -> Result<StepKey, InterfaceError> {
        let trial = self.trial_key(run, trial)?;
        if step == 0 || step as usize > self.horizon {
            return Err(reject(format!("step {step} is not 1..{}", self.horizon)));
        }
        Ok(StepKey { trial, step })
    }

    /// One entry per seat of `field`, each turned into a cell.
    fn cells(&self, field: &str, numbers: &[u16]) -> Result<Vec<Cell>, InterfaceError> {
        self.per_seat(field, numbers)?;
        let n = self.maze.grid.n_cells();
        let cell = |(i, &c): (usize, &u16)| {
            self.maze
                .grid
                .cell(usize::from(c))
                .ok_or_else(|| reject(format!("{field}[{i}] = {c} is not a cell (1..{n})")))
        };
        numbers.iter().enumerate().map(cell).collect()
    }

    fn per_seat<T>(&self, field: &str, values: &[T]) -> Result<(), InterfaceError> {
        if values.len() == self.seats.len() {
            return Ok(());
        }
        Err(reject(format!("{field} has {} entries for {} seats", values.len(), self.seats.len())))
    }
}

fn reject(what: String) -> InterfaceError {
    InterfaceError::Rejected(what)
}

/// A move on the wire: 1..5 (up, down, left, right, wait).
fn wire_move(field: &str, m: u8) -> Result<Move, InterfaceError> {
    usize::from(m).checked_sub(1).and_then(Move::from_index).ok_or_else(|| reject(format!("{field} = {m} is not 1..5")))
}

/// A move or none on the wire: 0 (none) or 1..5.
fn wire_optional_move(field: &str, m: u8) -> Result<Option<Move>, InterfaceError> {
    if m == 0 {
        Ok(None)
    } else {
        wire_move(field, m).map(Some).map_err(|_| reject(format!("{field} = {m} is not 0..5")))
    }
}

fn move_number(m: Option<Move>) -> u8 {
    m.map_or(0, |m| m.index() as u8 + 1)
}

impl TryFrom<(&WorldState, &Session<'_>)> for StepState {
    type Error = InterfaceError;
    fn try_from((m, session): (&WorldState, &Session<'_>)) -> Result<Self, InterfaceError> {
        let key = session.step_key(m.run, m.trial, m.step)?;
        let cells = session.cells("cells", &m.cells)?;
        let observed = session.cells("observed_cells", &m.observed_cells)?;
        session.per_seat("last_moves", &m.last_moves)?;
        let last_moves = m
            .last_moves
            .iter()
            .enumerate()
            .map(|(i, &mv)| wire_optional_move(&format!("last_moves[{i}]"), mv))
            .collect::<Result<Vec<_>, _>>()?;
        // The world tells every seat's move after the first step, and none before.
        let expected_some = key.step > 1;
        if let Some(i) = last_moves.iter().position(|mv| mv.is_some() != expected_some) {
            return Err(reject(format!("last_moves[{i}] = {} at step {}", m.last_moves[i], key.step)));
        }
        Ok(StepState { key, cells, observed, last_moves })
    }
}

impl TryFrom<(&AgentAction, &Session<'_>)> for SeatAction {
    type Error = InterfaceError;
    fn try_from((m, session): (&AgentAction, &Session<'_>)) -> Result<Self, InterfaceError> {
        let seat = session.seat(&m.agent)?;
        let key = session.step_key(m.run, m.trial, m.step)?;
        let r#move = wire_move("move", m.r#move)?;
        let predicted_other = wire_optional_move("predicted_other_move", m.predicted_other_move)?;
        Ok(SeatAction { seat, key, r#move, predicted_other })
    }
}

impl TryFrom<(&TrialOutcome, &Session<'_>)> for TrialEnd {
    type Error = InterfaceError;
    fn try_from((m, session): (&TrialOutcome, &Session<'_>)) -> Result<Self, InterfaceError> {
        let key = session.trial_key(m.run, m.trial)?;
        let result = TrialResult::from_name(&m.outcome)
            .ok_or_else(|| reject(format!("outcome {:?} is not red, blue or fail", m.outcome)))?;
        if m.steps as usize > session.horizon {
            return Err(reject(format!("steps {} is more than the horizon {}", m.steps, session.horizon)));
        }
        let final_cells = session.cells("final_cells", &m.final_cells)?;
        if let Some(goal) = result.goal() {
            let at = session.maze.goal_cell(goal);
            if let Some(i) = final_cells.iter().position(|&c| c != at) {
                return Err(reject(format!("outcome {goal} but final_cells[{i}] = {}", m.final_cells[i])));
            }
        }
        let reason = parse_reason(&m.reason, session);
        if reason.is_some() && result != TrialResult::Fail {
            return Err(reject(format!("reason {:?} on a success", m.reason)));
        }
        Ok(TrialEnd { key, result, steps: m.steps as usize, final_cells, reason })
    }
}

/// Our world writes `timeout: SEAT, …`; a reason of another kind is kept as written.
fn parse_reason(text: &str, session: &Session<'_>) -> Option<FailReason> {
    if text.is_empty() {
        return None;
    }
    let seats = text.strip_prefix("timeout: ").map(|names| names.split(", ").map(|n| session.seat(n).ok()).collect());
    Some(match seats {
        Some(Some(seats)) => FailReason::Timeout(seats),
        _ => FailReason::Other(text.to_string()),
    })
}

/// What the analyses use of one agent's diagnostics, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatDiagnostics {
    /// Whose.
    pub seat: Seat,
    /// Which step.
    pub key: StepKey,
    /// The goal of the agent's model this trial.
    pub goal: Goal,
    /// The trial's prior context belief `d2`.
    pub trial_prior: [f64; 4],
    /// The context posterior at this step.
    pub context_belief: [f64; 4],
    /// Allowed plans (original numbers), aligned with the next two.
    pub allowed_policies: Vec<u16>,
    /// G of every allowed plan.
    pub policy_values: Vec<f64>,
    /// π of every allowed plan.
    pub policy_posterior: Vec<f64>,
}

impl TryFrom<(&AgentDiagnostics, &Session<'_>)> for SeatDiagnostics {
    type Error = InterfaceError;
    fn try_from((d, session): (&AgentDiagnostics, &Session<'_>)) -> Result<Self, InterfaceError> {
        let seat = session.seat(&d.agent)?;
        let key = session.step_key(d.run, d.trial, d.step)?;
        let goal = match d.goal.as_str() {
            "red" => Goal::Red,
            "blue" => Goal::Blue,
            other => return Err(reject(format!("{}: goal {other:?} is not red or blue", d.agent))),
        };
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&d.trial_prior)
            || !finite(&d.context_belief)
            || !d.precision.is_finite()
            || !finite(&d.action_marginal)
        {
            return Err(reject(format!("{}: non-finite prior, belief, precision or action marginal", d.agent)));
        }
        if (d.context_belief.iter().sum::<f64>() - 1.0).abs() > 1e-6 {
            return Err(reject(format!("{}: context belief {:?} does not sum to 1", d.agent, d.context_belief)));
        }
        let k = d.allowed_policies.len();
        let lists = [&d.policy_values, &d.policy_risk, &d.policy_ambiguity, &d.policy_posterior];
        if lists.iter().any(|l| l.len() != k || !finite(l)) {
            return Err(reject(format!("{}: per-policy lists are not {k} finite values", d.agent)));
        }
        Ok(SeatDiagnostics {
            seat,
            key,
            goal,
            trial_prior: d.trial_prior,
            context_belief: d.context_belief,
            allowed_policies: d.allowed_policies.clone(),
            policy_values: d.policy_values.clone(),
            policy_posterior: d.policy_posterior.clone(),
        })
    }
}

/// The message of a state.
pub fn world_state(s: &StepState, stamp: Time) -> WorldState {
    WorldState {
        stamp,
        run: s.key.trial.run,
        trial: s.key.trial.trial,
        step: s.key.step,
        cells: s.cells.iter().map(|c| c.number() as u16).collect(),
        observed_cells: s.observed.iter().map(|c| c.number() as u16).collect(),
        last_moves: s.last_moves.iter().map(|&m| move_number(m)).collect(),
    }
}

/// The message of an action.
pub fn action(a: &SeatAction, stamp: Time) -> AgentAction {
    AgentAction {
        stamp,
        agent: a.seat.name().to_string(),
        run: a.key.trial.run,
        trial: a.key.trial.trial,
        step: a.key.step,
        r#move: move_number(Some(a.r#move)),
        predicted_other_move: move_number(a.predicted_other),
    }
}

/// The message of a trial's end.
pub fn outcome(e: &TrialEnd, stamp: Time) -> TrialOutcome {
    TrialOutcome {
        stamp,
        run: e.key.run,
        trial: e.key.trial,
        outcome: e.result.name().to_string(),
        steps: e.steps as u32,
        final_cells: e.final_cells.iter().map(|c| c.number() as u16).collect(),
        reason: e.reason.as_ref().map(ToString::to_string).unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exp() -> Experiment {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
        crate::config::load(&path).unwrap().experiment
    }

    fn good_state() -> WorldState {
        WorldState {
            run: 1,
            trial: 2,
            step: 2,
            cells: vec![14, 8],
            observed_cells: vec![14, 8],
            last_moves: vec![1, 5],
            ..Default::default()
        }
    }

    #[test]
    fn a_valid_state_round_trips_and_each_bad_field_is_named() {
        let exp = exp();
        let session = Session::of(&exp);
        let s = StepState::try_from((&good_state(), &session)).unwrap();
        assert_eq!(world_state(&s, Time::default()), good_state());
        for (bad, field) in [
            (WorldState { cells: vec![14, 22], ..good_state() }, "cells[1] = 22"),
            (WorldState { observed_cells: vec![0, 8], ..good_state() }, "observed_cells[0] = 0"),
            (WorldState { cells: vec![14], ..good_state() }, "cells has 1 entries for 2 seats"),
            (WorldState { last_moves: vec![1, 6], ..good_state() }, "last_moves[1] = 6"),
            (WorldState { last_moves: vec![1, 0], ..good_state() }, "last_moves[1] = 0 at step 2"),
            (WorldState { step: 10, ..good_state() }, "step 10 is not 1..9"),
            (WorldState { trial: 31, ..good_state() }, "trial 31"),
            (WorldState { run: 0, ..good_state() }, "run 0"),
        ] {
            let e = StepState::try_from((&bad, &session)).unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
    }

    #[test]
    fn actions_and_outcomes_are_checked_and_round_trip() {
        let exp = exp();
        let session = Session::of(&exp);
        let good = AgentAction {
            agent: "grey".into(),
            run: 1,
            trial: 1,
            step: 3,
            r#move: 2,
            predicted_other_move: 0,
            ..Default::default()
        };
        let a = SeatAction::try_from((&good, &session)).unwrap();
        assert_eq!((a.seat, a.r#move, a.predicted_other), (Seat::Grey, Move::Down, None));
        assert_eq!(action(&a, Time::default()), good);
        for (bad, field) in [
            (AgentAction { agent: "blue".into(), ..good.clone() }, "\"blue\" is not a seat"),
            (AgentAction { r#move: 0, ..good.clone() }, "move = 0"),
            (AgentAction { predicted_other_move: 7, ..good.clone() }, "predicted_other_move = 7"),
        ] {
            let e = SeatAction::try_from((&bad, &session)).unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
        let red = TrialOutcome {
            run: 1,
            trial: 1,
            outcome: "red".into(),
            steps: 5,
            final_cells: vec![10, 10],
            ..Default::default()
        };
        let end = TrialEnd::try_from((&red, &session)).unwrap();
        assert_eq!(outcome(&end, Time::default()), red);
        let timeout = TrialOutcome {
            outcome: "fail".into(),
            final_cells: vec![19, 3],
            reason: "timeout: grey".into(),
            ..red.clone()
        };
        let end = TrialEnd::try_from((&timeout, &session)).unwrap();
        assert_eq!(end.reason, Some(FailReason::Timeout(vec![Seat::Grey])));
        assert_eq!(outcome(&end, Time::default()), timeout);
        for (bad, field) in [
            (TrialOutcome { final_cells: vec![10, 12], ..red.clone() }, "outcome red but final_cells[1] = 12"),
            (TrialOutcome { outcome: "green".into(), ..red.clone() }, "\"green\""),
            (TrialOutcome { steps: 12, ..red.clone() }, "steps 12"),
            (TrialOutcome { reason: "late".into(), ..red.clone() }, "on a success"),
        ] {
            let e = TrialEnd::try_from((&bad, &session)).unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
    }
}
