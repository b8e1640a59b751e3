//! The virtual rig: the published braked-wheel rig simulated in the time domain.
//!
//! A tyre on a wheel is towed along a rail at constant speed V under a constant vertical
//! load. A brake torque ramps up until the wheel locks, holds, and is released; the
//! load cell measures the longitudinal force, an encoder the wheel speed (hence slip).
//!
//! - Wheel spin dynamics ([`wheel`]): `J·dω/dt = T − R·F`, R = 0.49 m, J = 15 kg·m²,
//!   integrated with 8 linearly implicit sub-steps per sample (0.25 ms at 500 Hz).
//! - Tyre force F: the QUALITYRAIL truth model ([`truth`], the documented truth set,
//!   `data/default.toml` by default) with the chosen [`Effects`].
//! - Each braking ([`schedule`]): free rolling 0.8 s, brake-torque ramp from 0 to
//!   1.3 × R·Fz·max(y1, y2) (so the wheel locks before the ramp ends) over 2.5 s ×
//!   the repeat's factor (1.0, 0.6, 1.6 for repeats 1, 2, 3) × a random ±10 %, hold
//!   0.8 s at lock, release over 0.3 s, free rolling 0.8 s. The ramp rate thus varies
//!   between repeats and between brakings.
//! - A run has as many brakings as fit on an 80 m test track, at least 1 and at most 4
//!   (4 at 4 and 8.4 km/h, 2–3 at 15 and 16.3 km/h). Each scenario has 3 repeats (runs).
//!   With `drive`, each repeat also has a driving run: the same programme with a drive
//!   torque, wheelspin limited by the motor at s = +1.
//! - Measurement ([`measurement`]): by default (the `exact` profile, today's rig) point
//!   samples at 500 Hz (a load-cell rig's usual 100 Hz–1 kHz; 500 Hz puts several samples
//!   into the 10–40 ms lock-up and spin-up transients) and white Gaussian force noise of
//!   50 N RMS (0.1 % of a 50 kN strain-gauge cell's full scale, 0.3–0.7 % of the peak
//!   forces); slip, load, speed and wetness written as set (with the `load_oscillation`
//!   effect the load column keeps the nominal load). A [`Measurement`] adds slip, speed
//!   and load noise, load-proportional force noise, an anti-alias filter before the
//!   decimation, a skew of the slip channel, a rolling-radius error, a model-form
//!   deviation of the truth curve, slip-prescribed runs and non-linear ramp shapes; the
//!   profiles `realistic` and `harsh` ([`Profile`]) are synthetic assumptions.
//! - Integration: max(8, ⌈2 kHz / rate⌉) sub-steps per recorded sample (8 at 500 Hz,
//!   20 at 100 Hz), so the internal rate is an integer multiple of the recorded one and
//!   ≥ 2 kHz.
//! - Deterministic: each run draws from its own ChaCha8 stream, seeded from the seed and
//!   the run's name, so a run does not change when other scenarios are added. The
//!   measurement's noise and its programme choices (rig type, ramp shapes) come from two
//!   further streams of the run (other salts), the slip offset from the seed and the
//!   scenario's name, the form deviation from the seed alone: the `exact` profile draws
//!   nothing from them and reproduces the campaign of the rig before measurement models
//!   bit for bit, and switching the noise off changes nothing but the noise.
//! - Effect forms ([`Effects`], [`crate::effects::Form`]): [`simulate`] draws each
//!   effect's per-campaign form parameters from the seed and the effect
//!   ([`Effects::drawn`]), each run its per-run ones from the run's seed and the effect
//!   ([`Effects::for_run`]), both from streams of their own; the default forms draw
//!   nothing and reproduce the rig before effect families bit for bit. The
//!   `channel_delay` effect delays the recorded force channel in the fine internal
//!   signal (as the skew does for the slip channel).
//! - Raw channels ([`simulate_with_raw`], `qualityrail rig --raw`): the same runs with the
//!   wheel speed ω instead of the slip, for `qualityrail import`; the rolling-radius
//!   error becomes the wheel's true radius R/(1 + ε) ([`raw_radius_m`]) and the slip
//!   noise the encoder's noise on ω ([`simulate_run_with_raw`]).

