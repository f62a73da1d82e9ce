fn main() {
    for f in std::env::args().skip(1) {
        let t = interactive_inference::trace::load(std::path::Path::new(&f)).unwrap();
        let r = interactive_inference::trace::replay(&t);
        println!("== {f}: passed={} aborted={:?}", r.passed(), r.aborted);
        for (k, q) in &r.quantities {
            if q.failures > 0 || k == "G" || k == "X" {
                println!(
                    "  {k}: n={} abs={:.2e} rel={:.2e} fail={} {:?}",
                    q.count, q.max_abs, q.max_rel, q.failures, q.first_failure
                );
            }
        }
    }
}
