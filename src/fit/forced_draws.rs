//! The draws of a fitted agent (one particle of the filter, `fit::filter`): the agent's own
//! move is the recorded one, and every other draw of the agent (a follower's goal, the
//! exchange resample, the joint action's predicted partner component, the private states and
//! observations, the failure-reset uniform) comes from the particle's own ChaCha20 stream, as
//! in a simulation (decision 0025).

use crate::dyad::DrawSource;
use crate::engine::numeric::first_index_below_cumsum;
use crate::error::SimError;
use crate::maze::{JointAction, Move, Seat, N_MOVES};
use crate::protocol::{StepKey, TrialKey};
use rand::Rng;
use rand_chacha::ChaCha20Rng;
use std::collections::BTreeMap;
use std::sync::Arc;

/// How likely the agent was to make the recorded move at one decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveChance {
    /// The step decided.
    pub key: StepKey,
    /// The model's probability of the recorded own move: the action marginal summed over
    /// the joint actions with that own component, plus the mass it lacks when the default
    /// action (the all-wait one) has that component (MODEL.md §7.2(d)).
    pub model: f64,
    /// With the lapse: `(1 − ε)·model + ε/5`.
    pub with_lapse: f64,
}

/// One particle's draws.
#[derive(Debug, Clone)]
pub struct ForcedDraws {
    rng: ChaCha20Rng,
    moves: Arc<BTreeMap<StepKey, Move>>,
    lapse: f64,
    at: TrialKey,
    last: Option<MoveChance>,
}

impl ForcedDraws {
    /// Draws from `rng`, the recorded `moves` forced, with lapse rate `lapse` in [0, 1].
    pub fn new(rng: ChaCha20Rng, moves: Arc<BTreeMap<StepKey, Move>>, lapse: f64) -> Self {
        Self { rng, moves, lapse, at: TrialKey::new(1, 1), last: None }
    }

    /// The same recorded moves, drawing from `rng` (a resampled copy's own stream).
    pub fn with_rng(&self, rng: ChaCha20Rng) -> Self {
        Self { rng, moves: Arc::clone(&self.moves), lapse: self.lapse, at: self.at, last: self.last }
    }

    /// The chance of the recorded move at the last decision (`None` where no move was
    /// recorded, as at a step the seat did not answer).
    pub fn last(&self) -> Option<MoveChance> {
        self.last
    }

    fn categorical(&mut self, p: &[f64]) -> usize {
        let r: f64 = self.rng.random();
        first_index_below_cumsum(p, r).or_else(|| p.iter().rposition(|&v| v > 0.0)).unwrap_or(0)
    }

    /// The joint action with own component `own`: its partner component drawn from
    /// [`partner_given_own`].
    fn joint_with_own(&mut self, p: &[f64], own: Move, mass: f64) -> usize {
        let with = |other: usize| JointAction { own, other: Move::ALL[other] }.index();
        match partner_given_own(p, own, mass) {
            Some(partner) => with(self.categorical(&partner)),
            None => JointAction { own, other: Move::Wait }.index(),
        }
    }
}

/// The partner component of a joint action whose own component is `own` (`mass` its
/// probability under the action marginal `p`): the marginal restricted to `own`; where the
/// model gives `own` no mass (the person did what the agent would not), the marginal's
/// partner part; `None` (the partner waits) when that is empty too.
pub fn partner_given_own(p: &[f64], own: Move, mass: f64) -> Option<[f64; N_MOVES]> {
    let with = |other: usize| JointAction { own, other: Move::ALL[other] }.index();
    let mut partner = [0.0; N_MOVES];
    if mass > 0.0 {
        for (o, v) in partner.iter_mut().enumerate() {
            *v = p.get(with(o)).copied().unwrap_or(0.0) / mass;
        }
        return Some(partner);
    }
    for (u, &pu) in p.iter().enumerate() {
        if let Some(j) = JointAction::from_index(u) {
            partner[j.other.index()] += pu;
        }
    }
    let total: f64 = partner.iter().sum();
    if total <= 0.0 {
        return None;
    }
    partner.iter_mut().for_each(|v| *v /= total);
    Some(partner)
}

/// The model's probability of the recorded own move `own` under the action marginal `p`,
/// with the mass the marginal lacks given to `default` (the all-wait action; all of it when
/// no policy is allowed, MODEL.md §7.2(d)).
pub fn model_move_probability(p: &[f64], own: Move, default: usize) -> f64 {
    let mass = own_move_probability(p, own);
    let missing = (1.0 - p.iter().sum::<f64>()).max(0.0);
    let default_is_own = JointAction::from_index(default).is_some_and(|j| j.own == own);
    (mass + if default_is_own { missing } else { 0.0 }).clamp(0.0, 1.0)
}

