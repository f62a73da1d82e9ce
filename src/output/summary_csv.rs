//! `summary.csv` and the readable table of `summarize`.

use crate::analysis::summary::{block_mean, RunSummary, TrialSummary};
use std::fmt::Write as _;

/// CSV text of the per-trial series.
pub fn csv(summaries: &[TrialSummary]) -> String {
    let mut s = String::from(
        "trial,runs,success,red,blue,fail,white_long,grey_long,white_perimeter,grey_perimeter,\
kl_mean,kl_trimmed_mean,kl_trimmed_band,white_b1,white_b2,white_b3,white_b4,grey_b1,grey_b2,grey_b3,grey_b4,\
white_entropy,grey_entropy,white_p_long,grey_p_long,white_best_long_g_mean,white_best_long_g_std,\
white_best_short_g_mean,white_best_short_g_std\n",
    );
    for t in summaries {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.trial,
            t.runs,
            t.success,
            t.red,
            t.blue,
            t.fail,
            t.long[0],
            t.long[1],
            t.perimeter[0],
            t.perimeter[1],
            t.kl_mean,
            t.kl_trimmed_mean,
            t.kl_trimmed_band
        );
        for p in &t.prior {
            for b in p {
                let _ = write!(s, ",{b}");
            }
        }
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{},{},{}",
            t.entropy[0],
            t.entropy[1],
            t.p_long[0],
            t.p_long[1],
            t.white_best_long_g.0,
            t.white_best_long_g.1,
            t.white_best_short_g.0,
            t.white_best_short_g.1
        );
    }
    s
}

/// A fixed-width table for the terminal, with block means and per-run statistics.
pub fn table(summaries: &[TrialSummary], runs: &[RunSummary]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>5} {:>4} {:>7} {:>5} {:>5} {:>5} {:>7} {:>7} {:>9} {:>9} {:>22} {:>22} {:>6} {:>6}",
        "trial",
        "runs",
        "success",
        "red",
        "blue",
        "fail",
        "W_long",
        "G_long",
        "KL_mean",
        "KL_trim",
        "white_prior(BB..RR)",
        "grey_prior(BB..RR)",
        "H_w",
        "H_g"
    );
    for t in summaries {
        let b = |p: &[f64; 4]| format!("{:.2}/{:.2}/{:.2}/{:.2}", p[0], p[1], p[2], p[3]);
        let _ =
            writeln!(
            s,
            "{:>5} {:>4} {:>7.3} {:>5.2} {:>5.2} {:>5.2} {:>7.2} {:>7.2} {:>9.4} {:>9.4} {:>22} {:>22} {:>6.3} {:>6.3}",
            t.trial, t.runs, t.success, t.red, t.blue, t.fail, t.long[0], t.long[1], t.kl_mean,
            t.kl_trimmed_mean, b(&t.prior[0]), b(&t.prior[1]), t.entropy[0], t.entropy[1]
        );
    }
    let last = summaries.last().map_or(0, |t| t.trial);
    let _ = writeln!(s, "\nblock means (trials weighted equally):");
    for (a, b) in [(1, 5), (6, 15), (16, last.max(16))] {
        if a > last {
            continue;
        }
        let _ = writeln!(
            s,
            "  trials {a:>2}-{:<3} success {:.3}  white long {:.3}  white perimeter {:.3}  grey long {:.3}  KL mean {:.4}  KL trimmed {:.4}  white P(long) t=1 {:.3}",
            b.min(last),
            block_mean(summaries, a, b, |t| t.success),
            block_mean(summaries, a, b, |t| t.long[0]),
            block_mean(summaries, a, b, |t| t.perimeter[0]),
            block_mean(summaries, a, b, |t| t.long[1]),
            block_mean(summaries, a, b, |t| t.kl_mean),
            block_mean(summaries, a, b, |t| t.kl_trimmed_mean),
            block_mean(summaries, a, b, |t| t.p_long[0]),
        );
    }
    let n = runs.len().max(1) as f64;
    let switches: usize = runs.iter().map(|r| r.colour_switches).sum();
    let _ = writeln!(
        s,
        "\nruns: {}  successes red {} / blue {}  colour switches per run {:.2}  runs without a switch {}",
        runs.len(),
        runs.iter().map(|r| r.red).sum::<usize>(),
        runs.iter().map(|r| r.blue).sum::<usize>(),
        switches as f64 / n,
        runs.iter().filter(|r| r.colour_switches == 0).count()
    );
    let unclassed: usize = summaries.iter().map(|t| t.unclassed).sum();
    if unclassed > 0 {
        let _ = writeln!(
            s,
            "{unclassed} trials failed for a reason (a seat did not answer): no path class or beliefs, left out of the path shares and belief means"
        );
    }
    s
}
