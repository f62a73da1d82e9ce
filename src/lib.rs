//! # interactive_inference
//!
//! An exact, fast engine for the two-agent active-inference model of Maisto, Donnarumma &
//! Pezzulo, *Interactive inference: a multi-agent model of cooperative joint actions*, and the
//! research workflow around it. The reference variant reproduces the authors' MATLAB code
//! (specified in `MODEL.md`) to ~1e-13 on their golden traces.
//!
//! ## Layers
//!
//! Pure core, thin edges: every layer uses only those above it in this table, and only the
//! last three do I/O. `ARCHITECTURE.md` draws the same map.
//!
//! | layer | modules | I/O |
//! |---|---|---|
//! | generic engine | [`engine`] (with [`engine::numeric`]) | none |
//! | joint maze model | [`maze`] | none |
//! | the dyad's agents, world, experiment, draws and records | [`dyad`] | none |
//! | the lock-step protocol: world and seat machines, the offline driver | [`protocol`], [`batch`] | none (threads only) |
//! | study sessions: the study file, the condition order (Latin square), blocks and seeds | [`study`] | none |
//! | analyses: metrics, summaries, first-step analyses, rows from messages | [`analysis`] | none |
//! | fits of the model to a recorded seat: per-move likelihood (particle filter), estimates, intervals | [`fit`] | none (threads only) |
//! | ROS 2 interface: messages, CDR, the wire boundary, the topic registry, IDL for DDS peers (no DDS) | [`interface`], [`ros_args`] | none |
//! | edges: configs and parameters, outputs, golden traces, figures, bags, the CLI binary | [`config`], [`output`], [`trace`], [`plot`], [`bag`] | files |
//! | ROS 2 nodes over DDS (ros2-client, smol): world, agent, recorder, replay, a person's seat | [`nodes`], `src/bin/` | DDS, HTTP |
//!
//! ## Where the paper's equations live
//!
//! | paper | MODEL.md | code |
//! |---|---|---|
//! | Eq. 1-2, generative model `P(o, s, π, γ)` with `A`, `B`, `C`, `D` | §2, §4-5 | [`engine::GenerativeModel`], [`maze::build_agent_model`] |
//! | `A` (likelihood per modality) | §4 | [`engine::Likelihood`]; maze: [`maze::OwnPosition`] (A1), [`maze::OtherPosition`] (A2), [`maze::JointGoalCue`] (A3), [`maze::TaskOutcome`] (A4) |
//! | `B` (transitions per factor) | §5.1 | [`engine::Transition`], [`engine::MoveTransition`] |
//! | `C`, `D` | §5.2-5.3 | [`maze::ln_preferences`], [`maze::prior_from`] |
//! | Eq. 3a, state estimation | §7.2(a) | [`engine::estimate_states`] |
//! | Eq. 4, expected free energy (risk + ambiguity) | §7.2(b) | [`engine::evaluate_policies`] (and the direct transcription [`engine::evaluate_policies_plain`]) |
//! | Eq. 3b-3c, policy posterior and precision | §7.2(c) | [`engine::precision_iterations`] |
//! | action selection | §7.2(d) | [`engine::Decision`] (`action_marginal`), [`dyad::DrawSource::action`] |
//! | Eq. 5, salience map and its belief attenuation | §3 | [`maze::SalienceTables`] |
//! | one agent within a trial: observe, exchange, act | §7.2, §8 | [`dyad::AgentRuntime`] |
//! | message exchange and the lock-step (Fig. S8) | §8 | [`protocol::WorldMachine`], [`protocol::SeatProtocol`], [`protocol::AgentSeat`] |
//! | trials, rebuilds, goal sampling | §9 | [`dyad::AgentSession`], [`protocol::run_trials`] |
//! | volatility factor (0.7 cap) | §10 | [`dyad::update_belief`] |
//! | who draws what (the random streams) | §11.3 | [`dyad::Stream`], [`dyad::SeededDraws`] |
//! | figures' metrics (success, strategy, KL, beliefs) | §12 | [`analysis::trial_metrics`], [`analysis::summarize`] |
//! | likelihood of a person's moves, `P(own move)` summed over §7.2(d)'s joint actions | §7.2(d), §8, §10 | [`fit::session_likelihood`], [`fit::fit`] |
//! | the same with the draws replaced by their distributions (the mean-field agent) | §7.2(a), (e), §8 | [`fit::mean_field_likelihood`], [`fit::mean_field::MeanFieldRuntime`] |
//!
//! ## Example: the Sim 2 leader's first decision (Fig. S5)
//!
//! ```
//! use interactive_inference::engine::{decide, PrecisionParams, StepInput, Workspace};
//! use interactive_inference::maze::{build_agent_model, paper_plans, AgentBuild, Goal, Maze, ModelVariant, Role, Seat};
//!
//! let maze = Maze::paper();
//! let plans = paper_plans();
//! let belief = [0.0, 0.0, 0.5, 0.5]; // red leader: RB and RR equally likely
//! let (start, partner) = (maze.grid.cell(19).unwrap(), maze.grid.cell(3).unwrap());
//! let leader = build_agent_model(
//!     &maze,
//!     &AgentBuild { seat: Seat::White, role: Role::Leader, goal: Goal::Red, build_belief: &belief,
//!                   prior_belief: &belief, own_start: start, other_start: partner,
//!                   precision: PrecisionParams::reference(64.0), plans: &plans },
//!     &ModelVariant::default(),
//! )?;
//! let state = [start.index(), leader.true_context.index(), partner.index()];
//! let input = StepInput { t: 0, observations: &[0; 4], process_state: &state, previous: None, history: &[] };
//! let d = decide(&leader.model, &input, &mut Workspace::default());
//! // Policy 21 (leader long to red, follower short) is the best plan (MODEL.md §13.1).
//! assert!((d.values[20].g + 146.732).abs() < 5e-4);
//! assert!((d.pi[20] - 0.840922).abs() < 1e-6);
//! # Ok::<(), interactive_inference::error::ModelError>(())
//! ```
//!
//! Every random draw goes through a [`dyad::DrawSource`]: [`dyad::SeededDraws`] (ChaCha20,
//! one stream per owner and run) for simulations, or the recorded draws of a golden trace
//! ([`trace::replay()`]).

#![warn(clippy::too_many_lines)]

pub mod analysis;
pub mod bag;
pub mod batch;
pub mod config;
pub mod dyad;
pub mod engine;
pub mod error;
pub mod fit;
#[doc(hidden)]
pub mod fuzzing;
pub mod interface;
pub mod maze;
pub mod nodes;
pub mod output;
pub mod plot;
pub mod protocol;
pub mod ros_args;
pub mod study;
pub mod trace;
