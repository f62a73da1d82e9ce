//! Work remembered by its exact inputs, for many copies of one agent (a fit's particles,
//! decision 0026). [`decide`] is a pure function of the model and the step's input, a model is
//! a pure function of what it was built from, and a step's policy values (Eq. 4) are a pure
//! function of the model's tables, the posterior and the allowed policies (not of the
//! precision prior), so copies of an agent that meet bit-for-bit equal inputs compute the same
//! result; a [`Memo`] computes it once. Keys are the inputs' bits themselves (no hash stands in
//! for equality), so a remembered value is the one the computation would return.
//!
//! Scopes: the decisions of [`AgentMemos`] belong to one experiment and one seat ([`ModelKey`]
//! names a model only within them); its [`TableMemos`] (built models, policy values) may be
//! shared by the experiments of one fit, which differ only in parameters that neither reads
//! (α, β, λ, η and the lapse; a model taken from it gets the experiment's precision prior).

use crate::engine::{
    decide, decide_with_values, evaluate_policies, Beliefs, Decision, GenerativeModel, PolicyValue, StepInput,
    Workspace,
};
use crate::maze::{AgentModel, Goal, Seat};
use rustc_hash::FxHashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Who decides a step: the engine directly, or through memos.
pub trait Decider {
    /// The decision of `model` at `input` (shared: a memo hands out the one it keeps).
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Arc<Decision>;
}

impl Decider for Workspace {
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Arc<Decision> {
        Arc::new(decide(model, input, self))
    }
}

/// What a trial's model was made from, within one experiment: the seat, the goal and belief it
/// was built with (MODEL.md §9.1; they fix its tables), and the priors it holds (the context
/// prior changes every trial).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ModelKey {
    build: Vec<u64>,
    priors: Vec<u64>,
}

impl ModelKey {
    /// The key of a model built for `seat` with `goal` from `build_belief`, holding `ln_priors`.
    pub fn new(seat: Seat, goal: Goal, build_belief: &[f64], ln_priors: &[Vec<f64>]) -> Self {
        let mut priors = Vec::new();
        for prior in ln_priors {
            push_floats(&mut priors, prior);
        }
        Self { build: Self::build(seat, goal, build_belief), priors }
    }

    /// The key of a build for `seat` with `goal` from `build_belief` (which is also the
    /// prior it is built with, MODEL.md §9.1).
    pub fn build(seat: Seat, goal: Goal, build_belief: &[f64]) -> Vec<u64> {
        let mut words = vec![seat.index() as u64, goal.index() as u64];
        push_floats(&mut words, build_belief);
        words
    }
}

/// Length-prefixed, so that different splits of the same words never collide.
fn push_floats(words: &mut Vec<u64>, values: &[f64]) {
    words.push(values.len() as u64);
    words.extend(values.iter().map(|v| v.to_bits()));
}

fn push_indices(words: &mut Vec<u64>, values: &[usize]) {
    words.push(values.len() as u64);
    words.extend(values.iter().map(|&v| v as u64));
}

/// Words [`push_beliefs`] writes.
fn beliefs_len(beliefs: &Beliefs) -> usize {
    1 + beliefs.iter().map(|f| 1 + f.len()).sum::<usize>()
}

fn push_beliefs(words: &mut Vec<u64>, beliefs: &Beliefs) {
    words.push(beliefs.len() as u64);
    for factor in beliefs {
        push_floats(words, factor);
    }
}

/// Every bit [`decide`] reads from the input, after the model's key.
fn input_key(model: &ModelKey, input: &StepInput<'_>) -> Vec<u64> {
    let len = model.build.len()
        + model.priors.len()
        + 4
        + input.observations.len()
        + input.process_state.len()
        + input.history.len()
        + input.previous.map_or(1, beliefs_len);
    let mut words = Vec::with_capacity(len);
    words.extend(&model.build);
    words.extend(&model.priors);
    words.push(input.t as u64);
    push_indices(&mut words, input.observations);
    push_indices(&mut words, input.process_state);
    push_indices(&mut words, input.history);
    match input.previous {
        None => words.push(u64::MAX),
        Some(previous) => push_beliefs(&mut words, previous),
    }
    words
}

