//! The participant node (issue 10): a person takes a seat through a web page. It serves the
//! page ([`super::participant_web`]), drives a [`ParticipantSeat`] with the world's checked
//! states and outcomes and the page's moves, and publishes each move as the seat's action.
//! Instructions and practice trials (a local [`PracticeSession`], off the record) come first;
//! only then does it offer its action writer, so the world waits for the person (decision 0019).

use super::participant_web::{self, PageCommand, PageServer};
use super::responses::{Input, Responses};
use super::{log_rejection, make_node, next_seat_input, now_stamp, publisher, subscription, wait_until, Next};
use crate::config::{NodeConfig, ParticipantParams};
use crate::dyad::Experiment;
use crate::error::NodeError;
use crate::interface::boundary::{self, Session};
use crate::interface::{teleop, topics, Joy, Twist};
use crate::maze::Move;
use crate::maze::Role;
use crate::protocol::{
    practice_experiment, MoveRefusal, ParticipantSeat, Phase, PracticeSession, SeatView, StepKey, TrialKey,
};
use crate::ros_args::RosArgs;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// Serves the page and plays the seat for every trial of the experiment in `--params-file`.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let cfg = NodeConfig::<ParticipantParams>::from_ros_args(args)?;
    let (params, exp) = (cfg.params, cfg.experiment.experiment);
    let seat = params.seat;
    // Refuse an existing responses file, and check a prelude, before anything is served.
    let mut responses = params.responses.as_deref().map(Responses::create).transpose()?;
    let resume_after = resume_point(&params)?;
    let server = participant_web::serve(SocketAddr::new(params.http_address, params.http_port), layout(&exp, &params))?;
    // On stdout, so that a launcher (or a test) knows where the page is when the port was 0.
    println!("participant page: http://{}/", server.addr);
    log::info!("{seat}: participant page at http://{}/", server.addr);
    let mut person = ParticipantSeat::new(seat, (1, exp.runs as u32), exp.trials as u32, false);
    resume_after.inspect(|&last| person.resume_after(last));
    if params.teleop {
        person.start(false);
    } else {
        smol::block_on(read_and_practice(&server, &exp, &params, &mut person))?;
    }

    let (_context, mut node) = make_node(args, &format!("{seat}_participant"))?;
    let states = subscription(&mut node, args, topics::STATE)?;
    let outcomes = subscription(&mut node, args, topics::OUTCOME)?;
    let actions = publisher(&mut node, args, topics::ACTION)?;
    let teleop = Teleop::new(&mut node, args)?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    smol::block_on(executor.run(async {
        server.show(view(&person.view(), true, &exp));
        let readers = 1 + params.observers;
        let matched = wait_until(params.discovery_timeout, || {
            super::matched_both_ways(&actions, &node, readers) && states.get_publisher_count(&node) >= 1
        })
        .await;
        if !matched {
            return Err(NodeError::Timeout(format!("no world node matched within {:?}", params.discovery_timeout)));
        }
        let session = Session::of(&exp);
        let mut last_heard = Instant::now();
        let mut release_at = None;
        let mut rejected = 0usize;
        while !person.is_done() {
            let dds =
                smol::future::or(async { Dds::Seat(next_seat_input(&states, &outcomes, &session).await) }, async {
                    if params.teleop {
                        Dds::Teleop(teleop.next().await)
                    } else {
                        std::future::pending().await
                    }
                });
            match wake(&server, release_at, dds).await {
                Wake::Dds(Dds::Teleop(Ok(r#move))) => {
                    let Some(key) = person.waiting_for() else { continue };
                    let moved = (key, r#move, Input::Teleop);
                    if take_move(&mut person, (&actions, &mut responses), moved, (Instant::now(), None))?.is_ok() {
                        last_heard = Instant::now();
                    }
                }
                Wake::Dds(Dds::Teleop(Err(why))) => {
                    rejected += 1;
                    log_rejection(rejected, &why);
                }
                Wake::Dds(Dds::Seat(Next::Input(input, from))) => {
                    last_heard = Instant::now();
                    person.on_input_from(input, from);
                }
                Wake::Dds(Dds::Seat(Next::Idle)) => {
                    let thinking = person.view().phase == Phase::YourMove;
                    if !thinking && last_heard.elapsed() > params.world_timeout {
                        return Err(NodeError::Timeout(format!(
                            "{seat}: nothing from the world for {:?}: leaving",
                            params.world_timeout
                        )));
                    }
                }
                Wake::Dds(Dds::Seat(Next::Rejected(why))) => {
                    rejected += 1;
                    log_rejection(rejected, &why);
                }
                Wake::Page(PageCommand::Move { key, r#move, practice: false, received, page_ms }) => {
                    let moved = (key, r#move, Input::Page);
                    match take_move(&mut person, (&actions, &mut responses), moved, (received, page_ms))? {
                        Ok(()) => last_heard = Instant::now(),
                        Err(why) => log::info!("{seat}: page move not taken: {why}"),
                    }
                }
                Wake::Page(_) => {}
                Wake::Release => person.release(),
                Wake::Closed => return Err(NodeError::Io("the page server stopped".into())),
            }
            release_at = next_release(&person.view(), release_at, params.result_shown);
            if let Some(r) = &mut responses {
                r.showing(&person.view());
            }
            server.show(view(&person.view(), true, &exp));
        }
        log::info!(
            "{seat}: session over ({} page messages rejected, {} world messages from another participant than the world it follows)",
            server.rejected.load(std::sync::atomic::Ordering::Relaxed),
            person.foreign()
        );
        super::linger_for_delivery().await;
        Ok(())
    }))
}

/// The last trial a resumed session ended (`resume_from`), checked before anything is served.
fn resume_point(params: &ParticipantParams) -> Result<Option<TrialKey>, NodeError> {
    let Some(prelude) = params.resume_from.as_deref().map(super::prelude::load).transpose()? else {
        return Ok(None);
    };
    let last = prelude.prelude.trials.last().map(|t| t.key);
    last.map(Some)
        .ok_or_else(|| NodeError::Setup(format!("-p resume_from: the prelude holds no trial ({})", params.seat)))
}

/// A move for step `key`: if the seat takes it, published as the seat's action and appended
/// to `responses.csv`; `received` is when it came, `page_ms` the page's reaction time.
fn take_move(
    person: &mut ParticipantSeat,
    (actions, responses): (&ros2_client::Publisher<crate::interface::AgentAction>, &mut Option<Responses>),
    (key, r#move, input): (StepKey, Move, Input),
    (received, page_ms): (Instant, Option<f64>),
) -> Result<Result<(), MoveRefusal>, NodeError> {
    let action = match person.on_move(key, r#move) {
        Ok(action) => action,
        Err(why) => return Ok(Err(why)),
    };
    actions.publish(boundary::action(&action, now_stamp())).map_err(|e| NodeError::Io(format!("{e:?}")))?;
    if let Some(r) = responses {
        r.moved(&person.view(), (r#move, input), received, page_ms)?;
    }
    Ok(Ok(()))
}

/// Instructions, then the practice trials (if any) and their introduction, until the person
/// begins the recorded trials.
async fn read_and_practice(
    server: &PageServer,
    exp: &Experiment,
    params: &ParticipantParams,
    person: &mut ParticipantSeat,
) -> Result<(), NodeError> {
    let show = |person: &ParticipantSeat, done: bool| server.show(view(&person.view(), done, exp));
    show(person, false);
    while person.view().phase == Phase::Instructions {
        if let PageCommand::Start = command(server).await? {
            person.start(params.practice_trials > 0);
        }
        show(person, false);
    }
    if params.practice_trials == 0 {
        return Ok(());
    }
    while !matches!(command(server).await?, PageCommand::Begin) {}
    let practice = practice_experiment(exp, params.practice_trials);
    let mut session = PracticeSession::new(&practice, params.seat).map_err(|e| NodeError::Setup(e.to_string()))?;
    let mut release_at = None;
    while !session.is_done() {
        server.show(view(&session.view(), false, exp));
        match wake(server, release_at, std::future::pending::<()>()).await {
            Wake::Page(PageCommand::Move { key, r#move, practice: true, .. }) => {
                if let Err(why) = session.on_move(key, r#move).map_err(|e| NodeError::Setup(e.to_string()))? {
                    log::info!("practice: page move not taken: {why}");
                }
            }
            Wake::Release => session.release(),
            Wake::Closed => return Err(NodeError::Io("the page server stopped".into())),
            _ => {}
        }
        release_at = next_release(&session.view(), release_at, params.result_shown);
    }
    // The practice's last result, then its introduction again: "practice over, begin".
    server.show(view(&session.view(), false, exp));
    smol::Timer::after(params.result_shown).await;
    show(person, true);
    while !matches!(command(server).await?, PageCommand::Begin) {}
    person.begin_trials();
    Ok(())
}

async fn command(server: &PageServer) -> Result<PageCommand, NodeError> {
    server.commands.recv().await.map_err(|_| NodeError::Io("the page server stopped".into()))
}

enum Dds {
    Seat(Next),
    Teleop(Result<crate::maze::Move, String>),
}

/// The teleop inputs of a seat: `cmd_vel` (Twist) and `joy` (Joy), relative to the namespace
/// and remappable like every topic (`-r cmd_vel:=/teleop/cmd_vel`).
struct Teleop {
    twist: ros2_client::Subscription<Twist>,
    joy: ros2_client::Subscription<Joy>,
}

impl Teleop {
    fn new(node: &mut ros2_client::Node, args: &RosArgs) -> Result<Self, NodeError> {
        let qos = super::reader_qos();
        let twist = super::dds_topic::<Twist>(node, args, "cmd_vel", &qos)?;
        let joy = super::dds_topic::<Joy>(node, args, "joy", &qos)?;
        let io = |e: &dyn std::fmt::Display| NodeError::Io(format!("teleop subscription: {e}"));
        Ok(Self {
            twist: node.create_subscription::<Twist>(&twist, Some(qos.clone())).map_err(|e| io(&e))?,
            joy: node.create_subscription::<Joy>(&joy, Some(qos)).map_err(|e| io(&e))?,
        })
    }

    /// The next move asked for (a Joy at rest is skipped), or why a message was refused.
    async fn next(&self) -> Result<crate::maze::Move, String> {
        loop {
            let got = smol::future::or(
                async { self.twist.async_take().await.map(|(t, _)| teleop::twist_move(&t).map(Some)) },
                async { self.joy.async_take().await.map(|(j, _)| teleop::joy_move(&j)) },
            )
            .await;
            match got {
                Ok(Ok(Some(m))) => return Ok(m),
                Ok(Ok(None)) => {}
                Ok(Err(why)) => return Err(why),
                Err(e) => return Err(format!("unreadable teleop message: {e:?}")),
            }
        }
    }
}

enum Wake<T> {
    Dds(T),
    Page(PageCommand),
    Release,
    Closed,
}

/// The first of: `dds`, a page command, or the time to release a shown result.
async fn wake<T>(
    server: &PageServer,
    release_at: Option<Instant>,
    dds: impl std::future::Future<Output = T>,
) -> Wake<T> {
    let page = async {
        match server.commands.recv().await {
            Ok(c) => Wake::Page(c),
            Err(_) => Wake::Closed,
        }
    };
    let release = async {
        match release_at {
            Some(at) => {
                smol::Timer::at(at).await;
                Wake::Release
            }
            None => std::future::pending().await,
        }
    };
    smol::future::or(smol::future::or(async { Wake::Dds(dds.await) }, page), release).await
}

/// When to release the result on show: kept while shown, set when a result appears.
fn next_release(view: &SeatView, current: Option<Instant>, shown: Duration) -> Option<Instant> {
    match view.phase {
        Phase::TrialOver => Some(current.unwrap_or_else(|| Instant::now() + shown)),
        _ => None,
    }
}

/// The layout message: the grid, the buttons, the seat, the countdown, a hint of the role.
fn layout(exp: &Experiment, params: &ParticipantParams) -> String {
    let grid = &exp.maze.grid;
    let open: Vec<(usize, usize, usize)> = grid
        .cells()
        .map(|c| {
            let (row, col) = grid.coords(c);
            (c.number(), row, col)
        })
        .collect();
    let me = exp.seats().iter().position(|&s| s == params.seat).and_then(|i| exp.agents.get(i));
    let hint = match (me.map(|a| a.role), exp.joint_goal) {
        (Some(Role::Leader), Some(goal)) => {
            format!("You know the goal: the {} button. Your partner does not.", goal.name())
        }
        (Some(Role::Follower), Some(_)) => "Your partner knows the goal. You do not.".to_string(),
        _ => "Neither of you knows which button to press.".to_string(),
    };
    serde_json::json!({
        "type": "layout",
        "rows": grid.n_rows(),
        "cols": grid.n_cols(),
        "open": open,
        "red": exp.maze.red.number(),
        "blue": exp.maze.blue.number(),
        "seat": params.seat.name(),
        "step_timeout_ms": params.step_timeout.as_millis() as u64,
        "practice_trials": params.practice_trials,
        "hint": hint,
        "block_title": params.block_title,
        "more_blocks": params.more_blocks,
    })
    .to_string()
}

/// A view message for the page.
fn view(v: &SeatView, practice_done: bool, exp: &Experiment) -> String {
    let me = exp.seats().iter().position(|&s| s == v.seat).unwrap_or(0);
    let partner = 1 - me.min(1);
    let cells =
        v.last_end.as_ref().map(|e| e.final_cells.clone()).or_else(|| v.state.as_ref().map(|s| s.cells.clone()));
    let cell = |i: usize| cells.as_ref().and_then(|c| c.get(i)).map(|c| c.number());
    let state = v.state.as_ref();
    let partner_move = state.and_then(|s| s.last_moves.get(partner).copied().flatten());
    let partner_from = v.previous.as_ref().and_then(|p| p.get(partner)).map(|c| c.number());
    let result = v.last_end.as_ref().map(|e| {
        let goal = match e.result {
            crate::dyad::TrialResult::Success(goal) => Some(goal.name()),
            crate::dyad::TrialResult::Fail => None,
        };
        serde_json::json!({ "success": goal.is_some(), "goal": goal, "reason": e.reason.as_ref().map(|r| r.to_string()) })
    });
    serde_json::json!({
        "type": "view",
        "phase": v.phase.name(),
        "practice": v.practice,
        "practice_done": practice_done,
        "run": state.map(|s| s.key.trial.run),
        "trial": state.map(|s| s.key.trial.trial),
        "step": state.map(|s| s.key.step),
        "cell": cell(me),
        "partner_cell": cell(partner),
        "partner_from": partner_from,
        "partner_last_move": partner_move.map(|m| m.name()),
        "answered": v.answered.map(|m| m.name()),
        "result": result,
    })
    .to_string()
}
