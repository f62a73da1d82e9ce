use anyhow::Context as _;
use interactive_inference::analysis::{first_step, signalling_sweep, FirstStep, SweepRow, SWEEP_GRID};
use interactive_inference::config;
use interactive_inference::maze::{Goal, PlanClass, Seat};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Experiment config.
    #[arg(long)]
    config: PathBuf,
    /// Agent: 1 = white, 2 = grey.
    #[arg(long, default_value_t = 1)]
    agent: u8,
    /// Context belief BB,BR,RB,RR (default: the agent's initial belief).
    #[arg(long, value_delimiter = ',')]
    belief: Option<Vec<f64>>,
    /// A follower's goal for the model build (default: the shared goal it believes more, ties blue).
    #[arg(long)]
    goal: Option<String>,
    /// The leader's signalling sweep over its belief (MODEL.md §13.2, Fig. 7B) instead.
    #[arg(long)]
    sweep: bool,
    /// Print CSV instead of a table.
    #[arg(long)]
    csv: bool,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let cfg = config::load(&a.config)?;
    let exp = &cfg.experiment;
    let seat = match a.agent {
        1 => Seat::White,
        2 => Seat::Grey,
        n => anyhow::bail!("--agent {n}: expected 1 (white) or 2 (grey)"),
    };
    if a.sweep {
        print_sweep(&signalling_sweep(exp, seat, &SWEEP_GRID)?, a.csv)?;
        return Ok(ExitCode::SUCCESS);
    }
    let belief = match a.belief {
        None => None,
        Some(v) => {
            let arr: [f64; 4] =
                v.clone().try_into().map_err(|_| anyhow::anyhow!("--belief {v:?}: needs 4 numbers BB,BR,RB,RR"))?;
            let total: f64 = arr.iter().sum();
            if arr.iter().any(|x| !x.is_finite() || *x < 0.0) || (total - 1.0).abs() > 1e-9 {
                anyhow::bail!("--belief {v:?}: entries must be >= 0 and sum to 1");
            }
            Some(arr)
        }
    };
    let goal = match a.goal.as_deref() {
        None => None,
        Some("red") => Some(Goal::Red),
        Some("blue") => Some(Goal::Blue),
        Some(g) => anyhow::bail!("--goal {g}: expected red or blue"),
    };
    let fs = first_step(exp, seat, belief, goal).context("building the model")?;
    if !a.csv {
        outln!(
            "{} agent ({}), goal {}, belief {:?}, trial 1 step 1 ({})",
            seat.name(),
            exp.name,
            fs.goal,
            fs.belief,
            cfg.file.display()
        )?;
    }
    print_policy_values(&fs, a.csv)?;
    Ok(ExitCode::SUCCESS)
}

/// The leader's signalling sweep as a table or CSV.
fn print_sweep(rows: &[SweepRow], csv: bool) -> std::io::Result<()> {
    if csv {
        outln!("{}", SweepRow::CSV_HEADER)?;
    } else {
        outln!(
            "{:>5} {:>8} {:>12} {:>10} {:>12} {:>12} {:>5} {:>8}",
            "a",
            "H(bits)",
            "softmax_long",
            "P(long)",
            "best_long_G",
            "best_short_G",
            "best",
            "W"
        )?;
    }
    for r in rows {
        if csv {
            outln!("{}", r.csv_line())?;
        } else {
            outln!(
                "{:>5} {:>8.3} {:>12.5} {:>10.4} {:>12.3} {:>12.3} {:>5} {:>8.4}",
                r.a,
                r.entropy_bits,
                r.softmax_long,
                r.posterior_long,
                r.best_long_g,
                r.best_short_g,
                r.best_plan,
                r.precision
            )?;
        }
    }
    Ok(())
}

/// Every allowed plan's value and posterior at trial 1, step 1, as a table or CSV.
fn print_policy_values(fs: &FirstStep, csv: bool) -> std::io::Result<()> {
    let d = &fs.decision;
    if csv {
        outln!("policy,class,g,risk,ambiguity,pi")?;
    } else {
        outln!("{:>6} {:>16} {:>12} {:>12} {:>12} {:>10}", "policy", "class", "G", "risk", "ambiguity", "pi")?;
    }
    for (i, &k) in d.allowed.iter().enumerate() {
        let v = d.values[i];
        if csv {
            outln!("{},{:?},{},{},{},{}", fs.plan_ids[k], fs.classes[k], v.g, v.risk, v.ambiguity, d.pi[i])?;
        } else {
            outln!(
                "{:>6} {:>16} {:>12.6} {:>12.6} {:>12.6} {:>10.6}",
                fs.plan_ids[k],
                format!("{:?}", fs.classes[k]),
                v.g,
                v.risk,
                v.ambiguity,
                d.pi[i]
            )?;
        }
    }
    if !csv {
        let p_long: f64 =
            d.allowed.iter().zip(&d.pi).filter(|(&k, _)| fs.classes[k] == PlanClass::Long).map(|(_, p)| p).sum();
        outln!("precision W = {:.6}   P(long) = {:.6}", d.precision, p_long)?;
    }
    Ok(())
}