/// Every bit [`evaluate_policies`] reads, after the tables' build: the preferences, the step,
/// the posterior and the allowed policies.
fn values_key(
    model: &ModelKey,
    ln_preferences: &[Vec<f64>],
    t: usize,
    posterior: &Beliefs,
    allowed: &[usize],
) -> Vec<u64> {
    let preferences: usize = ln_preferences.iter().map(|c| 1 + c.len()).sum();
    let len = model.build.len() + preferences + 2 + beliefs_len(posterior) + allowed.len();
    let mut words = Vec::with_capacity(len);
    words.extend(&model.build);
    for c in ln_preferences {
        push_floats(&mut words, c);
    }
    words.push(t as u64);
    push_beliefs(&mut words, posterior);
    push_indices(&mut words, allowed);
    words
}

/// Values by their exact keys, shared between threads; at most `capacity` are kept (later ones
/// are computed and not remembered).
#[derive(Debug)]
pub struct Memo<V> {
    // Keys are our own computation's bits, not input from outside: a fast hash is safe.
    entries: Mutex<FxHashMap<Vec<u64>, V>>,
    capacity: usize,
    hits: AtomicUsize,
    misses: AtomicUsize,
}

impl<V: Clone> Memo<V> {
    /// An empty memo keeping at most `capacity` values.
    pub fn new(capacity: usize) -> Self {
        Self {
            entries: Mutex::new(FxHashMap::default()),
            capacity,
            hits: AtomicUsize::new(0),
            misses: AtomicUsize::new(0),
        }
    }

    /// The value of `key`: remembered, or computed by `compute` (an error is not remembered).
    pub fn get_or_compute<E>(&self, key: Vec<u64>, compute: impl FnOnce() -> Result<V, E>) -> Result<V, E> {
        // A poisoned lock only means another thread panicked between two whole operations on
        // the map; the map itself is intact.
        let known = self.entries.lock().unwrap_or_else(|e| e.into_inner()).get(&key).cloned();
        if let Some(value) = known {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(value);
        }
        self.misses.fetch_add(1, Ordering::Relaxed);
        // Computed outside the lock: two threads may compute the same value, never a different
        // one.
        let value = compute()?;
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if entries.len() < self.capacity {
            entries.insert(key, value.clone());
        }
        Ok(value)
    }

    /// [`Memo::get_or_compute`] for a computation that cannot fail.
    pub fn get_or(&self, key: Vec<u64>, compute: impl FnOnce() -> V) -> V {
        match self.get_or_compute::<std::convert::Infallible>(key, || Ok(compute())) {
            Ok(value) => value,
            Err(never) => match never {},
        }
    }

    /// Values taken from the memo and values computed.
    pub fn counts(&self) -> (usize, usize) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }
}

/// Decisions by model and input.
pub type DecisionMemo = Memo<Arc<Decision>>;

/// Policy values by the tables' build, preferences, step, posterior and allowed policies.
pub type ValuesMemo = Memo<Vec<PolicyValue>>;

/// What does not depend on the precision prior or the between-trial update: built models
/// and policy values (see the module's scopes).
#[derive(Debug)]
pub struct TableMemos {
    /// Built models (before the trial's context prior and precision prior) by
    /// [`ModelKey::build`].
    pub models: Memo<AgentModel>,
    /// Policy values.
    pub values: ValuesMemo,
}

impl TableMemos {
    /// Memos keeping at most `models` models and `values` steps' policy values.
    pub fn new(models: usize, values: usize) -> Self {
        Self { models: Memo::new(models), values: Memo::new(values) }
    }

    /// The policy values (Eq. 4) of `model`, named by `key`, at step `t` for `posterior` and
    /// the `allowed` policies: remembered, or computed in `ws`.
    pub fn policy_values(
        &self,
        key: &ModelKey,
        model: &GenerativeModel,
        (t, posterior, allowed): (usize, &Beliefs, &[usize]),
        ws: &mut Workspace,
    ) -> Vec<PolicyValue> {
        let words = values_key(key, model.ln_preferences(), t, posterior, allowed);
        self.values.get_or(words, || evaluate_policies(model, posterior, t, allowed, ws))
    }
}

