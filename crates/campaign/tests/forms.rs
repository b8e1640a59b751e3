//! Effect families: the default forms reproduce the rig from before the families bit for
//! bit (fingerprints recorded from commit b0e37b9), and each form does what its
//! documentation says.

use qualityrail_campaign::effects::{Effect, Effects, Form, FormPool, RigEffect};
use qualityrail_campaign::rig::{
    simulate, simulate_scenario, truth::Truth, Profile, RigConfig, ScenarioSpec,
};
use qualityrail_campaign::{Campaign, Run};
use qualityrail_model::{Model, Operating, Params};

fn truth() -> Params {
    Params::default_tyre()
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

fn specs() -> [ScenarioSpec; 2] {
    [
        ScenarioSpec::new(25_500.0, 8.4, 0.0, false),
        ScenarioSpec::new(23_000.0, 5.0, 1.0, true),
    ]
}

/// Each effect alone at level 1, and all together on the harsh profile, with drive runs.
fn default_form_fingerprints() -> Vec<u64> {
    let mut out = Vec::new();
    for e in Effect::ALL {
        let mut fx = Effects::default();
        fx.set(e, 1.0);
        let config = RigConfig {
            repeats: 1,
            drive: true,
            effects: fx,
            seed: 11,
            ..RigConfig::default()
        };
        out.push(fingerprint(&simulate(&truth(), &config, &specs()).unwrap()));
    }
    let mut fx = Effects::default();
    for e in Effect::ALL {
        fx.set(e, 0.7);
    }
    let config = RigConfig {
        repeats: 1,
        drive: true,
        effects: fx,
        seed: 5,
        ..Profile::harsh().apply(RigConfig::default())
    };
    out.push(fingerprint(&simulate(&truth(), &config, &specs()).unwrap()));
    out
}

#[test]
fn forms_of_effects_that_are_off_change_nothing() {
    let config = RigConfig {
        repeats: 1,
        drive: true,
        seed: 11,
        ..RigConfig::default()
    };
    let clean = fingerprint(&simulate(&truth(), &config, &specs()).unwrap());
    let mut fx = Effects::default();
    fx.held_out_forms();
    let off = RigConfig {
        effects: fx,
        ..config.clone()
    };
    assert_eq!(
        fingerprint(&simulate(&truth(), &off, &specs()).unwrap()),
        clean
    );
    // Setting the default form explicitly is the default.
    let mut fx = Effects::default();
    fx.set(Effect::Judder, 1.0);
    let plain = fx;
    fx.set_form(Effect::Judder, Form::JudderNarrow).unwrap();
    assert_eq!(fx, plain);
}

#[test]
fn default_forms_are_the_previous_rig_bit_for_bit() {
    let got = default_form_fingerprints();
    let want: [u64; 8] = [
        0xa810777976e6dd30,
        0x235a808c634bd22b,
        0xcbf280c90b2eaa8a,
        0x0c57347a212eae24,
        0xa8ddfdc00e581c6f,
        0x4d8c6152d7ce29c1,
        0x607e4acfdb8aafc7,
        0x1d75c883b82b9563,
    ];
    assert_eq!(got, want);
}

// ---------------------------------------------------------------------------------------
// Each form does what its documentation says (sign and size at level 1).

/// A noise-free 500 Hz rig, one repeat.
fn quiet(effects: Effects) -> RigConfig {
    RigConfig {
        force_noise_n: 0.0,
        repeats: 1,
        effects,
        ..RigConfig::default()
    }
}

/// `effect` at `level` in `form`, parameters nominal, with the pinned `params`.
fn with_form(effect: impl Into<RigEffect> + Copy, form: Form, params: &[(&str, f64)]) -> Effects {
    let mut e = Effects::default();
    e.set(effect, 1.0);
    e.set_form(effect, form).unwrap();
    for (name, value) in params {
        e.set_parameter(effect, name, *value).unwrap();
    }
    e
}

/// The runs of `spec` with the effects as given (no campaign draw: nominal or pinned
/// parameters; per-run parameters drawn from the run's seed).
fn one(effects: Effects, spec: &ScenarioSpec, drive: bool) -> Vec<Run> {
    let config = RigConfig {
        drive,
        ..quiet(effects)
    };
    let truth = Truth::new(truth(), config.effects).unwrap();
    simulate_scenario(&truth, &config, spec)
}

fn model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| Model::new(truth()).unwrap())
}

