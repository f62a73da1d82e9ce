//! A fit's log-likelihood for profilers: one 30-trial session of the Sim 2 white leader with
//! the filter's particles (default 2 in 2 islands), repeated N times (default 5).
//!
//! ```sh
//! cargo build --release --example profile_fit
//! valgrind --tool=callgrind target/release/examples/profile_fit 1 2   # where the instructions go
//! ```
//!
//! Use the benchmark (`cargo bench --bench fit`) for timings.

use interactive_inference::fit::{session_likelihood, simulated_record, FilterSettings};
use interactive_inference::maze::Seat;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args.next().map_or(Ok(5), |a| a.parse())?;
    let particles: usize = args.next().map_or(Ok(2), |a| a.parse())?;
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
    let exp = interactive_inference::config::load(&path)?.experiment;
    let record = simulated_record(&exp, 1, Seat::White)?;
    let settings = FilterSettings { particles, islands: 2, ..FilterSettings::default() };
    let mut total = 0.0;
    for _ in 0..rounds {
        total += session_likelihood(&exp, &record, &settings)?.log_likelihood;
    }
    println!("{} moves, mean log-likelihood {:.4}", record.n_moves(), total / rounds as f64);
    Ok(())
}