pub mod filter;
pub mod measurement;
pub mod schedule;
pub mod truth;
pub mod wheel;

use qualityrail_model::{kinematics, ParamError, Params};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::effects::{Effects, Form};
use crate::format::{Campaign, Run, Sample};
use crate::raw::{RawCampaign, RawRun};
use crate::scenario::{scenario_name, VALIDATION_PREFIX};
pub use measurement::{Decimation, Measurement, Profile, ProfileError, RampShape};
use schedule::{Braking, Phases, Schedule};
use truth::Truth;
use wheel::Wheel;

/// The loads of the test matrix (N).
pub const MATRIX_LOADS_N: [f64; 3] = [18_500.0, 25_500.0, 30_500.0];
/// The speeds of the test matrix (km/h).
pub const MATRIX_SPEEDS_KMH: [f64; 3] = [4.0, 8.4, 16.3];
/// The validation tests: (load N, speed km/h, wetness).
pub const VALIDATION_TESTS: [(f64, f64, f64); 2] = [(28_000.0, 15.0, 0.0), (23_000.0, 5.0, 1.0)];

/// One scenario to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioSpec {
    /// Its name in the `scenario` column, e.g. `dry_25.5kN_8.4kmh`, `val_dry_28kN_15kmh`.
    pub name: String,
    /// Vertical load (N).
    pub load_n: f64,
    /// Towed speed (m/s), > 0.
    pub speed_mps: f64,
    /// Rail wetness (1): 0 dry, 1 wet.
    pub wetness: f64,
}

impl ScenarioSpec {
    /// The scenario at load (N), speed (km/h) and wetness (1), named by
    /// [`scenario_name`], with the `val_` prefix if `validation`.
    pub fn new(load_n: f64, speed_kmh: f64, wetness: f64, validation: bool) -> ScenarioSpec {
        let speed_mps = speed_kmh / 3.6;
        let name = scenario_name(load_n, speed_mps, wetness);
        ScenarioSpec {
            name: if validation {
                format!("{VALIDATION_PREFIX}{name}")
            } else {
                name
            },
            load_n,
            speed_mps,
            wetness,
        }
    }
}

/// The published campaign: the 18 scenarios (loads 18.5, 25.5, 30.5 kN × speeds 4, 8.4,
/// 16.3 km/h × dry, wet; dry first, then by load, then by speed) and the two validation
/// tests (dry 28 kN 15 km/h, wet 23 kN 5 km/h).
pub fn test_matrix() -> Vec<ScenarioSpec> {
    let mut out = Vec::new();
    for wetness in [0.0, 1.0] {
        for load in MATRIX_LOADS_N {
            for speed in MATRIX_SPEEDS_KMH {
                out.push(ScenarioSpec::new(load, speed, wetness, false));
            }
        }
    }
    for (load, speed, wetness) in VALIDATION_TESTS {
        out.push(ScenarioSpec::new(load, speed, wetness, true));
    }
    out
}

/// Settings of the virtual rig. [`RigConfig::default`] is the documented rig (the
/// `exact` measurement profile).
#[derive(Clone, Debug, PartialEq)]
pub struct RigConfig {
    /// Recorded sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Least integration sub-steps per recorded sample (1); the rig uses
    /// [`Measurement::fine_substeps`] (at least this, and an internal rate ≥ 2 kHz).
    pub substeps: usize,
    /// Constant RMS of the load cell's white Gaussian force noise (N); adds in variance
    /// to the measurement's load-proportional part.
    pub force_noise_n: f64,
    /// How the recorder measures beyond the sample rate and the constant force noise;
    /// the default is today's rig.
    pub measurement: Measurement,
    /// Repeats (runs) per scenario and direction (1).
    pub repeats: usize,
    /// Largest number of brakings per run (1).
    pub max_brakings: usize,
    /// Length of test track available for one run (m).
    pub track_length_m: f64,
    /// Ramp-duration factor of each repeat (1), cycled.
    pub ramp_factors: Vec<f64>,
    /// Relative random variation of each braking's ramp duration (1), uniform ±.
    pub ramp_jitter: f64,
    /// Largest torque as a multiple of R·Fz·max(y1, y2) (1), > 1 so the wheel locks.
    pub torque_margin: f64,
    /// Phase durations of one braking (s).
    pub phases: Phases,
    /// The wheel.
    pub wheel: Wheel,
    /// Whether to add driving runs (positive slip).
    pub drive: bool,
    /// Truth-side effects.
    pub effects: Effects,
    /// Seed of the noise and of the ramp variation.
    pub seed: u64,
}

