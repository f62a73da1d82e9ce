//! A validated experiment: the maze, both agents, the variant and the run schedule
//! (MODEL.md §9, §11). Config files parse into this type (see `config`).

use super::belief_update::BetweenTrialParams;
use crate::engine::PrecisionParams;
use crate::maze::{AgentBuild, Cell, DyadPlan, Goal, Maze, ModelVariant, Role, Seat};
use serde::Serialize;

/// One agent's fixed set-up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentSetup {
    /// Leader or follower.
    pub role: Role,
    /// Start cell.
    #[serde(serialize_with = "serialize_cell")]
    pub start: Cell,
    /// Precision prior.
    pub precision: PrecisionParams,
    /// Context belief at trial 1 (`d2`), BB, BR, RB, RR.
    pub initial_belief: [f64; 4],
}

/// What a change of mind sets the belief to (MODEL.md §9.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NewBelief {
    /// One-hot on the shared goal the agent currently does not favour (ties favour blue).
    Opposite,
    /// A fixed vector.
    Fixed([f64; 4]),
}

/// A scheduled change of mind, applied before the trial's model build.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChangeOfMind {
    /// 1-based trial.
    pub trial: usize,
    /// Whose belief.
    pub seat: Seat,
    /// The new belief.
    pub belief: NewBelief,
}

/// A complete experiment with its run plan: everything a simulation, a node or an analysis
/// needs, validated once (config files parse into it, see `config`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Experiment {
    /// Short name (e.g. `sim1_leaderless`).
    pub name: String,
    /// Base seed of the batch (decision 0002). Outputs name it beside the experiment.
    #[serde(skip)]
    pub seed: u64,
    /// Runs (repetitions) of the batch.
    #[serde(skip)]
    pub runs: usize,
    /// Maze.
    #[serde(skip)]
    pub maze: Maze,
    /// Plan library, shared by both agents.
    #[serde(skip)]
    pub plans: Vec<DyadPlan>,
    /// Agents in seat order (white, grey): one per seat of [`Experiment::seats`]. The model
    /// is dyadic; constructors refuse any other number (decision 0016).
    pub agents: Vec<AgentSetup>,
    /// The leader's goal (required when an agent leads).
    pub joint_goal: Option<Goal>,
    /// Variant switches.
    pub variant: ModelVariant,
    /// Trials per run.
    pub trials: usize,
    /// Rebuild A, C and the follower goal samples every this many trials (1, 1 + k, …).
    pub rebuild_every: usize,
    /// Between-trial rule.
    pub between_trials: BetweenTrialParams,
    /// Changes of mind.
    pub changes_of_mind: Vec<ChangeOfMind>,
}

fn serialize_cell<S: serde::Serializer>(c: &Cell, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(c.number() as u64)
}

/// Seats the model knows, in order.
const SEATS: [Seat; 2] = Seat::BOTH;

impl Experiment {
    /// The seats of this experiment, in seat order (the order of every per-seat list in
    /// messages and outputs).
    pub fn seats(&self) -> &[Seat] {
        &SEATS[..self.agents.len().min(SEATS.len())]
    }

    /// Checks that `agents` holds one setup per seat of the dyadic model.
    pub fn check_seats(agents: &[AgentSetup]) -> Result<(), String> {
        if agents.len() == SEATS.len() {
            return Ok(());
        }
        Err(format!(
            "{} agents: the model is dyadic and needs exactly {} ({}); see decision 0016 for N agents",
            agents.len(),
            SEATS.len(),
            SEATS.map(Seat::name).join(", ")
        ))
    }

    /// The setup of one seat.
    pub fn agent(&self, seat: Seat) -> &AgentSetup {
        &self.agents[seat.index()]
    }

    /// Planning horizon `T`.
    pub fn horizon(&self) -> usize {
        self.plans.first().map_or(0, |p| p.white.len())
    }

    /// The goal a leader pursues; followers get theirs by sampling.
    pub fn leader_goal(&self) -> Goal {
        self.joint_goal.unwrap_or(Goal::Red)
    }

    /// What `seat`'s model build needs, for its goal and beliefs (MODEL.md §9.1).
    pub fn agent_build<'a>(
        &'a self,
        seat: Seat,
        goal: Goal,
        build_belief: &'a [f64],
        prior_belief: &'a [f64],
    ) -> AgentBuild<'a> {
        let setup = self.agent(seat);
        AgentBuild {
            seat,
            role: setup.role,
            goal,
            build_belief,
            prior_belief,
            own_start: setup.start,
            other_start: self.agent(seat.other()).start,
            precision: setup.precision,
            plans: &self.plans,
        }
    }

    /// A trial on which models are rebuilt by schedule (1-based).
    pub fn is_scheduled_rebuild(&self, trial: usize) -> bool {
        (trial - 1).is_multiple_of(self.rebuild_every.max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maze::Grid;

    fn setup() -> AgentSetup {
        let start = Grid::paper().cell(1).unwrap();
        AgentSetup {
            role: Role::Follower,
            start,
            precision: PrecisionParams::reference(64.0),
            initial_belief: [0.25; 4],
        }
    }

    #[test]
    fn the_model_takes_exactly_two_agents_and_says_why_not_others() {
        assert!(Experiment::check_seats(&[setup(), setup()]).is_ok());
        for n in [0, 1, 3] {
            let e = Experiment::check_seats(&vec![setup(); n]).unwrap_err();
            assert!(e.contains(&format!("{n} agents")) && e.contains("dyadic") && e.contains("0016"), "{e}");
        }
    }
}
