//! The maze-world node: authoritative positions and own-position observations, the trial and
//! step clock, outcomes. Lock-step (decision 0010): publish `WorldState`, wait for one valid
//! `AgentAction` per seat, apply the moves, repeat; publish `TrialOutcome` after each trial.
//! Writes the world's columns of `trials.csv` to `out` when given; on SIGINT or SIGTERM it
//! stops, writes the trials completed so far and exits 0.

use super::{make_node, now_stamp, publisher, subscription, topics, TopicQos};
use crate::dyad::draws::{categorical, stream};
use crate::dyad::world::World;
use crate::dyad::{DrawSource, Experiment};
use crate::error::{NodeError, SimError};
use crate::interface::msgs::Expectation;
use crate::interface::std_types::{agent_pose, maze_markers, MarkerArray, PoseStamped, StdString};
use crate::interface::to_rows::{Diagnostics, PlayedTrial};
use crate::interface::{AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::maze::{Cell, Move, Seat};
use crate::ros_args::RosArgs;
use async_signal::{Signal, Signals};
use futures::{FutureExt as _, StreamExt as _};
use rand_chacha::ChaCha20Rng;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Node parameters (`-p name:=value`) besides the experiment's.
pub const NODE_PARAMS: [&str; 5] = ["step_timeout", "discovery_timeout", "out", "observers", "step_period"];

/// The world's draws: each agent's next own position and own-position observation.
struct WorldDraws(ChaCha20Rng);

impl DrawSource for WorldDraws {
    fn goal(&mut self, _: Seat, _: &[f64]) -> Result<usize, SimError> {
        Err(SimError::Draw("the world draws no goals".into()))
    }
    fn exchange(&mut self, _: Seat, _: usize, _: &[f64]) -> Result<usize, SimError> {
        Err(SimError::Draw("the world draws no exchange".into()))
    }
    fn action(&mut self, _: Seat, _: usize, _: &[f64], _: usize) -> Result<usize, SimError> {
        Err(SimError::Draw("the world draws no actions".into()))
    }
    fn state(&mut self, _: Seat, _: usize, _: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(&mut self.0, p))
    }
    fn observation(&mut self, _: Seat, _: usize, _: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(&mut self.0, p))
    }
    fn reset_uniform(&mut self, _: Seat) -> Result<f64, SimError> {
        Err(SimError::Draw("the world draws no resets".into()))
    }
}

/// Splits `-p` into this node's parameters and experiment overrides.
pub fn split_params(args: &RosArgs, node_params: &[&str]) -> (Vec<(String, String)>, RosArgs) {
    let (mine, rest): (Vec<_>, Vec<_>) =
        args.params.iter().cloned().partition(|(k, _)| node_params.contains(&k.as_str()));
    (mine, RosArgs { params: rest, ..args.clone() })
}

/// A node parameter in seconds (> 0); a bad value is an error naming it.
pub(super) fn seconds(params: &[(String, String)], key: &str, default: f64) -> Result<Duration, NodeError> {
    match params.iter().rev().find(|(k, _)| k == key) {
        None => Ok(Duration::from_secs_f64(default)),
        Some((_, v)) => v
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s > 0.0)
            .map(Duration::from_secs_f64)
            .ok_or_else(|| NodeError::Setup(format!("-p {key}:={v}: expected a positive number of seconds"))),
    }
}

/// A node parameter that counts something (default 0); a bad value is an error naming it.
pub(super) fn count(params: &[(String, String)], key: &str) -> Result<usize, NodeError> {
    match params.iter().rev().find(|(k, _)| k == key) {
        None => Ok(0),
        Some((_, v)) => v.parse::<usize>().map_err(|_| NodeError::Setup(format!("-p {key}:={v}: expected a count"))),
    }
}

fn move_number(m: Option<Move>) -> u8 {
    m.map_or(0, |m| m.index() as u8 + 1)
}

