//! The dyad's agents and world (MODEL.md §7-10): one agent within a trial (`agent_runtime`)
//! and across trials (`agent_session`, with the between-trial update of `belief_update`), the
//! models and decisions shared by copies of one agent (`memo`), the
//! world's positions (`world`), the experiment (`experiment`), what a run records (`records`)
//! and where every random draw comes from (`draws`). The lock-step that composes them is in
//! `protocol`.

pub(crate) mod agent_runtime;
pub(crate) mod agent_session;
pub(crate) mod belief_update;
pub(crate) mod draws;
pub(crate) mod experiment;
pub(crate) mod memo;
pub(crate) mod records;
pub(crate) mod world;

pub use agent_runtime::{AgentRuntime, PartnerView};
pub use agent_session::{is_rebuild_trial, AgentSession};
pub use belief_update::{admissible, initial_belief, update_belief, AgentOutcomeView, BetweenTrialParams};
pub use draws::{categorical, stream, DrawSource, SeededDraws, Stream};
pub use experiment::{AgentSetup, ChangeOfMind, Experiment, NewBelief};
pub use memo::{AgentMemos, Decider, DecisionMemo, Memo, Memoised, ModelKey, TableMemos, ValuesMemo};
pub use records::{AgentTrial, StepRecord, TrialPlay, TrialRecord, TrialResult};
pub use world::World;
