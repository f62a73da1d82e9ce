//! The joint maze of the paper: geometry, salience, the agents' A/B/C/D and the plan library.

pub mod grid;
pub mod likelihoods;
pub mod model;
pub mod policies;
pub mod roles;
pub mod salience;

pub use grid::{Cell, Grid, Move};
pub use model::{build_agent_model, AgentBuild, AgentModel, CueKind, Maze, ModelVariant};
pub use policies::{paper_plans, DyadPlan, PlanClass};
pub use roles::{Context, Goal, JointAction, Role, Seat};