/// Runs the world for every run and trial of the experiment in `--params-file`.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let (params, exp_args) = split_params(args, &NODE_PARAMS);
    let cfg = exp_args.experiment()?;
    let step_timeout = seconds(&params, "step_timeout", 10.0)?;
    let discovery_timeout = seconds(&params, "discovery_timeout", 30.0)?;
    // Minimum wall time per step, so that people can follow (and join) the interaction.
    let step_period = match params.iter().rev().find(|(k, _)| k == "step_period") {
        None => Duration::ZERO,
        Some((_, v)) => v
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s >= 0.0)
            .map(Duration::from_secs_f64)
            .ok_or_else(|| NodeError::Setup(format!("-p step_period:={v}: expected seconds >= 0")))?,
    };
    let out = params.iter().rev().find(|(k, _)| k == "out").map(|(_, v)| PathBuf::from(v));
    // Readers besides the two agents (observers, recorders) to wait for before starting.
    let observers = count(&params, "observers")?;
    let (_context, mut node) = make_node(args, "maze_world")?;
    let exp = &cfg.experiment;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let layout_pub = publisher::<MazeLayout>(&mut node, args, topics::LAYOUT, TopicQos::Latched)?;
    let state_pub = publisher::<WorldState>(&mut node, args, topics::STATE, TopicQos::Default)?;
    let outcome_pub = publisher::<TrialOutcome>(&mut node, args, topics::OUTCOME, TopicQos::Default)?;
    let markers_pub = publisher::<MarkerArray>(&mut node, args, topics::MARKERS, TopicQos::Latched)?;
    let params_pub = publisher::<StdString>(&mut node, args, topics::PARAMETERS, TopicQos::Latched)?;
    let pose_pubs = Seat::BOTH
        .iter()
        .map(|s| publisher::<PoseStamped>(&mut node, args, &topics::pose(s.name()), TopicQos::Default))
        .collect::<Result<Vec<_>, NodeError>>()?;
    let action_sub = subscription::<AgentAction>(&mut node, args, topics::ACTION, TopicQos::Default)?;
    let diag_subs = Seat::BOTH
        .iter()
        .map(|s| subscription::<AgentDiagnostics>(&mut node, args, &topics::diagnostics(s.name()), TopicQos::Default))
        .collect::<Result<Vec<_>, NodeError>>()?;
    // SIGINT (Ctrl-C) and SIGTERM stop the run after writing the complete trials.
    let mut signals = Signals::new([Signal::Int, Signal::Term]).map_err(|e| io(&e))?;
    let executor = smol::Executor::new();
    executor.spawn(node.spinner().map_err(|e| io(&e))?.spin()).detach();
    smol::block_on(executor.run(async {
        let mut diags = Diagnostics::new(exp);
        let layout = crate::interface::from_core::layout(exp, &cfg.raw.maze.rows, now_stamp());
        layout_pub.publish(layout).map_err(|e| io(&format!("{e:?}")))?;
        markers_pub.publish(maze_markers(&exp.maze, now_stamp())).map_err(|e| io(&format!("{e:?}")))?;
        params_pub.publish(crate::interface::from_core::parameters(&cfg)).map_err(|e| io(&format!("{e:?}")))?;
        // Wait on discovery, not on sleeps: both agents read state and outcome, and write actions.
        let deadline = Instant::now() + discovery_timeout;
        let readers = 2 + observers;
        while state_pub.get_subscription_count(&node) < readers
            || outcome_pub.get_subscription_count(&node) < readers
            || action_sub.get_publisher_count(&node) < 2
            || pose_pubs.iter().any(|p| p.get_subscription_count(&node) < observers)
        {
            if signals.next().now_or_never().is_some() {
                log::warn!("interrupted before the agents matched: no trials played");
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(NodeError::Timeout(format!(
                    "after {discovery_timeout:?}: {} state readers, {} outcome readers ({readers} expected), {} action writers (2 expected)",
                    state_pub.get_subscription_count(&node),
                    outcome_pub.get_subscription_count(&node),
                    action_sub.get_publisher_count(&node)
                )));
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        }
        log::info!("{}: both agents matched, starting {} runs x {} trials", exp.name, cfg.raw.runs, exp.trials);
        let mut played: Vec<PlayedTrial> = Vec::new();
        let mut rejected = 0usize;
        let mut round_trips: Vec<Duration> = Vec::new();
        let started = Instant::now();
        'runs: for run in 1..=cfg.raw.runs {
            let mut draws = WorldDraws(stream(cfg.raw.seed, run as u64, 0));
            for trial in 1..=exp.trials {
                let played_trial = play_trial(
                    exp,
                    run,
                    trial,
                    &state_pub,
                    (&outcome_pub, &pose_pubs),
                    &action_sub,
                    &mut draws,
                    (step_timeout, step_period),
                    &mut rejected,
                    &mut round_trips,
                    &mut signals,
                )
                .await?;
                let Some(trial_record) = played_trial else {
                    log::warn!("interrupted in run {run} trial {trial}: writing the {} complete trials", played.len());
                    break 'runs;
                };
                played.push(trial_record);
                drain(&mut diags, &diag_subs);
            }
        }
        let wall = started.elapsed();
        if rejected > 0 {
            log::warn!("rejected {rejected} invalid, stale or duplicate actions");
        }
        round_trips.sort();
        let pct = |p: f64| round_trips.get(((round_trips.len() as f64 * p) as usize).min(round_trips.len().saturating_sub(1))).copied().unwrap_or_default();
        let timing = format!(
            "steps {}\nstep_round_trip_median_us {:.1}\nstep_round_trip_p90_us {:.1}\nstep_round_trip_max_us {:.1}\nwall_after_discovery_s {:.3}\nrejected_actions {rejected}\n",
            round_trips.len(),
            pct(0.5).as_secs_f64() * 1e6,
            pct(0.9).as_secs_f64() * 1e6,
            round_trips.last().copied().unwrap_or_default().as_secs_f64() * 1e6,
            wall.as_secs_f64()
        );
        log::info!("{}", timing.replace('\n', "  "));
        // Diagnostics may trail the last actions (a repaired sample): the agents linger for
        // DELIVERY_GRACE, so wait at most twice that.
        let until = Instant::now() + 2 * super::DELIVERY_GRACE;
        while !diags.complete(&played) && Instant::now() < until {
            drain(&mut diags, &diag_subs);
            smol::Timer::after(Duration::from_millis(5)).await;
        }
        if let Some(dir) = &out {
            let (csv, outcomes) = diags.rows(exp, &played);
            std::fs::create_dir_all(dir).map_err(|e| io(&e))?;
            std::fs::write(dir.join("trials.csv"), &csv).map_err(|e| io(&e))?;
            std::fs::write(dir.join("outcomes.csv"), &outcomes).map_err(|e| io(&e))?;
            std::fs::write(dir.join("timing.txt"), &timing).map_err(|e| io(&e))?;
        }
        // Let the last outcome reach the agents before the participant goes away.
        super::linger_for_delivery().await;
        Ok(())
    }))
}

