//! An active-inference agent node for one seat: on each `WorldState` it observes, exchanges,
//! decides and publishes its `AgentAction` (and `AgentDiagnostics`); on each `TrialOutcome` it
//! applies the between-trial update. It draws only from its own stream (decision 0002).

use super::world::split_params;
use super::{make_node, now_stamp, publisher, subscription, topics, TopicQos};
use crate::dyad::agent_runtime::{AgentRuntime, PartnerView, StepRecord};
use crate::dyad::agent_session::{is_rebuild_trial, AgentSession};
use crate::dyad::draws::{categorical, stream};
use crate::dyad::DrawSource;
use crate::engine::Workspace;
use crate::error::{NodeError, SimError};
use crate::interface::{from_core, AgentAction, AgentDiagnostics, TrialOutcome, WorldState};
use crate::maze::model::factor;
use crate::maze::{Goal, Move, Seat};
use crate::numeric::first_index_below_cumsum;
use crate::ros_args::RosArgs;
use rand::Rng;
use rand_chacha::ChaCha20Rng;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Node parameters besides the experiment's.
pub const NODE_PARAMS: [&str; 4] = ["seat", "discovery_timeout", "observers", "partner"];

/// One agent's draws: everything but its own position and own-position observation.
struct AgentDraws(ChaCha20Rng);

impl DrawSource for AgentDraws {
    fn goal(&mut self, _: Seat, belief: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(&mut self.0, belief))
    }
    fn exchange(&mut self, _: Seat, _: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(&mut self.0, p))
    }
    fn action(&mut self, _: Seat, _: usize, p: &[f64], default: usize) -> Result<usize, SimError> {
        let r: f64 = self.0.random();
        Ok(first_index_below_cumsum(p, r).unwrap_or(default))
    }
    fn state(&mut self, _: Seat, _: usize, f: usize, p: &[f64]) -> Result<usize, SimError> {
        if f == factor::OWN {
            return Err(SimError::Draw("an agent does not draw its own position".into()));
        }
        Ok(categorical(&mut self.0, p))
    }
    fn observation(&mut self, _: Seat, _: usize, g: usize, p: &[f64]) -> Result<usize, SimError> {
        if g == 0 {
            return Err(SimError::Draw("an agent does not draw its own-position observation".into()));
        }
        Ok(categorical(&mut self.0, p))
    }
    fn reset_uniform(&mut self, _: Seat) -> Result<f64, SimError> {
        Ok(self.0.random())
    }
}

enum Event {
    State(WorldState),
    Outcome(TrialOutcome),
}

impl Event {
    fn key(&self) -> (u32, u32) {
        match self {
            Event::State(s) => (s.run, s.trial),
            Event::Outcome(o) => (o.run, o.trial),
        }
    }
}

