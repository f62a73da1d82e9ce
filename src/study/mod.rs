//! Study sessions (issue 10, decision 0020): the study file, a participant's plan (condition
//! order from a balanced Latin square, blocks, seeds). Pure: `cli::study` launches the nodes,
//! writes the session folder and resumes it.

mod config;
mod plan;

pub use config::{Condition, StudyConfig};
pub use plan::{latin_square, participant_number, plan, Block, PlanError, SessionPlan};
