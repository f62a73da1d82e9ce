//! The dyad's agents and world (MODEL.md §7-10): one agent within a trial
//! ([`agent_runtime`]) and across trials ([`agent_session`], with the between-trial update of
//! [`belief_update`]), the world's positions ([`world`]), the experiment ([`experiment`]), what a
//! run records ([`records`]) and where every random draw comes from ([`draws`]). The
//! lock-step that composes them is in `protocol`.

pub mod agent_runtime;
pub mod agent_session;
pub mod belief_update;
pub mod draws;
pub mod experiment;
pub mod records;
pub mod world;

pub use belief_update::BetweenTrialParams;
pub use draws::{DrawSource, SeededDraws, Stream};
pub use experiment::{AgentSetup, ChangeOfMind, Experiment, NewBelief};
pub use records::{AgentTrial, StepRecord, TrialPlay, TrialRecord, TrialResult};
