//! One trial of the dyad in lock-step (MODEL.md §7.2 (e) and §8): exchange, both agents' steps,
//! their private generative processes, trial end and outcome.

use super::draws::DrawSource;
use crate::engine::{decide, Beliefs, Decision, Workspace};
use crate::error::SimError;
use crate::maze::model::{factor, modality};
use crate::maze::{AgentModel, Cell, Goal, JointAction, Maze, Seat};
use crate::numeric::softmax;

/// Everything recorded about one agent's step (the fixture's step object).
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Step, 0-based.
    pub t: usize,
    /// Process states used at this step, after the exchange (own, context, other).
    pub state: [usize; 3],
    /// Observations used at this step, after the exchange.
    pub observations: [usize; 4],
    /// Own sampled joint action of the previous step, before correction.
    pub prev_sampled: Option<usize>,
    /// Previous joint action after the exchange put in the other's actual move.
    pub prev_corrected: Option<usize>,
    /// Private other position before the exchange resampled it.
    pub other_before_exchange: Option<usize>,
    /// Own observation of the other before the exchange overwrote it.
    pub other_obs_before_exchange: Option<usize>,
    /// Distribution the exchange resampled the private other position from.
    pub exchange_distribution: Option<Vec<f64>>,
    /// The engine's output.
    pub decision: Decision,
    /// Sampled joint action (0-based).
    pub action: usize,
    /// Process states for the next step (before the next exchange); `None` at the horizon.
    pub next_state: Option<[usize; 3]>,
    /// Observations for the next step; `None` at the horizon.
    pub next_observations: Option<[usize; 4]>,
}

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

struct Participant<'m> {
    seat: Seat,
    model: &'m AgentModel,
    state: [usize; 3],
    observations: [usize; 4],
    posterior: Option<Beliefs>,
    history: Vec<usize>,
}

impl Participant<'_> {
    fn new<'m>(seat: Seat, model: &'m AgentModel, own: Cell, other: Cell) -> Participant<'m> {
        let state = [own.index(), model.true_context.index(), other.index()];
        // The reference fills o(1) but never reads it; use the most likely outcomes.
        let mut observations = [0; 4];
        for (g, a) in model.model.likelihoods().iter().enumerate() {
            let mut col = vec![0.0; a.n_outcomes()];
            a.column(&state, &mut col);
            observations[g] = argmax(&col);
        }
        Participant { seat, model, state, observations, posterior: None, history: Vec::new() }
    }
}

fn argmax(v: &[f64]) -> usize {
    v.iter().enumerate().fold(0, |best, (i, &x)| if x > v[best] { i } else { best })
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
    let mut agents = [
        Participant::new(Seat::White, models[0], starts[0], starts[1]),
        Participant::new(Seat::Grey, models[1], starts[1], starts[0]),
    ];
    let mut steps: [Vec<StepRecord>; 2] = [Vec::new(), Vec::new()];
    let mut t_end = horizon;
    for t in 0..horizon {
        let exchanges = if t > 0 { exchange(&mut agents, t, draws)? } else { [None, None] };
        let mut ended = true;
        for (i, ex) in exchanges.into_iter().enumerate() {
            let record = agent_step(&mut agents[i], t, horizon, ex, draws, ws)?;
            ended &= maze.goal_at(Cell::from_index(agents[i].state[factor::OWN])).is_some();
            steps[i].push(record);
        }
        if t + 1 < horizon && ended {
            t_end = t + 1;
            break;
        }
    }
    let final_positions = [0, 1].map(|i| Cell::from_index(agents[i].state[factor::OWN]));
    let outcome = match (maze.goal_at(final_positions[0]), final_positions[0] == final_positions[1]) {
        (Some(g), true) => TrialOutcome::Success(g),
        _ => TrialOutcome::Fail,
    };
    Ok(TrialPlay { steps, t_end, final_positions, outcome })
}

struct Exchanged {
    prev_sampled: usize,
    prev_corrected: usize,
    other_before: usize,
    other_obs_before: usize,
    distribution: Vec<f64>,
}

