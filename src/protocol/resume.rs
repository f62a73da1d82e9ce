//! Resuming a session after a crash (issue 10, decision 0020): every machine is deterministic
//! given the seed and the person's moves, so each node that comes back replays the trials that
//! ended before the crash, offline and at once, and is where it was: the world machine at the
//! next trial's first state, every agent with its beliefs carried over (MODEL.md §10), the
//! person's seat after the last trial that ended. The trial in progress at the crash is played
//! again from its first step. Each replayed trial must end as it was recorded, or nothing
//! resumes.

use super::agent_seat::{AgentReply, AgentSeat};
use super::messages::{FailReason, Origin, SeatAction, StepState, TrialEnd, TrialKey};
use super::seat_protocol::SeatInput;
use super::world_machine::{WorldMachine, WorldOutput};
use crate::dyad::{DrawSource, Experiment, Stream};
use crate::error::SimError;
use crate::maze::{Move, Seat};

/// A trial that ended before the session stopped, as recorded: the person's moves, one per
/// step in order, and the world's outcome.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EndedTrial {
    /// The trial.
    pub key: TrialKey,
    /// The person's move at steps 1, 2, … (a move the world did not take may follow the last).
    pub moves: Vec<Move>,
    /// `red`, `blue` or `fail`, as in `outcomes.csv`.
    pub result: String,
    /// Steps executed.
    pub steps: usize,
    /// The seats that timed out, if the trial ended so.
    pub timed_out: Vec<Seat>,
}

/// What a session played before it stopped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Prelude {
    /// The person's seat; every other seat is a model agent.
    pub person: Seat,
    /// The trials that ended, in the world's order from the session's first.
    pub trials: Vec<EndedTrial>,
}

/// The machines where the session stopped.
pub struct Resumed<'e, D> {
    /// The world, showing `state`.
    pub world: WorldMachine<'e, D>,
    /// The first state of the trial to play next.
    pub state: StepState,
    /// One agent per seat other than the person's, in seat order.
    pub agents: Vec<AgentSeat<'e, D>>,
    /// The last trial that ended.
    pub last_ended: TrialKey,
}

impl<'e, D: DrawSource> Resumed<'e, D> {
    /// The agent in `seat`.
    pub fn take_agent(self, seat: Seat) -> Option<AgentSeat<'e, D>> {
        self.agents.into_iter().find(|a| a.seat() == seat)
    }
}

fn mismatch(key: TrialKey, what: String) -> SimError {
    SimError::Draw(format!("cannot resume: {key} {what}"))
}

/// Replays `prelude` through the world machine and one agent per model seat of `exp` (the
/// agents' experiment: with the policy filter they play with), drawing from `draws(stream)`.
pub fn fast_forward<'e, D: DrawSource>(
    exp: &'e Experiment,
    prelude: &Prelude,
    mut draws: impl FnMut(Stream) -> D,
) -> Result<Resumed<'e, D>, SimError> {
    if !exp.seats().contains(&prelude.person) {
        return Err(SimError::Draw(format!("cannot resume: {} is not a seat of the experiment", prelude.person)));
    }
    let runs = (1, exp.runs as u32);
    let (mut world, mut state) = WorldMachine::new(exp, runs, draws(Stream::World))?;
    let mut agents: Vec<AgentSeat<'e, D>> = exp
        .seats()
        .iter()
        .filter(|&&s| s != prelude.person)
        .map(|&s| AgentSeat::new(exp, s, runs, draws(Stream::Seat(s))))
        .collect();
    let mut last_ended = None;
    for recorded in &prelude.trials {
        if state.key.trial != recorded.key {
            return Err(mismatch(recorded.key, format!("was recorded where {} comes next", state.key.trial)));
        }
        let (end, next) = replay_trial(&mut world, &mut agents, state, recorded, prelude.person)?;
        check_end(&end, recorded)?;
        for agent in agents.iter_mut() {
            agent.on_input(SeatInput::End(end.clone()))?;
        }
        last_ended = Some(end.key);
        state = next.ok_or_else(|| mismatch(end.key, "was the session's last: nothing is left to play".into()))?;
    }
    let last_ended = last_ended.ok_or_else(|| SimError::Draw("cannot resume: no trial ended yet".into()))?;
    // The replay answered as LOCAL; the seats belong to whichever nodes answer next.
    world.free_seats();
    Ok(Resumed { world, state, agents, last_ended })
}

