//! Runs for the crate's unit tests (compiled for tests only).

use crate::format::Sample;
use crate::Run;

/// A braking run `name` of `n` samples at 100 Hz starting on file line `first_line`: 20 kN
/// and 2 m/s on a dry rail, slip ramped from 0 towards −0.5, force = load × `mu_per_slip` ×
/// slip (N; braking: negative).
pub(crate) fn braking_run(name: &str, n: usize, first_line: u64, mu_per_slip: f64) -> Run {
    let mut run = Run::new(name, "s");
    run.first_line = first_line;
    for i in 0..n {
        let slip = -0.5 * i as f64 / n as f64;
        run.push(Sample {
            time_s: 0.01 * i as f64,
            slip,
            load_n: 20_000.0,
            speed_mps: 2.0,
            wetness: 0.0,
            force_n: 20_000.0 * mu_per_slip * slip,
        });
    }
    run
}
