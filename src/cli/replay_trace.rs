use interactive_inference::trace::{self, ABS_TOL, REL_TOL};
use std::path::Path;
use std::process::ExitCode;

pub fn run(file: &Path) -> anyhow::Result<ExitCode> {
    let t = trace::load(file).map_err(anyhow::Error::msg)?;
    let report = trace::replay(&t);
    outln!(
        "{} ({}, repetition {}, {} trials): tolerance {REL_TOL:e} relative or {ABS_TOL:e} absolute",
        file.display(),
        t.experiment,
        t.repetition,
        t.n_trials
    )?;
    outln!("{:<22} {:>7} {:>12} {:>12} {:>8}", "quantity", "values", "max_abs", "max_rel", "failures")?;
    for (name, q) in &report.quantities {
        outln!("{:<22} {:>7} {:>12.3e} {:>12.3e} {:>8}", name, q.count, q.max_abs, q.max_rel, q.failures)?;
        if let Some(f) = &q.first_failure {
            outln!("    first failure: {f}")?;
        }
    }
    if let Some(why) = &report.aborted {
        outln!("replay aborted: {why}")?;
    }
    let ok = report.passed();
    outln!("{}", if ok { "PASS" } else { "FAIL" })?;
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
