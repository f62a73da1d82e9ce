//! The generic active-inference engine: factorised discrete POMDP agents (no I/O, no maze).
//!
//! | module | paper | MODEL.md |
//! |---|---|---|
//! | `likelihood` ([`Likelihood`], [`DenseLikelihood`]) | `A` | §4 |
//! | `transition` ([`Transition`], [`MoveTransition`]) | `B` | §5.1 |
//! | `model` ([`GenerativeModel`]) | `A`, `B`, `ln C`, `ln D`, policies, precision prior | §2, §5 |
//! | `decide` ([`decide`], [`estimate_states`], [`precision_iterations`]) | Eq. 3a-3c, `P(u)` | §7.2 (a), (c), (d) |
//! | `efe` ([`evaluate_policies`], [`evaluate_policies_plain`]) | Eq. 4 | §7.2 (b) |
//! | [`numeric`] | `ln(x + 1e-16)`, softmax, the categorical rule, KL, entropy | §7, §11.3 |

pub(crate) mod decide;
pub(crate) mod efe;
pub(crate) mod likelihood;
pub(crate) mod model;
pub mod numeric;
pub(crate) mod options;
pub(crate) mod policy;
pub(crate) mod transition;
pub(crate) mod values;

pub use decide::{
    allowed_policies, decide, decide_from_posterior, decide_with_values, estimate_states,
    estimate_states_with_evidence, log_likelihood_at, precision_iterations, Decision, StepInput,
};
pub use efe::{evaluate_policies, evaluate_policies_plain, Workspace};
pub use likelihood::{risk_of, DenseLikelihood, Likelihood, Predicted};
pub use model::{GenerativeModel, ModelParts};
pub use options::{EfeTerms, EngineOptions, LikelihoodConditioning, PolicyFilter, PrecisionParams, StatePrior};
pub use policy::PolicyTable;
pub use transition::{MoveTransition, Transition};
pub use values::{Beliefs, PolicyValue};
