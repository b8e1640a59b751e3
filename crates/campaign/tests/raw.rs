//! The rig's raw channels: the same runs as the campaign, the wheel speed in place of the
//! slip, so that the slip computed from them with the true radius is the recorded one.

use qualityrail_campaign::raw::{read_raw_bytes, to_campaign, write_raw, RawOptions};
use qualityrail_campaign::rig::{
    raw_radius_m, simulate, simulate_with_raw, Profile, RigConfig, ScenarioSpec,
};
use qualityrail_model::kinematics::longitudinal_slip;
use qualityrail_model::Params;

fn specs() -> Vec<ScenarioSpec> {
    vec![
        ScenarioSpec::new(25_500.0, 8.4, 0.0, false),
        ScenarioSpec::new(23_000.0, 5.0, 1.0, true),
    ]
}

#[test]
fn exact_raw_channels_give_the_campaign_and_change_nothing() {
    let config = RigConfig {
        repeats: 2,
        drive: true,
        ..RigConfig::default()
    };
    let (campaign, raw) = simulate_with_raw(&Params::default_tyre(), &config, &specs()).unwrap();
    // The campaign made beside the raw channels is the plain rig's, bit for bit.
    assert_eq!(
        campaign,
        simulate(&Params::default_tyre(), &config, &specs()).unwrap()
    );
    assert_eq!(raw.runs.len(), campaign.runs.len());
    for spec in specs() {
        assert_eq!(raw_radius_m(&config, &spec.name), 0.49);
    }
    let back = to_campaign(&raw, &vec![0.49; raw.runs.len()]);
    for (a, b) in campaign.runs.iter().zip(&back.runs) {
        assert_eq!((&a.name, &a.scenario), (&b.name, &b.scenario));
        assert_eq!(a.force_n, b.force_n);
        let worst = a
            .slip
            .iter()
            .zip(&b.slip)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-14, "{}: {worst}", a.name);
    }
    // Written and read back: ω to 1e-7 rad/s, the slip to a few 1e-8.
    let mut text = Vec::new();
    write_raw(&mut text, &raw).unwrap();
    let read = read_raw_bytes(&text, "raw.csv", &RawOptions::default()).unwrap();
    let back = to_campaign(&read, &vec![0.49; read.runs.len()]);
    for (a, b) in campaign.runs.iter().zip(&back.runs) {
        let worst = a
            .slip
            .iter()
            .zip(&b.slip)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e-7, "{}: {worst}", a.name);
    }
}

#[test]
fn realistic_raw_channels_carry_the_radius_error_and_encoder_noise() {
    let config = RigConfig {
        repeats: 1,
        seed: 3,
        ..Profile::realistic().apply(RigConfig::default())
    };
    let (campaign, raw) = simulate_with_raw(&Params::default_tyre(), &config, &specs()).unwrap();
    let quiet = RigConfig {
        measurement: qualityrail_campaign::rig::Measurement {
            speed_noise: 0.0,
            ..config.measurement.clone()
        },
        ..config.clone()
    };
    let (quiet_campaign, quiet_raw) =
        simulate_with_raw(&Params::default_tyre(), &quiet, &specs()).unwrap();
    for spec in specs() {
        let r = raw_radius_m(&config, &spec.name);
        let eps = 0.49 / r - 1.0;
        assert!(eps.abs() <= 0.001 && eps != 0.0, "{}: {eps}", spec.name);
    }
    for ((a, w), spec) in quiet_campaign.runs.iter().zip(&quiet_raw.runs).zip(specs()) {
        // With the nominal radius and an exact speed: the normal path's recorded slip
        // (1 + ε)(1 + s) − 1 + noise, up to the noise × ε.
        let nominal: Vec<f64> = w
            .wheel_speed_radps
            .iter()
            .zip(&w.speed_mps)
            .map(|(&o, &v)| longitudinal_slip(o, 0.49, v))
            .collect();
        let worst = a
            .slip
            .iter()
            .zip(&nominal)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-5, "{}: {worst}", a.name);
        // With the true radius the offset is gone: free rolling (before the first ramp)
        // averages 0 to within its noise.
        let r = raw_radius_m(&quiet, &spec.name);
        let free: Vec<f64> = (0..w.len())
            .filter(|&i| w.time_s[i] < 0.78)
            .map(|i| longitudinal_slip(w.wheel_speed_radps[i], r, w.speed_mps[i]))
            .collect();
        let mean = free.iter().sum::<f64>() / free.len() as f64;
        assert!(
            mean.abs() < 5.0 * 0.003 / (free.len() as f64).sqrt(),
            "{mean}"
        );
    }
    // The speed noise enters the slip computed from raw channels; the other channels are
    // the campaign's.
    for (a, w) in campaign.runs.iter().zip(&raw.runs) {
        assert_eq!(a.force_n, w.force_n);
        assert_eq!(a.speed_mps, w.speed_mps);
        assert_eq!(a.load_n, w.load_n);
    }
}
