//! The maze-world node: drives the protocol's [`WorldMachine`] over DDS (decision 0010). It
//! publishes each `WorldState`, feeds the machine the actions it receives (checked at the wire
//! boundary; malformed, stale and duplicate ones are rejected and counted), tells it when a
//! step's time limit passes, and publishes each `TrialOutcome`. Writes `trials.csv` (the agent
//! columns from the agents' diagnostics), `outcomes.csv` and `timing.txt` to `out` when given;
//! on SIGINT or SIGTERM it stops, writes the trials completed so far and exits 0.

use super::{
    log_rejection, make_node, matched_both_ways, now_stamp, participant_of, publisher, subscription, wait_until,
};
use crate::analysis::{outcome_line, Diagnostics, PlayedTrial, OUTCOMES_HEADER};
use crate::config::{ExperimentConfig, NodeConfig, WorldParams};
use crate::dyad::{Experiment, SeededDraws, Stream};
use crate::error::NodeError;
use crate::interface::boundary::{self, Session};
use crate::interface::std_types::{agent_pose, maze_markers, MarkerArray, PoseStamped, StdString};
use crate::interface::topics;
use crate::interface::{from_core, AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::maze::Seat;
use crate::output::run_files::AppendFile;
use crate::output::trials_csv;
use crate::protocol::{fast_forward, Origin, SeatAction, StepKey, StepState, WorldMachine, WorldOutput};
use crate::ros_args::RosArgs;
use async_signal::{Signal, Signals};
use futures::{FutureExt as _, StreamExt as _};
use ros2_client::{Node, Publisher, Subscription};
use std::time::{Duration, Instant};

/// The world's publishers and subscriptions.
struct WorldIo {
    layout: Publisher<MazeLayout>,
    markers: Publisher<MarkerArray>,
    parameters: Publisher<StdString>,
    state: Publisher<WorldState>,
    poses: Vec<(Seat, Publisher<PoseStamped>)>,
    outcome: Publisher<TrialOutcome>,
    actions: Subscription<AgentAction>,
    diagnostics: Vec<(Seat, Subscription<AgentDiagnostics>)>,
}

fn io_err(e: &dyn std::fmt::Debug) -> NodeError {
    NodeError::Io(format!("{e:?}"))
}

impl WorldIo {
    fn new(node: &mut Node, args: &RosArgs, seats: &[Seat]) -> Result<Self, NodeError> {
        Ok(Self {
            layout: publisher(node, args, topics::LAYOUT)?,
            markers: publisher(node, args, topics::MARKERS)?,
            parameters: publisher(node, args, topics::PARAMETERS)?,
            state: publisher(node, args, topics::STATE)?,
            poses: seats
                .iter()
                .map(|&s| Ok((s, publisher(node, args, topics::pose(s))?)))
                .collect::<Result<_, NodeError>>()?,
            outcome: publisher(node, args, topics::OUTCOME)?,
            actions: subscription(node, args, topics::ACTION)?,
            diagnostics: seats
                .iter()
                .map(|&s| Ok((s, subscription(node, args, topics::diagnostics(s))?)))
                .collect::<Result<_, NodeError>>()?,
        })
    }

    fn publish_latched(&self, cfg: &ExperimentConfig) -> Result<(), NodeError> {
        let exp = &cfg.experiment;
        self.layout.publish(from_core::layout(exp, now_stamp())).map_err(|e| io_err(&e))?;
        self.markers.publish(maze_markers(&exp.maze, now_stamp())).map_err(|e| io_err(&e))?;
        self.parameters.publish(from_core::parameters(cfg)).map_err(|e| io_err(&e))
    }

    fn publish_state(&self, exp: &Experiment, state: &StepState) -> Result<(), NodeError> {
        self.state.publish(boundary::world_state(state, now_stamp())).map_err(|e| io_err(&e))?;
        for ((_, pose), &cell) in self.poses.iter().zip(&state.cells) {
            pose.publish(agent_pose(&exp.maze.grid, cell, now_stamp())).map_err(|e| io_err(&e))?;
        }
        Ok(())
    }

    /// Every reader and writer the session needs has matched. The latched topics need no
    /// reader: a reader that matches later still gets their last sample.
    fn matched(&self, node: &Node, seats: usize, observers: usize) -> bool {
        let readers = seats + observers;
        matched_both_ways(&self.state, node, readers)
            && matched_both_ways(&self.outcome, node, readers)
            && self.actions.get_publisher_count(node) >= seats
            && self.poses.iter().all(|(_, p)| matched_both_ways(p, node, observers))
    }

    /// Takes every pending diagnostics message; returns how many were rejected (malformed, or
    /// from another participant than the one whose action the step took).
    fn drain_diagnostics(&self, session: &Session<'_>, diags: &mut Diagnostics, tally: &ActionTally) -> usize {
        let mut rejected = 0;
        for (seat, sub) in &self.diagnostics {
            while let Ok(Some((d, info))) = sub.take() {
                let accepted = boundary::SeatDiagnostics::try_from((&d, session)).is_ok_and(|d| {
                    let from_answerer = tally.answered_by.get(&(d.key, d.seat)) == Some(&participant_of(&info));
                    (d.key.step > 2 || from_answerer) && diags.add(*seat, &d)
                });
                rejected += usize::from(!accepted);
            }
        }
        rejected
    }
}

/// `trials.csv` and `outcomes.csv`, appended as trials end (issue 9).
struct RunFiles {
    trials: AppendFile,
    outcomes: AppendFile,
}

impl RunFiles {
    /// Both files in `dir`, which must not hold a run yet.
    fn create(dir: &std::path::Path) -> Result<Self, NodeError> {
        let io = |e: std::io::Error| NodeError::Io(e.to_string());
        std::fs::create_dir_all(dir).map_err(|e| NodeError::Io(format!("{}: {e}", dir.display())))?;
        for name in ["trials.csv", "outcomes.csv", "timing.txt"] {
            if dir.join(name).exists() {
                return Err(NodeError::Setup(format!(
                    "-p out:={}: holds a run already ({name}); choose another directory or move it away",
                    dir.display()
                )));
            }
        }
        let trials = AppendFile::create(dir, "trials.csv", &trials_csv::header_line()).map_err(io)?;
        let outcomes = AppendFile::create(dir, "outcomes.csv", OUTCOMES_HEADER).map_err(io)?;
        Ok(Self { trials, outcomes })
    }
}

/// How long a trial's row waits for its agents' diagnostics before it is written without them
/// (a seat that publishes none: a replayed participant, a person).
const ROW_GRACE: Duration = Duration::from_secs(5);

/// Actions rejected (all, and those from a writer that does not hold the seat), and the DDS
/// participant whose action each seat's first two steps took: a seat's diagnostics are taken
/// only from it, so another node publishing on the seat's topic cannot change the row.
#[derive(Debug, Default)]
struct ActionTally {
    all: usize,
    not_owner: usize,
    answered_by: std::collections::HashMap<(StepKey, Seat), crate::protocol::WorldSource>,
}

/// What a session of the world played and measured.
struct Played {
    /// Trials whose `trials.csv` row is not written yet, with when they ended.
    unwritten: std::collections::VecDeque<(PlayedTrial, Instant)>,
    trials: usize,
    files: Option<RunFiles>,
    diags: Diagnostics,
    rejected: ActionTally,
    rejected_diagnostics: usize,
    round_trips: Vec<Duration>,
    wall: Duration,
}

impl Played {
    /// A trial ended: its outcome line now, its row once its diagnostics are in.
    fn trial_ended(&mut self, exp: &Experiment, trial: PlayedTrial) -> Result<(), NodeError> {
        if let Some(files) = &mut self.files {
            files.outcomes.append(&outcome_line(&trial)).map_err(|e| NodeError::Io(e.to_string()))?;
        }
        self.trials += 1;
        self.unwritten.push_back((trial, Instant::now()));
        self.write_rows(exp, false)
    }

    /// Writes, in trial order, the rows whose diagnostics are complete or whose grace has
    /// passed (every row when `all`).
    fn write_rows(&mut self, exp: &Experiment, all: bool) -> Result<(), NodeError> {
        while let Some((trial, ended)) = self.unwritten.front() {
            if !(all || self.diags.is_complete(trial) || ended.elapsed() > ROW_GRACE) {
                break;
            }
            if let Some(files) = &mut self.files {
                files.trials.append(&self.diags.row(exp, trial)).map_err(|e| NodeError::Io(e.to_string()))?;
            }
            self.unwritten.pop_front();
        }
        Ok(())
    }
}

/// Runs the world for every run and trial of the experiment in `--params-file`.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let cfg = NodeConfig::<WorldParams>::from_ros_args(args)?;
    let (params, exp) = (&cfg.params, &cfg.experiment.experiment);
    // Refuse a directory that holds a run before anything starts.
    let files = params.out.as_deref().map(RunFiles::create).transpose()?;
    // A resumed session replays what it recorded before anything opens (decision 0020).
    let prelude = params.resume_from.as_deref().map(super::prelude::load).transpose()?;
    let replayed_exp = prelude.as_ref().map(|p| super::prelude::agents_experiment(exp, p.agent_partner));
    let start = match (&prelude, &replayed_exp) {
        (Some(p), Some(replayed)) => {
            let resumed = fast_forward(replayed, &p.prelude, |s| SeededDraws::new(exp.seed, s))?;
            log::info!("resuming after {}: {} trials replayed", resumed.last_ended, p.prelude.trials.len());
            (resumed.world, resumed.state)
        }
        _ => WorldMachine::new(exp, (1, exp.runs as u32), SeededDraws::new(exp.seed, Stream::World))?,
    };
    let (_context, mut node) = make_node(args, "maze_world")?;
    let io = WorldIo::new(&mut node, args, exp.seats())?;
    // SIGINT (Ctrl-C) and SIGTERM stop the run after writing the complete trials.
    let mut signals = Signals::new([Signal::Int, Signal::Term]).map_err(|e| NodeError::Io(e.to_string()))?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    smol::block_on(executor.run(async {
        io.publish_latched(&cfg.experiment)?;
        // Wait on discovery, not on sleeps: every agent reads state and outcome, and writes actions.
        let (seats, observers) = (exp.seats().len(), params.observers);
        let interrupted = std::cell::Cell::new(false);
        let matched = wait_until(params.discovery_timeout, || {
            interrupted.set(interrupted.get() || signals.next().now_or_never().is_some());
            interrupted.get() || io.matched(&node, seats, observers)
        })
        .await;
        if interrupted.get() {
            log::warn!("interrupted before the agents matched: no trials played");
            return Ok(());
        }
        if !matched {
            return Err(NodeError::Timeout(format!(
                "after {:?}: {} state readers ({} acknowledged), {} outcome readers ({} acknowledged), {} expected; {} action writers ({seats} expected)",
                params.discovery_timeout,
                io.state.get_subscription_count(&node),
                rustdds::acknowledging_readers(io.state.guid()),
                io.outcome.get_subscription_count(&node),
                rustdds::acknowledging_readers(io.outcome.guid()),
                seats + observers,
                io.actions.get_publisher_count(&node)
            )));
        }
        log::info!("{}: both agents matched, starting {} runs x {} trials", exp.name, exp.runs, exp.trials);
        let played = play(exp, (params, files), start, &io, &mut signals).await?;
        finish(exp, params, &io, played).await
    }))
}

