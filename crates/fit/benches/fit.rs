//! Benchmark: a full campaign fit (the 18-scenario matrix plus the two validation tests
//! held out, 3 repeats, 500 Hz: about 578 000 samples) from the in-memory campaign, with
//! and without the direct least-squares refinement. Reading the CSV file adds about
//! 0.3 s (see the README for the end-to-end command).
//!
//! The second group fits campaigns with a measured slip (the rig's `realistic` profile:
//! slip noise, radius offset, load-proportional force noise; at its 200 Hz and at
//! 1000 Hz), where the fit estimates each run's noise from its free rolling and fits by
//! errors in variables.
//!
//! Run: `cargo bench -p qualityrail-fit --bench fit`

use criterion::{criterion_group, criterion_main, Criterion};
use qualityrail_campaign::rig::{simulate, test_matrix, Profile, RigConfig};
use qualityrail_campaign::scenario;
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::Params;
use std::hint::black_box;
use std::time::Duration;

fn campaign_fit(c: &mut Criterion) {
    let truth = Params::default_tyre();
    let campaign = simulate(&truth, &RigConfig::default(), &test_matrix()).expect("valid truth");
    let holdout = default_holdout(&scenario::group(&campaign));
    let mut group = c.benchmark_group("full campaign fit");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for refine in [false, true] {
        let options = FitOptions {
            holdout: holdout.clone(),
            refine,
            ..Default::default()
        };
        let name = if refine {
            "points + surfaces + refinement"
        } else {
            "points + surfaces"
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                fit_campaign(black_box(&campaign), &truth, &options, &mut |_, _, _| {})
                    .expect("fit")
            })
        });
    }
    group.finish();
}

/// The fit (with refinement, as `qualityrail diagnose` makes it) of `realistic` campaigns
/// at 200 Hz and 1000 Hz: errors in variables on every sample.
fn measured_fit(c: &mut Criterion) {
    let truth = Params::default_tyre();
    let mut group = c.benchmark_group("full campaign fit, measured slip");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    for rate in [200.0, 1000.0] {
        let config = RigConfig { seed: 2, sample_rate_hz: rate, ..Profile::realistic().apply(RigConfig::default()) };
        let campaign = simulate(&truth, &config, &test_matrix()).expect("valid truth");
        let options = FitOptions { holdout: default_holdout(&scenario::group(&campaign)), refine: true, ..Default::default() };
        let samples: usize = campaign.runs.iter().map(|r| r.len()).sum();
        group.bench_function(format!("realistic at {rate} Hz ({samples} samples), with refinement"), |b| {
            b.iter(|| fit_campaign(black_box(&campaign), &truth, &options, &mut |_, _, _| {}).expect("fit"))
        });
    }
    group.finish();
}

criterion_group!(benches, campaign_fit, measured_fit);
criterion_main!(benches);