/// Takes every pending diagnostics message.
fn drain(diags: &mut Diagnostics, subs: &[ros2_client::Subscription<AgentDiagnostics>]) {
    for (seat, sub) in subs.iter().enumerate() {
        while let Ok(Some((d, _))) = sub.take() {
            diags.add(seat, &d);
        }
    }
}

/// Logs the first rejections, then every 1000th, so that a flood cannot flood the log.
fn log_rejection(count: usize, what: &dyn std::fmt::Display) {
    if count <= 10 || count.is_multiple_of(1000) {
        log::warn!("{what} ({count} rejected so far)");
    }
}

#[allow(clippy::too_many_arguments)]
async fn play_trial(
    exp: &Experiment,
    run: usize,
    trial: usize,
    state_pub: &ros2_client::Publisher<WorldState>,
    (outcome_pub, pose_pubs): (&ros2_client::Publisher<TrialOutcome>, &[ros2_client::Publisher<PoseStamped>]),
    action_sub: &ros2_client::Subscription<AgentAction>,
    draws: &mut WorldDraws,
    (step_timeout, step_period): (Duration, Duration),
    rejected: &mut usize,
    round_trips: &mut Vec<Duration>,
    signals: &mut Signals,
) -> Result<Option<PlayedTrial>, NodeError> {
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let horizon = exp.horizon();
    let starts = [exp.agents[0].start, exp.agents[1].start];
    let mut world = World::new(&exp.maze, starts);
    let mut paths: [Vec<Cell>; 2] = [vec![starts[0]], vec![starts[1]]];
    let names: Vec<String> = Seat::BOTH.iter().map(|s| s.name().to_string()).collect();
    let mut t_end = horizon;
    let mut reason = String::new();
    for t in 0..horizon {
        let state = WorldState {
            stamp: super::now_stamp(),
            run: run as u32,
            trial: trial as u32,
            step: t as u32 + 1,
            cells: Seat::BOTH.iter().map(|&s| world.cell(s) as u16 + 1).collect(),
            observed_cells: Seat::BOTH.iter().map(|&s| world.observed(s) as u16 + 1).collect(),
            last_moves: Seat::BOTH.iter().map(|&s| move_number(world.last_move(s))).collect(),
        };
        let sent = Instant::now();
        state_pub.publish(state).map_err(|e| io(&format!("{e:?}")))?;
        for (seat, pose_pub) in Seat::BOTH.iter().zip(pose_pubs) {
            let pose = agent_pose(&exp.maze.grid, Cell::from_index(world.cell(*seat)), super::now_stamp());
            pose_pub.publish(pose).map_err(|e| io(&format!("{e:?}")))?;
        }
        let expect = Expectation {
            agents: &names,
            n_cells: exp.maze.grid.n_cells(),
            run: run as u32,
            trial: trial as u32,
            step: t as u32 + 1,
        };
        let mut moves: [Option<Move>; 2] = [None, None];
        let deadline = Instant::now() + step_timeout;
        while moves.iter().any(Option::is_none) {
            enum Wake<T> {
                Received(T),
                Timeout,
                Signal,
            }
            let next = smol::future::or(
                smol::future::or(async { Wake::Received(action_sub.async_take().await) }, async {
                    smol::Timer::at(deadline).await;
                    Wake::Timeout
                }),
                async {
                    signals.next().await;
                    Wake::Signal
                },
            )
            .await;
            let received = match next {
                Wake::Received(r) => r,
                Wake::Signal => return Ok(None),
                Wake::Timeout => {
                    let missing: Vec<&str> =
                        Seat::BOTH.iter().filter(|s| moves[s.index()].is_none()).map(|s| s.name()).collect();
                    reason = format!("timeout: {}", missing.join(", "));
                    break;
                }
            };
            match received {
                Ok((action, _)) => match action.validate(&expect) {
                    Ok(seat) if moves[seat].is_none() => moves[seat] = Move::from_index(usize::from(action.r#move) - 1),
                    Ok(_) => *rejected += 1,
                    Err(e) => {
                        *rejected += 1;
                        log_rejection(*rejected, &e);
                    }
                },
                Err(e) => {
                    *rejected += 1;
                    log_rejection(*rejected, &format!("unreadable action: {e:?}"));
                }
            }
        }
        if !reason.is_empty() {
            t_end = t;
            break;
        }
        round_trips.push(sent.elapsed());
        if let Some(rest) = step_period.checked_sub(sent.elapsed()) {
            smol::Timer::after(rest).await;
        }
        if t + 1 < horizon {
            world.advance(t, [moves[0].unwrap_or(Move::Wait), moves[1].unwrap_or(Move::Wait)], draws)?;
            for s in Seat::BOTH {
                paths[s.index()].push(Cell::from_index(world.cell(s)));
            }
            if world.both_on_goals() {
                t_end = t + 1;
                break;
            }
        }
    }
    let finals = [Cell::from_index(world.cell(Seat::White)), Cell::from_index(world.cell(Seat::Grey))];
    let outcome = match (exp.maze.goal_at(finals[0]), finals[0] == finals[1], reason.is_empty()) {
        (Some(g), true, true) => g.name(),
        _ => "fail",
    };
    outcome_pub
        .publish(TrialOutcome {
            stamp: super::now_stamp(),
            run: run as u32,
            trial: trial as u32,
            outcome: outcome.to_string(),
            steps: t_end as u32,
            final_cells: finals.iter().map(|c| c.number() as u16).collect(),
            reason: reason.clone(),
        })
        .map_err(|e| io(&format!("{e:?}")))?;
    Ok(Some(PlayedTrial { run: run as u32, trial: trial as u32, outcome, t_end, paths, reason }))
}
