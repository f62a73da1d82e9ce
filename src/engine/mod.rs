//! The generic active-inference engine: factorised discrete POMDP agents (no I/O, no maze).

pub mod decide;
pub mod efe;
pub mod likelihood;
pub mod model;
pub mod numeric;
pub mod options;
pub mod policy;
pub mod transition;
pub mod values;

pub use decide::{decide, Beliefs, Decision, PolicyValue, StepInput, Workspace};
pub use likelihood::{DenseLikelihood, Likelihood};
pub use model::{GenerativeModel, ModelParts};
pub use options::{EfeTerms, EngineOptions, LikelihoodConditioning, PolicyFilter, PrecisionParams, StatePrior};
pub use policy::PolicyTable;
pub use transition::{MoveTransition, Transition};
