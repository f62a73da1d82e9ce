//! Work remembered by its exact inputs, for many copies of one agent (a fit's particles,
//! decision 0026). [`decide`] is a pure function of the model and the step's input, and a
//! model is a pure function of what it was built from, so copies of an agent of the same
//! experiment and seat that meet bit-for-bit equal inputs compute the same result; a [`Memo`]
//! computes it once. Keys are the inputs' bits themselves (no hash stands in for equality), so
//! a remembered value is the one the computation would return.
//!
//! The memos of [`AgentMemos`] belong to one experiment and one seat: [`ModelKey`] names a
//! model only within them.

use crate::engine::{decide, Decision, GenerativeModel, StepInput, Workspace};
use crate::maze::{AgentModel, Goal, Seat};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Who decides a step: the engine directly, or through a memo.
pub trait Decider {
    /// The decision of `model` at `input`.
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Decision;
}

impl Decider for Workspace {
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Decision {
        decide(model, input, self)
    }
}

/// What a trial's model was made from, within one experiment: the seat, the goal and belief it
/// was built with (MODEL.md §9.1), and the priors it holds (the context prior changes every
/// trial).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ModelKey(Vec<u64>);

impl ModelKey {
    /// The key of a model built for `seat` with `goal` from `build_belief`, holding `ln_priors`.
    pub fn new(seat: Seat, goal: Goal, build_belief: &[f64], ln_priors: &[Vec<f64>]) -> Self {
        let mut words = Self::build(seat, goal, build_belief);
        for prior in ln_priors {
            push_floats(&mut words, prior);
        }
        Self(words)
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

/// Every bit [`decide`] reads from the input, after the model's key.
fn input_key(model: &ModelKey, input: &StepInput<'_>) -> Vec<u64> {
    let mut words = model.0.clone();
    words.push(input.t as u64);
    push_indices(&mut words, input.observations);
    push_indices(&mut words, input.process_state);
    push_indices(&mut words, input.history);
    match input.previous {
        None => words.push(u64::MAX),
        Some(previous) => {
            words.push(previous.len() as u64);
            for factor in previous {
                push_floats(&mut words, factor);
            }
        }
    }
    words
}

/// Values by their exact keys, shared between threads; at most `capacity` are kept (later ones
/// are computed and not remembered).
#[derive(Debug)]
pub struct Memo<V> {
    entries: Mutex<HashMap<Vec<u64>, V>>,
    capacity: usize,
    hits: AtomicUsize,
    misses: AtomicUsize,
}

impl<V: Clone> Memo<V> {
    /// An empty memo keeping at most `capacity` values.
    pub fn new(capacity: usize) -> Self {
        Self { entries: Mutex::new(HashMap::new()), capacity, hits: AtomicUsize::new(0), misses: AtomicUsize::new(0) }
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

    /// Values taken from the memo and values computed.
    pub fn counts(&self) -> (usize, usize) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }
}

/// A memo of decisions ([`Memo::decide`]).
pub type DecisionMemo = Memo<Decision>;

impl Memo<Decision> {
    /// The decision of `model` (named by `key`) at `input`: remembered, or computed in `ws`.
    pub fn decide(
        &self,
        key: &ModelKey,
        model: &GenerativeModel,
        input: &StepInput<'_>,
        ws: &mut Workspace,
    ) -> Decision {
        let computed: Result<Decision, std::convert::Infallible> =
            self.get_or_compute(input_key(key, input), || Ok(decide(model, input, ws)));
        match computed {
            Ok(decision) => decision,
            Err(never) => match never {},
        }
    }
}

/// The memos the copies of one agent share: its models by what they were built from, its
/// decisions by their inputs.
#[derive(Debug)]
pub struct AgentMemos {
    /// Built models (before the trial's context prior) by [`ModelKey::build`].
    pub models: Memo<AgentModel>,
    /// Decisions by model and input.
    pub decisions: DecisionMemo,
}

impl AgentMemos {
    /// Memos keeping at most `models` models and `decisions` decisions.
    pub fn new(models: usize, decisions: usize) -> Self {
        Self { models: Memo::new(models), decisions: Memo::new(decisions) }
    }
}

/// [`Decider`] through a memo, for the model named by `key`.
pub struct Memoised<'a> {
    /// The shared memo.
    pub memo: &'a DecisionMemo,
    /// The model's key.
    pub key: &'a ModelKey,
    /// Where a decision not remembered is computed.
    pub ws: &'a mut Workspace,
}

impl Decider for Memoised<'_> {
    fn decide(&mut self, model: &GenerativeModel, input: &StepInput<'_>) -> Decision {
        self.memo.decide(self.key, model, input, self.ws)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maze::{build_agent_model, paper_plans, AgentBuild, Maze, ModelVariant, Role};

    #[test]
    fn a_remembered_decision_is_the_one_decide_returns_and_other_inputs_miss() {
        let maze = Maze::paper();
        let plans = paper_plans();
        let b = [0.0, 0.0, 0.5, 0.5];
        let (own, other) = (maze.grid.cell(19).expect("cell"), maze.grid.cell(3).expect("cell"));
        let build = AgentBuild {
            seat: Seat::White,
            role: Role::Leader,
            goal: Goal::Red,
            build_belief: &b,
            prior_belief: &b,
            own_start: own,
            other_start: other,
            precision: crate::engine::PrecisionParams::reference(64.0),
            plans: &plans,
        };
        let am = build_agent_model(&maze, &build, &ModelVariant::default()).expect("model");
        let key = ModelKey::new(Seat::White, Goal::Red, &b, am.model.ln_priors());
        let memo = DecisionMemo::new(16);
        let mut ws = Workspace::default();
        let state = [own.index(), am.true_context.index(), other.index()];
        let first = StepInput { t: 0, observations: &[0; 4], process_state: &state, previous: None, history: &[] };
        let direct = decide(&am.model, &first, &mut Workspace::default());
        assert_eq!(memo.decide(&key, &am.model, &first, &mut ws), direct);
        assert_eq!(memo.decide(&key, &am.model, &first, &mut ws), direct);
        assert_eq!(memo.counts(), (1, 1));
        // Another process state and another model key are other decisions.
        let moved = [own.index(), am.true_context.index(), maze.grid.cell(4).expect("cell").index()];
        let second = StepInput { process_state: &moved, ..first };
        assert_eq!(memo.decide(&key, &am.model, &second, &mut ws), decide(&am.model, &second, &mut ws));
        let blue = ModelKey::new(Seat::White, Goal::Blue, &b, am.model.ln_priors());
        memo.decide(&blue, &am.model, &first, &mut ws);
        assert_eq!(memo.counts(), (1, 3));
        // Past its capacity the memo computes and forgets.
        let full = DecisionMemo::new(0);
        assert_eq!(full.decide(&key, &am.model, &first, &mut ws), direct);
        full.decide(&key, &am.model, &first, &mut ws);
        assert_eq!(full.counts(), (0, 2));
    }
}
