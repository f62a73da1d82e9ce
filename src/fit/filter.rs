//! The likelihood of a seat's recorded moves under the model (decision 0025): a particle
//! filter over the agent's private random draws. Each particle is the model agent of the
//! recorded seat ([`AgentSeat`]), fed the world's recorded states and outcomes, with its own
//! move forced to the recorded one ([`ForcedDraws`]). Per move, the probability the model
//! gives to it is the particles' weighted mean of `P(own move)`, MODEL.md §7.2(d); the
//! session's log-likelihood is the sum of their logarithms (the particle filter's estimate of
//! the marginal likelihood, unbiased in the likelihood itself).
//!
//! The particles are split into independent islands; the islands' spread gives the estimate's
//! Monte-Carlo standard error, and each island runs on its own thread. The particles share
//! one [`AgentMemos`]: particles whose draws led them to bit-identical inputs (every particle
//! at a trial's first step while their beliefs agree, resampled copies until their draws
//! part) compute their decision once, and the likelihoods of one fit share the models and the
//! policy values of the steps they have in common (decision 0026).
//!
//! Draws: fit seed `s`, ChaCha20 key `seed_from_u64(s)`; island `b` (0-based) resamples from
//! stream `(b + 1)·2³²` and its `k`-th particle (1-based, in creation order) draws from stream
//! `(b + 1)·2³² + k`. The result does not depend on the number of threads.

use super::forced_draws::{ForcedDraws, MoveChance};
use super::record::SeatRecord;
use crate::analysis::plan_classes;
use crate::dyad::{AgentMemos, Experiment, TableMemos};
use crate::error::SimError;
use crate::maze::model::factor;
use crate::maze::{Cell, Move, PlanClass};
use crate::protocol::{AgentReply, AgentSeat, StepKey};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::sync::Arc;

/// At most this many decisions are remembered per likelihood (~2 KB each).
const MEMO_CAPACITY: usize = 1 << 15;

/// At most this many models (~150 KB each) and steps' policy values (~1.5 KB each with the
/// key) are remembered per fit.
const MODELS_CAPACITY: usize = 1 << 10;
const VALUES_CAPACITY: usize = 1 << 16;

/// How the likelihood is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSettings {
    /// Particles in all (a multiple of `islands`).
    pub particles: usize,
    /// Independent islands (at least 2: their spread is the standard error).
    pub islands: usize,
    /// The fit's seed.
    pub seed: u64,
    /// Lapse rate ε: a move is the model's with probability 1 − ε, uniform otherwise.
    pub lapse: f64,
    /// How the agent's private draws are treated.
    pub method: LikelihoodMethod,
}

/// How a likelihood treats the agent's private draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LikelihoodMethod {
    /// The reference agent, its draws averaged by this particle filter (decision 0025).
    #[default]
    ParticleFilter,
    /// The deterministic mean-field agent, its draws replaced by their distributions
    /// (decision 0029, [`super::mean_field_likelihood`]); particles, islands and seed unused.
    MeanField,
}

impl LikelihoodMethod {
    /// The name `fit.json` and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            LikelihoodMethod::ParticleFilter => "particle-filter",
            LikelihoodMethod::MeanField => "mean-field",
        }
    }
}

impl Default for FilterSettings {
    fn default() -> Self {
        Self { particles: 64, islands: 8, seed: 1, lapse: 0.01, method: LikelihoodMethod::ParticleFilter }
    }
}

/// One scored move.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveScore {
    /// The step.
    pub key: StepKey,
    /// The seat's cell when it decided.
    pub cell: Cell,
    /// The recorded move.
    pub r#move: Move,
    /// The probability the model gives to it (with the lapse), given the moves before.
    pub p_move: f64,
    /// The agent's context posterior when it decided (BB, BR, RB, RR: own goal first).
    pub belief: [f64; 4],
    /// The agent's probability of following a long plan (the authors' class, MODEL.md §6.1).
    pub p_long: f64,
}

/// The likelihood of one seat's recorded moves.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionLikelihood {
    /// `Σ ln p_move`.
    pub log_likelihood: f64,
    /// Monte-Carlo standard error of `log_likelihood` (from the islands' spread).
    pub std_error: f64,
    /// Every scored move in order.
    pub moves: Vec<MoveScore>,
    /// How often an island resampled its particles.
    pub resamplings: usize,
}

/// One island's estimate at one scored move.
#[derive(Debug, Clone)]
struct IslandStep {
    key: StepKey,
    cell: Cell,
    r#move: Move,
    log_z_before: f64,
    q: f64,
    belief: [f64; 4],
    p_long: f64,
}

struct Island<'e> {
    particles: Vec<AgentSeat<'e, ForcedDraws>>,
    weights: Vec<f64>,
    resampler: ChaCha20Rng,
    base_stream: u64,
    created: u64,
    resamplings: usize,
    classes: Vec<PlanClass>,
}