/// Plays one recorded trial from `state`, its first step; returns its end and the next trial's
/// first state.
fn replay_trial<D: DrawSource>(
    world: &mut WorldMachine<'_, D>,
    agents: &mut [AgentSeat<'_, D>],
    mut state: StepState,
    recorded: &EndedTrial,
    person: Seat,
) -> Result<(TrialEnd, Option<StepState>), SimError> {
    loop {
        let step = state.key.step as usize;
        // At the step where the trial timed out, the seats it names did not answer in time.
        let ends_here = !recorded.timed_out.is_empty() && step == recorded.steps + 1;
        let answers = |seat: Seat| !(ends_here && recorded.timed_out.contains(&seat));
        for agent in agents.iter_mut() {
            for reply in agent.on_input(SeatInput::State(state.clone()))? {
                if let AgentReply::Act { action, .. } = reply {
                    if answers(action.seat) {
                        take(world, &action)?;
                    }
                }
            }
        }
        if answers(person) {
            let r#move = *recorded
                .moves
                .get(step - 1)
                .ok_or_else(|| mismatch(recorded.key, format!("has no recorded move for step {step}")))?;
            take(world, &SeatAction { seat: person, key: state.key, r#move, predicted_other: None })?;
        }
        let output = if ends_here { world.time_out()? } else { world.advance()? };
        match output {
            WorldOutput::Step(next) => state = next,
            WorldOutput::TrialOver { end, next, .. } => return Ok((end, next)),
        }
        if step > recorded.steps + 1 {
            return Err(mismatch(recorded.key, format!("goes on past its recorded {} steps", recorded.steps)));
        }
    }
}

fn take<D: DrawSource>(world: &mut WorldMachine<'_, D>, action: &SeatAction) -> Result<(), SimError> {
    world.on_action(action, Origin::LOCAL).map_err(|r| SimError::Draw(r.describe(action, world.playing())))
}

fn check_end(end: &TrialEnd, recorded: &EndedTrial) -> Result<(), SimError> {
    let timed_out = match &end.reason {
        Some(FailReason::Timeout(seats)) => seats.clone(),
        _ => Vec::new(),
    };
    let replayed = (end.result.name(), end.steps, &timed_out);
    if replayed != (recorded.result.as_str(), recorded.steps, &recorded.timed_out) {
        return Err(mismatch(
            end.key,
            format!(
                "ends {} after {} steps (timed out: {timed_out:?}) when replayed, but was recorded as {} after {} steps (timed out: {:?})",
                replayed.0, replayed.1, recorded.result, recorded.steps, recorded.timed_out
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dyad::SeededDraws;

    fn experiment() -> Experiment {
        let mut cfg = crate::config::load(std::path::Path::new("config/sim2_leader_red.yaml")).unwrap();
        cfg.experiment.runs = 1;
        cfg.experiment.trials = 4;
        cfg.experiment
    }

    /// Plays the whole run offline; per trial: its end and each seat's moves.
    fn play_offline(exp: &Experiment) -> Vec<(TrialEnd, Vec<Vec<Move>>)> {
        let (mut world, mut state) = WorldMachine::new(exp, (1, 1), SeededDraws::new(exp.seed, Stream::World)).unwrap();
        let mut seats: Vec<_> = exp
            .seats()
            .iter()
            .map(|&s| AgentSeat::new(exp, s, (1, 1), SeededDraws::new(exp.seed, Stream::Seat(s))))
            .collect();
        let (mut trials, mut moves) = (Vec::new(), vec![Vec::new(); 2]);
        loop {
            for (i, seat) in seats.iter_mut().enumerate() {
                for reply in seat.on_input(SeatInput::State(state.clone())).unwrap() {
                    if let AgentReply::Act { action, .. } = reply {
                        moves[i].push(action.r#move);
                        take(&mut world, &action).unwrap();
                    }
                }
            }
            match world.advance().unwrap() {
                WorldOutput::Step(next) => state = next,
                WorldOutput::TrialOver { end, next, .. } => {
                    for seat in seats.iter_mut() {
                        seat.on_input(SeatInput::End(end.clone())).unwrap();
                    }
                    trials.push((end, std::mem::replace(&mut moves, vec![Vec::new(); 2])));
                    match next {
                        Some(next) => state = next,
                        None => return trials,
                    }
                }
            }
        }
    }

    /// The offline run's first trials as a prelude where white is "the person".
    fn prelude(exp: &Experiment, trials: usize) -> Prelude {
        let trials = play_offline(exp)[..trials]
            .iter()
            .map(|(end, moves)| EndedTrial {
                key: end.key,
                moves: moves[0].clone(),
                result: end.result.name().to_string(),
                steps: end.steps,
                timed_out: Vec::new(),
            })
            .collect();
        Prelude { person: Seat::White, trials }
    }

    #[test]
    fn resumed_machines_continue_as_the_uninterrupted_run() {
        let exp = experiment();
        let whole = play_offline(&exp);
        let resumed = fast_forward(&exp, &prelude(&exp, 2), |s| SeededDraws::new(exp.seed, s)).unwrap();
        assert_eq!(resumed.last_ended, TrialKey::new(1, 2));
        assert_eq!(resumed.state.key.trial, TrialKey::new(1, 3));
        // Play trial 3 on with the recorded white moves: grey acts as in the whole run.
        let mut world = resumed.world;
        let mut grey = resumed.agents.into_iter().next().unwrap();
        let mut state = resumed.state;
        let (whole_end, whole_moves) = &whole[2];
        let (white, grey_moves) = (&whole_moves[0], &whole_moves[1]);
        for (step, &m) in white.iter().enumerate() {
            for reply in grey.on_input(SeatInput::State(state.clone())).unwrap() {
                if let AgentReply::Act { action, .. } = reply {
                    assert_eq!(action.r#move, grey_moves[step], "grey's move at step {}", step + 1);
                    take(&mut world, &action).unwrap();
                }
            }
            take(&mut world, &SeatAction { seat: Seat::White, key: state.key, r#move: m, predicted_other: None })
                .unwrap();
            match world.advance().unwrap() {
                WorldOutput::Step(next) => state = next,
                WorldOutput::TrialOver { end, .. } => {
                    assert_eq!(&end, whole_end);
                    return;
                }
            }
        }
        panic!("trial 3 did not end");
    }

    #[test]
    fn a_prelude_that_does_not_replay_is_refused() {
        let exp = experiment();
        let mut p = prelude(&exp, 1);
        p.trials[0].steps += 1;
        let err = fast_forward(&exp, &p, |s| SeededDraws::new(exp.seed, s)).err().unwrap().to_string();
        assert!(err.contains("cannot resume: run 1 trial 1"), "{err}");
        let mut p = prelude(&exp, 2);
        p.trials.swap(0, 1);
        assert!(fast_forward(&exp, &p, |s| SeededDraws::new(exp.seed, s)).is_err());
    }

    #[test]
    fn a_timed_out_step_replays_as_a_timeout() {
        let exp = experiment();
        let mut p = prelude(&exp, 1);
        p.trials[0] = EndedTrial {
            key: TrialKey::new(1, 1),
            moves: p.trials[0].moves[..1].to_vec(),
            result: "fail".into(),
            steps: 1,
            timed_out: vec![Seat::White],
        };
        let resumed = fast_forward(&exp, &p, |s| SeededDraws::new(exp.seed, s)).unwrap();
        assert_eq!(resumed.state.key.trial, TrialKey::new(1, 2));
    }
}
