//! Statistical claims of MODEL.md §16, each over 100 runs × 30 trials (seed 100, as in the
//! shipped configs).
//!
//! Tolerances. The §16 numbers come from only 10 (trials 1-10) and 8 (trials 11-30) Octave
//! repetitions, so they carry about ±0.15 per trial and ±0.05 per block of Monte-Carlo error;
//! ours, with 100 runs, about ±0.05 per trial and ±0.02-0.03 per block. Bounds are therefore set
//! at the claim's qualitative threshold (e.g. "at least 90 %") or, for comparisons, at a margin
//! of about 2-3 combined standard errors, never at our own observed values.

mod common;

use interactive_inference::analysis::{block_mean, run_summaries, summarize, RunSummary, TrialRow, TrialSummary};
use interactive_inference::analysis::{plan_classes, trial_metrics};
use interactive_inference::batch::run_batch;
use interactive_inference::config;
use interactive_inference::maze::Seat;
use interactive_inference::output::trials_csv;
use std::sync::OnceLock;

struct Study {
    trials: Vec<TrialSummary>,
    runs: Vec<RunSummary>,
    rows: Vec<TrialRow>,
}

fn run(file: &str) -> Study {
    let cfg = config::load(&common::config(file)).expect("config");
    let exp = &cfg.experiment;
    assert_eq!((cfg.experiment.runs, exp.trials), (100, 30), "{file}: the claims are stated for 100 × 30");
    let classes = [plan_classes(exp, Seat::White), plan_classes(exp, Seat::Grey)];
    let csv: String = run_batch(
        exp,
        |r, recs| recs.iter().map(|t| trials_csv::row_line(&trial_metrics(exp, r, t, &classes))).collect::<String>(),
        || {},
    )
    .expect("batch runs")
    .concat();
    let rows = trials_csv::parse(&(trials_csv::header_line() + &csv), file).expect("csv parses");
    assert_eq!(rows.len(), 3000);
    Study { trials: summarize(&rows), runs: run_summaries(&rows), rows }
}

macro_rules! study {
    ($name:ident, $file:expr) => {
        fn $name() -> &'static Study {
            static S: OnceLock<Study> = OnceLock::new();
            S.get_or_init(|| run($file))
        }
    };
}
study!(sim1, "sim1_leaderless.yaml");
study!(rl, "sim1_no_interactive_inference.yaml");
study!(sim2, "sim2_leader_red.yaml");
study!(sim2_blue, "sim2_leader_blue.yaml");
study!(kl, "sim2_no_epistemic.yaml");

fn block(s: &Study, a: usize, b: usize, f: impl Fn(&TrialSummary) -> f64) -> f64 {
    block_mean(&s.trials, a, b, f)
}

#[test]
fn sim1_dyads_coordinate_on_one_colour_and_align_beliefs() {
    let s = sim1();
    let late = block(s, 6, 30, |t| t.success);
    assert!(late >= 0.90, "success over trials 6-30 = {late} (§16: 1.00 / 0.98)");
    let early = block(s, 1, 5, |t| t.success);
    assert!((0.6..0.98).contains(&early), "success over trials 1-5 = {early} (§16: 0.84)");
    // Across runs both colours occur (147 red vs 103 blue in Octave).
    let (red, blue): (usize, usize) = (s.runs.iter().map(|r| r.red).sum(), s.runs.iter().map(|r| r.blue).sum());
    let red_share = red as f64 / (red + blue) as f64;
    assert!((0.3..0.7).contains(&red_share), "red share of successes {red_share}");
    // Within a run the dyad keeps its colour (0.1 switches per run in Octave).
    let switches = s.runs.iter().map(|r| r.colour_switches).sum::<usize>() as f64 / s.runs.len() as f64;
    assert!(switches <= 0.5, "colour switches per run {switches}");
    // Beliefs reach the 0.7 cap (0.881 bits) and KL vanishes.
    let h = block(s, 16, 30, |t| t.entropy[0].max(t.entropy[1]));
    assert!(h < 0.9, "late prior entropy {h}");
    let kl_late = block(s, 16, 30, |t| t.kl_trimmed_mean);
    let kl_early = block(s, 2, 4, |t| t.kl_trimmed_mean);
    assert!(kl_late < 0.05 && kl_late < 0.2 * kl_early, "KL late {kl_late}, trials 2-4 {kl_early}");
    // Mostly pragmatic: white long ≈ 20 %, grey ≈ 6 %.
    let white_long = block(s, 1, 30, |t| t.long[0]);
    let grey_long = block(s, 1, 30, |t| t.long[1]);
    assert!((0.08..0.35).contains(&white_long), "white long {white_long}");
    assert!(grey_long < 0.15, "grey long {grey_long}");
}

