//! The dyad: lock-step interaction, trials and runs (MODEL.md §8-10).

pub mod agent_runtime;
pub mod agent_session;
pub mod belief_update;
pub mod draws;
pub mod experiment;
pub mod run;
pub mod trial;
pub mod world;

pub use belief_update::BetweenTrialParams;
pub use draws::{DrawSource, SeededDraws};
pub use experiment::{AgentSetup, ChangeOfMind, Experiment, NewBelief};
pub use run::{run_trials, AgentTrial, TrialRecord};
pub use trial::{StepRecord, TrialOutcome, TrialPlay};
