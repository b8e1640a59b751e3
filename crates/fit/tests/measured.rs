//! The fit on campaigns whose inputs are measured: the recorded slip carries white
//! noise and the force noise grows with the load. The noise is added here to the exact
//! rig's channels (decimated to 125 Hz), so that this test does not depend on the rig's
//! own measurement model; the errors-in-variables fit must recover the truth where the
//! ordinary regression on the noisy slip cannot (at slip noise 0.005; at 0.003 the robust
//! refinement leaves the ordinary fit close behind). A campaign behind a filter on every
//! channel checks the refinement's robustness.

use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::{Model, Params};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The exact rig's campaign recorded at 125 Hz with slip noise σ_s (absolute), load noise
/// 0.3 % and force noise 0.6 % of the load, and a rolling-radius offset `eps`.
fn measured(slip_sigma: f64, eps: f64) -> Campaign {
    let config = RigConfig { force_noise_n: 0.0, ..RigConfig::default() };
    let mut c = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut n = || -> f64 { StandardNormal.sample(&mut rng) };
    for r in c.runs.iter_mut() {
        let keep: Vec<usize> = (0..r.len()).step_by(4).collect();
        for col in [&mut r.time_s, &mut r.slip, &mut r.load_n, &mut r.speed_mps, &mut r.wetness, &mut r.force_n] {
            *col = keep.iter().map(|&i| col[i]).collect();
        }
        for i in 0..r.len() {
            let load = r.load_n[i];
            r.slip[i] = (1.0 + eps) * (1.0 + r.slip[i]) - 1.0 + slip_sigma * n();
            r.force_n[i] += 0.006 * load * n();
            r.load_n[i] = load * (1.0 + 0.003 * n());
        }
    }
    c
}

/// Largest relative deviation (1) of the fitted x1, y1, y2 from the truth over the
/// campaign's scenarios.
fn worst(campaign: &Campaign, exact_inputs: bool) -> [f64; 3] {
    worst_refined(campaign, exact_inputs, false).0
}

/// [`worst`], with the refinement by plain least squares where `plain`, and the number of
/// conditions whose refinement was kept.
fn worst_refined(campaign: &Campaign, exact_inputs: bool, plain: bool) -> ([f64; 3], usize) {
    let groups = scenario::group(campaign);
    let truth = Params::default_tyre();
    let options = FitOptions { holdout: default_holdout(&groups), refine: true, exact_inputs, plain_refinement: plain };
    let fit = fit_campaign(campaign, &truth, &options, &mut |_, _, _| {}).unwrap();
    let kept = fit.refinements.len();
    let (want, got) = (Model::new(truth).unwrap(), Model::new(fit.params).unwrap());
    let mut out = [0.0f64; 3];
    for g in &groups {
        let (a, b) = (want.points(g.load_n, g.speed_mps, g.wetness), got.points(g.load_n, g.speed_mps, g.wetness));
        for (k, c) in Coordinate::ALL.iter().enumerate() {
            out[k] = out[k].max((c.of(&b) / c.of(&a) - 1.0).abs());
        }
    }
    (out, kept)
}

#[test]
fn errors_in_variables_recover_the_truth_from_a_noisy_slip() {
    // The recorder (slip noise 0.003) and the top of its range (0.005). The
    // robust refinement keeps the ordinary fit's bias small at 0.003 (measured: x1 0.73 %
    // against 0.66 %, y1 0.35 % against 0.15 %), so the comparison is made at 0.005.
    for sigma in [0.003, 0.005] {
        let campaign = measured(sigma, 0.001);
        let eiv = worst(&campaign, false);
        let ordinary = (sigma == 0.005).then(|| worst(&campaign, true));
        eprintln!("slip noise {sigma}: worst deviation: ordinary {ordinary:?}, errors in variables {eiv:?}");
        if let Some(ordinary) = ordinary {
            // Measured here: x1 4.30 % against 0.84 % (5.1×), y1 1.58 % against 0.16 % (9.8×).
            for k in 0..2 {
                assert!(ordinary[k] > 2.0 * eiv[k], "x1 and y1 of the ordinary fit are expected to be worse here: {ordinary:?} vs {eiv:?}");
            }
        }
        for (k, c) in Coordinate::ALL.iter().enumerate() {
            assert!(eiv[k] < 0.01, "slip noise {sigma}: {}: worst deviation {:.2} %", c.name(), 100.0 * eiv[k]);
        }
    }
}

