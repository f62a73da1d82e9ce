//! The joint maze of the paper (MODEL.md §1-6): geometry, seats and roles, salience, the
//! agents' A/B/C/D and the plan library.
//!
//! | module | what | MODEL.md |
//! |---|---|---|
//! | `grid` ([`Grid`], [`Cell`], [`Move`]) | cells (column-major, 1-based numbers), moves | §1.1 |
//! | `roles` ([`Seat`], [`Role`], [`Goal`], [`Context`], [`JointAction`]) | who is where and wants what | §1.3, §2 |
//! | `salience` ([`SalienceTables`]) | Eq. 5: ξ, its attenuation and sharpening, val, κ | §3 |
//! | `likelihoods` | A1-A4, structured | §4 |
//! | `policies` ([`DyadPlan`], [`PlanClass`]) | the 25 plans and their classes | §6.1 |
//! | `model` ([`build_agent_model`]) | an agent's A, B, C, D | §5, §9.1 |

pub(crate) mod grid;
pub(crate) mod likelihoods;
pub(crate) mod model;
pub(crate) mod policies;
pub(crate) mod roles;
pub(crate) mod salience;

pub use grid::{Cell, Grid, Move, N_MOVES, PAPER_ROWS};
pub use likelihoods::{JointGoalCue, OtherPosition, Outcome, OwnPosition, TaskOutcome, WrongMass};
pub use model::{
    build_agent_model, factor, ln_preferences, modality, prior_from, set_context_prior, AgentBuild, AgentModel,
    CueKind, Maze, ModelVariant,
};
pub use policies::{paper_plans, parse_plan, plan_class, planning_library, policy_table, DyadPlan, PlanClass};
pub use roles::{Context, Goal, JointAction, Role, Seat, N_CONTEXTS, N_JOINT};
pub use salience::{CueOwnSalience, SalienceTables};
