//! Policy values (paper Eq. 4, MODEL.md §7.2(b)): `G_π = −Σ_τ Σ_g (risk + ambiguity)` over the
//! remaining horizon, transition first, then evaluation.
//!
//! The fast path exploits three kinds of sharing, all exact up to float rounding:
//! * a factor's predicted belief depends only on its own part of the controls
//!   ([`Transition::control_key`]), so beliefs live in one prefix trie per factor;
//! * likelihoods may summarise one factor's belief ([`Likelihood::summarise`]) once per trie
//!   node, leaving only cheap per-policy work;
//! * policies sharing a prefix of joint controls share its terms.
//!
//! [`evaluate_policies_plain`] is the direct transcription, kept as the reference the fast
//! path is tested against.
//!
//! [`Transition::control_key`]: super::Transition::control_key
//! [`Likelihood::summarise`]: super::Likelihood::summarise

use super::likelihood::{risk_of, Predicted};
use super::model::GenerativeModel;
use super::options::EfeTerms;
use super::values::{Beliefs, PolicyValue};

/// Reusable buffers of the policy evaluation (no allocation per node once warm).
#[derive(Debug, Default)]
pub struct Workspace {
    factors: Vec<FactorTrie>,
    /// `paths[(i * depth + d) * n_factors + f]`: node of factor `f` after `d + 1` steps of
    /// policy `i`.
    paths: Vec<u32>,
    cum_risk: Vec<f64>,
    cum_amb: Vec<f64>,
    q: Vec<Vec<f64>>,
    ones: Vec<f64>,
}

/// Predicted beliefs of one factor, as a prefix trie over its control keys.
#[derive(Debug, Default)]
struct FactorTrie {
    size: usize,
    parent: Vec<u32>,
    key: Vec<usize>,
    action: Vec<usize>,
    beliefs: Vec<f64>,
    mass: Vec<f64>,
    /// Per modality: summary length and the summaries of every node.
    summary_len: Vec<usize>,
    summaries: Vec<Vec<f64>>,
    ones_summary: Vec<Vec<f64>>,
}

impl FactorTrie {
    /// Forgets the nodes; buffers keep their capacity and are overwritten, never re-zeroed.
    fn reset(&mut self, size: usize, n_modalities: usize) {
        self.size = size;
        self.parent.clear();
        self.key.clear();
        self.action.clear();
        self.summary_len.resize(n_modalities, 0);
        self.summaries.resize_with(n_modalities, Vec::new);
        self.ones_summary.resize_with(n_modalities, Vec::new);
    }

    fn child(&mut self, parent: u32, key: usize, action: usize) -> u32 {
        // Children of a node are few; a scan beats hashing here.
        let found = (parent as usize + 1..self.parent.len()).find(|&i| self.parent[i] == parent && self.key[i] == key);
        match found {
            Some(i) => i as u32,
            None => {
                self.parent.push(parent);
                self.key.push(key);
                self.action.push(action);
                (self.parent.len() - 1) as u32
            }
        }
    }

    fn belief(&self, node: u32) -> &[f64] {
        let i = node as usize * self.size;
        &self.beliefs[i..i + self.size]
    }

    fn summary(&self, g: usize, node: u32) -> &[f64] {
        let len = self.summary_len[g];
        let i = node as usize * len;
        &self.summaries[g][i..i + len]
    }
}

/// Eq. 4 for each listed policy (indices into the table) from the current belief, at step
/// `t` (0-based).
pub fn evaluate_policies(
    model: &GenerativeModel,
    posterior: &Beliefs,
    t: usize,
    policies: &[usize],
    ws: &mut Workspace,
) -> Vec<PolicyValue> {
    let table = model.policies();
    let depth = table.horizon().saturating_sub(t);
    let n_f = model.factor_sizes().len();
    let n_g = model.likelihoods().len();
    let mut values = vec![PolicyValue { g: 0.0, risk: 0.0, ambiguity: 0.0 }; policies.len()];
    if policies.is_empty() || depth == 0 {
        return values;
    }
    build_factor_tries(model, posterior, t, policies, depth, ws);
    ws.q.resize_with(n_g, Vec::new);
    for (q, a) in ws.q.iter_mut().zip(model.likelihoods()) {
        q.resize(a.n_outcomes(), 0.0);
    }
    ws.cum_risk.clear();
    ws.cum_risk.resize(depth + 1, 0.0);
    ws.cum_amb.clear();
    ws.cum_amb.resize(depth + 1, 0.0);
    let suffix_of = |k: usize| &table.sequence(k)[t..];
    let mut order: Vec<usize> = (0..policies.len()).collect();
    order.sort_by(|&a, &b| suffix_of(policies[a]).cmp(suffix_of(policies[b])));
    let full = model.options().efe == EfeTerms::Full;
    let mut previous: Option<&[usize]> = None;
    let mut beliefs: Vec<&[f64]> = Vec::with_capacity(n_f);
    let mut masses: Vec<f64> = Vec::with_capacity(n_f);
    // `summaries[g * n_f + f]`: modality g's summary of factor f.
    let mut summaries: Vec<&[f64]> = Vec::with_capacity(n_g * n_f);
    for &i in &order {
        let suffix = suffix_of(policies[i]);
        let shared = previous.map_or(0, |p| p.iter().zip(suffix).take_while(|(a, b)| a == b).count());
        for d in shared..depth {
            let nodes = &ws.paths[(i * depth + d) * n_f..(i * depth + d + 1) * n_f];
            beliefs.clear();
            beliefs.extend(nodes.iter().zip(&ws.factors).map(|(&n, tr)| tr.belief(n)));
            masses.clear();
            masses.extend(nodes.iter().zip(&ws.factors).map(|(&n, tr)| tr.mass[n as usize]));
            summaries.clear();
            for g in 0..n_g {
                summaries.extend(nodes.iter().zip(&ws.factors).map(|(&n, tr)| tr.summary(g, n)));
            }
            let (mut risk, mut amb) = (0.0, 0.0);
            for (g, (a, q)) in model.likelihoods().iter().zip(ws.q.iter_mut()).enumerate() {
                let x = Predicted { beliefs: &beliefs, masses: &masses, summaries: &summaries[g * n_f..(g + 1) * n_f] };
                let (r, neg_entropy) = a.expected_terms(&x, &model.ln_preferences()[g], q);
                risk += r;
                if full {
                    amb -= neg_entropy;
                }
            }
            ws.cum_risk[d + 1] = ws.cum_risk[d] + risk;
            ws.cum_amb[d + 1] = ws.cum_amb[d] + amb;
        }
        let (risk, ambiguity) = (ws.cum_risk[depth], ws.cum_amb[depth]);
        values[i] = PolicyValue { g: -(risk + ambiguity), risk, ambiguity };
        previous = Some(suffix);
    }
    values
}