/// `(1 − ε)·p + ε/5`: a move is the model's with probability `1 − ε`, uniform otherwise.
pub fn with_lapse(model: f64, lapse: f64) -> f64 {
    (1.0 - lapse) * model + lapse / N_MOVES as f64
}

/// The model's probability of own move `own` under the action marginal `p`.
pub fn own_move_probability(p: &[f64], own: Move) -> f64 {
    p.iter()
        .enumerate()
        .filter(|&(u, _)| JointAction::from_index(u).is_some_and(|j| j.own == own))
        .map(|(_, &v)| v)
        .sum()
}

impl DrawSource for ForcedDraws {
    fn begin_run(&mut self, run: usize) -> Result<(), SimError> {
        self.at = TrialKey::new(run as u32, self.at.trial);
        Ok(())
    }
    fn begin_trial(&mut self, trial: usize) -> Result<(), SimError> {
        self.at = TrialKey::new(self.at.run, trial as u32);
        Ok(())
    }
    fn goal(&mut self, _seat: Seat, belief: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(belief))
    }
    fn exchange(&mut self, _seat: Seat, _t: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn action(&mut self, _seat: Seat, t: usize, p: &[f64], default: usize) -> Result<usize, SimError> {
        let key = StepKey { trial: self.at, step: t as u32 + 1 };
        let Some(&own) = self.moves.get(&key) else {
            self.last = None;
            let r: f64 = self.rng.random();
            return Ok(first_index_below_cumsum(p, r).unwrap_or(default));
        };
        let mass = own_move_probability(p, own);
        let default_is_own = JointAction::from_index(default).is_some_and(|j| j.own == own);
        let model = model_move_probability(p, own, default);
        self.last = Some(MoveChance { key, model, with_lapse: with_lapse(model, self.lapse) });
        if default_is_own && mass <= 0.0 {
            return Ok(default);
        }
        Ok(self.joint_with_own(p, own, mass))
    }
    fn state(&mut self, _seat: Seat, _t: usize, _factor: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn observation(&mut self, _seat: Seat, _t: usize, _modality: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn reset_uniform(&mut self, _seat: Seat) -> Result<f64, SimError> {
        Ok(self.rng.random())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn draws(moves: &[(u32, Move)], lapse: f64) -> ForcedDraws {
        let map = moves.iter().map(|&(step, m)| (StepKey { trial: TrialKey::new(1, 1), step }, m)).collect();
        ForcedDraws::new(ChaCha20Rng::seed_from_u64(3), Arc::new(map), lapse)
    }

    #[test]
    fn the_recorded_move_is_played_and_its_probability_is_the_marginal_over_partner_moves() {
        let mut d = draws(&[(1, Move::Up)], 0.0);
        let mut p = vec![0.0; 25];
        p[JointAction { own: Move::Up, other: Move::Left }.index()] = 0.2;
        p[JointAction { own: Move::Up, other: Move::Wait }.index()] = 0.1;
        p[JointAction { own: Move::Down, other: Move::Wait }.index()] = 0.7;
        for _ in 0..50 {
            let u = d.action(Seat::White, 0, &p, 24).unwrap();
            let j = JointAction::from_index(u).unwrap();
            assert_eq!(j.own, Move::Up);
            assert!(j.other == Move::Left || j.other == Move::Wait);
            let chance = d.last().unwrap();
            assert!((chance.model - 0.3).abs() < 1e-15 && chance.with_lapse == chance.model);
        }
    }

    #[test]
    fn a_move_the_model_excludes_gets_the_lapse_and_is_still_played() {
        let mut d = draws(&[(1, Move::Right)], 0.05);
        let mut p = vec![0.0; 25];
        p[JointAction { own: Move::Down, other: Move::Up }.index()] = 1.0;
        let j = JointAction::from_index(d.action(Seat::White, 0, &p, 24).unwrap()).unwrap();
        assert_eq!(j, JointAction { own: Move::Right, other: Move::Up }, "the partner part keeps its marginal");
        assert!((d.last().unwrap().with_lapse - 0.01).abs() < 1e-15);
        // With no policy allowed the marginal is empty and the agent waits: a recorded wait
        // is certain, any other move a lapse.
        let empty = vec![0.0; 25];
        let mut waits = draws(&[(1, Move::Wait), (2, Move::Up)], 0.05);
        assert_eq!(waits.action(Seat::White, 0, &empty, 24).unwrap(), 24);
        assert!((waits.last().unwrap().model - 1.0).abs() < 1e-15);
        waits.action(Seat::White, 1, &empty, 24).unwrap();
        assert_eq!(waits.last().unwrap().model, 0.0);
        // A step with no recorded move is drawn as in a simulation and not scored.
        assert!(d.action(Seat::White, 1, &p, 24).is_ok() && d.last().is_none());
    }
}