impl Default for RigConfig {
    fn default() -> Self {
        RigConfig {
            sample_rate_hz: 500.0,
            substeps: 8,
            force_noise_n: 50.0,
            measurement: Measurement::default(),
            repeats: 3,
            max_brakings: 4,
            track_length_m: 80.0,
            ramp_factors: vec![1.0, 0.6, 1.6],
            ramp_jitter: 0.1,
            torque_margin: 1.3,
            phases: Phases::default(),
            wheel: Wheel::default(),
            drive: false,
            effects: Effects::default(),
            seed: 1,
        }
    }
}

/// Braking (negative slip) or driving (positive slip).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// Brake torque: slip from 0 to −1.
    Brake,
    /// Drive torque: slip from 0 to +1.
    Drive,
}

impl Direction {
    fn word(self) -> &'static str {
        match self {
            Direction::Brake => "brake",
            Direction::Drive => "drive",
        }
    }

    fn sign(self) -> f64 {
        match self {
            Direction::Brake => -1.0,
            Direction::Drive => 1.0,
        }
    }
}

/// SplitMix64 finaliser: spreads the bits of `x`.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// FNV-1a (64 bit) of the name `name`: a stable hash of a run's or scenario's name.
pub fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The seed of the run called `name`: [`name_hash`] of the name mixed with `seed`.
pub fn run_seed(seed: u64, name: &str) -> u64 {
    mix(seed ^ mix(name_hash(name)))
}

/// The torque programme of one run (see the module documentation).
fn schedule(
    truth: &Truth,
    config: &RigConfig,
    spec: &ScenarioSpec,
    repeat: usize,
    rng: &mut ChaCha8Rng,
) -> Schedule {
    let factor = config
        .ramp_factors
        .get(repeat % config.ramp_factors.len().max(1))
        .copied()
        .unwrap_or(1.0);
    let mu = truth.max_friction(spec.load_n, spec.speed_mps, spec.wetness);
    let torque_max_nm = config.torque_margin * config.wheel.radius_m * spec.load_n * mu;
    let mut out = Schedule::default();
    let mut start = 0.0;
    while out.brakings.len() < config.max_brakings.max(1) {
        let jitter = 1.0 + config.ramp_jitter * (2.0 * rng.random::<f64>() - 1.0);
        let mut phases = config.phases;
        phases.ramp_s *= factor * jitter;
        let braking = Braking {
            start_s: start,
            phases,
            torque_max_nm,
            shape: RampShape::Linear,
        };
        let end = start + braking.duration_s();
        if !out.brakings.is_empty() && end * spec.speed_mps > config.track_length_m {
            break;
        }
        out.brakings.push(braking);
        start = end;
    }
    out
}

/// The time-varying state of one run.
struct RunState {
    /// Wheel angular speed (rad/s).
    omega: f64,
    /// Lagged curve force (N), used when there is a relaxation length.
    lagged_n: f64,
    /// Lagged slip seen by the curve (1), used by `relaxation_lag@slip_lag`.
    lagged_slip: f64,
    /// Thermal state: accumulated sliding work (J), or the sliding distance (m) with
    /// `thermal@distance_drift`.
    thermal_j: f64,
    /// Judder oscillator phase (rad).
    judder_rad: f64,
    /// The `judder@gaussian` resonator's state (complex, unit variance).
    judder_z: [f64; 2],
}

/// Linear interpolation in `fine` at the fractional index `x`, clamped to its ends; an
/// integral `x` returns the sample itself.
fn sample_at(fine: &[f64], x: f64) -> f64 {
    let last = fine.len() - 1;
    if x <= 0.0 {
        return fine[0];
    }
    if x >= last as f64 {
        return fine[last];
    }
    let i = x.floor();
    let frac = x - i;
    let i = i as usize;
    if frac == 0.0 {
        fine[i]
    } else {
        fine[i] + frac * (fine[i + 1] - fine[i])
    }
}

