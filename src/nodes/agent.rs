//! An active-inference agent node for one seat: drives the protocol's [`AgentSeat`] over DDS.
//! Every `WorldState` and `TrialOutcome` is checked at the wire boundary (malformed ones are
//! rejected and counted) and handed to the machine; each action it returns is published with
//! its `AgentDiagnostics`. It draws only from its own stream (decision 0002).

use super::{log_rejection, make_node, next_seat_input, now_stamp, publisher, subscription, wait_until, Next};
use crate::config::{AgentParams, NodeConfig};
use crate::dyad::{SeededDraws, Stream};
use crate::error::NodeError;
use crate::interface::boundary::{self, Session};
use crate::interface::{from_core, topics, AgentAction, AgentDiagnostics};
use crate::protocol::{fast_forward, AgentReply, AgentSeat};
use crate::ros_args::RosArgs;
use ros2_client::Publisher;
use std::time::Instant;

/// Runs one seat for every run and trial of the experiment in `--params-file`.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let cfg = NodeConfig::<AgentParams>::from_ros_args(args)?;
    let params = cfg.params;
    // A partner outside the model (a person, a replay) may match none of the agent's plans:
    // re-plan from the current belief at every step (decision 0012).
    let exp = super::prelude::agents_experiment(&cfg.experiment.experiment, params.partner);
    let seat = params.seat;
    // A resumed session: the agent replays what it recorded, beliefs and all (decision 0020).
    let prelude = params.resume_from.as_deref().map(super::prelude::load).transpose()?;
    let runs = (1, exp.runs as u32);
    let draws = |s| SeededDraws::new(exp.seed, s);
    let mut agent = match &prelude {
        Some(p) => fast_forward(&exp, &p.prelude, draws)?
            .take_agent(seat)
            .ok_or_else(|| NodeError::Setup(format!("-p seat:={seat}: the prelude's person plays that seat")))?,
        None => AgentSeat::new(&exp, seat, runs, draws(Stream::Seat(seat))),
    };
    let (_context, mut node) = make_node(args, &format!("{seat}_agent"))?;
    let states = subscription(&mut node, args, topics::STATE)?;
    let outcomes = subscription(&mut node, args, topics::OUTCOME)?;
    let actions = publisher(&mut node, args, topics::ACTION)?;
    let diagnostics = publisher(&mut node, args, topics::diagnostics(seat))?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    let receding = exp.variant.policy_filter == crate::engine::PolicyFilter::RecedingHorizon;
    let ids: Vec<u16> = crate::maze::policies::planning_library(&exp.plans, receding).iter().map(|p| p.id).collect();
    smol::block_on(executor.run(async {
        let readers = 1 + params.observers;
        let matched = wait_until(params.discovery_timeout, || {
            super::matched_both_ways(&actions, &node, readers)
                && super::matched_both_ways(&diagnostics, &node, readers)
                && states.get_publisher_count(&node) >= 1
        })
        .await;
        if !matched {
            return Err(NodeError::Timeout(format!(
                "{seat}: no world node matched within {:?}: {} action readers ({} acknowledged), {} diagnostics readers ({} acknowledged), {readers} expected; {} state writers",
                params.discovery_timeout,
                actions.get_subscription_count(&node),
                rustdds::acknowledging_readers(actions.guid()),
                diagnostics.get_subscription_count(&node),
                rustdds::acknowledging_readers(diagnostics.guid()),
                states.get_publisher_count(&node),
            )));
        }
        log::info!("{seat}: world matched, playing {} runs x {} trials of {}", exp.runs, exp.trials, exp.name);
        let session = Session::of(&exp);
        let mut rejected = 0usize;
        // A world killed outright is still matched until its lease expires: silence is what
        // tells. world_timeout is kept above the world's step_timeout (a partner may think);
        // before the first state the world may still be waiting for the other seats.
        let mut last_heard = Instant::now() + params.discovery_timeout;
        while !agent.is_done() {
            match next_seat_input(&states, &outcomes, &session).await {
                Next::Input(input, from) => {
                    last_heard = Instant::now();
                    for reply in agent.on_input_from(input, from)? {
                        publish(&reply, (&actions, &diagnostics), &ids)?;
                    }
                }
                Next::Idle if last_heard.elapsed() > params.world_timeout => {
                    let playing = agent.playing().map_or("no trial".to_string(), |k| k.to_string());
                    let matched = states.get_publisher_count(&node);
                    return Err(NodeError::Timeout(format!(
                        "{seat}: nothing from the world for {:?} ({playing}; {matched} world writers matched): leaving",
                        params.world_timeout
                    )));
                }
                Next::Idle => {}
                Next::Rejected(why) => {
                    last_heard = Instant::now();
                    rejected += 1;
                    log_rejection(rejected, &why);
                }
            }
        }
        if rejected > 0 || agent.foreign() > 0 {
            let foreign = agent.foreign();
            log::warn!("{seat}: rejected {rejected} malformed world messages and {foreign} from another participant than the world it follows");
        }
        // The last actions and diagnostics must reach the world and recorders (or be repaired).
        super::linger_for_delivery().await;
        Ok(())
    }))
}

fn publish(
    reply: &AgentReply,
    (actions, diagnostics): (&Publisher<AgentAction>, &Publisher<AgentDiagnostics>),
    ids: &[u16],
) -> Result<(), NodeError> {
    let AgentReply::Act { action, record, goal, prior } = reply else {
        return Ok(());
    };
    let io = |e: &dyn std::fmt::Debug| NodeError::Io(format!("{e:?}"));
    actions.publish(boundary::action(action, now_stamp())).map_err(|e| io(&e))?;
    let diag = from_core::diagnostics(action.seat, action.key, (*goal, prior), record, ids, now_stamp());
    diagnostics.publish(diag).map_err(|e| io(&e))
}
