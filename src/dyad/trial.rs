//! One trial of the dyad in lock-step (MODEL.md §8): the world moves both agents, each agent
//! observes, exchanges, decides and acts; the trial ends when both stand on goals or at the
//! horizon.

pub use super::agent_runtime::StepRecord;
use super::agent_runtime::{AgentRuntime, PartnerView};
use super::draws::DrawSource;
use super::world::World;
use crate::engine::Workspace;
use crate::error::SimError;
use crate::maze::{AgentModel, Cell, Goal, Maze, Move, Seat};

/// How a trial ended (MODEL.md §8, M1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrialOutcome {
    /// Both on this goal.
    Success(Goal),
    /// Anything else.
    Fail,
}

impl TrialOutcome {
    /// `red`, `blue` or `fail`.
    pub fn name(self) -> &'static str {
        match self {
            TrialOutcome::Success(g) => g.name(),
            TrialOutcome::Fail => "fail",
        }
    }
    /// The reached goal on success.
    pub fn goal(self) -> Option<Goal> {
        match self {
            TrialOutcome::Success(g) => Some(g),
            TrialOutcome::Fail => None,
        }
    }
}

/// The dyad's play of one trial.
#[derive(Debug, Clone)]
pub struct TrialPlay {
    /// Steps of each agent, in seat order.
    pub steps: [Vec<StepRecord>; 2],
    /// Number of executed steps.
    pub t_end: usize,
    /// Final own positions.
    pub final_positions: [Cell; 2],
    /// Outcome.
    pub outcome: TrialOutcome,
}

/// Plays one trial from the starts.
pub fn play_trial(
    maze: &Maze,
    models: [&AgentModel; 2],
    starts: [Cell; 2],
    draws: &mut dyn DrawSource,
    ws: &mut Workspace,
) -> Result<TrialPlay, SimError> {
    let horizon = models[0].model.policies().horizon();
    let mut world = World::new(maze, starts);
    let mut agents = [
        AgentRuntime::new(Seat::White, models[0], starts[0], starts[1]),
        AgentRuntime::new(Seat::Grey, models[1], starts[1], starts[0]),
    ];
    let mut t_end = horizon;
    for t in 0..horizon {
        if t > 0 {
            for agent in agents.iter_mut() {
                let partner = agent.seat().other();
                let partner_move = world
                    .last_move(partner)
                    .ok_or_else(|| SimError::Draw(format!("step {t}: no previous move of {}", partner.name())))?;
                let view = PartnerView { partner_move, partner_observation: world.observed(partner) };
                agent.exchange(t, view, draws)?;
            }
        }
        let mut moves = [Move::Wait; 2];
        for (i, agent) in agents.iter_mut().enumerate() {
            moves[i] = agent.act(t, horizon, draws, ws)?;
        }
        if t + 1 < horizon {
            world.advance(t, moves, draws)?;
            for agent in agents.iter_mut() {
                let seat = agent.seat();
                agent.observe(t, world.cell(seat), world.observed(seat), draws)?;
            }
            if world.both_on_goals() {
                t_end = t + 1;
                break;
            }
        }
    }
    let final_positions = [Seat::White, Seat::Grey].map(|s| Cell::from_index(world.cell(s)));
    let outcome = match (maze.goal_at(final_positions[0]), final_positions[0] == final_positions[1]) {
        (Some(g), true) => TrialOutcome::Success(g),
        _ => TrialOutcome::Fail,
    };
    let [white, grey] = agents;
    Ok(TrialPlay { steps: [white.into_steps(), grey.into_steps()], t_end, final_positions, outcome })
}