/// The recorded value at fine index `centre` of the fine signal `fine` delayed by `delay`
/// fine steps: a point sample, or the boxcar of `width` fine steps (one recorded period)
/// centred there (odd width: equal taps; even: half taps at both ends).
fn record(fine: &[f64], centre: usize, delay: f64, width: usize, decimation: Decimation) -> f64 {
    let x = centre as f64 - delay;
    match decimation {
        Decimation::Point | Decimation::Butterworth => sample_at(fine, x),
        Decimation::MovingAverage => {
            let half = (width / 2) as isize;
            let mut sum = 0.0;
            for o in -half..=half {
                let w = if width % 2 == 0 && o.unsigned_abs() == width / 2 {
                    0.5
                } else {
                    1.0
                };
                sum += w * sample_at(fine, x + o as f64);
            }
            sum / width as f64
        }
    }
}

/// Simulates one run of `spec` (repeat `repeat`, 0-based) in `direction`.
///
/// The wheel is integrated at the fine internal rate (k = [`Measurement::fine_substeps`]
/// sub-steps per recorded sample); the fine slip and force are kept, and the recorder
/// makes the channels of `config.measurement` from them (see [`measurement`]).
pub fn simulate_run(
    truth: &Truth,
    config: &RigConfig,
    spec: &ScenarioSpec,
    repeat: usize,
    direction: Direction,
) -> Run {
    simulate_recorded(truth, config, spec, repeat, direction, false).0
}

/// [`simulate_run`] and the same run's raw channels ([`crate::raw`]): the wheel speed ω
/// (rad/s) instead of the slip, the other channels as in the run (the same draws).
///
/// The wheel of the raw channels has the scenario's true rolling radius
/// [`raw_radius_m`] = R/(1 + ε), ε the measurement's rolling-radius error: whoever
/// computes the slip with the nominal R = 0.49 m instead of calibrating it records the
/// normal path's (1 + ε)(1 + s) − 1. ω = (1 + s)·V/R_true from the recorded (skewed,
/// filtered) slip s before noise; the slip noise is the encoder's: ω gets
/// `slip_noise`·V/R_true rad/s RMS (same draws and colour as the slip noise), so the
/// slip computed from ω with R_true and an exact V carries noise `slip_noise`, and a
/// noisy speed channel adds (1 + s)·`speed_noise` on top. The noise is added at lock
/// too (ω then a little either side of 0), as the normal path adds it to s = −1.
pub fn simulate_run_with_raw(
    truth: &Truth,
    config: &RigConfig,
    spec: &ScenarioSpec,
    repeat: usize,
    direction: Direction,
) -> (Run, RawRun) {
    let (run, omega) = simulate_recorded(truth, config, spec, repeat, direction, true);
    let raw = RawRun {
        name: run.name.clone(),
        scenario: Some(run.scenario.clone()),
        first_line: 0,
        time_s: run.time_s.clone(),
        wheel_speed_radps: omega,
        speed_mps: run.speed_mps.clone(),
        load_n: run.load_n.clone(),
        wetness: run.wetness.clone(),
        force_n: run.force_n.clone(),
    };
    (run, raw)
}

/// The true rolling radius (m) of the wheel in the raw channels of scenario `scenario`:
/// R/(1 + ε) with the wheel's R and the scenario's rolling-radius error ε
/// ([`Measurement::slip_offset_for`]); R itself when the profile has no radius error.
pub fn raw_radius_m(config: &RigConfig, scenario: &str) -> f64 {
    let epsilon = config.measurement.slip_offset_for(config.seed, scenario);
    config.wheel.radius_m / (1.0 + epsilon)
}