/// Runs one seat for every run and trial of the experiment in `--params-file`.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let (params, exp_args) = split_params(args, &NODE_PARAMS);
    let mut cfg = exp_args.experiment()?;
    // A partner outside the model (a person, a replay) may match none of the agent's plans:
    // re-plan from the current belief at every step (decision 0012).
    match params.iter().rev().find(|(k, _)| k == "partner").map(|(_, v)| v.as_str()) {
        None | Some("model") => {}
        Some("external") => cfg.experiment.variant.policy_filter = crate::engine::PolicyFilter::RecedingHorizon,
        Some(other) => return Err(NodeError::Setup(format!("-p partner:={other}: expected model or external"))),
    }
    let exp = &cfg.experiment;
    let seat = match params.iter().rev().find(|(k, _)| k == "seat").map(|(_, v)| v.as_str()) {
        Some("white") => Seat::White,
        Some("grey") => Seat::Grey,
        other => {
            return Err(NodeError::Setup(format!("-p seat:={}: expected white or grey", other.unwrap_or("<missing>"))))
        }
    };
    let discovery_timeout = super::world::seconds(&params, "discovery_timeout", 30.0)?;
    let observers = super::world::count(&params, "observers")?;
    let (_context, mut node) = make_node(args, &format!("{}_agent", seat.name()))?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let state_sub = subscription::<WorldState>(&mut node, args, topics::STATE, TopicQos::Default)?;
    let outcome_sub = subscription::<TrialOutcome>(&mut node, args, topics::OUTCOME, TopicQos::Default)?;
    let action_pub = publisher::<AgentAction>(&mut node, args, topics::ACTION, TopicQos::Default)?;
    let diag_topic = topics::diagnostics(seat.name());
    let diag_pub = publisher::<AgentDiagnostics>(&mut node, args, &diag_topic, TopicQos::Default)?;
    let executor = smol::Executor::new();
    executor.spawn(node.spinner().map_err(|e| io(&e))?.spin()).detach();
    let receding = exp.variant.policy_filter == crate::engine::PolicyFilter::RecedingHorizon;
    let ids: Vec<u16> = crate::maze::policies::planning_library(&exp.plans, receding).iter().map(|p| p.id).collect();
    smol::block_on(executor.run(async {
        let deadline = Instant::now() + discovery_timeout;
        while action_pub.get_subscription_count(&node) < 1 + observers
            || diag_pub.get_subscription_count(&node) < 1 + observers
            || state_sub.get_publisher_count(&node) < 1
        {
            if Instant::now() > deadline {
                return Err(NodeError::Timeout(format!("no world node matched within {discovery_timeout:?}")));
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        }
        let mut pending: VecDeque<Event> = VecDeque::new();
        let (states, outcomes) = (&state_sub, &outcome_sub);
        let next_event = move |pending: &mut VecDeque<Event>, key: (u32, u32)| {
            let found = pending.iter().position(|e| e.key() == key).and_then(|i| pending.remove(i));
            async move {
                if let Some(e) = found {
                    return Ok(e);
                }
                loop {
                    let e =
                        smol::future::or(async { states.async_take().await.map(|(m, _)| Event::State(m)) }, async {
                            outcomes.async_take().await.map(|(m, _)| Event::Outcome(m))
                        })
                        .await;
                    match e {
                        Ok(ev) => return Ok::<Event, NodeError>(ev),
                        Err(err) => log::warn!("unreadable message: {err:?}"),
                    }
                }
            }
        };
        let horizon = exp.horizon();
        let mut ws = Workspace::default();
        let publish = |s: &StepRecord, run: usize, trial: usize, goal: Goal, prior: &[f64]| -> Result<(), NodeError> {
            action_pub
                .publish(from_core::action(seat, (run, trial), s, now_stamp()))
                .map_err(|e| io(&format!("{e:?}")))?;
            let diag = from_core::diagnostics(seat, (run, trial), (goal, prior), s, &ids, now_stamp());
            diag_pub.publish(diag).map_err(|e| io(&format!("{e:?}")))
        };
        // Trials are driven by the world's step-1 states. An agent that joins late, or comes
        // back after a crash, takes its seat at the next trial start it sees (fresh session if
        // the run changed); in an undisturbed run this visits every trial in order.
        let (runs, trials) = (cfg.raw.runs as u32, exp.trials as u32);
        let mut session_run = 0u32;
        let mut session = AgentSession::new(exp, seat);
        let mut draws = AgentDraws(stream(cfg.raw.seed, 1, 1 + seat.index() as u64));
        let mut next_trial = 1u32;
        let mut finished = (0u32, 0u32);
        while finished != (runs, trials) {
            // The next trial start: the first step-1 state of a trial not yet played.
            let start = loop {
                let any = (0u32, 0u32);
                let found = pending
                    .iter()
                    .position(|e| matches!(e, Event::State(s) if s.step == 1 && (s.run, s.trial) > finished));
                let ev = match found.and_then(|i| pending.remove(i)) {
                    Some(e) => e,
                    None => next_event(&mut pending, any).await?,
                };
                match ev {
                    Event::State(s)
                        if s.step == 1
                            && (s.run, s.trial) > finished
                            && s.run >= 1
                            && s.run <= runs
                            && s.trial >= 1
                            && s.trial <= trials =>
                    {
                        break s
                    }
                    Event::State(s) if (s.run, s.trial) > finished => pending.push_back(Event::State(s)),
                    Event::Outcome(o) if (o.run, o.trial) > finished => pending.push_back(Event::Outcome(o)),
                    _ => {} // stale: a trial already played, or not part of this experiment
                }
                if pending.len() > 1000 {
                    pending.drain(..500);
                }
            };
            let (run, trial) = (start.run as usize, start.trial as usize);
            if start.run != session_run {
                session_run = start.run;
                session = AgentSession::new(exp, seat);
                draws = AgentDraws(stream(cfg.raw.seed, run as u64, 1 + seat.index() as u64));
                next_trial = 1;
            }
            if trial as u32 != next_trial {
                log::warn!("{} joins at run {run} trial {trial} (expected trial {next_trial})", seat.name());
            }
            for skipped in next_trial as usize..trial {
                session.apply_changes_of_mind(exp, skipped);
            }
            let key = (start.run, start.trial);
            pending.push_front(Event::State(start));
            session.apply_changes_of_mind(exp, trial);
            session.begin_trial(exp, is_rebuild_trial(exp, trial), &mut draws)?;
            let model = session.model()?;
            let goal = session.goal().ok_or_else(|| NodeError::Sim(SimError::Draw("no goal".into())))?;
            let prior = session.belief().to_vec();
            let own_start = exp.agent(seat).start;
            let mut rt = AgentRuntime::new(seat, model, own_start, exp.agent(seat.other()).start);
            let (mut t, mut acted) = (0usize, false);
            let outcome = loop {
                let event = next_event(&mut pending, key).await?;
                if event.key() != key {
                    if event.key() > key {
                        pending.push_back(event);
                    }
                    continue;
                }
                match event {
                    Event::State(st) => {
                        let step = st.step as usize;
                        if st.cells.len() != 2 || st.observed_cells.len() != 2 || st.last_moves.len() != 2 || step == 0
                        {
                            log::warn!("rejected malformed world state of step {step}");
                            continue;
                        }
                        let (me, partner) = (seat.index(), seat.other().index());
                        let cell_ok = |c: u16| c >= 1 && usize::from(c) <= exp.maze.grid.n_cells();
                        if !st.cells.iter().chain(&st.observed_cells).all(|&c| cell_ok(c))
                            || st.last_moves.iter().any(|&m| m > 5)
                        {
                            log::warn!("rejected world state of step {step}: cell or move out of range");
                            continue;
                        }
                        if step == 1 && !acted {
                            rt.act(0, horizon, &mut draws, &mut ws)?;
                        } else if acted && step == t + 2 {
                            rt.observe(
                                t,
                                usize::from(st.cells[me]) - 1,
                                usize::from(st.observed_cells[me]) - 1,
                                &mut draws,
                            )?;
                            let Some(partner_move) =
                                Move::from_index(usize::from(st.last_moves[partner]).wrapping_sub(1))
                            else {
                                log::warn!("rejected world state of step {step} without the partner's move");
                                continue;
                            };
                            let view = PartnerView {
                                partner_move,
                                partner_observation: usize::from(st.observed_cells[partner]) - 1,
                            };
                            rt.exchange(t + 1, view, &mut draws)?;
                            rt.act(t + 1, horizon, &mut draws, &mut ws)?;
                            t += 1;
                        } else {
                            log::warn!("rejected stale or duplicate world state of step {step}");
                            continue;
                        }
                        acted = true;
                        if let Some(s) = rt.steps().last() {
                            publish(s, run, trial, goal, &prior)?;
                        }
                    }
                    Event::Outcome(o) => {
                        let n_cells = exp.maze.grid.n_cells();
                        let valid = o.final_cells.len() == 2
                            && o.final_cells.iter().all(|&c| c >= 1 && usize::from(c) <= n_cells)
                            && ["red", "blue", "fail"].contains(&o.outcome.as_str());
                        if !valid {
                            log::warn!("rejected malformed outcome of trial {}", o.trial);
                            continue;
                        }
                        if (o.steps as usize) < horizon && o.reason.is_empty() && acted {
                            let cell = usize::from(o.final_cells[seat.index()]) - 1;
                            rt.observe(t, cell, cell, &mut draws)?;
                        }
                        break o;
                    }
                }
            };
            let reached = match outcome.outcome.as_str() {
                "red" => Some(Goal::Red),
                "blue" => Some(Goal::Blue),
                _ => None,
            };
            let last = rt.steps().last().map(|s| s.decision.posterior[factor::CONTEXT].clone());
            session.end_trial(exp, reached, last.as_deref(), &mut draws)?;
            finished = key;
            next_trial = key.1 + 1;
        }
        // The last actions and diagnostics must reach the world and recorders (or be repaired).
        super::linger_for_delivery().await;
        Ok(())
    }))
}