/// MODEL.md §8 EXCHANGE for both receivers (agent 1 first).
fn exchange(
    agents: &mut [Participant<'_>; 2],
    t: usize,
    draws: &mut dyn DrawSource,
) -> Result<[Option<Exchanged>; 2], SimError> {
    let own_moves = [0, 1].map(|i| agents[i].history.last().and_then(|&u| JointAction::from_index(u)));
    let own_obs = [agents[0].observations[modality::OWN], agents[1].observations[modality::OWN]];
    let mut out = [None, None];
    for r in 0..2 {
        let s = 1 - r;
        let (Some(mine), Some(theirs)) = (own_moves[r], own_moves[s]) else {
            return Err(SimError::Draw(format!("step {t}: an agent has no previous action")));
        };
        let agent = &mut agents[r];
        let prev_sampled = mine.index();
        let prev_corrected = JointAction { own: mine.own, other: theirs.own }.index();
        if let Some(last) = agent.history.last_mut() {
            *last = prev_corrected;
        }
        let other_obs_before = agent.observations[modality::OTHER];
        agent.observations[modality::OTHER] = own_obs[s];
        let n = agent.model.model.factor_sizes()[factor::OTHER];
        let mut probe = agent.state;
        let v: Vec<f64> = (0..n)
            .map(|j| {
                probe[factor::OTHER] = j;
                crate::engine::decide::log_likelihood_at(&agent.model.model, &agent.observations, &probe)
            })
            .collect();
        let distribution = softmax(&v);
        let other_before = agent.state[factor::OTHER];
        agent.state[factor::OTHER] = draws.exchange(agent.seat, t, &distribution)?;
        out[r] = Some(Exchanged { prev_sampled, prev_corrected, other_before, other_obs_before, distribution });
    }
    Ok(out)
}

/// MODEL.md §7.2: decide, sample the joint action, advance the private process.
fn agent_step(
    agent: &mut Participant<'_>,
    t: usize,
    horizon: usize,
    exchanged: Option<Exchanged>,
    draws: &mut dyn DrawSource,
    ws: &mut Workspace,
) -> Result<StepRecord, SimError> {
    let model = &agent.model.model;
    let input = crate::engine::StepInput {
        t,
        observations: &agent.observations,
        process_state: &agent.state,
        previous: agent.posterior.as_ref(),
        history: &agent.history,
    };
    let decision = decide(model, &input, ws);
    let action = draws.action(agent.seat, t, &decision.action_marginal, model.default_action())?;
    let (state, observations) = (agent.state, agent.observations);
    let (mut next_state, mut next_observations) = (None, None);
    if t + 1 < horizon {
        let mut buf = vec![0.0; model.factor_sizes().iter().copied().max().unwrap_or(0)];
        for (f, b) in model.transitions().iter().enumerate() {
            let col = &mut buf[..b.size()];
            b.column(action, agent.state[f], col);
            agent.state[f] = draws.state(agent.seat, t, f, col)?;
        }
        for (g, a) in model.likelihoods().iter().enumerate() {
            let mut col = vec![0.0; a.n_outcomes()];
            a.column(&agent.state, &mut col);
            agent.observations[g] = draws.observation(agent.seat, t, g, &col)?;
        }
        next_state = Some(agent.state);
        next_observations = Some(agent.observations);
    }
    agent.history.push(action);
    agent.posterior = Some(decision.posterior.clone());
    Ok(StepRecord {
        t,
        state,
        observations,
        prev_sampled: exchanged.as_ref().map(|e| e.prev_sampled),
        prev_corrected: exchanged.as_ref().map(|e| e.prev_corrected),
        other_before_exchange: exchanged.as_ref().map(|e| e.other_before),
        other_obs_before_exchange: exchanged.as_ref().map(|e| e.other_obs_before),
        exchange_distribution: exchanged.map(|e| e.distribution),
        decision,
        action,
        next_state,
        next_observations,
    })
}