/// Makes `v` at least `n` long without touching the elements it keeps.
fn ensure_len<T: Copy + Default>(v: &mut Vec<T>, n: usize) {
    if v.len() < n {
        v.resize(n, T::default());
    }
}

fn build_factor_tries(
    model: &GenerativeModel,
    posterior: &Beliefs,
    t: usize,
    policies: &[usize],
    depth: usize,
    ws: &mut Workspace,
) {
    let table = model.policies();
    let sizes = model.factor_sizes();
    let n_f = sizes.len();
    let likelihoods = model.likelihoods();
    ws.factors.resize_with(n_f, FactorTrie::default);
    ensure_len(&mut ws.paths, policies.len() * depth * n_f);
    for (f, (trie, b)) in ws.factors.iter_mut().zip(model.transitions()).enumerate() {
        trie.reset(sizes[f], likelihoods.len());
        trie.parent.push(u32::MAX);
        trie.key.push(usize::MAX);
        trie.action.push(usize::MAX);
        for (i, &k) in policies.iter().enumerate() {
            let mut node = 0u32;
            for d in 0..depth {
                let u = table.action(k, t + d);
                node = trie.child(node, b.control_key(u), u);
                ws.paths[(i * depth + d) * n_f + f] = node;
            }
        }
        // Beliefs, in creation order (parents first).
        let n_nodes = trie.parent.len();
        ensure_len(&mut trie.beliefs, n_nodes * trie.size);
        trie.beliefs[..trie.size].copy_from_slice(&posterior[f]);
        ensure_len(&mut trie.mass, n_nodes);
        trie.mass[0] = crate::engine::numeric::sum(&posterior[f]);
        for node in 1..n_nodes {
            let (done, rest) = trie.beliefs.split_at_mut(node * trie.size);
            let p = trie.parent[node] as usize;
            b.propagate(trie.action[node], &done[p * trie.size..(p + 1) * trie.size], &mut rest[..trie.size]);
            trie.mass[node] = crate::engine::numeric::sum(&rest[..trie.size]);
        }
        // Summaries of every node, per modality.
        for (g, a) in likelihoods.iter().enumerate() {
            let len = a.summary_len(f);
            trie.summary_len[g] = len;
            if len == 0 {
                continue;
            }
            let linear = a.summary_is_linear(f);
            let mut all = std::mem::take(&mut trie.summaries[g]);
            ensure_len(&mut all, n_nodes * len);
            if linear {
                ws.ones.clear();
                ws.ones.resize(trie.size, 1.0);
                trie.ones_summary[g].resize(len, 0.0);
                a.summarise(f, &ws.ones, &mut trie.ones_summary[g]);
            }
            for node in 0..n_nodes {
                let (done, rest) = all.split_at_mut(node * len);
                let out = &mut rest[..len];
                let affine = (node > 0 && linear).then(|| b.identity_affine(trie.action[node])).flatten();
                match affine {
                    Some((scale, leak)) => {
                        let p = trie.parent[node] as usize;
                        let base = leak * trie.mass[p];
                        for ((o, &ps), &one) in
                            out.iter_mut().zip(&done[p * len..(p + 1) * len]).zip(&trie.ones_summary[g])
                        {
                            *o = scale * ps + base * one;
                        }
                    }
                    None => a.summarise(f, trie.belief(node as u32), out),
                }
            }
            trie.summaries[g] = all;
        }
    }
}

/// The direct transcription of MODEL.md §7.2(b): every policy, every step, full predictions.
pub fn evaluate_policies_plain(
    model: &GenerativeModel,
    posterior: &Beliefs,
    t: usize,
    policies: &[usize],
) -> Vec<PolicyValue> {
    let table = model.policies();
    policies
        .iter()
        .map(|&k| {
            let mut x = posterior.clone();
            let (mut risk, mut ambiguity) = (0.0, 0.0);
            for tau in t..table.horizon() {
                let u = table.action(k, tau);
                for (f, b) in model.transitions().iter().enumerate() {
                    let mut next = vec![0.0; x[f].len()];
                    b.propagate(u, &x[f], &mut next);
                    x[f] = next;
                }
                let refs: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
                for (a, c) in model.likelihoods().iter().zip(model.ln_preferences()) {
                    let mut q = vec![0.0; a.n_outcomes()];
                    let neg_entropy = a.predict(&refs, &mut q);
                    risk += risk_of(&q, c);
                    if model.options().efe == EfeTerms::Full {
                        ambiguity -= neg_entropy;
                    }
                }
            }
            PolicyValue { g: -(risk + ambiguity), risk, ambiguity }
        })
        .collect()
}