/// The recorded run and, if `raw`, its wheel-speed channel (rad/s; empty otherwise).
fn simulate_recorded(
    truth: &Truth,
    config: &RigConfig,
    spec: &ScenarioSpec,
    repeat: usize,
    direction: Direction,
    raw: bool,
) -> (Run, Vec<f64>) {
    let name = format!("{}/{}{}", spec.name, direction.word(), repeat + 1);
    let seed = run_seed(config.seed, &name);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = &config.measurement;
    let mut programme = ChaCha8Rng::seed_from_u64(mix(seed ^ measurement::PROGRAMME_SALT));
    let mut noise = ChaCha8Rng::seed_from_u64(mix(seed ^ measurement::NOISE_SALT));
    let mut plan = schedule(truth, config, spec, repeat, &mut rng);
    let slip_rig = match m.slip_prescribed_share {
        s if s <= 0.0 => false,
        s if s >= 1.0 => true,
        s => programme.random::<f64>() < s,
    };
    if m.ramp_shapes.len() > 1 {
        for b in &mut plan.brakings {
            b.shape = m.ramp_shapes[programme.random_range(0..m.ramp_shapes.len())];
        }
    } else if let Some(&shape) = m.ramp_shapes.first() {
        for b in &mut plan.brakings {
            b.shape = shape;
        }
    }
    let form = m.form(config.seed);
    let load_phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
    let effects = truth.effects().for_run(seed);
    let effects = &effects;
    let wheel = config.wheel;
    let (v, w, nominal_load) = (spec.speed_mps, spec.wetness, spec.load_n);
    let sigma = truth.force_lag_length_m(nominal_load);
    let sigma_slip = truth.slip_lag_length_m();
    let dt = 1.0 / config.sample_rate_hz;
    let substeps = Measurement::fine_substeps(config.sample_rate_hz, config.substeps);
    let h = dt / substeps as f64;
    let samples = (plan.duration_s() * config.sample_rate_hz).round() as usize + 1;

    let mut state = RunState {
        omega: wheel.omega(0.0, v),
        lagged_n: 0.0,
        lagged_slip: wheel.slip(wheel.omega(0.0, v), v),
        thermal_j: 0.0,
        judder_rad: 2.0 * std::f64::consts::PI * rng.random::<f64>(),
        judder_z: [0.0; 2],
    };
    let gaussian_judder = effects.level(crate::Effect::Judder) > 0.0 && effects.form(crate::Effect::Judder) == Form::JudderGaussian;
    if gaussian_judder {
        // The resonator's stationary distribution (the other forms draw nothing here).
        let (a, b): (f64, f64) = (StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
        state.judder_z = [a / std::f64::consts::SQRT_2, b / std::f64::consts::SQRT_2];
    }
    // The truth's curve with the form deviation.
    let curve = |slip: f64, load: f64, thermal_j: f64| {
        let mut c = truth.curve(slip, load, v, w, thermal_j);
        if !form.is_zero() {
            c.force_n += form.delta_n(slip, c.y1, load);
        }
        c
    };
    // The force on the wheel at time t: curve (or lagged) force plus judder.
    let wheel_force = |state: &RunState, t: f64| {
        let load = effects.actual_load_n(nominal_load, t, load_phase);
        let slip = wheel.slip(state.omega, v);
        let seen = if sigma_slip > 0.0 {
            state.lagged_slip
        } else {
            slip
        };
        let c = curve(seen, load, state.thermal_j);
        let curve = if sigma > 0.0 {
            state.lagged_n
        } else {
            c.force_n
        };
        let judder = effects.judder_n(slip, c.x1, load, w, state.judder_rad) + effects.judder_gaussian_n(slip, c.x1, load, w, state.judder_z);
        (
            curve + judder,
            if sigma > 0.0 || sigma_slip > 0.0 {
                0.0
            } else {
                c.stiffness_n
            },
            load,
        )
    };

    // The fine signals (slip, load-cell force without noise) at t = i·h, and the
    // main stream's force-noise draw of each recorded sample (today's order of draws).
    let fine_len = (samples - 1) * substeps + 1;
    let mut fine_slip = Vec::with_capacity(fine_len);
    let mut fine_force = Vec::with_capacity(fine_len);
    let mut force_normal: Vec<f64> = Vec::with_capacity(samples);
    for k in 0..samples {
        let t = k as f64 * dt;
        for j in 0..substeps {
            let tj = t + j as f64 * h;
            let (force, stiffness, load) = wheel_force(&state, tj);
            let slip = wheel.slip(state.omega, v);
            fine_slip.push(slip);
            fine_force.push(force + effects.rolling_resistance_n(load, v));
            if j == 0 {
                force_normal.push(StandardNormal.sample(&mut rng));
                if k + 1 == samples {
                    break;
                }
            }
            if slip_rig {
                state.omega = wheel.omega(direction.sign() * plan.fraction(tj + h), v);
            } else {
                let torque = direction.sign() * plan.torque_nm(tj + 0.5 * h);
                state.omega = wheel.step(state.omega, v, torque, force, stiffness, h);
            }
            let slip = wheel.slip(state.omega, v);
            if sigma_slip > 0.0 {
                let approach = -(-h * v / sigma_slip).exp_m1();
                state.lagged_slip += (slip - state.lagged_slip) * approach;
            }
            if sigma > 0.0 {
                let seen = if sigma_slip > 0.0 {
                    state.lagged_slip
                } else {
                    slip
                };
                let steady = curve(seen, load, state.thermal_j).force_n;
                let approach = -(-h * v / sigma).exp_m1();
                state.lagged_n += (steady - state.lagged_n) * approach;
            }
            state.thermal_j = effects.thermal_advance(state.thermal_j, force, slip, v, h);
            if gaussian_judder {
                let (n1, n2): (f64, f64) = (StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
                state.judder_z = effects.judder_gaussian_step(state.judder_z, h, n1, n2);
            } else if effects.level(crate::Effect::Judder) > 0.0 {
                let normal: f64 = StandardNormal.sample(&mut rng);
                state.judder_rad = effects.judder_step(state.judder_rad, h, v, normal);
            }
        }
    }

    // The recorder: its causal filters on the fine signals first (the force cell's
    // amplifier, then the anti-alias filter of every channel), then the sampling.
    if let Some(fc) = m.force_filter_hz {
        fine_force = filter::first_order(&fine_force, fc, h);
    }
    if m.decimation == Decimation::Butterworth {
        let fc = Decimation::butterworth_cutoff_hz(config.sample_rate_hz);
        fine_force = filter::butterworth2(&fine_force, fc, h);
        fine_slip = filter::butterworth2(&fine_slip, fc, h);
    }
    let epsilon = m.slip_offset_for(config.seed, &spec.name);
    let delay = m.skew_s / h;
    // The channel_delay effect: the force column at t shows the force of t − d.
    let force_delay = effects.channel_delay_s() / h;
    let force_rel_n = m.force_noise_rel * nominal_load;
    // AR(1) coefficient of the low-passed slip noise at the recorded rate.
    let ar = m
        .slip_noise_cutoff_hz
        .map(|fc| (-2.0 * std::f64::consts::PI * fc * dt).exp());
    let mut slip_state = 0.0;
    // The load channel's slow drift: AR(1) at the recorded rate, its own stream.
    let mut drift = (m.load_drift > 0.0).then(|| {
        let rng = ChaCha8Rng::seed_from_u64(mix(seed ^ measurement::LOAD_DRIFT_SALT));
        LoadDrift::new(rng, dt)
    });
    let mut run = Run::new(&name, &spec.name);
    let radius_true = wheel.radius_m / (1.0 + epsilon);
    let mut omega = Vec::with_capacity(if raw { samples } else { 0 });
    // k indexes the recorded sample, the fine signals (k · substeps) and the noise draws.
    #[allow(clippy::needless_range_loop)]
    for k in 0..samples {
        let centre = k * substeps;
        let mut force = record(&fine_force, centre, force_delay, substeps, m.decimation)
            + config.force_noise_n * force_normal[k];
        let mut slip = record(&fine_slip, centre, delay, substeps, m.decimation);
        let n: [f64; 4] = std::array::from_fn(|_| StandardNormal.sample(&mut noise));
        let clean = slip;
        if epsilon != 0.0 {
            slip = (1.0 + epsilon) * (1.0 + slip) - 1.0;
        }
        if m.slip_noise > 0.0 {
            slip_state = match ar {
                None => n[0],
                Some(_) if k == 0 => n[0],
                Some(a) => a * slip_state + (1.0 - a * a).sqrt() * n[0],
            };
            slip += m.slip_noise * slip_state;
        }
        if raw {
            let mut w = kinematics::wheel_speed(clean, radius_true, v);
            if m.slip_noise > 0.0 {
                w += m.slip_noise * slip_state * v.abs().max(kinematics::SLIP_SPEED_FLOOR_MPS)
                    / radius_true;
            }
            omega.push(w);
        }
        if force_rel_n > 0.0 {
            force += force_rel_n * n[3];
        }
        run.push(Sample {
            time_s: k as f64 * dt,
            slip,
            // The drift draws only when there is one (its own stream); without noise or
            // drift the factor is exactly 1.
            load_n: nominal_load
                * (1.0 + (m.load_noise * n[2] + drift.as_mut().map_or(0.0, |d| m.load_drift * d.next()))),
            speed_mps: if m.speed_noise > 0.0 {
                v * (1.0 + m.speed_noise * n[1])
            } else {
                v
            },
            wetness: w,
            force_n: force,
        });
    }
    (run, omega)
}

/// A unit-variance first-order (Ornstein–Uhlenbeck) wander of correlation time
/// [`measurement::LOAD_DRIFT_TAU_S`], sampled every `dt`, started from its stationary
/// distribution.
struct LoadDrift {
    rng: ChaCha8Rng,
    a: f64,
    x: Option<f64>,
}

impl LoadDrift {
    fn new(rng: ChaCha8Rng, dt: f64) -> LoadDrift {
        LoadDrift { rng, a: (-dt / measurement::LOAD_DRIFT_TAU_S).exp(), x: None }
    }

    /// The next sample (1).
    fn next(&mut self) -> f64 {
        let n: f64 = StandardNormal.sample(&mut self.rng);
        let x = match self.x {
            None => n,
            Some(x) => self.a * x + (1.0 - self.a * self.a).sqrt() * n,
        };
        self.x = Some(x);
        x
    }
}

/// Simulates every repeat of `spec` (and the driving runs if `config.drive`).
pub fn simulate_scenario(truth: &Truth, config: &RigConfig, spec: &ScenarioSpec) -> Vec<Run> {
    let mut runs = Vec::new();
    for repeat in 0..config.repeats {
        runs.push(simulate_run(truth, config, spec, repeat, Direction::Brake));
        if config.drive {
            runs.push(simulate_run(truth, config, spec, repeat, Direction::Drive));
        }
    }
    runs
}

/// [`simulate_scenario`] with every run's raw channels ([`simulate_run_with_raw`]).
pub fn simulate_scenario_with_raw(
    truth: &Truth,
    config: &RigConfig,
    spec: &ScenarioSpec,
) -> (Vec<Run>, Vec<RawRun>) {
    let mut out = (Vec::new(), Vec::new());
    for repeat in 0..config.repeats {
        let mut directions = vec![Direction::Brake];
        if config.drive {
            directions.push(Direction::Drive);
        }
        for direction in directions {
            let (run, raw) = simulate_run_with_raw(truth, config, spec, repeat, direction);
            out.0.push(run);
            out.1.push(raw);
        }
    }
    out
}

/// [`simulate`] with the raw channels of the same runs ([`simulate_run_with_raw`]).
pub fn simulate_with_raw(
    truth: &Params,
    config: &RigConfig,
    specs: &[ScenarioSpec],
) -> Result<(Campaign, RawCampaign), ParamError> {
    let truth = Truth::drawn(truth.clone(), config.effects, config.seed)?;
    let (mut runs, mut raw) = (Vec::new(), Vec::new());
    for spec in specs {
        let (r, w) = simulate_scenario_with_raw(&truth, config, spec);
        runs.extend(r);
        raw.extend(w);
    }
    let source = format!("virtual rig (seed {})", config.seed);
    Ok((
        Campaign {
            source: source.clone(),
            runs,
            scenario_column: true,
            ..Default::default()
        },
        RawCampaign {
            source,
            runs: raw,
            scenario_column: true,
        },
    ))
}

/// Simulates the scenarios `specs` with the truth parameter set `truth` (validated).
pub fn simulate(
    truth: &Params,
    config: &RigConfig,
    specs: &[ScenarioSpec],
) -> Result<Campaign, ParamError> {
    let truth = Truth::drawn(truth.clone(), config.effects, config.seed)?;
    let runs = specs
        .iter()
        .flat_map(|s| simulate_scenario(&truth, config, s))
        .collect();
    Ok(Campaign {
        source: format!("virtual rig (seed {})", config.seed),
        runs,
        scenario_column: true,
        ..Default::default()
    })
}
