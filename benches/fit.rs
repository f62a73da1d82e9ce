//! Fit speed (issue 12): the log-likelihood of one 30-trial session (Sim 2, the white leader)
//! alone, with 2 particles (the cost per particle), the default 64, and 8, 16 and 32; one full
//! fit of α with the defaults (25 grid points), whose likelihoods share models and policy
//! values (decision 0026), and the mean likelihood within it; then the mean-field likelihood
//! (decision 0029): the same session, a Sim 1 follower's, a fit of α and a recovery of 100
//! mean-field participants; last, the 100-participant recovery of α with `fit-recovery`'s
//! defaults (32 particles, 17 grid points). The filter's islands run on threads; each line
//! gives the wall time and the process's CPU time (CPU time is the time on one core). Run
//! with `cargo bench --bench fit`.

use interactive_inference::dyad::Experiment;
use interactive_inference::fit::{
    fit, recover, session_likelihood, simulated_record, stats, truth_range, Cohort, FilterSettings, FitParam, FitSpec,
    LikelihoodMethod, SeatRecord,
};
use interactive_inference::maze::Seat;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Allocates through mimalloc, as the package's programs do (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn cpu_time() -> Duration {
    // utime + stime of this process, in clock ticks (100 per second on Linux).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks: u64 = fields.get(11..13).map_or(0, |f| f.iter().filter_map(|v| v.parse::<u64>().ok()).sum());
    Duration::from_millis(ticks * 10)
}

fn timed<T>(label: &str, rounds: u32, mut f: impl FnMut() -> T) -> T {
    let mut out = None;
    let (wall, cpu) = (Instant::now(), cpu_time());
    for _ in 0..rounds {
        out = Some(f());
    }
    let w = wall.elapsed() / rounds;
    let c = (cpu_time() - cpu) / rounds;
    println!("{label}: {:.1} ms wall, {:.1} ms CPU", w.as_secs_f64() * 1e3, c.as_secs_f64() * 1e3);
    out.expect("at least one round")
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
    let exp = interactive_inference::config::load(&path).expect("config").experiment;
    let record = simulated_record(&exp, 1, Seat::White).expect("simulated session");
    println!("session: {} trials, {} moves of the white leader", record.trials.len(), record.n_moves());
    let two = FilterSettings { particles: 2, islands: 2, ..FilterSettings::default() };
    timed("log-likelihood, 2 particles", 20, || session_likelihood(&exp, &record, &two).expect("likelihood"));
    let ll = timed("log-likelihood, 64 particles (8 islands)", 5, || {
        session_likelihood(&exp, &record, &FilterSettings::default()).expect("likelihood")
    });
    println!("  = {:.3} ± {:.3}, {} resamplings", ll.log_likelihood, ll.std_error, ll.resamplings);
    // Fewer particles: faster, with the standard error each reports (from its islands' spread).
    for (particles, islands) in [(8, 2), (16, 4), (32, 4)] {
        let settings = FilterSettings { particles, islands, ..FilterSettings::default() };
        let label = format!("log-likelihood, {particles} particles ({islands} islands)");
        let ll = timed(&label, 5, || session_likelihood(&exp, &record, &settings).expect("likelihood"));
        println!("  = {:.3} ± {:.3}", ll.log_likelihood, ll.std_error);
    }
    let spec = FitSpec { params: vec![FitParam::Alpha], grid_points: 25, settings: FilterSettings::default() };
    let (wall, cpu) = (Instant::now(), cpu_time());
    let f = timed("fit of alpha, 25 grid points, 64 particles", 1, || fit(&exp, &record, &spec).expect("fit"));
    let per = |d: Duration| d.as_secs_f64() * 1e3 / f.evaluations as f64;
    println!(
        "log-likelihood within that fit (mean of {}): {:.1} ms wall, {:.1} ms CPU",
        f.evaluations,
        per(wall.elapsed()),
        per(cpu_time() - cpu)
    );
    let e = &f.estimates[0];
    println!("  alpha = {:.2} (95% {:.2} .. {:.2})", e.estimate, e.ci95.0, e.ci95.1);
    mean_field(&exp, &record);
    let settings = FilterSettings { particles: 32, islands: 4, ..FilterSettings::default() };
    let spec = FitSpec { params: vec![FitParam::Alpha], grid_points: 17, settings };
    let ranges = [(FitParam::Alpha, truth_range(FitParam::Alpha, None))];
    let cohort = Cohort { participants: 100, seed: 1, agent: LikelihoodMethod::ParticleFilter };
    let rows = timed("recovery of alpha, 100 participants, 32 particles, 17 grid points", 1, || {
        recover(&exp, Seat::White, &ranges, &cohort, &spec, |_| {}).expect("recovery")
    });
    let r = stats(&rows, FitParam::Alpha);
    println!("  r = {:.3}, coverage {:.0}%", r.correlation, r.coverage * 100.0);
}

/// The mean-field likelihood (decision 0029): one thread, no Monte-Carlo error. The Sim 2
/// leader's session as above, a Sim 1 follower's (with its goal and reset branches), a fit of
/// α and the 100-participant recovery with mean-field participants.
fn mean_field(exp: &Experiment, record: &SeatRecord) {
    let settings = FilterSettings { method: LikelihoodMethod::MeanField, ..FilterSettings::default() };
    let ll = timed("log-likelihood, mean-field agent", 20, || {
        session_likelihood(exp, record, &settings).expect("likelihood")
    });
    println!("  = {:.3}", ll.log_likelihood);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim1_leaderless.yaml");
    let sim1 = interactive_inference::config::load(&path).expect("config").experiment;
    let follower = simulated_record(&sim1, 1, Seat::White).expect("simulated session");
    let label = format!("log-likelihood, mean-field agent, Sim 1 follower ({} moves)", follower.n_moves());
    let ll = timed(&label, 10, || session_likelihood(&sim1, &follower, &settings).expect("likelihood"));
    println!("  = {:.3}, {} prunings", ll.log_likelihood, ll.resamplings);
    let spec = FitSpec { params: vec![FitParam::Alpha], grid_points: 25, settings };
    let f = timed("fit of alpha, 25 grid points, mean-field agent", 3, || fit(exp, record, &spec).expect("fit"));
    let e = &f.estimates[0];
    println!("  alpha = {:.2} (95% {:.2} .. {:.2})", e.estimate, e.ci95.0, e.ci95.1);
    let spec = FitSpec { grid_points: 17, ..spec };
    let ranges = [(FitParam::Alpha, truth_range(FitParam::Alpha, None))];
    let cohort = Cohort { participants: 100, seed: 1, agent: LikelihoodMethod::MeanField };
    let rows = timed("recovery of alpha, 100 mean-field participants, mean-field agent, 17 grid points", 1, || {
        recover(exp, Seat::White, &ranges, &cohort, &spec, |_| {}).expect("recovery")
    });
    let r = stats(&rows, FitParam::Alpha);
    println!("  r = {:.3}, coverage {:.0}%", r.correlation, r.coverage * 100.0);
}