#[test]
fn without_interactive_inference_success_stays_low_and_colours_keep_switching() {
    let (s, base) = (rl(), sim1());
    let all = block(s, 1, 30, |t| t.success);
    let all_sim1 = block(base, 1, 30, |t| t.success);
    assert!(all < all_sim1 - 0.15, "RL success {all} vs Sim 1 {all_sim1} (§16: 0.71 vs 0.97)");
    let (early, late) = (block(s, 1, 5, |t| t.success), block(s, 16, 30, |t| t.success));
    assert!(late < 0.85 && (late - early).abs() < 0.15, "no improvement: {early} -> {late}");
    let switches = s.runs.iter().map(|r| r.colour_switches).sum::<usize>() as f64 / s.runs.len() as f64;
    assert!(switches >= 5.0, "colour switches per run {switches} (§16: ≈ 12)");
    // The first-step posterior is the same in every trial (flat cue): P(long) = 0.468193; only
    // the context prior moves it, through the ~1e-6 leak of A4 into contexts 2 and 3.
    let worst = s.rows.iter().map(|r| (r.p_long[0] - 0.468193).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-4, "white first-step P(long) deviates by {worst}");
    let h = block(s, 1, 30, |t| t.entropy[0]);
    assert!(h > 0.93, "white prior entropy {h} (§16: 0.966)");
}

#[test]
fn sim2_red_leader_signals_early_and_the_dyad_always_lands_on_red() {
    let s = sim2();
    assert_eq!(s.runs.iter().map(|r| r.blue).sum::<usize>(), 0, "a success on blue");
    let long12 = block(s, 1, 2, |t| t.long[0]);
    assert!(long12 >= 0.8, "leader long over trials 1-2 = {long12} (§16: 0.8, 1.0)");
    let long_late = block(s, 16, 30, |t| t.long[0]);
    assert!((0.35..0.8).contains(&long_late), "leader long over 16-30 = {long_late} (§16: 0.62)");
    let (t1, mid) = (s.trials[0].success, block(s, 6, 15, |t| t.success));
    assert!(block(s, 6, 30, |t| t.success) >= 0.9 && t1 < mid - 0.2, "success {t1} -> {mid}");
    let (kl1, kl_late) = (s.trials[0].kl_trimmed_mean, block(s, 16, 30, |t| t.kl_trimmed_mean));
    assert!(kl1 > 2.0 && kl_late < 0.1, "KL {kl1} -> {kl_late} (§16: 3.83 -> 0.008)");
    let cap = block(s, 16, 30, |t| t.prior[0][3]);
    assert!((0.65..=0.7 + 1e-12).contains(&cap), "leader belief in RR late {cap} (cap 0.7)");
    assert!(block(s, 1, 30, |t| t.long[1]) < 0.15, "follower mostly pragmatic");
    let p_cap = block(s, 16, 30, |t| t.p_long[0]);
    assert!((0.45..0.6).contains(&p_cap), "first-step P(long) at the cap {p_cap} (§13.2: 0.511)");
}

#[test]
fn sim2_blue_leader_is_the_mirror_image() {
    let s = sim2_blue();
    assert_eq!(s.runs.iter().map(|r| r.red).sum::<usize>(), 0, "a success on red");
    assert!(block(s, 1, 2, |t| t.long[0]) >= 0.8);
    assert!(block(s, 6, 30, |t| t.success) >= 0.9);
}

#[test]
fn without_the_epistemic_term_coordination_is_slower_but_reaches_the_plateau() {
    let (s, base) = (kl(), sim2());
    let (early, early2) = (block(s, 1, 5, |t| t.success), block(base, 1, 5, |t| t.success));
    assert!(early < early2 - 0.05, "trials 1-5: {early} vs Sim 2 {early2} (§16: 0.56 vs 0.72)");
    assert!(block(s, 16, 30, |t| t.success) >= 0.9, "same plateau");
    let kl_early = block(s, 1, 5, |t| t.kl_trimmed_mean);
    assert!(kl_early > block(base, 1, 5, |t| t.kl_trimmed_mean), "alignment slower");
    let (per, per2) = (block(s, 6, 15, |t| t.perimeter[0]), block(base, 6, 15, |t| t.perimeter[0]));
    assert!(per > per2 + 0.15, "leader perimeter 6-15 {per} vs {per2} (§16: 0.88 vs 0.56)");
    assert!(block(s, 1, 30, |t| t.long[1]) > 0.3, "follower goes long much more often");
    let p_cap = block(s, 16, 30, |t| t.p_long[0]);
    assert!((0.75..0.9).contains(&p_cap), "first-step P(long) at the cap {p_cap} (§16: 0.83)");
}
