//! The lock-step protocol of the dyad (MODEL.md §8, decision 0010) as state machines without
//! I/O, clocks or async. Every driver runs these machines and only moves their inputs and
//! outputs: the offline loop ([`run_trials`]), the world and agent nodes over DDS, the replay of
//! a recorded seat, and the browser seat of a person.
//!
//! - [`WorldMachine`]: show a state, collect one action per seat, move everyone, announce the
//!   outcome, go on with the next trial; time limits arrive as [`WorldMachine::time_out`].
//! - [`SeatProtocol`]: which states a seat answers and when its trials begin and end.
//! - [`AgentSeat`]: the active-inference agent in a seat.
//! - [`ParticipantSeat`]: a person in a seat: the page's phase and one move per shown step.
//! - [`fast_forward`]: the machines where a stopped session was, from what it recorded.
//!
//! They take checked values ([`StepState`], [`SeatAction`], [`TrialEnd`]); wire messages become
//! those only in `interface::boundary`.

mod agent_seat;
mod messages;
mod offline;
mod participant;
mod practice;
mod resume;
mod seat_protocol;
mod world_machine;

pub use agent_seat::{AgentReply, AgentSeat, StepView};
pub use messages::{FailReason, Origin, SeatAction, StepKey, StepState, TrialEnd, TrialKey};
pub use offline::{run_trials, run_trials_watched, Passed};
pub use participant::{MoveRefusal, ParticipantSeat, Phase, SeatView};
pub use practice::{practice_experiment, PracticeSession, PRACTICE_SEED_OFFSET};
pub use resume::{fast_forward, EndedTrial, Prelude, Resumed};
pub use seat_protocol::{SeatInput, SeatProtocol, SeatTurn, WorldSource, MAX_PENDING};
pub use world_machine::{Rejection, WorldMachine, WorldOutput};
