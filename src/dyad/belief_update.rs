//! Between-trial update of the context beliefs (MODEL.md §10): reinforcement towards the goal
//! reached, follower resets, projection onto the admissible contexts and the 0.7 cap
//! (the paper's "volatility factor").

use crate::maze::{Context, Goal, Role};
use serde::{Deserialize, Serialize};

/// Parameters of the rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BetweenTrialParams {
    /// Reinforcement rate η.
    pub eta: f64,
    /// Cap θ on any belief component.
    pub cap: f64,
    /// A follower resets after a failure when its uniform draw exceeds this.
    pub reset_threshold: f64,
}

impl Default for BetweenTrialParams {
    fn default() -> Self {
        Self { eta: 0.5, cap: 0.7, reset_threshold: 0.7 }
    }
}

/// One agent's side of the update.
#[derive(Debug, Clone, Copy)]
pub struct AgentOutcomeView<'a> {
    /// Role.
    pub role: Role,
    /// A leader's goal (ignored for followers).
    pub goal: Goal,
    /// Belief the trial started with (`d2`).
    pub belief: &'a [f64],
    /// Context posterior at the last executed step.
    pub last_posterior: &'a [f64],
}

/// Contexts a role's belief may carry mass on.
pub fn admissible(role: Role, goal: Goal) -> [bool; 4] {
    match (role, goal) {
        (Role::Follower, _) => [true, false, false, true],
        (Role::Leader, Goal::Red) => [false, false, true, true],
        (Role::Leader, Goal::Blue) => [true, true, false, false],
    }
}

/// The reference's initial belief for a role (MODEL.md §9.3).
pub fn initial_belief(role: Role, goal: Goal) -> [f64; 4] {
    match (role, goal) {
        (Role::Follower, _) => [0.5, 0.0, 0.0, 0.5],
        (Role::Leader, Goal::Red) => [0.0, 0.0, 0.5, 0.5],
        (Role::Leader, Goal::Blue) => [0.5, 0.5, 0.0, 0.0],
    }
}

/// Applies the rule to one agent. `success` is the goal both reached, `None` on failure;
/// `reset_draw` is the agent's uniform after a failure.
pub fn update_belief(
    params: &BetweenTrialParams,
    agent: &AgentOutcomeView<'_>,
    success: Option<Goal>,
    reset_draw: Option<f64>,
) -> Vec<f64> {
    let bb = Context::BB.index();
    let rr = Context::RR.index();
    let mut e = agent.belief.to_vec();
    match success {
        Some(reached) => {
            let pos = |i: usize| agent.belief[i] > 0.0;
            let x = agent.last_posterior;
            match agent.role {
                Role::Leader => {
                    let own = agent.goal.shared_context().index();
                    if pos(own) && reached == agent.goal {
                        e[own] += params.eta * x[own];
                    } else if reached != agent.goal {
                        e = vec![1.0; 4];
                    }
                }
                Role::Follower => {
                    let (hit, miss) = match reached {
                        Goal::Blue => (bb, rr),
                        Goal::Red => (rr, bb),
                    };
                    if pos(hit) && e[hit] >= e[miss] {
                        e[hit] += params.eta * x[hit];
                    } else {
                        e = vec![1.0; 4];
                    }
                }
            }
            let total: f64 = e.iter().sum();
            e.iter_mut().for_each(|v| *v /= total);
        }
        None => {
            if agent.role == Role::Follower && reset_draw.is_some_and(|r| r > params.reset_threshold) {
                e = vec![0.25; 4];
            }
        }
    }
    project_and_cap(params.cap, admissible(agent.role, agent.goal), e)
}

/// Zeroes inadmissible contexts, renormalises, and caps the largest component at `cap`,
/// handing the excess to the other admissible ones.
fn project_and_cap(cap: f64, admissible: [bool; 4], mut e: Vec<f64>) -> Vec<f64> {
    for (v, ok) in e.iter_mut().zip(admissible) {
        if !ok {
            *v = 0.0;
        }
    }
    let total: f64 = e.iter().sum();
    e.iter_mut().for_each(|v| *v /= total);
    if let Some(j) = (0..4).find(|&j| e[j] > cap) {
        let receivers: Vec<usize> = (0..4).filter(|&i| admissible[i] && i != j && e[i] <= cap).collect();
        if !receivers.is_empty() {
            let share = (e[j] - cap) / receivers.len() as f64;
            for i in receivers {
                e[i] += share;
            }
            e[j] = cap;
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn follower(belief: &[f64], x: &[f64]) -> Vec<f64> {
        let view = AgentOutcomeView { role: Role::Follower, goal: Goal::Blue, belief, last_posterior: x };
        update_belief(&BetweenTrialParams::default(), &view, Some(Goal::Blue), None)
    }

    #[test]
    fn follower_sequence_of_model_md_10() {
        let b1 = follower(&[0.5, 0.0, 0.0, 0.5], &[1.0, 0.0, 0.0, 0.0]);
        assert!((b1[0] - 2.0 / 3.0).abs() < 1e-12 && (b1[3] - 1.0 / 3.0).abs() < 1e-12);
        let b2 = follower(&b1, &[1.0, 0.0, 0.0, 0.0]);
        assert!((b2[0] - 0.7).abs() < 1e-12 && (b2[3] - 0.3).abs() < 1e-12);
        assert_eq!(follower(&b2, &[1.0, 0.0, 0.0, 0.0]), b2);
    }

    #[test]
    fn contradicted_follower_resets_and_red_leader_caps() {
        // Belief favours red but the dyad succeeded on blue: back to 50/50.
        let b = follower(&[0.3, 0.0, 0.0, 0.7], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(b, vec![0.5, 0.0, 0.0, 0.5]);
        let leader = AgentOutcomeView {
            role: Role::Leader,
            goal: Goal::Red,
            belief: &[0.0, 0.0, 0.5, 0.5],
            last_posterior: &[0.0, 0.0, 0.0, 1.0],
        };
        let p = BetweenTrialParams::default();
        let l1 = update_belief(&p, &leader, Some(Goal::Red), None);
        assert!((l1[3] - 2.0 / 3.0).abs() < 1e-12);
        let l2 = update_belief(&p, &AgentOutcomeView { belief: &l1, ..leader }, Some(Goal::Red), None);
        assert!((l2[3] - 0.7).abs() < 1e-12 && (l2[2] - 0.3).abs() < 1e-12);
    }

    #[test]
    fn failure_resets_only_followers_above_threshold() {
        let p = BetweenTrialParams::default();
        let view = AgentOutcomeView {
            role: Role::Follower,
            goal: Goal::Blue,
            belief: &[0.7, 0.0, 0.0, 0.3],
            last_posterior: &[1.0, 0.0, 0.0, 0.0],
        };
        assert_eq!(update_belief(&p, &view, None, Some(0.71)), vec![0.5, 0.0, 0.0, 0.5]);
        assert_eq!(update_belief(&p, &view, None, Some(0.69)), vec![0.7, 0.0, 0.0, 0.3]);
        let leader = AgentOutcomeView { role: Role::Leader, goal: Goal::Red, belief: &[0.0, 0.0, 0.3, 0.7], ..view };
        assert_eq!(update_belief(&p, &leader, None, Some(0.99)), vec![0.0, 0.0, 0.3, 0.7]);
    }
}