fn stream(seed: u64, n: u64) -> ChaCha20Rng {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    rng.set_stream(n);
    rng
}

/// The log-likelihood of `record`'s moves under `exp`'s agent of the recorded seat.
pub fn session_likelihood(
    exp: &Experiment,
    record: &SeatRecord,
    settings: &FilterSettings,
) -> Result<SessionLikelihood, SimError> {
    session_likelihood_sharing(exp, record, settings, &table_memos())
}

/// Memos of models and policy values for the likelihoods of one fit
/// ([`session_likelihood_sharing`]).
pub fn table_memos() -> Arc<TableMemos> {
    Arc::new(TableMemos::new(MODELS_CAPACITY, VALUES_CAPACITY))
}

/// [`session_likelihood`] with the models and policy values shared through `tables` with the other
/// likelihoods of one fit: experiments that differ from `exp` only in α, β, λ, η or the lapse,
/// for the same seat (neither reads them; decision 0026). The result is the one
/// [`session_likelihood`] returns.
pub fn session_likelihood_sharing(
    exp: &Experiment,
    record: &SeatRecord,
    settings: &FilterSettings,
    tables: &Arc<TableMemos>,
) -> Result<SessionLikelihood, SimError> {
    if settings.method == LikelihoodMethod::MeanField {
        return super::mean_field_likelihood(exp, record, settings.lapse, tables);
    }
    let islands = settings.islands.max(2);
    let per_island = (settings.particles / islands).max(1);
    let moves = Arc::new(record.moves());
    let memo =
        Arc::new(AgentMemos::new((settings.particles * record.n_moves()).min(MEMO_CAPACITY), Arc::clone(tables)));
    let traces: Vec<Result<(Vec<IslandStep>, usize), SimError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..islands)
            .map(|b| {
                let (moves, memo) = (Arc::clone(&moves), Arc::clone(&memo));
                scope.spawn(move || run_island(exp, record, moves, memo, settings, b as u64, per_island))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(SimError::Draw("a filter thread panicked".into()))))
            .collect()
    });
    let mut all = Vec::with_capacity(islands);
    let mut resamplings = 0;
    for t in traces {
        let (steps, r) = t?;
        resamplings += r;
        all.push(steps);
    }
    Ok(combine(&all, resamplings))
}

