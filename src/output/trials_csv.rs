//! `trials.csv`: one row per run and trial.

use crate::analysis::metrics::{AgentMetrics, TrialMetrics};
use crate::analysis::summary::TrialRow;
use std::fmt::Write as _;

/// Column names, in order.
pub const HEADER: &[&str] = &[
    "run",
    "trial",
    "outcome",
    "t_end",
    "white_path",
    "grey_path",
    "white_class",
    "grey_class",
    "white_perimeter",
    "grey_perimeter",
    "white_goal",
    "grey_goal",
    "kl_step2",
    "kl_prior",
    "white_b1",
    "white_b2",
    "white_b3",
    "white_b4",
    "white_entropy",
    "grey_b1",
    "grey_b2",
    "grey_b3",
    "grey_b4",
    "grey_entropy",
    "white_p_long",
    "grey_p_long",
    "white_best_long_g",
    "white_best_short_g",
    "grey_best_long_g",
    "grey_best_short_g",
];

/// The header line with newline.
pub fn header_line() -> String {
    let mut s = HEADER.join(",");
    s.push('\n');
    s
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| x.to_string())
}

fn path(a: &AgentMetrics) -> String {
    a.path.iter().map(|c| c.number().to_string()).collect::<Vec<_>>().join("-")
}

/// One row with newline. Floats use Rust's shortest round-trip form, so the text is a pure
/// function of the values.
pub fn row_line(m: &TrialMetrics) -> String {
    let [w, g] = &m.agents;
    let mut s = String::new();
    let class = |a: &AgentMetrics| if m.unplayed { "" } else { a.class.name() };
    let _ = write!(
        s,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},",
        m.run,
        m.trial,
        m.outcome,
        m.t_end,
        path(w),
        path(g),
        class(w),
        class(g),
        w.perimeter,
        g.perimeter,
        w.goal,
        g.goal,
        opt(m.kl_step2),
    );
    if m.unplayed {
        // No beliefs: 1 KL, 2 × (4 beliefs + entropy), 2 P(long), 4 best values.
        s.push_str(&",".repeat(16));
        s.push('\n');
        return s;
    }
    let _ = write!(s, "{}", m.kl_prior);
    for a in [w, g] {
        for b in a.prior {
            let _ = write!(s, ",{b}");
        }
        let _ = write!(s, ",{}", a.entropy_bits);
    }
    let _ = write!(s, ",{},{}", w.first_p_long, g.first_p_long);
    for a in [w, g] {
        let _ = write!(s, ",{},{}", opt(a.best_long_g), opt(a.best_short_g));
    }
    s.push('\n');
    s
}

/// Parses `trials.csv` text into summary rows; errors name the line and column.
pub fn parse(text: &str, file: &str) -> Result<Vec<TrialRow>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or_else(|| format!("{file}: empty"))?.split(',').collect();
    let col =
        |name: &str| header.iter().position(|h| *h == name).ok_or_else(|| format!("{file}: missing column `{name}`"));
    let idx: Vec<usize> = HEADER.iter().map(|h| col(h)).collect::<Result<_, _>>()?;
    let at = |name: &str| idx[HEADER.iter().position(|h| *h == name).unwrap_or(0)];
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let lineno = n + 2;
        let get = |name: &str| -> Result<&str, String> {
            cells.get(at(name)).copied().ok_or_else(|| format!("{file}:{lineno}: missing `{name}`"))
        };
        // An empty value: a trial that failed for a reason carries no beliefs.
        let num = |name: &str| -> Result<f64, String> {
            match get(name)? {
                "" => Ok(f64::NAN),
                v => v.parse::<f64>().map_err(|_| format!("{file}:{lineno}: `{name}` = {v:?} is not a number")),
            }
        };
        let opt_num = |name: &str| -> Result<Option<f64>, String> {
            if get(name)?.is_empty() {
                Ok(None)
            } else {
                num(name).map(Some)
            }
        };
        let int = |name: &str| -> Result<usize, String> {
            let v = get(name)?;
            v.parse::<usize>().map_err(|_| format!("{file}:{lineno}: `{name}` = {v:?} is not a count"))
        };
        let flag = |name: &str| -> Result<bool, String> {
            match get(name)? {
                "true" => Ok(true),
                "false" => Ok(false),
                v => Err(format!("{file}:{lineno}: `{name}` = {v:?} is not true/false")),
            }
        };
        let class = |name: &str| -> Result<Option<bool>, String> {
            match get(name)? {
                "long" => Ok(Some(true)),
                "short" => Ok(Some(false)),
                "" => Ok(None),
                v => Err(format!("{file}:{lineno}: `{name}` = {v:?} is not long/short (or empty)")),
            }
        };
        let outcome = get("outcome")?;
        if !["red", "blue", "fail"].contains(&outcome) {
            return Err(format!("{file}:{lineno}: `outcome` = {outcome:?} is not red/blue/fail"));
        }
        let prior = |seat: &str| -> Result<[f64; 4], String> {
            Ok([
                num(&format!("{seat}_b1"))?,
                num(&format!("{seat}_b2"))?,
                num(&format!("{seat}_b3"))?,
                num(&format!("{seat}_b4"))?,
            ])
        };
        rows.push(TrialRow {
            run: int("run")?,
            trial: int("trial")?,
            outcome: outcome.to_string(),
            long: [class("white_class")?, class("grey_class")?],
            perimeter: [flag("white_perimeter")?, flag("grey_perimeter")?],
            kl_step2: opt_num("kl_step2")?,
            prior: [prior("white")?, prior("grey")?],
            entropy: [num("white_entropy")?, num("grey_entropy")?],
            p_long: [num("white_p_long")?, num("grey_p_long")?],
            white_best: [opt_num("white_best_long_g")?, opt_num("white_best_short_g")?],
        });
    }
    Ok(rows)
}