#[test]
fn the_slip_offset_and_noise_are_measured_from_free_rolling() {
    let campaign = measured(0.003, 0.0015);
    let groups = scenario::group(&campaign);
    let options = FitOptions { holdout: default_holdout(&groups), ..Default::default() };
    let fit = fit_campaign(&campaign, &Params::default_tyre(), &options, &mut |_, _, _| {}).unwrap();
    assert_eq!(fit.noise.len(), campaign.runs.len());
    // Each run from its own 0.5–4 s of free rolling (a few per cent of scatter), and the
    // mean over the runs close to the truth.
    let (mut slip_ratio, mut force_ratio) = (0.0, 0.0);
    for (run, noise) in campaign.runs.iter().zip(&fit.noise) {
        let n = noise.as_ref().unwrap_or_else(|| panic!("{}: no noise estimate", run.name));
        if std::env::var("NOISE_DEBUG").is_ok() {
            eprintln!("{} {:.3} {:.3} eps {:.5} free {:.2} stretches {}", run.name, n.slip_sigma / 0.003, n.force_sigma_n / (0.006 * run.load_n[0]), n.slip_offset, n.free_s, n.stretches.len());
            continue;
        }
        assert!((n.slip_offset - 0.0015).abs() < 4e-4, "{}: {n:?}", run.name);
        assert!((n.slip_sigma / 0.003 - 1.0).abs() < 0.25, "{}: {n:?}", run.name);
        let load = run.load_n.iter().sum::<f64>() / run.len() as f64;
        assert!((n.force_sigma_n / (0.006 * load) - 1.0).abs() < 0.25, "{}: {n:?}", run.name);
        slip_ratio += n.slip_sigma / 0.003 / campaign.runs.len() as f64;
        force_ratio += n.force_sigma_n / (0.006 * load) / campaign.runs.len() as f64;
    }
    assert!((slip_ratio - 1.0).abs() < 0.04, "mean slip noise / truth {slip_ratio}");
    assert!((force_ratio - 1.0).abs() < 0.04, "mean force noise / truth {force_ratio}");
}


/// The exact rig's campaign through a recorder with a first-order low-pass at `cutoff_hz`
/// on every channel (an analogue filter before the converter), then recorded at 250 Hz
/// with slip noise 0.002 and force noise 30 N + 0.5 % of |F|.
fn filtered(cutoff_hz: f64) -> Campaign {
    let config = RigConfig { force_noise_n: 0.0, ..RigConfig::default() };
    let mut c = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut n = || -> f64 { StandardNormal.sample(&mut rng) };
    for r in c.runs.iter_mut() {
        let dt = r.time_s[1] - r.time_s[0];
        let alpha = 1.0 - (-2.0 * std::f64::consts::PI * cutoff_hz * dt).exp();
        for col in [&mut r.slip, &mut r.load_n, &mut r.speed_mps, &mut r.force_n] {
            let mut y = col[0];
            for v in col.iter_mut() {
                y += alpha * (*v - y);
                *v = y;
            }
        }
        let keep: Vec<usize> = (0..r.len()).step_by(2).collect();
        for col in [&mut r.time_s, &mut r.slip, &mut r.load_n, &mut r.speed_mps, &mut r.wetness, &mut r.force_n] {
            *col = keep.iter().map(|&i| col[i]).collect();
        }
        for i in 0..r.len() {
            r.slip[i] += 0.002 * n();
            r.force_n[i] += (30.0 + 0.005 * r.force_n[i].abs()) * n();
        }
    }
    c
}

#[test]
fn a_filter_smearing_the_lock_up_does_not_pull_the_refined_laws() {
    // A 40 Hz filter on every channel smears the fast run through the peak to lock-up,
    // most at low speed; those samples lie far off the curve. Before the refinement was
    // made robust they pulled x1 up in every scenario (on the fourth independent
    // generator's recorder H, 3–10 %, with the step-1 points within 1.7 %). Measured here:
    // x1 0.21 %, y1 0.05 %, y2 0.05 %; with the refinement not robust x1 2.61 %.
    let campaign = filtered(40.0);
    let (w, kept) = worst_refined(&campaign, false, false);
    let (plain, _) = worst_refined(&campaign, false, true);
    eprintln!("worst deviation behind a 40 Hz filter: {w:?} (plain least squares {plain:?})");
    assert_eq!(kept, 2, "both conditions' robust refinements kept");
    assert!(plain[0] > 0.015, "the campaign shows the smear: plain x1 {:.2} %", 100.0 * plain[0]);
    for (k, c) in Coordinate::ALL.iter().enumerate() {
        assert!(w[k] < 0.01, "{}: worst deviation {:.2} %", c.name(), 100.0 * w[k]);
    }
}