/// The islands' estimates combined: at each move, each island weighs by its likelihood so far.
fn combine(islands: &[Vec<IslandStep>], resamplings: usize) -> SessionLikelihood {
    // Every island scores the same moves (they see the same inputs); take the common ones.
    let n_moves = islands.iter().map(Vec::len).min().unwrap_or(0);
    let mut moves = Vec::with_capacity(n_moves);
    let mut log_likelihood = 0.0;
    for i in 0..n_moves {
        let steps: Vec<&IslandStep> = islands.iter().map(|s| &s[i]).collect();
        let top = steps.iter().map(|s| s.log_z_before).fold(f64::NEG_INFINITY, f64::max);
        // Islands that already explain nothing weigh nothing; if none explains anything, the
        // likelihood is zero from here on.
        let omega: Vec<f64> = if top.is_finite() {
            steps.iter().map(|s| (s.log_z_before - top).exp()).collect()
        } else {
            vec![1.0; steps.len()]
        };
        let total: f64 = omega.iter().sum();
        let mean =
            |f: &dyn Fn(&IslandStep) -> f64| steps.iter().zip(&omega).map(|(s, w)| w * f(s)).sum::<f64>() / total;
        let p_move = mean(&|s| s.q);
        let mut belief = [0.0; 4];
        for (c, b) in belief.iter_mut().enumerate() {
            *b = mean(&|s| s.belief[c]);
        }
        log_likelihood += p_move.ln();
        if let Some(s) = steps.first() {
            let p_long = mean(&|s| s.p_long);
            moves.push(MoveScore { key: s.key, cell: s.cell, r#move: s.r#move, p_move, belief, p_long });
        }
    }
    let finals: Vec<f64> = islands.iter().map(|s| s.last().map_or(0.0, |l| l.log_z_before + l.q.ln())).collect();
    SessionLikelihood { log_likelihood, std_error: log_std_error(&finals), moves, resamplings }
}

/// The standard error of `ln mean(exp(z_b))` from the islands' `z_b` (delta method).
fn log_std_error(z: &[f64]) -> f64 {
    let b = z.len() as f64;
    let top = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if b < 2.0 || !top.is_finite() {
        return f64::INFINITY;
    }
    let r: Vec<f64> = z.iter().map(|v| (v - top).exp()).collect();
    let mean = r.iter().sum::<f64>() / b;
    let var = r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (b - 1.0);
    (var / b).sqrt() / mean
}

/// The policy posterior's mass on the authors' "long" plans (MODEL.md §6.1).
pub(super) fn p_long(classes: &[PlanClass], d: &crate::engine::Decision) -> f64 {
    d.allowed.iter().zip(&d.pi).filter(|(&k, _)| classes.get(k) == Some(&PlanClass::Long)).map(|(_, p)| p).sum()
}

fn run_island(
    exp: &Experiment,
    record: &SeatRecord,
    moves: Arc<std::collections::BTreeMap<StepKey, Move>>,
    memo: Arc<AgentMemos>,
    settings: &FilterSettings,
    b: u64,
    n: usize,
) -> Result<(Vec<IslandStep>, usize), SimError> {
    let base_stream = (b + 1) << 32;
    let runs = record.trials.first().zip(record.trials.last()).map_or((1, 1), |(f, l)| (f.key.run, l.key.run));
    let mut island = Island {
        particles: Vec::with_capacity(n),
        weights: vec![1.0 / n as f64; n],
        resampler: stream(settings.seed, base_stream),
        base_stream,
        created: 0,
        resamplings: 0,
        classes: plan_classes(exp, record.seat),
    };
    for _ in 0..n {
        let draws = ForcedDraws::new(island.next_stream(settings.seed), Arc::clone(&moves), settings.lapse);
        island.particles.push(AgentSeat::new(exp, record.seat, runs, draws).with_memos(Arc::clone(&memo)));
    }
    let mut steps = Vec::with_capacity(record.n_moves());
    let mut log_z = 0.0;
    for input in record.inputs() {
        if let Some(mut step) = island.feed(&input)? {
            step.log_z_before = log_z;
            log_z += step.q.ln();
            steps.push(step);
            island.resample_if_degenerate(settings.seed)?;
        }
    }
    Ok((steps, island.resamplings))
}

impl Island<'_> {
    fn next_stream(&mut self, seed: u64) -> ChaCha20Rng {
        self.created += 1;
        stream(seed, self.base_stream + self.created)
    }

    /// Feeds one input to every particle; at a scored move, reweighs them.
    fn feed(&mut self, input: &crate::protocol::SeatInput) -> Result<Option<IslandStep>, SimError> {
        let mut scored: Vec<(MoveChance, [f64; 4], f64)> = Vec::new();
        let mut at: Option<(StepKey, Cell, Move)> = None;
        for particle in &mut self.particles {
            for reply in particle.on_input(input.clone())? {
                let AgentReply::Act { action, record, .. } = reply else { continue };
                let Some(chance) = particle.draws().last().filter(|c| c.key == action.key) else { continue };
                let mut belief = [0.0; 4];
                belief.iter_mut().zip(&record.decision.posterior[factor::CONTEXT]).for_each(|(b, v)| *b = *v);
                let p_long = p_long(&self.classes, &record.decision);
                let cell = Cell::from_index(record.state[factor::OWN]);
                at = Some((action.key, cell, action.r#move));
                scored.push((chance, belief, p_long));
            }
        }
        let Some((key, cell, r#move)) = at else { return Ok(None) };
        if scored.len() != self.particles.len() {
            return Err(SimError::Draw(format!(
                "{key}: only {} of {} particles scored the move",
                scored.len(),
                self.particles.len()
            )));
        }
        let q: f64 = scored.iter().zip(&self.weights).map(|((c, ..), w)| w * c.with_lapse).sum();
        let mut belief = [0.0; 4];
        let mut p_long = 0.0;
        for ((_, b, l), w) in scored.iter().zip(&self.weights) {
            belief.iter_mut().zip(b).for_each(|(acc, v)| *acc += w * v);
            p_long += w * l;
        }
        if q > 0.0 {
            for ((c, ..), w) in scored.iter().zip(self.weights.iter_mut()) {
                *w *= c.with_lapse / q;
            }
        }
        Ok(Some(IslandStep { key, cell, r#move, log_z_before: 0.0, q, belief, p_long }))
    }

    /// Systematic resampling when the effective sample size falls below half the particles.
    fn resample_if_degenerate(&mut self, seed: u64) -> Result<(), SimError> {
        let n = self.particles.len();
        let ess = 1.0 / self.weights.iter().map(|w| w * w).sum::<f64>();
        if !ess.is_finite() || ess >= n as f64 / 2.0 {
            return Ok(());
        }
        self.resamplings += 1;
        let u0: f64 = self.resampler.random::<f64>() / n as f64;
        let mut counts = vec![0usize; n];
        let (mut cumulative, mut j) = (self.weights[0], 0);
        for i in 0..n {
            let u = u0 + i as f64 / n as f64;
            while u > cumulative && j + 1 < n {
                j += 1;
                cumulative += self.weights[j];
            }
            counts[j] += 1;
        }
        let old = std::mem::take(&mut self.particles);
        for (particle, count) in old.into_iter().zip(counts) {
            for _ in 1..count {
                let draws = particle.draws().with_rng(self.next_stream(seed));
                self.particles.push(particle.duplicate(draws));
            }
            if count > 0 {
                self.particles.push(particle);
            }
        }
        self.weights = vec![1.0 / n as f64; n];
        Ok(())
    }
}
