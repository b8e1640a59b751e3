//! The rig's measurement model: `exact` is today's rig bit for bit, and each part of a
//! [`Measurement`] shows in the recorded channels as documented. A few scenarios only.

use qualityrail_campaign::effects::{Effect, Effects};
use qualityrail_campaign::rig::{
    measurement, simulate, simulate_scenario, truth::Truth, Decimation, Measurement, Profile, RampShape,
    RigConfig, ScenarioSpec,
};
use qualityrail_campaign::{Campaign, Run};
use qualityrail_model::{Model, Operating, Params};

fn truth() -> Params {
    Params::default_tyre()
}

fn runs(config: &RigConfig, spec: &ScenarioSpec) -> Vec<Run> {
    let truth = Truth::new(truth(), config.effects).unwrap();
    simulate_scenario(&truth, config, spec)
}

fn spec() -> ScenarioSpec {
    ScenarioSpec::new(25_500.0, 8.4, 0.0, false)
}

/// FNV-1a over the bits of every value of every column.
fn fingerprint(c: &Campaign) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for r in &c.runs {
        for col in [
            &r.time_s,
            &r.slip,
            &r.load_n,
            &r.speed_mps,
            &r.wetness,
            &r.force_n,
        ] {
            for v in col.iter() {
                for b in v.to_bits().to_le_bytes() {
                    h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    h
}

/// Values recorded from the rig before the measurement model was added (commit 2c45794):
/// the `exact` profile must reproduce them bit for bit.
#[test]
fn exact_profile_is_the_previous_rig_bit_for_bit() {
    let specs = [spec(), ScenarioSpec::new(23_000.0, 5.0, 1.0, true)];
    let mut fx = Effects::default();
    for e in Effect::ALL {
        fx.set(e, 1.0);
    }
    let plain = RigConfig {
        repeats: 1,
        ..RigConfig::default()
    };
    assert_eq!(Profile::of(&plain).name, "exact");
    let c = simulate(&truth(), &plain, &specs).unwrap();
    assert_eq!(fingerprint(&c), 0xca97494409ff8ee4);
    let r = &c.runs[0];
    assert_eq!(r.len(), 10114);
    assert_eq!(r.force_n[100], 14.831551386702625);
    assert_eq!(r.force_n[1500], -16483.329437827404);
    assert_eq!(r.slip[1500], -1.0);
    let all = RigConfig {
        repeats: 1,
        drive: true,
        effects: fx,
        seed: 7,
        ..Profile::exact().apply(RigConfig::default())
    };
    let c = simulate(&truth(), &all, &specs).unwrap();
    assert_eq!(fingerprint(&c), 0x9e7950228fc2eb25);
    assert_eq!(c.runs[0].force_n[100], -251.19584438331557);
    assert_eq!(c.runs[0].force_n[1500], -17412.287880287986);
}

/// Free-rolling samples of a run: before the first ramp starts (0.8 s).
fn free(run: &Run) -> std::ops::Range<usize> {
    0..run.time_s.iter().position(|t| *t > 0.78).unwrap()
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

fn realistic(seed: u64) -> RigConfig {
    RigConfig {
        seed,
        ..Profile::realistic().apply(RigConfig::default())
    }
}

#[test]
fn realistic_slip_noise_offset_and_load_proportional_force_noise() {
    let config = realistic(3);
    let m = &config.measurement;
    let mut offsets = Vec::new();
    let mut slip_dev = Vec::new();
    for spec in [
        ScenarioSpec::new(18_500.0, 4.0, 0.0, false),
        ScenarioSpec::new(30_500.0, 16.3, 1.0, false),
    ] {
        let eps = m.slip_offset_for(config.seed, &spec.name);
        assert!(eps.abs() <= 0.001);
        offsets.push(eps);
        let mut slip = Vec::new();
        let mut force = Vec::new();
        for run in runs(&config, &spec) {
            slip.extend_from_slice(&run.slip[free(&run)]);
            force.extend_from_slice(&run.force_n[free(&run)]);
            let (load_mean, load_std) = mean_std(&run.load_n);
            assert!((load_mean / spec.load_n - 1.0).abs() < 5e-4);
            assert!(
                (load_std / spec.load_n / 0.003 - 1.0).abs() < 0.1,
                "load {load_std}"
            );
            let (_, speed_std) = mean_std(&run.speed_mps);
            assert!((speed_std / spec.speed_mps / 0.002 - 1.0).abs() < 0.1);
        }
        let (mean, std) = mean_std(&slip);
        // ε shows as the free-rolling slip mean: (1 + ε)(1 + 0) − 1 = ε.
        let tol = 4.0 * 0.003 / (slip.len() as f64).sqrt();
        assert!(
            (mean - eps).abs() < tol,
            "{}: mean {mean} vs ε {eps}",
            spec.name
        );
        slip_dev.extend(slip.iter().map(|s| s - mean));
        assert!((std / 0.003 - 1.0).abs() < 0.1, "slip noise {std}");
        // Free rolling: the truth's force is 0, so the force is noise: 0.6 % of the load.
        let (_, fstd) = mean_std(&force);
        assert!(
            (fstd / spec.load_n / 0.006 - 1.0).abs() < 0.1,
            "{}: force noise {fstd} N",
            spec.name
        );
    }
    assert_ne!(offsets[0], offsets[1], "each scenario draws its own ε");
    let (_, std) = mean_std(&slip_dev);
    assert!((std / 0.003 - 1.0).abs() < 0.1, "pooled slip noise {std}");
}

#[test]
fn low_passed_slip_noise_keeps_its_rms_and_is_correlated() {
    let mut config = realistic(5);
    config.measurement.slip_noise = 0.005;
    config.measurement.slip_noise_cutoff_hz = Some(30.0);
    config.measurement.slip_offset = 0.0;
    let mut slip = Vec::new();
    let mut lag1 = (0.0, 0.0);
    for run in runs(&config, &spec()) {
        let s = &run.slip[free(&run)];
        slip.extend_from_slice(s);
        for w in s.windows(2) {
            lag1.0 += w[0] * w[1];
            lag1.1 += w[0] * w[0];
        }
    }
    let (_, std) = mean_std(&slip);
    assert!((std / 0.005 - 1.0).abs() < 0.2, "{std}");
    let rho = lag1.0 / lag1.1;
    let want = (-2.0 * std::f64::consts::PI * 30.0 / 200.0).exp();
    assert!(
        (rho - want).abs() < 0.1,
        "lag-1 correlation {rho} vs {want}"
    );
}

#[test]
fn load_drift_is_slow_of_its_rms_and_only_on_the_load_channel() {
    let mut config = realistic(7);
    config.measurement.load_noise = 0.0;
    let plain = runs(&config, &spec());
    config.measurement.load_drift = 0.005;
    let drifting = runs(&config, &spec());
    let (mut dev, mut lag1, mut lag0) = (Vec::new(), 0.0, 0.0);
    for (a, b) in plain.iter().zip(&drifting) {
        assert_eq!((&a.force_n, &a.slip, &a.speed_mps), (&b.force_n, &b.slip, &b.speed_mps), "only the load changes");
        assert!(a.load_n.iter().all(|l| *l == spec().load_n), "no drift, no load noise: the nominal load");
        let d: Vec<f64> = b.load_n.iter().map(|l| l / spec().load_n - 1.0).collect();
        for w in d.windows(2) {
            lag1 += w[0] * w[1];
            lag0 += w[0] * w[0];
        }
        dev.extend(d);
    }
    // Runs of ~15 s against a 3 s correlation time: the RMS is known to about 25 %.
    let rms = (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt();
    assert!((rms / 0.005 - 1.0).abs() < 0.4, "drift RMS {rms}");
    let want = (-1.0 / (config.sample_rate_hz * measurement::LOAD_DRIFT_TAU_S)).exp();
    assert!((lag1 / lag0 - want).abs() < 0.002, "lag-1 correlation {} vs {want}", lag1 / lag0);
}

#[test]
fn decimation_gives_the_requested_rate() {
    for rate in [100.0, 200.0, 1000.0] {
        let config = RigConfig {
            sample_rate_hz: rate,
            repeats: 1,
            ..realistic(1)
        };
        let run = &runs(&config, &spec())[0];
        assert!(run
            .time_s
            .windows(2)
            .all(|w| (w[1] - w[0] - 1.0 / rate).abs() < 1e-9));
        let reference = &runs(
            &RigConfig {
                sample_rate_hz: 500.0,
                ..config.clone()
            },
            &spec(),
        )[0];
        let duration = |r: &Run| *r.time_s.last().unwrap();
        assert!((duration(run) - duration(reference)).abs() <= 1.0 / rate + 1e-9);
    }
    // The boxcar smooths: at lock-up (a 10–40 ms transient) a 100 Hz point sample jumps
    // further between samples than the filtered one.
    let quiet = |decimation| RigConfig {
        sample_rate_hz: 100.0,
        force_noise_n: 0.0,
        repeats: 1,
        measurement: Measurement {
            decimation,
            ..Measurement::default()
        },
        ..RigConfig::default()
    };
    let jump = |r: &Run| {
        r.slip
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max)
    };
    let point = &runs(&quiet(Decimation::Point), &spec())[0];
    let boxcar = &runs(&quiet(Decimation::MovingAverage), &spec())[0];
    assert!(
        jump(boxcar) < jump(point),
        "{} vs {}",
        jump(boxcar),
        jump(point)
    );
}

/// The delay (s) of `shifted` against `base` (same instants, 1 kHz): the shift d in
/// 0–10 ms (0.05 ms steps) whose `base` interpolated at t − d is closest to `shifted` in
/// least squares.
fn delay_between(base: &[f64], shifted: &[f64], dt: f64) -> f64 {
    let at = |t: f64| {
        let x = t / dt;
        let i = x.floor() as usize;
        base[i] + (x - i as f64) * (base[i + 1] - base[i])
    };
    let cost = |d: f64| {
        (20..shifted.len() - 20)
            .map(|k| (shifted[k] - at(k as f64 * dt - d)).powi(2))
            .sum::<f64>()
    };
    (0..=200)
        .map(|i| i as f64 * 5e-5)
        .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
        .unwrap()
}

#[test]
fn causal_filters_delay_their_channels() {
    let at = |decimation, force_filter_hz| {
        let config = RigConfig {
            sample_rate_hz: 1000.0,
            force_noise_n: 0.0,
            repeats: 1,
            measurement: Measurement {
                decimation,
                force_filter_hz,
                ..Measurement::default()
            },
            ..RigConfig::default()
        };
        runs(&config, &spec()).remove(0)
    };
    let dt = 1e-3;
    let base = at(Decimation::Point, None);
    // The force cell's first-order filter at 50 Hz lags the force alone: by τ = 1/(2π·fc)
    // on a ramp, by less on a step such as the lock-up (its half-rise time is ln 2·τ);
    // measured 2.8 ms for τ 3.2 ms.
    let cell = at(Decimation::Point, Some(50.0));
    assert_eq!(cell.slip, base.slip, "the slip channel is not filtered");
    let tau = 1.0 / (2.0 * std::f64::consts::PI * 50.0);
    let lag = delay_between(&base.force_n, &cell.force_n, dt);
    assert!(
        (0.7 * tau..=1.05 * tau).contains(&lag),
        "force lag {lag} s, τ {tau} s"
    );
    // The Butterworth anti-alias filter (250 Hz at 1 kHz) delays slip and force alike.
    let aa = at(Decimation::Butterworth, None);
    let group = std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * 250.0);
    let (slip_lag, force_lag) = (
        delay_between(&base.slip, &aa.slip, dt),
        delay_between(&base.force_n, &aa.force_n, dt),
    );
    assert!(
        (slip_lag - group).abs() < 0.3e-3 && (force_lag - group).abs() < 0.3e-3,
        "slip {slip_lag} s, force {force_lag} s, group delay {group} s"
    );
    // Away from the transients a filter passes the signal unchanged.
    let i = 300; // free rolling, 0.3 s in
    assert!(
        (aa.force_n[i] - base.force_n[i]).abs() < 1e-6
            && (cell.force_n[i] - base.force_n[i]).abs() < 1e-6
    );
}

#[test]
fn skew_shifts_the_slip_channel() {
    let at = |skew_s| {
        let config = RigConfig {
            sample_rate_hz: 1000.0,
            force_noise_n: 0.0,
            repeats: 1,
            measurement: Measurement {
                skew_s,
                ..Measurement::default()
            },
            ..RigConfig::default()
        };
        runs(&config, &spec()).remove(0)
    };
    let base = at(0.0);
    for (skew, want) in [(0.008, 8isize), (-0.005, -5)] {
        let shifted = at(skew);
        assert_eq!(
            shifted.force_n, base.force_n,
            "the force channel is the reference"
        );
        // Cross-correlation of the slip rates: its peak is at the skew.
        let d = |r: &Run| r.slip.windows(2).map(|w| w[1] - w[0]).collect::<Vec<f64>>();
        let (a, b) = (d(&base), d(&shifted));
        let corr = |lag: isize| {
            (50..a.len() - 50)
                .map(|i| b[i] * a[(i as isize - lag) as usize])
                .sum::<f64>()
        };
        let best = (-20..=20)
            .max_by(|x, y| corr(*x).total_cmp(&corr(*y)))
            .unwrap();
        assert_eq!(best, want, "skew {skew} s");
    }
}

#[test]
fn slip_prescribed_rig_reaches_lock_with_the_truths_force() {
    let config = RigConfig {
        force_noise_n: 0.0,
        repeats: 2,
        measurement: Measurement {
            slip_prescribed_share: 1.0,
            ..Measurement::default()
        },
        ..RigConfig::default()
    };
    let s = spec();
    let model = Model::new(truth()).unwrap();
    let steady = |slip: f64| {
        model
            .steady(&Operating {
                slip,
                load_n: s.load_n,
                speed_mps: s.speed_mps,
                wetness: 0.0,
            })
            .force_n
    };
    for run in runs(&config, &s) {
        let locked = run.slip.iter().filter(|x| **x == -1.0).count();
        assert!(
            locked as f64 / 500.0 > 0.7,
            "{}: {locked} samples at lock",
            run.name
        );
        for i in 0..run.len() {
            assert!((run.force_n[i] - steady(run.slip[i])).abs() < 1e-6);
        }
        // The slip sweeps smoothly: no jump at lock-up as on the torque rig.
        let jump = run
            .slip
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        assert!(jump < 0.01, "{jump}");
    }
    // Half the runs slip-prescribed: some of each kind.
    let mixed = RigConfig {
        repeats: 8,
        force_noise_n: 0.0,
        measurement: Measurement {
            slip_prescribed_share: 0.5,
            ..Measurement::default()
        },
        ..RigConfig::default()
    };
    let kinds: Vec<bool> = runs(&mixed, &s)
        .iter()
        .map(|r| {
            r.slip
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(0.0, f64::max)
                < 0.01
        })
        .collect();
    assert!(
        kinds.iter().any(|k| *k) && kinds.iter().any(|k| !*k),
        "{kinds:?}"
    );
}

#[test]
fn ramp_shapes_change_the_time_to_lock() {
    let to_lock = |shape| {
        let config = RigConfig {
            force_noise_n: 0.0,
            repeats: 1,
            measurement: Measurement {
                ramp_shapes: vec![shape],
                ..Measurement::default()
            },
            ..RigConfig::default()
        };
        let run = runs(&config, &spec()).remove(0);
        run.time_s[run.slip.iter().position(|x| *x <= -0.999).unwrap()]
    };
    let (lin, cvx, ccv, s) = (
        to_lock(RampShape::Linear),
        to_lock(RampShape::Convex),
        to_lock(RampShape::Concave),
        to_lock(RampShape::SCurve),
    );
    assert!(ccv + 0.2 < lin && lin + 0.2 < cvx, "{ccv} {lin} {cvx}");
    assert!((s - lin).abs() > 0.05, "{s} {lin}");
}

#[test]
fn form_deviation_is_bounded_and_on_the_truth_side() {
    let dev = 0.005;
    let config = RigConfig {
        force_noise_n: 0.0,
        repeats: 1,
        measurement: Measurement {
            form_deviation: dev,
            ..Measurement::default()
        },
        ..RigConfig::default()
    };
    let s = spec();
    let model = Model::new(truth()).unwrap();
    let y1 = model.points(s.load_n, s.speed_mps, 0.0).y1;
    let run = runs(&config, &s).remove(0);
    let diff: Vec<f64> = (0..run.len())
        .map(|i| {
            run.force_n[i]
                - model
                    .steady(&Operating {
                        slip: run.slip[i],
                        load_n: s.load_n,
                        speed_mps: s.speed_mps,
                        wetness: 0.0,
                    })
                    .force_n
        })
        .collect();
    let worst = diff.iter().fold(0.0f64, |a, d| a.max(d.abs()));
    let bound = dev * y1 * s.load_n;
    assert!(
        worst <= bound * (1.0 + 1e-6) && worst > 0.5 * bound,
        "{worst} vs {bound}"
    );
    assert_eq!(diff[0], 0.0, "no deviation at zero slip");
    let other = RigConfig {
        seed: 2,
        ..config.clone()
    };
    assert_ne!(
        runs(&other, &s)[0].force_n,
        run.force_n,
        "shape drawn per seed"
    );
}

#[test]
fn noise_off_changes_only_the_noise() {
    let config = realistic(4);
    let clean = RigConfig {
        force_noise_n: 0.0,
        measurement: config.measurement.without_noise(),
        ..config.clone()
    };
    let s = ScenarioSpec::new(30_500.0, 8.4, 0.0, false);
    for (a, b) in runs(&config, &s).iter().zip(&runs(&clean, &s)) {
        assert_eq!(a.time_s, b.time_s);
        let residual: Vec<f64> = a
            .force_n
            .iter()
            .zip(&b.force_n)
            .map(|(x, y)| x - y)
            .collect();
        let (_, std) = mean_std(&residual);
        assert!((std / (0.006 * s.load_n) - 1.0).abs() < 0.1, "{std}");
        let eps = config.measurement.slip_offset_for(config.seed, &s.name);
        assert!(
            b.slip[..10].iter().all(|x| (x - eps).abs() < 1e-12),
            "offset kept"
        );
    }
}

#[test]
fn harsh_profile_runs() {
    let config = RigConfig {
        repeats: 2,
        ..Profile::harsh().apply(RigConfig::default())
    };
    let rs = runs(&config, &spec());
    assert!(rs.iter().all(|r| r.time_s[1] == 0.01));
    assert!(rs
        .iter()
        .all(|r| r.slip.iter().all(|s| s.is_finite() && s.abs() < 1.1)));
}