fn steady(spec: &ScenarioSpec, slip: f64) -> f64 {
    model()
        .steady(&Operating {
            slip,
            load_n: spec.load_n,
            speed_mps: spec.speed_mps,
            wetness: spec.wetness,
        })
        .force_n
}

fn x1(spec: &ScenarioSpec) -> f64 {
    model().points(spec.load_n, spec.speed_mps, spec.wetness).x1
}

/// Index ranges of the lock episodes (|slip| ≥ 0.999).
fn locks(run: &Run) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, s) in run.slip.iter().enumerate() {
        match (s.abs() >= 0.999, start) {
            (true, None) => start = Some(i),
            (false, Some(a)) => {
                out.push(a..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        out.push(a..run.len());
    }
    out
}

/// Frequency (Hz) from the mean crossings of `f` sampled at `rate` (Hz), and the largest
/// deviation from the mean (N).
fn crossing_frequency(f: &[f64], rate: f64) -> (f64, f64) {
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let crossings = f
        .windows(2)
        .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
        .count();
    let amp = f.iter().map(|v| (v - mean).abs()).fold(0.0, f64::max);
    (crossings as f64 / 2.0 / (f.len() as f64 / rate), amp)
}

/// The longest lock's force (without its first 20 and last 2 samples).
fn lock_force(run: &Run) -> Vec<f64> {
    let l = locks(run).into_iter().max_by_key(|l| l.len()).unwrap();
    run.force_n[l.start + 20..l.end - 2].to_vec()
}

#[test]
fn rolling_resistance_forms() {
    let spec = ScenarioSpec::new(25_500.0, 8.4, 0.0, false);
    let v = spec.speed_mps;
    let run = &one(
        with_form(Effect::RollingResistance, Form::RollingSpeedLinear, &[]),
        &spec,
        false,
    )[0];
    let want = -(0.006 + 0.001 * v) * spec.load_n;
    assert!(
        (run.force_n[0] - want).abs() < 1e-9,
        "{} vs {want}",
        run.force_n[0]
    );
    for load in [18_500.0, 30_500.0] {
        let spec = ScenarioSpec::new(load, 8.4, 0.0, false);
        let run = &one(
            with_form(Effect::RollingResistance, Form::RollingLoadPower, &[]),
            &spec,
            false,
        )[0];
        let want = -0.008 * load * (load / 25_000.0f64).powf(-0.1);
        assert!(
            (run.force_n[0] - want).abs() < 1e-9,
            "{} vs {want}",
            run.force_n[0]
        );
        // Load-nonlinear: the coefficient falls with load (by 2 % from 25 to 30.5 kN).
        let c = -run.force_n[0] / load;
        assert!(
            if load > 25_000.0 {
                c < 0.008 * 0.985
            } else {
                c > 0.008 * 1.02
            },
            "{c}"
        );
    }
}

#[test]
fn relaxation_lag_forms() {
    let spec = ScenarioSpec::new(25_500.0, 8.4, 0.0, false);
    for form in [Form::LagSlip, Form::LagLoadLength] {
        let run = &one(with_form(Effect::RelaxationLag, form, &[]), &spec, false)[0];
        let diff: Vec<f64> = (0..run.len())
            .map(|i| run.force_n[i] - steady(&spec, run.slip[i]))
            .collect();
        let worst = diff.iter().fold(0.0f64, |a, d| a.max(d.abs()));
        assert!(worst > 1000.0, "{form}: the force lags the slip, {worst} N");
        // Below the peak on the ramp, the lagged force is smaller in magnitude than the
        // steady force of the current slip.
        let x1 = x1(&spec);
        let ramp: Vec<usize> = (1..run.len())
            .filter(|&i| {
                run.slip[i] < -0.2 * x1 && run.slip[i] > -0.8 * x1 && run.slip[i] < run.slip[i - 1]
            })
            .collect();
        assert!(!ramp.is_empty());
        let lagging = ramp
            .iter()
            .filter(|&&i| run.force_n[i].abs() < steady(&spec, run.slip[i]).abs())
            .count();
        assert!(
            lagging as f64 > 0.9 * ramp.len() as f64,
            "{form}: {lagging} of {}",
            ramp.len()
        );
        let end = locks(run)[0].end - 1;
        assert!(
            (run.force_n[end] - steady(&spec, -1.0)).abs() < 1.0,
            "{form}: settles at lock"
        );
    }
    // The load-dependent length.
    let e = with_form(Effect::RelaxationLag, Form::LagLoadLength, &[]);
    assert!((e.force_lag_length_m(30_000.0) - 0.15 * 1.2).abs() < 1e-12);
    assert_eq!(e.slip_lag_length_m(), 0.0);
    let e = with_form(Effect::RelaxationLag, Form::LagSlip, &[]);
    assert_eq!(e.force_lag_length_m(30_000.0), 0.0);
    assert!((e.slip_lag_length_m() - 0.15).abs() < 1e-12);
}

#[test]
fn judder_random_frequency_differs_between_runs() {
    let spec = ScenarioSpec::new(25_500.0, 8.4, 0.0, false);
    let config = RigConfig {
        repeats: 3,
        ..quiet(with_form(Effect::Judder, Form::JudderRandomFrequency, &[]))
    };
    let c = simulate(&truth(), &config, std::slice::from_ref(&spec)).unwrap();
    let freqs: Vec<f64> = c
        .runs
        .iter()
        .map(|r| crossing_frequency(&lock_force(r), 500.0).0)
        .collect();
    for f in &freqs {
        assert!((6.0..=28.0).contains(f), "{freqs:?}");
    }
    let a = config.effects.drawn(config.seed).parameters(Effect::Judder)[0];
    for r in &c.runs {
        let (_, amp) = crossing_frequency(&lock_force(r), 500.0);
        let full = a * spec.load_n;
        assert!(
            amp > 0.5 * full && amp < 1.6 * full,
            "amplitude {amp} N vs {full}"
        );
    }
    let spread = freqs.iter().cloned().fold(f64::MIN, f64::max)
        - freqs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 2.0, "frequencies differ between runs: {freqs:?}");
    // The drawn values, the same as the rig uses.
    let drawn = config.effects.drawn(config.seed);
    let a = drawn.parameters(Effect::Judder)[0];
    assert!((0.03..=0.05).contains(&a), "{a}");
    // The default form: 18 Hz in every run.
    let config = RigConfig {
        repeats: 3,
        ..quiet(with_form(Effect::Judder, Form::JudderNarrow, &[]))
    };
    let c = simulate(&truth(), &config, std::slice::from_ref(&spec)).unwrap();
    for r in &c.runs {
        let (f, _) = crossing_frequency(&lock_force(r), 500.0);
        assert!((f - 18.0).abs() < 3.0, "{f}");
    }
}

#[test]
fn judder_speed_tuned_and_late_onset() {
    let mut last = 0.0;
    for kmh in [4.0, 16.3] {
        let spec = ScenarioSpec::new(25_500.0, kmh, 0.0, false);
        let run = &one(
            with_form(Effect::Judder, Form::JudderSpeedTuned, &[]),
            &spec,
            false,
        )[0];
        let (f, amp) = crossing_frequency(&lock_force(run), 500.0);
        let want = 11.0 * (1.0 + spec.speed_mps / 5.0);
        assert!((f - want).abs() < 3.0, "{kmh} km/h: {f} Hz vs {want}");
        assert!(
            amp > 0.5 * 0.04 * spec.load_n && amp < 1.6 * 0.04 * spec.load_n,
            "{amp}"
        );
        assert!(f > last);
        last = f;
    }
    // Late onset: nothing until x1 + δ, full from x1 + δ + 0.1.
    let e = with_form(
        Effect::Judder,
        Form::JudderLateOnset,
        &[("onset_offset", 0.2)],
    );
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert_eq!(e.judder_n(-0.3, 0.15, 25_000.0, 0.0, half_pi), 0.0);
    assert!((e.judder_n(-0.46, 0.15, 25_000.0, 0.0, half_pi) - 1000.0).abs() < 1e-9);
    let spec = ScenarioSpec::new(25_500.0, 8.4, 0.0, false);
    let run = &one(e, &spec, false)[0];
    let i = run
        .slip
        .iter()
        .position(|s| *s < -(x1(&spec) + 0.15))
        .unwrap();
    assert!(
        (run.force_n[i] - steady(&spec, run.slip[i])).abs() < 1e-6,
        "no judder before the onset"
    );
    let (_, amp) = crossing_frequency(&lock_force(run), 500.0);
    assert!(amp > 0.5 * 0.04 * spec.load_n, "judder at lock: {amp}");
}

#[test]
fn thermal_forms() {
    let spec = ScenarioSpec::new(25_500.0, 16.3, 0.0, false);
    for (form, params, sign) in [
        (Form::ThermalSaturating, vec![], -1.0),
        (Form::ThermalSaturating, vec![("k", 0.15)], 1.0),
        (Form::ThermalDistance, vec![], -1.0),
        (Form::ThermalDistance, vec![("rate", 0.004)], 1.0),
    ] {
        let run = &one(with_form(Effect::Thermal, form, &params), &spec, false)[0];
        let l = locks(run);
        assert!(l.len() >= 2);
        let first = run.force_n[l[0].start + 2].abs();
        let last = run.force_n[l[l.len() - 1].end - 2].abs();
        let change = last / first - 1.0;
        assert!(
            sign * change > 0.005 && change.abs() < 0.2,
            "{form} {params:?}: {first} → {last}"
        );
    }
    // distance_drift: the size, from the recorded sliding distance.
    let run = &one(
        with_form(Effect::Thermal, Form::ThermalDistance, &[]),
        &spec,
        false,
    )[0];
    let dt = 1.0 / 500.0;
    let mut distance = 0.0;
    let l = locks(run);
    let end = l[l.len() - 1].end - 2;
    for i in 0..end {
        distance += (run.slip[i] * run.speed_mps[i]).abs() * dt;
    }
    let ratio = run.force_n[end] / steady(&spec, -1.0);
    let want = 1.0 - 0.004 * distance;
    assert!(
        (ratio - want).abs() < 2e-3,
        "{ratio} vs {want} after {distance} m"
    );
}

#[test]
fn sliding_velocity_forms() {
    for (form, g) in [
        (
            Form::SlidingExponential,
            (|v: f64| 1.0 - (-v / 1.0).exp()) as fn(f64) -> f64,
        ),
        (Form::SlidingLinearSaturating, |v: f64| (v / 2.0).min(1.0)),
    ] {
        for (wetness, kmh) in [(1.0, 16.3), (0.0, 16.3), (1.0, 4.0)] {
            let spec = ScenarioSpec::new(25_500.0, kmh, wetness, false);
            let run = &one(with_form(Effect::SlidingVelocity, form, &[]), &spec, false)[0];
            let i = locks(run)[0].start + 5;
            let ratio = run.force_n[i] / steady(&spec, -1.0);
            let v = spec.speed_mps;
            let share = wetness + (1.0 - wetness) * 0.5;
            let want = 1.0 - share * 0.2 * (g(v) - g(x1(&spec) * v));
            assert!(
                (ratio - want).abs() < 1e-9,
                "{form} {wetness} {kmh}: {ratio} vs {want}"
            );
            assert!(
                ratio < 0.99,
                "{form}: friction falls with sliding speed, also dry"
            );
        }
    }
}

#[test]
fn asymmetry_forms() {
    let spec = ScenarioSpec::new(25_500.0, 8.4, 0.0, false);
    let y2 = steady(&spec, 1.0);
    for (form, driving_lock) in [
        (Form::AsymmetryX1, 1.0),
        (Form::AsymmetryY1, 1.0),
        (Form::AsymmetryY2, 0.9),
    ] {
        let runs = one(with_form(Effect::Asymmetry, form, &[]), &spec, true);
        let at = |run: &Run| run.force_n[locks(run)[0].start + 5];
        assert!(
            (at(&runs[0]) + y2).abs() < 1e-6,
            "{form}: braking unchanged"
        );
        assert!(
            (at(&runs[1]) - driving_lock * y2).abs() < 1e-6,
            "{form}: driving lock"
        );
        // The driving curve's points.
        let e = with_form(Effect::Asymmetry, form, &[]);
        let p = model().points(spec.load_n, spec.speed_mps, 0.0);
        let d = e.points_at(p, 0.5);
        let want = match form {
            Form::AsymmetryX1 => (p.x1 * 1.2, p.y1, p.y2),
            Form::AsymmetryY1 => (p.x1, p.y1 * 0.9, p.y2),
            _ => (p.x1, p.y1, p.y2 * 0.9),
        };
        assert_eq!((d.x1, d.y1, d.y2), want, "{form}");
        assert_eq!(e.points_at(p, -0.5), p);
    }
}

/// Least-squares amplitudes of sines at `freqs` (Hz) in `f` sampled at 500 Hz, with a mean.
fn tone_amplitudes(f: &[f64], freqs: &[f64]) -> Vec<f64> {
    let n = 1 + 2 * freqs.len();
    let row = |i: usize| {
        let t = i as f64 / 500.0;
        let mut r = vec![1.0];
        for fr in freqs {
            let w = 2.0 * std::f64::consts::PI * fr * t;
            r.push(w.sin());
            r.push(w.cos());
        }
        r
    };
    let mut a = vec![vec![0.0; n + 1]; n];
    for (i, y) in f.iter().enumerate() {
        let r = row(i);
        for j in 0..n {
            for k in 0..n {
                a[j][k] += r[j] * r[k];
            }
            a[j][n] += r[j] * y;
        }
    }
    for c in 0..n {
        let p = (c..n)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        a.swap(c, p);
        for r in 0..n {
            if r != c {
                let m = a[r][c] / a[c][c];
                let pivot = a[c].clone();
                for (v, p) in a[r].iter_mut().zip(&pivot).skip(c) {
                    *v -= m * p;
                }
            }
        }
    }
    let x: Vec<f64> = (0..n).map(|j| a[j][n] / a[j][j]).collect();
    (0..freqs.len())
        .map(|k| x[1 + 2 * k].hypot(x[2 + 2 * k]))
        .collect()
}

#[test]
fn load_oscillation_forms() {
    let spec = ScenarioSpec::new(25_500.0, 4.0, 0.0, false);
    let y2 = steady(&spec, -1.0).abs();
    let e = with_form(
        Effect::LoadOscillation,
        Form::LoadSingle,
        &[("frequency", 5.0)],
    );
    let run = &one(e, &spec, false)[0];
    assert!(
        run.load_n.iter().all(|l| *l == spec.load_n),
        "the load column keeps the nominal load"
    );
    let f = lock_force(run);
    let amps = tone_amplitudes(&f, &[5.0]);
    assert!((amps[0] / y2 - 0.1).abs() < 0.03, "±10 % at 5 Hz: {amps:?}");
    let e = with_form(
        Effect::LoadOscillation,
        Form::LoadTwoTone,
        &[
            ("frequency1", 2.0),
            ("frequency2", 5.5),
            ("amplitude2", 0.08),
        ],
    );
    let run = &one(e, &spec, false)[0];
    let amps = tone_amplitudes(&lock_force(run), &[2.0, 5.5]);
    assert!((amps[0] / y2 - 0.05).abs() < 0.02, "{amps:?}");
    assert!((amps[1] / y2 - 0.08).abs() < 0.02, "{amps:?}");
}

/// The lag (samples, −30..=30) that maximises the correlation of the differences of `a`
/// with those of `b` shifted: `a[k] ≈ b[k − lag]`.
fn best_lag(a: &[f64], b: &[f64]) -> i64 {
    let da: Vec<f64> = a.windows(2).map(|w| w[1] - w[0]).collect();
    let db: Vec<f64> = b.windows(2).map(|w| w[1] - w[0]).collect();
    (-30i64..=30)
        .max_by(|&x, &y| {
            let c = |lag: i64| -> f64 {
                (40..da.len() - 40)
                    .map(|k| da[k] * db[(k as i64 - lag) as usize])
                    .sum()
            };
            c(x).total_cmp(&c(y))
        })
        .unwrap()
}

#[test]
fn channel_delay_shifts_the_force() {
    let specs = [ScenarioSpec::new(25_500.0, 8.4, 0.0, false)];
    let mut fx = Effects::default();
    fx.set(RigEffect::ChannelDelay, 1.0);
    let config = RigConfig {
        repeats: 1,
        seed: 3,
        force_noise_n: 0.0,
        effects: fx,
        ..RigConfig::default()
    };
    let plain = RigConfig {
        effects: Effects::default(),
        ..config.clone()
    };
    let a = simulate(&truth(), &config, &specs).unwrap();
    let b = simulate(&truth(), &plain, &specs).unwrap();
    let d = fx.drawn(config.seed).channel_delay_s();
    assert!((0.002..=0.015).contains(&d), "{d}");
    let (ra, rb) = (&a.runs[0], &b.runs[0]);
    assert_eq!(ra.slip, rb.slip, "only the force channel moves");
    let lag = best_lag(&ra.force_n, &rb.force_n);
    assert!(
        (lag as f64 - d * 500.0).abs() <= 1.0,
        "lag {lag} samples, delay {d} s"
    );
    // Pinned 10 ms, level 1.5: 15 ms = 7.5 samples; the force at k is the force at
    // t − d, interpolated (no noise).
    let mut fx = Effects::default();
    fx.set(RigEffect::ChannelDelay, 1.5);
    fx.set_parameter(RigEffect::ChannelDelay, "delay", 0.010)
        .unwrap();
    let config = RigConfig {
        force_noise_n: 0.0,
        effects: fx,
        ..config
    };
    let plain = RigConfig {
        force_noise_n: 0.0,
        ..plain
    };
    let a = simulate(&truth(), &config, &specs).unwrap();
    let b = simulate(&truth(), &plain, &specs).unwrap();
    let (ra, rb) = (&a.runs[0], &b.runs[0]);
    assert!((best_lag(&ra.force_n, &rb.force_n) - 7).abs() <= 1);
    assert_eq!(ra.force_n[0], rb.force_n[0]);
    // 10 ms at level 1 = 5 recorded samples: the force column is the undelayed one
    // shifted by 5 samples.
    let mut fx = Effects::default();
    fx.set(RigEffect::ChannelDelay, 1.0);
    fx.set_parameter(RigEffect::ChannelDelay, "delay", 0.010)
        .unwrap();
    let a = simulate(
        &truth(),
        &RigConfig {
            effects: fx,
            ..config.clone()
        },
        &specs,
    )
    .unwrap();
    let (ra, rb) = (&a.runs[0], &b.runs[0]);
    let worst = (5..ra.len())
        .map(|k| (ra.force_n[k] - rb.force_n[k - 5]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "shifted by 5 samples: worst {worst} N");
    assert!((1..ra.len()).any(|k| (ra.force_n[k] - rb.force_n[k]).abs() > 100.0));
    // Per run: a delay per run in [2, 15] ms.
    let mut fx = Effects::default();
    fx.set(RigEffect::ChannelDelay, 1.0);
    fx.set_form(RigEffect::ChannelDelay, Form::DelayPerRun)
        .unwrap();
    let ds: Vec<f64> = (0..5).map(|s| fx.for_run(s).channel_delay_s()).collect();
    assert!(ds.iter().all(|d| (0.002..=0.015).contains(d)), "{ds:?}");
    assert!(ds.windows(2).any(|w| w[0] != w[1]), "{ds:?}");
}

// ---------------------------------------------------------------------------------------
// The API: forms, held-out forms, random forms, draws, parsing.

#[test]
fn forms_and_held_out() {
    for effect in RigEffect::ALL {
        let all = Form::all_for(effect);
        let want = if effect == RigEffect::ChannelDelay {
            2
        } else {
            3
        };
        assert!(all.len() >= want, "{effect}: {all:?}");
        assert!(all[0].is_default() && Form::default_for(effect) == all[0]);
        assert_eq!(
            all.iter().filter(|f| f.is_held_out()).count(),
            1,
            "{effect}"
        );
        assert!(!Form::held_out(effect).is_default());
        assert!(!Form::tuning_for(effect).contains(&Form::held_out(effect)));
        for f in &all {
            assert_eq!(f.effect(), effect);
            assert_eq!(Form::from_name(effect, f.name()), Some(*f));
            assert!(f.params().len() <= qualityrail_campaign::effects::MAX_PARAMS);
            for p in f.params() {
                assert!(
                    p.lo <= p.hi && (p.lo..=p.hi).contains(&p.nominal.abs()),
                    "{f} {}",
                    p.name
                );
            }
        }
    }
    let mut e = Effects::default();
    for seed in 0..50 {
        e.random_forms(seed, FormPool::Tuning);
        for effect in RigEffect::ALL {
            assert!(!e.form(effect).is_held_out());
        }
    }
    let mut a = Effects::default();
    a.random_forms(9, FormPool::Any);
    let mut b = Effects::default();
    b.random_forms(9, FormPool::Any);
    assert_eq!(a, b, "deterministic");
    e.held_out_forms();
    assert!(RigEffect::ALL.iter().all(|&x| e.form(x).is_held_out()));
    assert!(e
        .set_form(Effect::Judder, Form::ThermalExp)
        .unwrap_err()
        .contains("not one of judder's"));
}

#[test]
fn parameters_are_drawn_in_range_per_seed() {
    let mut e = Effects::default();
    for effect in RigEffect::ALL {
        e.set(effect, 1.0);
    }
    e.held_out_forms();
    e.set_form(Effect::Thermal, Form::ThermalSaturating)
        .unwrap();
    let a = e.drawn(1);
    assert_eq!(a, e.drawn(1));
    assert_ne!(a, e.drawn(2));
    let mut signs = Vec::new();
    for seed in 0..40 {
        let d = e.drawn(seed);
        for effect in RigEffect::ALL {
            for (p, v) in d.form(effect).params().iter().zip(d.parameters(effect)) {
                if !p.per_run {
                    assert!(
                        (p.lo..=p.hi).contains(&v.abs()),
                        "{effect} {} = {v}",
                        p.name
                    );
                    assert!(p.signed || v >= 0.0);
                }
            }
        }
        signs.push(d.parameters(Effect::Thermal)[0] > 0.0);
    }
    assert!(
        signs.contains(&true) && signs.contains(&false),
        "thermal k of either sign"
    );
    // Off effects and default forms draw nothing.
    let mut off = e;
    off.set(Effect::Judder, 0.0);
    assert_eq!(
        off.drawn(3).parameters(Effect::Judder),
        off.parameters(Effect::Judder)
    );
    let d = Effects::default();
    assert_eq!(d.drawn(3), d);
    assert!(a
        .describe(Effect::Judder)
        .starts_with("judder@speed_tuned (held out): amplitude = "));
}

#[test]
fn parsing_forms() {
    let e = Effects::parse(&[
        "judder=0.5@random_frequency".into(),
        "thermal@saturating".into(),
        "channel_delay=2".into(),
        "asymmetry=1".into(),
    ])
    .unwrap();
    assert_eq!(e.level(Effect::Judder), 0.5);
    assert_eq!(e.form(Effect::Judder), Form::JudderRandomFrequency);
    assert_eq!(e.level(Effect::Thermal), 1.0);
    assert_eq!(e.form(Effect::Thermal), Form::ThermalSaturating);
    assert_eq!(e.level(RigEffect::ChannelDelay), 2.0);
    assert_eq!(e.form(Effect::Asymmetry), Form::AsymmetryAll);
    assert_eq!(e.active().len(), 3);
    assert_eq!(e.active_all().len(), 4);
    let err = Effects::parse(&["judder=1@wobbly".into()]).unwrap_err();
    assert_eq!(
        err,
        "effect 'judder=1@wobbly': unknown form 'wobbly' of judder (valid: narrow_18hz, \
         random_frequency, late_onset, gaussian, speed_tuned (held out))"
    );
    let err = Effects::parse(&["squeal@x".into()]).unwrap_err();
    assert!(
        err.contains("unknown effect 'squeal'") && err.contains("channel_delay"),
        "{err}"
    );
    let err = Effects::parse(&["thermal=x@saturating".into()]).unwrap_err();
    assert!(err.contains("is not a number"), "{err}");
    let mut e = Effects::default();
    let err = e.set_parameter(Effect::Judder, "f", 3.0).unwrap_err();
    assert_eq!(
        err,
        "judder@narrow_18hz has no parameter 'f' (valid: amplitude, frequency, bandwidth)"
    );
}

/// `judder@gaussian`: narrow-band Gaussian noise — its 0.4 s block RMS wanders (a tone's
/// stays put), its level is A·Fz on a dry rail and A·q·Fz on a wet one, its zero crossings
/// near the centre frequency; the resonator keeps unit variance.
#[test]
fn judder_gaussian_has_a_random_envelope_on_both_rails() {
    let e = with_form(Effect::Judder, Form::JudderGaussian, &[("frequency", 14.0), ("bandwidth", 2.0), ("wet_share", 0.5)]);
    // The resonator alone: E|z|² = 1 over a long stretch (4000 s: the estimate's scatter
    // is ≈ 1 %).
    let mut z = [std::f64::consts::FRAC_1_SQRT_2, 0.0];
    use rand::SeedableRng;
    use rand_distr::Distribution;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut sq = 0.0;
    let steps = 2_000_000;
    for _ in 0..steps {
        let (a, b): (f64, f64) = (rand_distr::StandardNormal.sample(&mut rng), rand_distr::StandardNormal.sample(&mut rng));
        z = e.judder_gaussian_step(z, 2e-3, a, b);
        sq += z[0] * z[0] + z[1] * z[1];
    }
    assert!((sq / steps as f64 - 1.0).abs() < 0.05, "E|z|² = {}", sq / steps as f64);
    // Nothing from the phase forms' force, nothing before the peak.
    assert_eq!(e.judder_n(-0.8, 0.15, 25_000.0, 0.0, 1.0), 0.0);
    assert_eq!(e.judder_gaussian_n(-0.1, 0.15, 25_000.0, 0.0, [1.0, 0.0]), 0.0);
    let mut rms = Vec::new();
    for wetness in [0.0, 1.0] {
        let spec = ScenarioSpec::new(25_500.0, 8.4, wetness, false);
        let runs = one(e, &spec, false);
        let lock = lock_force(&runs[0]);
        let mean = lock.iter().sum::<f64>() / lock.len() as f64;
        let d: Vec<f64> = lock.iter().map(|v| v - mean).collect();
        // The periodogram's peak over 5–30 Hz (zero crossings would count the Lorentzian
        // tails of the resonator's spectrum).
        let power = |f: f64| {
            let w = 2.0 * std::f64::consts::PI * f / 500.0;
            let (c, s) = d.iter().enumerate().fold((0.0, 0.0), |(c, s), (i, v)| (c + v * (w * i as f64).cos(), s + v * (w * i as f64).sin()));
            c * c + s * s
        };
        let f = (0..=100).map(|k| 5.0 + 0.25 * k as f64).max_by(|a, b| power(*a).total_cmp(&power(*b))).unwrap();
        assert!((10.0..=18.0).contains(&f), "wetness {wetness}: peak at {f} Hz");
        let block = 200; // 0.4 s at 500 Hz
        let blocks: Vec<f64> = d.chunks_exact(block).map(|c| (c.iter().map(|v| v * v).sum::<f64>() / block as f64).sqrt()).collect();
        assert!(blocks.len() >= 3, "{} blocks", blocks.len());
        let m = blocks.iter().sum::<f64>() / blocks.len() as f64;
        let spread = blocks.iter().map(|b| (b - m).abs()).sum::<f64>() / blocks.len() as f64 / m;
        assert!(spread > 0.08, "wetness {wetness}: block RMS {blocks:?}");
        rms.push((d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt());
    }
    let dry_want = 0.03 * 25_500.0;
    assert!((rms[0] / dry_want - 1.0).abs() < 0.4, "dry RMS {} vs {dry_want}", rms[0]);
    assert!((rms[1] / rms[0] - 0.5).abs() < 0.3, "wet/dry {} (share 0.5)", rms[1] / rms[0]);
}
