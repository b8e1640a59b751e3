//! The run-level bootstrap of the fit (synthetic rig campaigns, truth data/default.toml).
//!
//! The normal suite checks the resampling (whole runs, within scenarios, seeded) and one
//! small bootstrap; the coverage study over many campaigns is `#[ignore]`d (about 15 min
//! on two cores):
//!
//! ```text
//! cargo test --release -p qualityrail-fit --test bootstrap -- --ignored --nocapture
//! ```
//!
//! with `QR_COVERAGE_CAMPAIGNS` (default 20), `QR_COVERAGE_REPLICATES` (default 50) and
//! `QR_COVERAGE_PROFILE` (default `realistic`).

use qualityrail_campaign::rig::{simulate, test_matrix, Profile, RigConfig};
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_fit::bootstrap::{bootstrap, derived_interval, intervals, resample_runs};
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::coefficients::coefficient;
use qualityrail_model::{Model, Params};

/// A synthetic rig campaign of the built-in truth with measurement profile `profile`.
/// `realistic-no-form` is `realistic` without its model-form deviation (a curve shape
/// QUALITYRAIL cannot represent, drawn per campaign; see the bootstrap's documentation).
fn campaign(profile: &str, seed: u64) -> Campaign {
    let mut p = Profile::resolve(profile.trim_end_matches("-no-form")).unwrap();
    if profile.ends_with("-no-form") {
        p.measurement.form_deviation = 0.0;
    }
    let config = p.apply(RigConfig { seed, ..RigConfig::default() });
    simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap()
}

fn options(c: &Campaign) -> FitOptions {
    FitOptions { holdout: default_holdout(&scenario::group(c)), ..Default::default() }
}

#[test]
fn resampling_draws_whole_runs_within_scenarios_reproducibly() {
    let c = campaign("exact", 3);
    let a = resample_runs(&c, 42, 0);
    assert_eq!(resample_runs(&c, 42, 0).runs.iter().map(|r| &r.name).collect::<Vec<_>>(),
               a.runs.iter().map(|r| &r.name).collect::<Vec<_>>(), "same seed, same replicate");
    let b = resample_runs(&c, 42, 1);
    let names = |x: &Campaign| x.runs.iter().map(|r| r.name.clone()).collect::<Vec<_>>();
    assert_ne!(names(&a), names(&b), "another replicate draws other runs");
    // Every scenario keeps its number of runs; each drawn run is one of its own runs,
    // sample for sample.
    let (ga, gc) = (scenario::group(&a), scenario::group(&c));
    assert_eq!(ga.len(), gc.len());
    let mut repeated = 0;
    for (sa, sc) in ga.iter().zip(&gc) {
        assert_eq!(sa.name, sc.name);
        assert_eq!(sa.runs.len(), sc.runs.len());
        for &r in &sa.runs {
            let run = &a.runs[r];
            let base = run.name.split('~').next().unwrap();
            repeated += usize::from(run.name.contains('~'));
            let orig = sc.runs.iter().map(|&k| &c.runs[k]).find(|o| o.name == base).expect("a run of the same scenario");
            assert_eq!(orig.force_n, run.force_n);
            assert_eq!(orig.slip, run.slip);
        }
    }
    // With 3 runs per scenario, 2/3 of the draws repeat a run somewhere in 20 scenarios.
    assert!(repeated > 0, "with replacement, some runs are drawn twice");
}

#[test]
fn a_small_bootstrap_is_reproducible_and_its_intervals_hold_the_truth() {
    // `exact`: the profile where the estimand is the truth (on `realistic` the per-campaign
    // form deviation, skew and filter bias every scenario alike; see the module docs).
    let c = campaign("exact", 7);
    let opts = options(&c);
    let nominal = fit_campaign(&c, &Params::default_tyre(), &opts, &mut |_, _, _| {}).unwrap();
    let boot = bootstrap(&c, &Params::default_tyre(), &opts, &nominal, 24, 5, &|_| {}).unwrap();
    assert!(boot.failed.is_empty(), "{:?}", boot.failed);
    assert_eq!(boot.runs_per_scenario, 3);
    // Same seed on one thread: the same sets, in the same order.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let again = pool.install(|| bootstrap(&c, &Params::default_tyre(), &opts, &nominal, 4, 5, &|_| {}).unwrap());
    for ((i, p), (j, q)) in boot.replicates.iter().zip(&again.replicates) {
        assert_eq!(i, j);
        assert_eq!(p.to_toml_string(), q.to_toml_string());
    }
    // The replicates differ (resampling matters) and the intervals are not degenerate.
    let ints = intervals(&nominal.params, &boot, 0.9);
    let y1 = ints.iter().find(|i| i.name == "dry.y1.at_reference").unwrap();
    assert!(y1.upper > y1.lower && y1.std_error > 0.0, "{y1:?}");
    assert!(y1.upper - y1.lower < 0.02, "a 90 % interval of the dry peak friction within ±1 %: {y1:?}");
    // Every at-reference coefficient's 90 % interval holds the truth here (seed 7, checked
    // once: a single campaign can miss one in ten, so this looks at the six central ones).
    let truth = Params::default_tyre();
    for i in ints.iter().filter(|i| i.name.ends_with("at_reference")) {
        let t = (coefficient(i.name).unwrap().get)(&truth);
        assert!(i.contains(t), "{}: truth {t} outside [{}, {}]", i.name, i.lower, i.upper);
    }
}