/// The memos the copies of one agent share.
#[derive(Debug)]
pub struct AgentMemos {
    /// Decisions by model and input.
    pub decisions: DecisionMemo,
    /// Models and policy values; may be shared wider (see the module's scopes).
    pub tables: Arc<TableMemos>,
}

impl AgentMemos {
    /// Memos keeping at most `decisions` decisions, with `tables`.
    pub fn new(decisions: usize, tables: Arc<TableMemos>) -> Self {
        Self { decisions: Memo::new(decisions), tables }
    }
}

/// [`Decider`] through an agent's memos, for the model named by `key`.
pub struct Memoised<'a> {
    /// The shared memos.
    pub memos: &'a AgentMemos,
    /// The model's key.
    pub key: &'a ModelKey,
    /// Where what is not remembered is computed.
    pub ws: &'a mut Workspace,
}

impl Decider for Memoised<'_> {
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Arc<Decision> {
        let Self { memos, key, ws } = self;
        memos.decisions.get_or(input_key(key, input), || {
            Arc::new(decide_with_values(model, input, &mut |posterior, allowed| {
                memos.tables.policy_values(key, model, (input.t, posterior, allowed), ws)
            }))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maze::{build_agent_model, paper_plans, AgentBuild, Maze, ModelVariant, Role};

    fn leader(alpha: f64) -> AgentModel {
        let maze = Maze::paper();
        let b = [0.0, 0.0, 0.5, 0.5];
        let build = AgentBuild {
            seat: Seat::White,
            role: Role::Leader,
            goal: Goal::Red,
            build_belief: &b,
            prior_belief: &b,
            own_start: maze.grid.cell(19).expect("cell"),
            other_start: maze.grid.cell(3).expect("cell"),
            precision: crate::engine::PrecisionParams::reference(alpha),
            plans: &paper_plans(),
        };
        build_agent_model(&maze, &build, &ModelVariant::default()).expect("model")
    }

    #[test]
    fn remembered_decisions_and_values_are_the_ones_computed_and_other_inputs_miss() {
        let (am, other_alpha) = (leader(64.0), leader(16.0));
        let b = [0.0, 0.0, 0.5, 0.5];
        let key = ModelKey::new(Seat::White, Goal::Red, &b, am.model.ln_priors());
        let tables = Arc::new(TableMemos::new(4, 16));
        let (memos, alpha_16) = (AgentMemos::new(16, tables.clone()), AgentMemos::new(16, tables.clone()));
        let values = &tables.values;
        let mut ws = Workspace::default();
        let state = [18, am.true_context.index(), 3];
        let first = StepInput { t: 0, observations: &[0; 4], process_state: &state, previous: None, history: &[] };
        let direct = decide(&am.model, &first, &mut Workspace::default());
        let mut memoised = |memos: &AgentMemos, model: &AgentModel, input: &StepInput<'_>| {
            Decision::clone(&Memoised { memos, key: &key, ws: &mut ws }.decide(&model.model, input))
        };
        assert_eq!(memoised(&memos, &am, &first), direct);
        assert_eq!(memoised(&memos, &am, &first), direct);
        assert_eq!((memos.decisions.counts(), values.counts()), ((1, 1), (0, 1)));
        // Another precision prior: another decision, the same policy values (taken from the
        // memo), and the decision is still the one computed directly.
        let direct_16 = decide(&other_alpha.model, &first, &mut Workspace::default());
        assert_ne!(direct_16, direct);
        assert_eq!(memoised(&alpha_16, &other_alpha, &first), direct_16);
        assert_eq!(values.counts(), (1, 1));
        // Another process state is another decision.
        let moved = [18, am.true_context.index(), 4];
        let second = StepInput { process_state: &moved, ..first };
        assert_eq!(memoised(&memos, &am, &second), decide(&am.model, &second, &mut Workspace::default()));
        assert_eq!(memos.decisions.counts(), (1, 2));
        // Past its capacity a memo computes and forgets.
        let full = Memo::new(0);
        assert_eq!(full.get_or(vec![1], || 7), 7);
        assert_eq!(full.get_or(vec![1], || 8), 8);
        assert_eq!(full.counts(), (0, 2));
        // Another build is another key.
        assert_ne!(ModelKey::build(Seat::White, Goal::Blue, &b), key.build);
    }
}