/// Plays the session until its last trial, or until a signal.
async fn play(
    exp: &Experiment,
    (params, files): (&WorldParams, Option<RunFiles>),
    (mut machine, first): (WorldMachine<'_, SeededDraws>, StepState),
    io: &WorldIo,
    signals: &mut Signals,
) -> Result<Played, NodeError> {
    let session = Session::of(exp);
    let mut played = Played {
        unwritten: Default::default(),
        trials: 0,
        files,
        diags: Diagnostics::new(exp),
        rejected: ActionTally::default(),
        rejected_diagnostics: 0,
        round_trips: Vec::new(),
        wall: Duration::ZERO,
    };
    let started = Instant::now();
    let mut output = WorldOutput::Step(first);
    loop {
        output = match output {
            WorldOutput::Step(state) => {
                io.publish_state(exp, &state)?;
                let sent = Instant::now();
                match collect_actions(&mut machine, &session, io, params.step_timeout, signals, &mut played.rejected)
                    .await
                {
                    Step::Answered => {
                        log::debug!("{}: every action in after {:?}", state.key, sent.elapsed());
                        played.round_trips.push(sent.elapsed());
                        if let Some(rest) = params.step_period.checked_sub(sent.elapsed()) {
                            smol::Timer::after(rest).await;
                        }
                        machine.advance()?
                    }
                    Step::TimedOut => machine.time_out()?,
                    Step::Interrupted => {
                        log::warn!("interrupted at {}: keeping the {} complete trials", state.key, played.trials);
                        break;
                    }
                }
            }
            WorldOutput::TrialOver { end, paths, next } => {
                io.outcome.publish(boundary::outcome(&end, now_stamp())).map_err(|e| io_err(&e))?;
                played.rejected_diagnostics += io.drain_diagnostics(&session, &mut played.diags, &played.rejected);
                played.trial_ended(exp, PlayedTrial::new(&end, paths))?;
                match next {
                    Some(state) => WorldOutput::Step(state),
                    None => break,
                }
            }
        };
    }
    played.wall = started.elapsed();
    Ok(played)
}

/// How collecting a step's actions ended.
enum Step {
    Answered,
    TimedOut,
    Interrupted,
}

/// A deadline noticed this late means the process was not running when it passed.
const PAUSED_LATENESS: Duration = Duration::from_millis(50);

/// How long a world that was stopped past a step's deadline keeps collecting before it blames.
const RESUMED_GRACE: Duration = Duration::from_millis(250);

/// Feeds the machine every action received until each seat has answered, the step's time limit
/// passes, or a signal arrives.
async fn collect_actions<D: crate::dyad::DrawSource>(
    machine: &mut WorldMachine<'_, D>,
    session: &Session<'_>,
    io: &WorldIo,
    step_timeout: Duration,
    signals: &mut Signals,
    rejected: &mut ActionTally,
) -> Step {
    enum Wake<T> {
        Received(T),
        Timeout,
        Signal,
    }
    let mut deadline = Instant::now() + step_timeout;
    let mut resumed_grace = false;
    while !machine.all_answered() {
        let next = smol::future::or(
            smol::future::or(async { Wake::Received(io.actions.async_take().await) }, async {
                smol::Timer::at(deadline).await;
                Wake::Timeout
            }),
            async {
                signals.next().await;
                Wake::Signal
            },
        )
        .await;
        match next {
            Wake::Received(r) => take_action(machine, session, r, rejected),
            // Actions may wait in the reader when the deadline fires (this process was stopped
            // and resumed): take them before blaming the seats.
            Wake::Timeout => {
                while let Ok(Some(r)) = io.actions.take() {
                    take_action(machine, session, Ok::<_, std::convert::Infallible>(r), rejected);
                }
                // Woken long after the deadline: this process was stopped. The actions that came
                // meanwhile may still sit in the socket, not yet in the reader: give the DDS
                // thread a moment before blaming anyone (once per step).
                let late = Instant::now().saturating_duration_since(deadline);
                if !machine.all_answered() && late > PAUSED_LATENESS && !resumed_grace {
                    resumed_grace = true;
                    deadline = Instant::now() + RESUMED_GRACE;
                    continue;
                }
                return if machine.all_answered() { Step::Answered } else { Step::TimedOut };
            }
            Wake::Signal => return Step::Interrupted,
        }
    }
    Step::Answered
}

/// Checks a received action and hands it to the machine; a rejection is counted and logged.
fn take_action<D: crate::dyad::DrawSource, E: std::fmt::Debug>(
    machine: &mut WorldMachine<'_, D>,
    session: &Session<'_>,
    received: Result<(AgentAction, ros2_client::MessageInfo), E>,
    rejected: &mut ActionTally,
) {
    let checked = received
        .map_err(|e| (None, format!("unreadable action: {e:?}")))
        .and_then(|(m, info)| {
            let origin = Origin(info.publisher_gid().to_bytes16());
            let checked = SeatAction::try_from((&m, session)).map_err(|e| (None, format!("action: {e}")))?;
            Ok((checked, origin, participant_of(&info)))
        })
        .and_then(|(a, origin, participant)| {
            machine.on_action(&a, origin).map_err(|r| (Some(r), r.describe(&a, machine.playing())))?;
            if a.key.step <= 2 {
                rejected.answered_by.insert((a.key, a.seat), participant);
            }
            Ok(())
        });
    if let Err((why, said)) = checked {
        rejected.all += 1;
        rejected.not_owner += usize::from(why == Some(crate::protocol::Rejection::NotOwner));
        log_rejection(rejected.all, &said);
    }
}

/// Waits for trailing diagnostics, writes the outputs and lingers for delivery.
async fn finish(exp: &Experiment, params: &WorldParams, io: &WorldIo, mut played: Played) -> Result<(), NodeError> {
    let session = Session::of(exp);
    if played.rejected.all > 0 {
        log::warn!(
            "rejected {} invalid, stale, duplicate or foreign actions ({} from writers not holding the seat)",
            played.rejected.all,
            played.rejected.not_owner
        );
    }
    // Diagnostics may trail the last actions (a repaired sample): the agents linger for
    // DELIVERY_GRACE, so wait at most twice that.
    let until = Instant::now() + 2 * super::DELIVERY_GRACE;
    while played.unwritten.iter().any(|(t, _)| !played.diags.is_complete(t)) && Instant::now() < until {
        played.rejected_diagnostics += io.drain_diagnostics(&session, &mut played.diags, &played.rejected);
        played.write_rows(exp, false)?;
        smol::Timer::after(Duration::from_millis(5)).await;
    }
    played.write_rows(exp, true)?;
    if played.rejected_diagnostics > 0 {
        log::warn!("rejected {} malformed or foreign diagnostics", played.rejected_diagnostics);
    }
    let timing = timing_report(&mut played);
    log::info!("{}", timing.replace('\n', "  "));
    if let Some(dir) = &params.out {
        let path = dir.join("timing.txt");
        std::fs::write(&path, &timing).map_err(|e| NodeError::Io(format!("{}: {e}", path.display())))?;
    }
    // Let the last outcome reach the agents before the participant goes away.
    super::linger_for_delivery().await;
    Ok(())
}

/// `timing.txt`: step round trips (state out, every action back) and the session's wall time.
fn timing_report(played: &mut Played) -> String {
    let trips = &mut played.round_trips;
    trips.sort();
    let at = |p: f64| {
        let i = ((trips.len() as f64 * p) as usize).min(trips.len().saturating_sub(1));
        trips.get(i).copied().unwrap_or_default().as_secs_f64() * 1e6
    };
    format!(
        "steps {}\nstep_round_trip_median_us {:.1}\nstep_round_trip_p90_us {:.1}\nstep_round_trip_max_us {:.1}\nwall_after_discovery_s {:.3}\nrejected_actions {}\nrejected_not_owner {}\nrejected_diagnostics {}\n",
        trips.len(),
        at(0.5),
        at(0.9),
        trips.last().copied().unwrap_or_default().as_secs_f64() * 1e6,
        played.wall.as_secs_f64(),
        played.rejected.all,
        played.rejected.not_owner,
        played.rejected_diagnostics
    )
}