/// The coverage study: over campaigns with new seeds, how often the nominal 90 %
/// intervals hold the truth, for the fitted coefficients and for the defining points at
/// the test-matrix scenarios.
#[test]
#[ignore = "coverage study: ~15 min on two cores; run with --ignored --nocapture"]
fn ninety_percent_intervals_cover_the_truth() {
    let env = |k: &str, d: usize| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let campaigns = env("QR_COVERAGE_CAMPAIGNS", 20);
    let replicates = env("QR_COVERAGE_REPLICATES", 50);
    let profile = std::env::var("QR_COVERAGE_PROFILE").unwrap_or_else(|_| "realistic".into());
    let truth = Params::default_tyre();
    let truth_model = Model::new(truth.clone()).unwrap();
    let (mut coef_hit, mut coef_n, mut pts_hit, mut pts_n) = (0usize, 0usize, 0usize, 0usize);
    let mut per_coord = [(0usize, 0usize); 3];
    let start = std::time::Instant::now();
    for k in 0..campaigns {
        let seed = 1000 + k as u64;
        let c = campaign(&profile, seed);
        let opts = options(&c);
        let nominal = fit_campaign(&c, &truth, &opts, &mut |_, _, _| {}).unwrap();
        let boot = bootstrap(&c, &truth, &opts, &nominal, replicates, seed, &|_| {}).unwrap();
        let (mut ch, mut cn) = (0, 0);
        for i in intervals(&nominal.params, &boot, 0.9) {
            // Only coefficients the fit estimates (zero-width intervals are fixed forms).
            if i.upper > i.lower {
                let t = (coefficient(i.name).unwrap().get)(&truth);
                cn += 1;
                ch += usize::from(i.contains(t));
            }
        }
        let (mut ph, mut pn) = (0, 0);
        for g in scenario::group(&c) {
            let want = truth_model.points(g.load_n, g.speed_mps, g.wetness);
            for (j, coord) in Coordinate::ALL.iter().enumerate() {
                let f = |p: &Params| coord.of(&Model::new(p.clone()).unwrap().points(g.load_n, g.speed_mps, g.wetness));
                let (lo, hi) = derived_interval(&boot, 0.9, &f).unwrap();
                let hit = lo <= coord.of(&want) && coord.of(&want) <= hi;
                pn += 1;
                ph += usize::from(hit);
                per_coord[j].0 += usize::from(hit);
                per_coord[j].1 += 1;
            }
        }
        eprintln!(
            "seed {seed}: coefficients {ch}/{cn}, points {ph}/{pn}, {} failed replicates ({:.0} s so far)",
            boot.failed.len(),
            start.elapsed().as_secs_f64()
        );
        coef_hit += ch;
        coef_n += cn;
        pts_hit += ph;
        pts_n += pn;
    }
    let coef_cov = coef_hit as f64 / coef_n as f64;
    let pts_cov = pts_hit as f64 / pts_n as f64;
    eprintln!(
        "profile {profile}, {campaigns} campaigns x {replicates} replicates: coverage of the nominal 90 % intervals: \
         coefficients {:.1} % ({coef_hit}/{coef_n}), defining points {:.1} % ({pts_hit}/{pts_n}; x1 {:.1} %, y1 {:.1} %, y2 {:.1} %); {:.0} s",
        100.0 * coef_cov,
        100.0 * pts_cov,
        100.0 * per_coord[0].0 as f64 / per_coord[0].1 as f64,
        100.0 * per_coord[1].0 as f64 / per_coord[1].1 as f64,
        100.0 * per_coord[2].0 as f64 / per_coord[2].1 as f64,
        start.elapsed().as_secs_f64()
    );
    assert!((0.80..=0.97).contains(&pts_cov), "defining points' coverage {pts_cov}");
    assert!((0.80..=0.97).contains(&coef_cov), "coefficients' coverage {coef_cov}");
}
