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
//! with `QR_COVERAGE_CAMPAIGNS` (default 20), `QR_COVERAGE_REPLICATES` (default 50),
//! `QR_COVERAGE_PROFILE` (default `realistic`; also `exact+form`, `realistic-no-form`),
//! `QR_COVERAGE_SEED` (first campaign seed, default 1000; methods were developed on
//! 2000+) and `QR_COVERAGE_FORM=0` to leave out level 3 (the model-form term).
//!
//! The truth the intervals are checked against is the parameter set the rig simulated
//! (`data/default.toml`): its coefficients, and its defining points at each scenario's
//! load, speed and wetness. Under a form deviation the rig's curve is that QUALITYRAIL
//! curve plus the deviation, which is not a QUALITYRAIL curve; the checked truth is
//! then the QUALITYRAIL part, not the best QUALITYRAIL approximation of the rig's curve
//! nor the rig curve's own peak.

use qualityrail_campaign::rig::{simulate, test_matrix, Profile, RigConfig};
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_fit::bootstrap::{bootstrap, bootstrap_levels, derived_interval, intervals, resample_runs, Levels};
use qualityrail_fit::form::form_term;
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::coefficients::coefficient;
use qualityrail_model::{Model, Params};

/// A synthetic rig campaign of the built-in truth with measurement profile `profile`.
/// `realistic-no-form` is `realistic` without its model-form deviation (a curve shape
/// QUALITYRAIL cannot represent, drawn per campaign; see the bootstrap's documentation);
/// `exact+form` is `exact` with the form deviation of `realistic` (0.3 % of the peak) and
/// nothing else.
fn campaign(profile: &str, seed: u64) -> Campaign {
    let base = profile.trim_end_matches("-no-form").trim_end_matches("+form");
    let mut p = Profile::resolve(base).unwrap();
    if profile.ends_with("-no-form") {
        p.measurement.form_deviation = 0.0;
    }
    if profile.ends_with("+form") {
        p.measurement.form_deviation = 0.003;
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
    let first = env("QR_COVERAGE_SEED", 1000) as u64;
    let levels = Levels { form: std::env::var("QR_COVERAGE_FORM").map_or(true, |v| v != "0"), ..Levels::default() };
    let truth = Params::default_tyre();
    let truth_model = Model::new(truth.clone()).unwrap();
    let (mut coef_hit, mut coef_n, mut pts_hit, mut pts_n) = (0usize, 0usize, 0usize, 0usize);
    let mut per_coord = [(0usize, 0usize); 3];
    let start = std::time::Instant::now();
    for k in 0..campaigns {
        let seed = first + k as u64;
        let c = campaign(&profile, seed);
        let opts = options(&c);
        let nominal = fit_campaign(&c, &truth, &opts, &mut |_, _, _| {}).unwrap();
        let boot = bootstrap_levels(&c, &truth, &opts, &nominal, replicates, seed, levels, &|_| {}).unwrap();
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
            "seed {seed}: coefficients {ch}/{cn}, points {ph}/{pn}, form sigma {:.2e}, {} failed replicates ({:.0} s so far)",
            boot.form.sigma,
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
        "profile {profile}, seeds {first}.., {campaigns} campaigns x {replicates} replicates, {levels:?}: coverage of the nominal 90 % intervals: \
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

#[test]
fn the_form_term_is_near_zero_on_exact_data_and_sized_by_a_form_deviation() {
    // Level 3 of the bootstrap. On `exact` the rig's curve is a QUALITYRAIL curve: the
    // residuals common to the scenarios are numerical noise and the term (σ, per unit
    // peak friction) must vanish against the deviation's size. With a 0.3 % form deviation
    // and nothing else it must be of the deviation's order: the shapes' coefficients are
    // normalised so that the largest deviation is 0.003, i.e. each is a few 1e-3 at most.
    // Seeds 2000+ (the development range, not the coverage study's).
    for seed in [2000, 2001] {
        let c = campaign("exact", seed);
        let nominal = fit_campaign(&c, &Params::default_tyre(), &options(&c), &mut |_, _, _| {}).unwrap();
        let f = form_term(&c, &nominal);
        assert!(f.sigma < 3e-4, "exact seed {seed}: form sigma {}", f.sigma);
        let c = campaign("exact+form", seed);
        let nominal = fit_campaign(&c, &Params::default_tyre(), &options(&c), &mut |_, _, _| {}).unwrap();
        let f = form_term(&c, &nominal);
        assert!((5e-4..5e-3).contains(&f.sigma), "exact+form seed {seed}: form sigma {}", f.sigma);
        // It moves the peaks: the y1 of a scenario shifts per unit shape coefficient.
        let g = f.shifts.values().next().unwrap();
        assert!(g.iter().any(|k| k[1].abs() > 0.01), "{g:?}");
    }
}

#[test]
fn the_form_term_widens_the_intervals_under_a_form_deviation_only() {
    let c = campaign("exact+form", 2002);
    let opts = options(&c);
    let nominal = fit_campaign(&c, &Params::default_tyre(), &opts, &mut |_, _, _| {}).unwrap();
    let width = |levels: Levels| {
        let boot = bootstrap_levels(&c, &Params::default_tyre(), &opts, &nominal, 12, 3, levels, &|_| {}).unwrap();
        let i = intervals(&nominal.params, &boot, 0.9).into_iter().find(|i| i.name == "dry.y1.at_reference").unwrap();
        (i.upper - i.lower, boot.form.sigma)
    };
    let (with, sigma) = width(Levels::default());
    let (without, zero) = width(Levels { form: false, ..Levels::default() });
    assert_eq!(zero, 0.0);
    assert!(sigma > 0.0 && with > 1.5 * without, "dry y1 interval {with} with the form term, {without} without (sigma {sigma})");
}
