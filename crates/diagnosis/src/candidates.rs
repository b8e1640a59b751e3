//! The effect library on the model side and the fit of each candidate.
//!
//! Each candidate is one `[effects.*]` table of the model (`qualityrail_model::effects`)
//! with 1–3 free parameters. Except for judder, it is fitted together with every
//! coefficient of the base laws by the joint time-domain least squares of
//! [`crate::joint`] on the calibration runs. Judder, whose phase no model can predict, is
//! fitted on band power: its frequency is the peak (a line at or above [`JUDDER_MIN_HZ`],
//! searched up to [`JUDDER_MAX_HZ`]) of the high-band residual spectrum past the peak
//! slip, its amplitude on dry and on wet runs (`amplitude`, `wet_factor`) and onset the
//! least-squares match of the model's own windowed oscillation power to the measured one
//! (the quantity the gap metric scores), over a grid of onsets.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::noise::RunWeights;
use qualityrail_campaign::Run;
use qualityrail_fit::data::Condition;
use qualityrail_model::{Model, Params};
use serde::Serialize;

use crate::metric::{bands, bands_of, window_powers};
use crate::joint::{self, EffectVariables, NoEffect};
use crate::series::{predict, sample_step};
use crate::spectrum;

pub use crate::joint::RESIDUAL_STRIDE;

/// One candidate effect of the library.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Candidate {
    /// `[effects.rolling_resistance]`: c0 and the speed term c1 (≥ 0).
    RollingResistance,
    /// Relaxation lag: the force lag `dynamics.relaxation_length_m` and the slip lag
    /// `[effects.relaxation_lag]` length_m together (either form of the same physics), and
    /// the slip lag's tread damping.
    RelaxationLag,
    /// `[effects.judder]`: amplitude, frequency_hz, onset_slip, wet_factor.
    Judder,
    /// `[effects.thermal]`: sensitivity_per_mj (either sign: glazing or cleaning),
    /// cooling_time_s, saturation (a change that drifts, or settles within a braking).
    Thermal,
    /// `[effects.sliding_velocity]`: drop_dry, drop_wet, velocity_mps.
    SlidingVelocity,
    /// `[effects.asymmetry]`: peak_slip, peak_friction, locked_friction.
    Asymmetry,
    /// A constant delay d of the recorded force behind the slip channel (s): a property
    /// of the recording, not of the tyre, so no `[effects]` table; scored by aligning the
    /// channels ([`shifted`]) and fitted by [`fit_delay`]. Told apart from the relaxation
    /// lag, whose time constant σ/V falls with speed.
    ChannelDelay,
}

impl Candidate {
    /// Every candidate, in the issue's order.
    pub const ALL: [Candidate; 7] = [
        Candidate::RollingResistance,
        Candidate::RelaxationLag,
        Candidate::Judder,
        Candidate::Thermal,
        Candidate::SlidingVelocity,
        Candidate::Asymmetry,
        Candidate::ChannelDelay,
    ];

    /// The effect's name, e.g. `rolling_resistance`.
    pub fn name(self) -> &'static str {
        match self {
            Candidate::RollingResistance => "rolling_resistance",
            Candidate::RelaxationLag => "relaxation_lag",
            Candidate::Judder => "judder",
            Candidate::Thermal => "thermal",
            Candidate::SlidingVelocity => "sliding_velocity",
            Candidate::Asymmetry => "asymmetry",
            Candidate::ChannelDelay => "channel_delay",
        }
    }

    /// The candidate called `name`.
    pub fn from_name(name: &str) -> Option<Candidate> {
        Candidate::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The coefficient names (`qualityrail_model::COEFFICIENTS`) the candidate fits.
    pub fn coefficients(self) -> &'static [&'static str] {
        match self {
            Candidate::RollingResistance => &["effects.rolling_resistance.coefficient", "effects.rolling_resistance.speed_coefficient_spm"],
            Candidate::RelaxationLag => &["dynamics.relaxation_length_m", "effects.relaxation_lag.length_m", "effects.relaxation_lag.damping"],
            Candidate::Judder => &[
                "effects.judder.amplitude",
                "effects.judder.frequency_hz",
                "effects.judder.onset_slip",
                "effects.judder.wet_factor",
            ],
            Candidate::Thermal => &["effects.thermal.sensitivity_per_mj", "effects.thermal.cooling_time_s", "effects.thermal.saturation"],
            Candidate::SlidingVelocity => &[
                "effects.sliding_velocity.drop_dry",
                "effects.sliding_velocity.drop_wet",
                "effects.sliding_velocity.velocity_mps",
            ],
            Candidate::Asymmetry => &[
                "effects.asymmetry.peak_slip",
                "effects.asymmetry.peak_friction",
                "effects.asymmetry.locked_friction",
            ],
            Candidate::ChannelDelay => &[],
        }
    }

    /// The test that separates this effect from `other` when the data cannot tell them
    /// apart.
    pub fn separating_test(self, other: Candidate) -> &'static str {
        use Candidate::*;
        let pair = |a: Candidate, b: Candidate| (self == a && other == b) || (self == b && other == a);
        if self == Asymmetry || other == Asymmetry {
            "add driving runs (positive slip) at the same loads and speeds"
        } else if self == ChannelDelay || other == ChannelDelay {
            "repeat the test at another speed: a relaxation lag's time constant σ/V falls with speed, a channel delay stays; and log both channels from one clock"
        } else if pair(RelaxationLag, Thermal) {
            "vary the ramp rate at a fixed speed (lag scales with slip rate, heating with sliding work), and leave long cooling pauses between brakings"
        } else if pair(RelaxationLag, SlidingVelocity) || pair(RelaxationLag, RollingResistance) {
            "vary the ramp rate at a fixed speed: a lag changes with the slip rate, a steady effect does not"
        } else if self == Judder || other == Judder {
            "hold at lock longer and record at ≥ 200 Hz: judder is a narrow spectral line"
        } else if pair(Thermal, SlidingVelocity) {
            "repeat brakings at one speed with long cooling pauses (thermal drifts from braking to braking), and vary the speed at fixed load (sliding velocity)"
        } else if pair(RollingResistance, SlidingVelocity) || pair(RollingResistance, Thermal) {
            "measure longer free rolling before each braking: rolling resistance is present at zero slip"
        } else {
            "vary the ramp rate at a fixed speed, hold at lock, and add driving runs"
        }
    }
}

/// |slip| beyond which a sample is well past any peak (1), for telling driving data.
pub const DRIVING_SLIP: f64 = 0.3;

/// Fraction of the samples past [`DRIVING_SLIP`] that must be driving (positive slip) for
/// asymmetry to be testable (1): deliberate driving tests, not the spin-up overshoot after
/// a braking's release (≈ 2 % with a strong relaxation lag).
pub const DRIVING_FRACTION: f64 = 0.1;

/// Whether `runs` contain driving tests: of their samples past [`DRIVING_SLIP`], at least
/// [`DRIVING_FRACTION`] are at positive slip (whether in runs of their own or mixed with
/// brakings).
pub fn has_driving_tests(runs: &[&Run]) -> bool {
    let (mut pos, mut past) = (0usize, 0usize);
    for s in runs.iter().flat_map(|r| r.slip.iter()) {
        if s.abs() >= DRIVING_SLIP {
            past += 1;
            if *s > 0.0 {
                pos += 1;
            }
        }
    }
    past > 0 && pos as f64 >= DRIVING_FRACTION * past as f64
}

/// Lowest judder frequency (Hz), the low end of the family's 8–25 Hz: the high band passes
/// 99 % of its amplitude there (the low band's moving average has its first null at
/// 1 / [`crate::series::LOW_BAND_WINDOW_S`] = 10 Hz).
pub const JUDDER_MIN_HZ: f64 = 8.0;

/// Where the judder fit's search for the high band's strongest frequency past the peak
/// starts (Hz), below [`JUDDER_MIN_HZ`]: the high band still passes 87 % of a 6 Hz
/// oscillation's amplitude (an unmeasured load oscillation of a few Hz), whose power a
/// judder above 8 Hz would otherwise take for its own. The strongest frequency must be a
/// local maximum at or above [`JUDDER_MIN_HZ`] (a line, not the falling tail of a lower
/// one).
pub const JUDDER_SEARCH_FROM_HZ: f64 = 6.0;

/// Highest judder frequency the fit searches (Hz): the family's 8–25 Hz with room for a
/// frequency that rises with speed or load past the tests' range, and below the 50 and
/// 60 Hz of mains pickup. A hum on the load channel reaches the model's force through the
/// recorded load (μ times it), so the residual carries it as a line that no tyre judder
/// makes (the third independent generator's towed rig, a hum of 0.1 % of the load at
/// 50 Hz: searched without this bound, judder was fitted at 50 Hz in each of its 20
/// campaigns of seeds 1–2 without judder, and there on a relaxation-lag campaign took 68 %
/// of the gap's excess).
pub const JUDDER_MAX_HZ: f64 = 40.0;

/// Whether the candidate can be tested on `runs` (asymmetry needs driving runs).
pub fn testable(c: Candidate, runs: &[&Run]) -> Result<(), String> {
    match c {
        Candidate::Asymmetry => {
            if has_driving_tests(runs) {
                Ok(())
            } else {
                Err(format!(
                    "no driving tests (fewer than {:.0} % of the samples past |s| = {DRIVING_SLIP} at positive slip): asymmetry cannot be tested",
                    100.0 * DRIVING_FRACTION
                ))
            }
        }
        _ => Ok(()),
    }
}

impl EffectVariables for Candidate {
    /// Start values of the free variables (effect part; log-scaled where positive-only).
    fn start(&self) -> Vec<f64> {
        match self {
            Candidate::RollingResistance => vec![0.004, 0.0],
            Candidate::RelaxationLag => vec![(0.05f64).ln(), (0.02f64).ln(), 0.0],
            Candidate::Judder => vec![],
            Candidate::Thermal => vec![0.2, (30.0f64).ln(), 0.0],
            Candidate::SlidingVelocity => vec![0.05, 0.05, 0.0],
            Candidate::Asymmetry => vec![0.0, 0.0, 0.0],
            Candidate::ChannelDelay => vec![],
        }
    }

    /// The relaxation lag also starts as a slip lag (force lag 5 mm, slip lag 0.1 m):
    /// from the force-lag start the fit stays in the force lag's minimum even on a
    /// campaign whose tyre lags in slip. (A pair whose first effect is the lag starts from
    /// the lag's own fit, in whichever basin that ended ([`fit_pair`]); one whose second
    /// effect is the lag starts it as a force lag only: a second start in every pair cost
    /// more time than the diagnosis has. Pairs leave [`EffectVariables::probed_starts`] out
    /// as well.)
    fn other_starts(&self) -> Vec<Vec<f64>> {
        match self {
            // A third start: a slip lag with tread damping (0.05 of the slip stiffness), whose
            // force spikes at lock-up neither plain form follows.
            Candidate::RelaxationLag => vec![vec![(0.005f64).ln(), (0.1f64).ln(), 0.0], vec![(0.005f64).ln(), (0.12f64).ln(), 0.05 + DEAD_ZONE]],
            // Thermal also starts as a change that settles within a braking, of either sign
            // (20 % at most, 5 per MJ at first: a 30 kJ slide takes it most of the way):
            // from the drifting start the saturation hardly moves where k·W is small.
            Candidate::Thermal => vec![vec![5.0, (30.0f64).ln(), 0.8 + DEAD_ZONE], vec![-5.0, (30.0f64).ln(), 0.8 + DEAD_ZONE]],
            _ => Vec::new(),
        }
    }

    /// Thermal also starts, probed only, as a change that follows the sliding power within
    /// about a second, of either sign (10 % at most, 15 per MJ, cooling 0.5 s: at 50 kW of
    /// sliding the stored work holds near 25 kJ, k·W ≈ 0.4, most of the 10 %) — the
    /// friction of a contact patch that a braking heats within its first second of sliding.
    /// From the slower starts the fit of such a change ends in a minimum that removes half
    /// as much (the third independent generator's thermal laws of the sliding work since the
    /// manoeuvre began, seed 1 of its towed recorder: 26 % of the excess against 49 %, and
    /// without this start the verdict `unexplained`); the probe reaches its basin within its
    /// 4 iterations there.
    fn probed_starts(&self) -> Vec<Vec<f64>> {
        match self {
            Candidate::Thermal => vec![vec![15.0, (0.5f64).ln(), 0.9 + DEAD_ZONE], vec![-15.0, (0.5f64).ln(), 0.9 + DEAD_ZONE]],
            _ => Vec::new(),
        }
    }

    /// Writes the effect variables `x` into `p`. The rolling resistance's c0 and c1 and the
    /// sliding velocity's drops must be ≥ 0 ([`qualityrail_model::Params::validate`]). The
    /// fit keeps those variables at or above 0 ([`EffectVariables::nonnegative`]): a step
    /// that would take one below is held at 0 while the others are solved again. (A bound
    /// that rejected such steps instead ended the fit at its start wherever c1 wanted to
    /// fall below 0: c0 = 0.004 on clean campaigns, candidate shrinks down to −3.2 on our
    /// `realistic` bench; the magnitudes |x| that replaced it left c1 oscillating about 0
    /// until the iterations ran out where its optimum is 0.) The magnitudes are still
    /// taken here, so that no point of the fit can be an invalid set.
    fn apply(&self, p: &mut Params, x: &[f64]) {
        let e = &mut p.effects;
        match self {
            Candidate::RollingResistance => {
                e.rolling_resistance.coefficient = x[0].abs();
                e.rolling_resistance.speed_coefficient_spm = x[1].abs();
            }
            Candidate::RelaxationLag => {
                e.relaxation_lag.length_m = x[1].exp();
                e.relaxation_lag.damping = dead_zoned(x[2]);
                p.dynamics.relaxation_length_m = x[0].exp();
            }
            Candidate::Judder => {}
            Candidate::Thermal => {
                e.thermal.sensitivity_per_mj = x[0];
                e.thermal.cooling_time_s = x[1].exp();
                e.thermal.saturation = 1.0 - dead_zoned(x[2]);
            }
            Candidate::SlidingVelocity => {
                e.sliding_velocity.drop_dry = x[0].abs();
                e.sliding_velocity.drop_wet = x[1].abs();
                e.sliding_velocity.velocity_mps = x[2].exp();
            }
            Candidate::Asymmetry => {
                e.asymmetry.peak_slip = x[0];
                e.asymmetry.peak_friction = x[1];
                e.asymmetry.locked_friction = x[2];
            }
            Candidate::ChannelDelay => {}
        }
    }

    fn has_state(&self) -> bool {
        matches!(self, Candidate::RelaxationLag | Candidate::Thermal | Candidate::Judder)
    }

    /// The rolling resistance's c0 and c1 and the sliding velocity's two drops: see
    /// [`EffectVariables::apply`] here.
    fn nonnegative(&self) -> Vec<usize> {
        match self {
            Candidate::RollingResistance | Candidate::SlidingVelocity => vec![0, 1],
            _ => Vec::new(),
        }
    }
}

/// Half-width of the dead zone around 0 of an effect variable that extends a form (1).
pub const DEAD_ZONE: f64 = 1e-3;

/// 0 within ±[`DEAD_ZONE`] of 0, and `x` less the zone outside it (continuous): the value
/// of an extension of a form from its variable — the thermal saturation S = 1 − that, the
/// lag's tread damping c = that. From a start of the plain form (x = 0) the fit's
/// finite-difference step stays in the zone, so the extension has no gradient there and the
/// fit is the plain form's step for step (a bound at x = 0 would reject every step beyond
/// it: the exp-like glazing of our rig wants S > 1); only the starts of the extended form fit
/// it. Values below 0 are invalid sets.
pub fn dead_zoned(x: f64) -> f64 {
    if x.abs() < DEAD_ZONE {
        0.0
    } else {
        x - DEAD_ZONE.copysign(x)
    }
}

/// Largest Levenberg–Marquardt iterations of a candidate's joint fit.
pub const FIT_ITERATIONS: usize = 25;

/// Fits `candidate` together with the base laws ([`crate::joint`]) to the calibration
/// `runs`, starting from `base`; returns the fitted parameter set, or why there is none.
/// `sigma_n` is the force noise (N), used by the judder fit (which keeps `base`'s laws).
/// `weights` are the runs' whitening gains ([`crate::noise`]), the residuals' weights.
pub fn fit(candidate: Candidate, base: &Params, runs: &[&Run], sigma_n: f64, weights: &HashMap<String, RunWeights>) -> Result<Params, String> {
    if candidate == Candidate::Judder {
        return fit_judder(base, runs, sigma_n, weights);
    }
    if candidate == Candidate::ChannelDelay {
        return Ok(base.clone());
    }
    joint::fit_weighted(&candidate, base, runs, weights, FIT_ITERATIONS)
        .ok_or_else(|| "the effect's start values make the base parameter set invalid; not fitted".to_string())
}

/// Two candidates fitted together, starting from `base`: jointly with the base laws
/// ([`crate::joint`]) when neither is judder; with judder, the other effect first and
/// judder's band-power fit on top (it keeps the laws). `weights` as for [`fit`].
///
/// `own`, where given, are `a`'s and `b`'s own fits ([`fit`] of each from `base` on
/// `runs`): the joint fit then starts from `a`'s — its laws and `a`'s variables there,
/// with `b` at its start values (switched on: rolling resistance c0 0.004, thermal 0.2
/// per MJ, …) — so that `a` begins in the basin its own fit found rather than having to
/// find it again; with judder, the other effect's own fit is taken as it is instead of
/// being fitted again.
pub fn fit_pair(
    a: Candidate,
    b: Candidate,
    base: &Params,
    runs: &[&Run],
    sigma_n: f64,
    weights: &HashMap<String, RunWeights>,
    own: [Option<&Params>; 2],
) -> Result<Params, String> {
    if a == Candidate::ChannelDelay || b == Candidate::ChannelDelay {
        return Err("a channel delay is not fitted jointly: it is the recording's; the diagnosis aligns the channels by it and fits the other effect on the aligned runs".into());
    }
    let own_or_fit = |c: Candidate, own: Option<&Params>| match own {
        Some(p) => Ok(p.clone()),
        None => fit(c, base, runs, sigma_n, weights),
    };
    match (a == Candidate::Judder, b == Candidate::Judder) {
        (true, true) => Err("a pair needs two different effects".into()),
        (true, false) => fit_judder(&own_or_fit(b, own[1])?, runs, sigma_n, weights),
        (false, true) => fit_judder(&own_or_fit(a, own[0])?, runs, sigma_n, weights),
        (false, false) => {
            let (pair, from, what) = match own[0] {
                Some(a_fitted) => (Pair { a, b, a_start: a.variables_of(a_fitted) }, a_fitted, "the first effect's fitted set"),
                None => (Pair::new(a, b), base, "the base parameter set"),
            };
            joint::fit_weighted(&pair, from, runs, weights, FIT_ITERATIONS).ok_or_else(|| format!("the pair's start values make {what} invalid; not fitted"))
        }
    }
}

/// Two candidates' free variables side by side (the first's, then the second's), the
/// first's starting at `a_start`.
struct Pair {
    a: Candidate,
    b: Candidate,
    a_start: Vec<f64>,
}

impl Pair {
    /// The pair of `a` and `b`, each from its own start.
    fn new(a: Candidate, b: Candidate) -> Pair {
        Pair { a, b, a_start: a.start() }
    }
}

impl EffectVariables for Pair {
    fn start(&self) -> Vec<f64> {
        let mut x = self.a_start.clone();
        x.extend(self.b.start());
        x
    }

    fn apply(&self, p: &mut Params, x: &[f64]) {
        let k = self.a_start.len();
        self.a.apply(p, &x[..k]);
        self.b.apply(p, &x[k..]);
    }

    fn has_state(&self) -> bool {
        self.a.has_state() || self.b.has_state()
    }

    fn nonnegative(&self) -> Vec<usize> {
        let k = self.a_start.len();
        let mut bounded = self.a.nonnegative();
        bounded.extend(self.b.nonnegative().into_iter().map(|i| i + k));
        bounded
    }
}

/// The value `x` of an extension variable whose [`dead_zoned`] value is `v` (0 for 0,
/// else `v` moved out by the zone): `dead_zoned(undead_zoned(v))` is `v` up to rounding.
fn undead_zoned(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else {
        v + DEAD_ZONE.copysign(v)
    }
}

impl Candidate {
    /// The effect variables of this candidate in `p` (as [`EffectVariables::apply`] writes
    /// them; log-scaled where positive-only): `apply` of them gives `p`'s values back up
    /// to rounding — but for a lag length of 0 (the lag off: a fit that kept the set
    /// without it, [`crate::joint::fit_weighted`]), which reads as [`OFF_LAG_START_M`] so
    /// that every variable is finite. The start of a fit from a set this candidate was
    /// fitted in.
    pub fn variables_of(&self, p: &Params) -> Vec<f64> {
        let e = &p.effects;
        let ln_length = |v: f64| if v > 0.0 { v.ln() } else { OFF_LAG_START_M.ln() };
        match self {
            Candidate::RollingResistance => vec![e.rolling_resistance.coefficient, e.rolling_resistance.speed_coefficient_spm],
            Candidate::RelaxationLag => vec![
                ln_length(p.dynamics.relaxation_length_m),
                ln_length(e.relaxation_lag.length_m),
                undead_zoned(e.relaxation_lag.damping),
            ],
            Candidate::Judder | Candidate::ChannelDelay => vec![],
            Candidate::Thermal => vec![e.thermal.sensitivity_per_mj, e.thermal.cooling_time_s.ln(), undead_zoned(1.0 - e.thermal.saturation)],
            Candidate::SlidingVelocity => vec![e.sliding_velocity.drop_dry, e.sliding_velocity.drop_wet, e.sliding_velocity.velocity_mps.ln()],
            Candidate::Asymmetry => vec![e.asymmetry.peak_slip, e.asymmetry.peak_friction, e.asymmetry.locked_friction],
        }
    }
}

/// The lag length (m) that [`Candidate::variables_of`] reads for a lag that is off (length
/// 0), as the start of a fit from that set: 1 nm, a time constant of 2 ns at 0.5 m/s,
/// which lags by nothing a rig records (and from which the log-scaled variable has no
/// gradient to speak of, so the lag stays off).
pub const OFF_LAG_START_M: f64 = 1e-9;

/// The base laws refitted in the time domain without any effect: the reference that
/// tells an effect's gain from the gain of refitting alone (`base` itself if it cannot
/// be refitted).
/// `weights` as for [`fit`].
pub fn refit_base(base: &Params, runs: &[&Run], weights: &HashMap<String, RunWeights>) -> Params {
    joint::fit_weighted(&NoEffect, base, runs, weights, FIT_ITERATIONS).unwrap_or_else(|| base.clone())
}

/// Largest channel delay searched, either sign (s).
pub const MAX_DELAY_S: f64 = 0.03;

/// `v` read at the fractional sample position `pos` (samples) by linear interpolation,
/// held at the first and last samples.
#[inline]
pub(crate) fn read_at(v: &[f64], pos: f64) -> f64 {
    let last = v.len() - 1;
    if pos <= 0.0 {
        return v[0];
    }
    if pos >= last as f64 {
        return v[last];
    }
    // pos > 0 here, where truncation is the floor (without a call to libm's floor).
    let k = pos as usize;
    let f = pos - k as f64;
    if f == 0.0 {
        v[k]
    } else {
        v[k] + f * (v[k + 1] - v[k])
    }
}

/// Time span (s) of the moving average that carries the sub-sample part of a shift.
const SHIFT_SMOOTHING_S: f64 = 0.02;

/// `v` moved `lag` samples later (the value at i is read at i − lag): whole samples as
/// they are, the fraction from a moving average over [`SHIFT_SMOOTHING_S`] (its change
/// over the fraction added to the sample's own value), so the sample-to-sample noise of
/// `v` is kept as it is — an interpolated channel would have less noise than the metric
/// and the floor assume. Held at the ends.
fn moved(v: &[f64], lag: f64, dt: f64) -> Vec<f64> {
    let shift = Shift::of(lag);
    let smooth = if shift.frac != 0.0 { shift_smoothed(v, dt) } else { Vec::new() };
    (0..v.len()).map(|i| shift.value_at(v, &smooth, i)).collect()
}

/// `v`'s moving average over [`SHIFT_SMOOTHING_S`] at sample step `dt` (s): the smoothed
/// course [`moved`] takes a shift's fraction of a sample from.
fn shift_smoothed(v: &[f64], dt: f64) -> Vec<f64> {
    let w = ((SHIFT_SMOOTHING_S / dt).round() as usize).max(3) | 1;
    qualityrail_fit::noise::moving_average(v, w)
}

/// A shift of `lag` samples split as [`moved`] applies it: the whole samples and the
/// fraction left (samples).
#[derive(Clone, Copy)]
struct Shift {
    whole: f64,
    frac: f64,
}

impl Shift {
    fn of(lag: f64) -> Shift {
        let whole = lag.round();
        Shift { whole, frac: lag - whole }
    }

    /// Sample `i` of `v` moved by the shift, `smooth` being [`shift_smoothed`] of `v`
    /// (not read when the fraction is 0).
    #[inline]
    fn value_at(&self, v: &[f64], smooth: &[f64], i: usize) -> f64 {
        let n = v.len() as i64;
        let out = v[(i as i64 - self.whole as i64).clamp(0, n - 1) as usize];
        if self.frac == 0.0 {
            return out;
        }
        let pos = i as f64 - self.whole;
        out + (read_at(smooth, pos - self.frac) - read_at(smooth, pos))
    }
}

/// A copy of `run` aligned for a force channel recorded `delay_s` (s) late: the inputs
/// (slip, load, speed, wetness) read at t − d ([`moved`]: whole samples, the fraction
/// from their smoothed course), the force left as recorded, so that its noise stays the
/// one the floor assumes and a delay need not be a whole number of samples.
pub fn shifted(run: &Run, delay_s: f64) -> Run {
    let mut out = run.clone();
    if delay_s == 0.0 || run.len() < 2 {
        return out;
    }
    let dt = sample_step(run);
    let lag = delay_s / dt;
    out.slip = moved(&run.slip, lag, dt);
    out.load_n = moved(&run.load_n, lag, dt);
    out.speed_mps = moved(&run.speed_mps, lag, dt);
    out.wetness = moved(&run.wetness, lag, dt);
    out
}

/// Sub-steps of one sample in the fine delay search of [`fit_delay`].
const DELAY_SUBSTEPS: i64 = 16;

/// The channel delay (s) that best aligns the calibration `runs` with `base`: the least
/// weighted (whitening gains, `weights`) sum of squares of the force against the model's
/// prediction moved d later ([`moved`]; the model is time-invariant, so the prediction of
/// inputs delayed by d is its prediction delayed by d). Searched over whole samples within
/// ±[`MAX_DELAY_S`], then to 1/[`DELAY_SUBSTEPS`] of a sample around the best.
pub fn fit_delay(base: &Params, runs: &[&Run], weights: &HashMap<String, RunWeights>) -> Result<f64, String> {
    let model = Model::new(base.clone()).map_err(|e| e.to_string())?;
    let runs: Vec<&Run> = runs.iter().copied().filter(|run| run.len() >= 2).collect();
    let preds: Vec<Vec<f64>> = runs.par_iter().map(|run| predict(&model, run).smooth_n).collect();
    least_cost_delay(&runs, preds, weights, RESIDUAL_STRIDE).map(|(d, _)| d)
}

/// The delay (s) by which the model forces `preds` (N, one per run of `runs`, each of two
/// or more samples) moved later (as [`shifted`] moves a channel) fit the recorded forces best, and that least
/// weighted sum of squares (N², whitening gains `weights`, at every `stride`-th sample):
/// whole samples within ±[`MAX_DELAY_S`] first, then 1/16 of a sample
/// around the best ([`fit_delay`]'s search). The first of equal costs is taken.
pub fn least_cost_delay(runs: &[&Run], preds: Vec<Vec<f64>>, weights: &HashMap<String, RunWeights>, stride: usize) -> Result<(f64, f64), String> {
    let dt = runs.first().map(|r| sample_step(r)).ok_or("no runs")?;
    let probes: Vec<DelayProbe> = runs.par_iter().zip(preds).map(|(run, pred)| DelayProbe::of(run, pred, weights, stride)).collect();
    let cost = |d: f64| -> f64 { probes.iter().map(|p| p.cost(d)).sum() };
    // Every delay costed once (in parallel), the first of the least cost taken.
    let best_of = |delays: Vec<f64>| {
        let costs: Vec<f64> = delays.par_iter().map(|&d| cost(d)).collect();
        delays.into_iter().zip(costs).min_by(|a, b| a.1.total_cmp(&b.1))
    };
    let n = (MAX_DELAY_S / dt).round() as i64;
    let coarse = best_of((-n..=n).map(|k| k as f64 * dt).collect()).ok_or_else(|| "no delays to try".to_string())?;
    let fine = (-DELAY_SUBSTEPS..=DELAY_SUBSTEPS).map(|k| coarse.0 + k as f64 * dt / DELAY_SUBSTEPS as f64);
    Ok(best_of(fine.filter(|d| d.abs() <= MAX_DELAY_S).collect()).unwrap_or(coarse))
}

/// The weighted sum of squares (N², whitening gains `weights`, every sample) of the
/// recorded forces of `runs` against the model forces `preds` (N, one per run, each of two
/// or more samples) moved `delay_s` (s) later (as [`shifted`] moves a channel).
pub fn delayed_cost(runs: &[&Run], preds: Vec<Vec<f64>>, weights: &HashMap<String, RunWeights>, delay_s: f64) -> f64 {
    // Per run in parallel, summed in run order (as a serial sum).
    let costs: Vec<f64> = runs.par_iter().zip(preds).map(|(run, pred)| DelayProbe::of(run, pred, weights, 1).cost(delay_s)).collect();
    costs.iter().sum()
}

/// One calibration run prepared for the delay search of [`least_cost_delay`]: its sample
/// step, the model's prediction along it and that prediction's smoothed course.
struct DelayProbe<'a> {
    run: &'a Run,
    /// The run's sample step (s).
    dt: f64,
    /// The model's force along the run (N).
    pred: Vec<f64>,
    /// [`shift_smoothed`] of `pred` (N).
    smooth: Vec<f64>,
    /// The run's whitening gains (1), if it has any.
    gain: Option<&'a [f64]>,
    /// Every how many samples the cost is summed (1).
    stride: usize,
}

impl<'a> DelayProbe<'a> {
    fn of(run: &'a Run, pred: Vec<f64>, weights: &'a HashMap<String, RunWeights>, stride: usize) -> DelayProbe<'a> {
        let dt = sample_step(run);
        let smooth = shift_smoothed(&pred, dt);
        DelayProbe { run, dt, pred, smooth, gain: weights.get(&run.name).map(|w| w.gain.as_slice()), stride }
    }

    /// Weighted sum of squares (N²) of the force against the prediction moved `d` (s)
    /// later ([`moved`]), at every `stride`-th sample.
    fn cost(&self, d: f64) -> f64 {
        let shift = Shift::of(d / self.dt);
        (0..self.run.len())
            .step_by(self.stride)
            .map(|i| {
                let g = self.gain.map_or(1.0, |g| g[i]);
                (g * (self.run.force_n[i] - shift.value_at(&self.pred, &self.smooth, i))).powi(2)
            })
            .sum::<f64>()
    }
}

/// The judder fit (see the module documentation).
fn fit_judder(base: &Params, runs: &[&Run], sigma_n: f64, weights: &HashMap<String, RunWeights>) -> Result<Params, String> {
    let model = Model::new(base.clone()).map_err(|e| e.to_string())?;
    let past_peak = |run: &Run, i: usize| {
        let x1 = model.points(run.load_n[i], run.speed_mps[i], run.wetness[i]).x1;
        run.slip[i].abs() > x1 + 0.02
    };
    let (freqs, power) = spectrum::high_band(&model, runs, &past_peak);
    let (k, _) = power
        .iter()
        .enumerate()
        .filter(|(k, _)| (JUDDER_SEARCH_FROM_HZ..=JUDDER_MAX_HZ).contains(&freqs[*k]))
        .fold((usize::MAX, 0.0), |a, (k, p)| if *p > a.1 { (k, *p) } else { a });
    let Some(&frequency) = freqs.get(k) else {
        return Err("no samples past the peak in segments of at least 0.2 s: judder cannot be tested".into());
    };
    let line = k > 0 && k + 1 < power.len() && power[k] > power[k - 1] && power[k] >= power[k + 1];
    if frequency < JUDDER_MIN_HZ || !line {
        return Err(format!(
            "the high band's strongest frequency past the peak within {JUDDER_SEARCH_FROM_HZ}–{JUDDER_MAX_HZ} Hz, {frequency:.1} Hz, is not a line at or above judder's {JUDDER_MIN_HZ} Hz (the tail of a slower oscillation, or the flank of a faster one?): not fitted as judder"
        ));
    }
    // The rail of each run: the amplitudes are fitted on dry (wetness 0) and wet (1) runs;
    // a run in between blends the two and is left out of them.
    let rail: Vec<Option<bool>> = runs
        .iter()
        .map(|r| r.nominal().and_then(|n| Condition::of_wetness(n.2)).map(|c| c == Condition::Wet))
        .collect();
    // Measured high-band window powers less the noise's, per run: σ_F² (the campaign's), or
    // where the force noise grows with the force (`RunWeights::force_sigma_n`) the run's
    // per-sample σ_F,i² averaged over the window.
    let noise = sigma_n * sigma_n;
    let measured: Vec<Vec<f64>> = runs
        .iter()
        .map(|run| {
            let b = bands(run, &predict(&model, run));
            let grows = weights.get(&run.name).filter(|w| !w.force_sigma_n.is_empty());
            window_powers(&b.high, b.window)
                .into_iter()
                .map(|(centre, p)| {
                    let noise = grows.map_or(noise, |w| {
                        let start = centre.saturating_sub(b.window / 2);
                        let end = (start + b.window).min(w.force_sigma_n.len());
                        (start..end).map(|i| w.force_sigma_at(i).powi(2)).sum::<f64>() / (end - start).max(1) as f64
                    });
                    p - noise * b.noise_high
                })
                .collect()
        })
        .collect();
    // For each onset on a grid: the model's own oscillation power per window at a unit
    // amplitude on either rail (q), the amplitude² on dry and on wet runs by least
    // squares, scored by Σ|P − a²·q| over the windows.
    const UNIT: f64 = 0.1;
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.1, false);
    for onset in [0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5] {
        let mut trial = base.clone();
        trial.effects.judder = qualityrail_model::effects::Judder {
            amplitude: UNIT,
            frequency_hz: frequency,
            onset_slip: onset,
            wet_factor: 1.0,
        };
        let Ok(m) = Model::new(trial) else { continue };
        let q: Vec<Vec<f64>> = runs
            .iter()
            .map(|run| {
                let pred = predict(&m, run);
                let b = bands_of(&pred.oscillation_n, sample_step(run));
                window_powers(&b.high, b.window).into_iter().map(|(_, p)| p / (UNIT * UNIT)).collect()
            })
            .collect();
        let pairs = |wet: bool| {
            measured.iter().zip(&q).zip(&rail).filter(move |(_, r)| **r == Some(wet)).flat_map(|((p, q), _)| p.iter().zip(q))
        };
        // (amplitude², whether the rail's runs reach the onset at all)
        let amplitude_sq = |wet: bool| {
            let sq: f64 = pairs(wet).map(|(_, q)| q * q).sum();
            if sq > 0.0 { ((pairs(wet).map(|(p, q)| p * q).sum::<f64>() / sq).max(0.0), true) } else { (0.0, false) }
        };
        let ((dry_a2, has_dry), (wet_a2, _)) = (amplitude_sq(false), amplitude_sq(true));
        if dry_a2 == 0.0 && wet_a2 == 0.0 {
            continue;
        }
        let cost: f64 = pairs(false).map(|(p, q)| (p - dry_a2 * q).abs()).sum::<f64>()
            + pairs(true).map(|(p, q)| (p - wet_a2 * q).abs()).sum::<f64>();
        if cost < best.0 {
            best = (cost, dry_a2.sqrt(), wet_a2.sqrt(), onset, has_dry);
        }
    }
    let (_, dry_a, wet_a, onset, has_dry) = best;
    // The model's amplitude is the dry one, the wet one its multiple k ≤ 4; without dry
    // runs past the onset the dry amplitude is unknown and taken as the wet one (k = 1).
    let amplitude = if has_dry { dry_a.max(wet_a / WET_FACTOR_MAX) } else { wet_a }.min(0.5);
    let wet_factor = if amplitude > 0.0 { (wet_a / amplitude).min(WET_FACTOR_MAX) } else { 0.0 };
    let mut p = base.clone();
    p.effects.judder.amplitude = amplitude;
    p.effects.judder.frequency_hz = frequency;
    p.effects.judder.onset_slip = onset;
    p.effects.judder.wet_factor = wet_factor;
    p.validate().map_err(|e| format!("the fitted judder is invalid: {e}"))?;
    Ok(p)
}

/// Largest wet factor of the judder fit (1): the model's bound on
/// `effects.judder.wet_factor`.
const WET_FACTOR_MAX: f64 = 4.0;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The exact rig's dry runs at 25.5 kN and three speeds, one repeat each, with `truth`.
    pub(crate) fn dry_at_three_speeds(truth: &Params) -> qualityrail_campaign::Campaign {
        use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
        let specs: Vec<_> = test_matrix().into_iter().filter(|s| s.wetness == 0.0 && s.load_n == 25_500.0 && !s.name.starts_with("val")).collect();
        assert_eq!(specs.len(), 3, "one load at three speeds");
        simulate(truth, &RigConfig { repeats: 1, ..RigConfig::default() }, &specs).unwrap()
    }

    /// `campaign` with a drag of `coefficient` × the load subtracted from every recorded
    /// force (a rolling resistance −c·Fz the base lacks).
    pub(crate) fn with_drag(campaign: &qualityrail_campaign::Campaign, coefficient: f64) -> qualityrail_campaign::Campaign {
        let mut dragged = campaign.clone();
        for run in dragged.runs.iter_mut() {
            for i in 0..run.len() {
                run.force_n[i] -= coefficient * run.load_n[i];
            }
        }
        dragged
    }

    /// A line above judder's band is not judder: a 50 Hz oscillation past the peak (mains
    /// pickup reaching the residual) is not fitted at 50 Hz, and beside it a weaker 18 Hz
    /// judder is found at its own frequency.
    #[test]
    fn a_mains_line_is_not_fitted_as_judder() {
        use std::f64::consts::TAU;
        let truth = Params::default_tyre();
        let model = Model::new(truth.clone()).unwrap();
        let campaign = dry_at_three_speeds(&truth);
        let with_lines = |amplitudes: [f64; 2]| {
            let mut c = campaign.clone();
            for run in c.runs.iter_mut() {
                for i in 0..run.len() {
                    let x1 = model.points(run.load_n[i], run.speed_mps[i], run.wetness[i]).x1;
                    if run.slip[i].abs() > x1 + 0.02 {
                        let t = run.time_s[i];
                        run.force_n[i] += run.load_n[i] * (amplitudes[0] * (TAU * 50.0 * t).sin() + amplitudes[1] * (TAU * 18.0 * t).sin());
                    }
                }
            }
            c
        };
        let frequency = |c: &qualityrail_campaign::Campaign| {
            let runs: Vec<&Run> = c.runs.iter().collect();
            fit(Candidate::Judder, &truth, &runs, 50.0, &HashMap::new()).map(|p| p.effects.judder.frequency_hz)
        };
        if let Ok(f) = frequency(&with_lines([0.02, 0.0])) {
            assert!(f <= JUDDER_MAX_HZ, "a 50 Hz line fitted as judder at {f} Hz");
        }
        let f = frequency(&with_lines([0.02, 0.01])).expect("the 18 Hz judder is a line");
        assert!((f - 18.0).abs() <= 0.5, "{f} Hz");
    }

    /// Thermal without its probed starts: the candidate as it was before them.
    struct ThermalWithoutProbes;

    impl EffectVariables for ThermalWithoutProbes {
        fn start(&self) -> Vec<f64> {
            Candidate::Thermal.start()
        }
        fn other_starts(&self) -> Vec<Vec<f64>> {
            Candidate::Thermal.other_starts()
        }
        fn apply(&self, p: &mut Params, x: &[f64]) {
            Candidate::Thermal.apply(p, x)
        }
        fn has_state(&self) -> bool {
            Candidate::Thermal.has_state()
        }
        fn nonnegative(&self) -> Vec<usize> {
            Candidate::Thermal.nonnegative()
        }
    }

    /// `campaign` with a friction change that restarts with every braking of a run: the
    /// recorded force × (1 + `size`·(1 − exp(−W/`w0_j`))), W the sliding work |F|·|s|·V
    /// (J) since the braking began (0 while the wheel rolls free) — the third independent
    /// generator's thermal law, which the candidate's stored work, carried through a run
    /// and cooled, follows only with a short cooling time.
    fn with_thermal_per_braking(campaign: &qualityrail_campaign::Campaign, size: f64, w0_j: f64) -> qualityrail_campaign::Campaign {
        let mut heated = campaign.clone();
        for run in heated.runs.iter_mut() {
            let mut work_j = 0.0;
            for i in 0..run.len() {
                if run.slip[i].abs() < 1e-4 {
                    work_j = 0.0;
                } else if i > 0 {
                    work_j += (run.force_n[i] * run.slip[i] * run.speed_mps[i]).abs() * (run.time_s[i] - run.time_s[i - 1]);
                }
                run.force_n[i] *= 1.0 + size * (1.0 - (-work_j / w0_j).exp());
            }
        }
        heated
    }

    /// A friction drop of 6 % that restarts with every braking and settles within its first
    /// 15 kJ of sliding work, on the exact rig's runs (2–4 brakings each): from thermal's
    /// fast-settling start the fit removes 98 % of the base's cost with the saturating form
    /// (S ≈ 0.1, cooling ≈ 0.7 s between brakings); from the older starts alone it ends at
    /// the drifting law (S = 1) with 2.6 times that cost left.
    #[test]
    fn a_friction_change_that_restarts_with_every_braking_is_fitted_from_the_fast_start() {
        let base = Params::default_tyre();
        let none = HashMap::new();
        let campaign = with_thermal_per_braking(&dry_at_three_speeds(&base), -0.06, 15e3);
        let runs: Vec<&Run> = campaign.runs.iter().collect();
        let cost = |p: &Params| joint::calibration_cost(p, &runs, &none).unwrap();
        let with = fit(Candidate::Thermal, &base, &runs, 10.0, &none).unwrap();
        let without = joint::fit_weighted(&ThermalWithoutProbes, &base, &runs, &none, FIT_ITERATIONS).unwrap();
        assert!(cost(&with) < 0.05 * cost(&base), "{} of the base's cost left", cost(&with) / cost(&base));
        assert!(with.effects.thermal.saturation < 0.5, "{:?}", with.effects.thermal);
        assert!(cost(&with) < 0.5 * cost(&without), "with the fast start {:.4e}, without {:.4e}", cost(&with), cost(&without));
    }

    /// A pair's bounded variables are each effect's own, at that effect's offset in the
    /// pair's vector, and they are the ones `apply` writes as magnitudes.
    #[test]
    fn a_pairs_bounded_variables_are_its_effects_at_their_offsets() {
        assert_eq!(Candidate::RollingResistance.nonnegative(), vec![0, 1]);
        assert_eq!(Candidate::Thermal.nonnegative(), Vec::<usize>::new());
        assert_eq!(Pair::new(Candidate::RollingResistance, Candidate::SlidingVelocity).nonnegative(), vec![0, 1, 2, 3]);
        // The lag's three variables first, then the rolling resistance's c0, c1.
        assert_eq!(Pair::new(Candidate::RelaxationLag, Candidate::RollingResistance).nonnegative(), vec![3, 4]);
        // The indices are those `apply` writes as magnitudes.
        let mut p = Params::default_tyre();
        Pair::new(Candidate::RelaxationLag, Candidate::RollingResistance).apply(&mut p, &[-3.0, -3.0, 0.0, -0.01, -0.002]);
        assert_eq!((p.effects.rolling_resistance.coefficient, p.effects.rolling_resistance.speed_coefficient_spm), (0.01, 0.002));
    }

    /// A drag the rolling resistance can carry only at the bound c1 = 0 (the data's falls
    /// with speed, −Fz·(0.02 − 0.006 s/m·V) added to the rig's exact runs, the base the
    /// truth): its fit leaves the start (c0 = 0.004, c1 = 0 at the bound) for c1 = 0 and the
    /// c0 of least cost; without the drag c0 and c1 go to 0. The fit's steps keep those
    /// variables at or above 0 ([`EffectVariables::nonnegative`]); with a bound that
    /// rejected the steps below 0, every step was rejected and the fit ended at its start.
    /// (The sliding velocity's drops are bounded the same way; from their start of 0.05 a
    /// clean campaign's fit ends near 0 either way.)
    #[test]
    fn effects_at_their_bound_fit_from_their_starts() {
        let base = Params::default_tyre();
        let clean = dry_at_three_speeds(&base);
        let mut dragged = clean.clone();
        for run in dragged.runs.iter_mut() {
            for i in 0..run.len() {
                run.force_n[i] -= run.load_n[i] * (0.02 - 0.006 * run.speed_mps[i]);
            }
        }
        let runs: Vec<&Run> = dragged.runs.iter().collect();
        let none = HashMap::new();
        let p = fit(Candidate::RollingResistance, &base, &runs, 10.0, &none).unwrap();
        let r = &p.effects.rolling_resistance;
        assert!(r.speed_coefficient_spm < 1e-4 && r.coefficient > 0.0045, "c0 {} c1 {} s/m", r.coefficient, r.speed_coefficient_spm);
        let cost = |c0: f64| {
            let mut q = p.clone();
            q.effects.rolling_resistance.coefficient = c0;
            joint::calibration_cost(&q, &runs, &none).unwrap()
        };
        let at = cost(r.coefficient);
        assert!(at < cost(0.9 * r.coefficient) && at < cost(1.1 * r.coefficient), "c0 {} is the least cost along c0", r.coefficient);
        let runs: Vec<&Run> = clean.runs.iter().collect();
        let r = fit(Candidate::RollingResistance, &base, &runs, 10.0, &none).unwrap().effects.rolling_resistance;
        assert!(r.coefficient < 2e-4 && r.speed_coefficient_spm < 1e-4, "c0 {} c1 {} s/m", r.coefficient, r.speed_coefficient_spm);
    }

    #[test]
    fn a_fractional_shift_moves_a_ramp_and_keeps_the_noise() {
        let dt = 0.005;
        let n = 400;
        // A ramp with alternating ±1e-3 "noise" on top.
        let v: Vec<f64> = (0..n).map(|i| 0.01 * i as f64 + if i % 2 == 0 { 1e-3 } else { -1e-3 }).collect();
        for lag in [0.3, -0.4, 1.25, -2.5] {
            let m = moved(&v, lag, dt);
            for (i, mi) in m.iter().enumerate().take(n - 20).skip(20) {
                let ramp = 0.01 * (i as f64 - lag);
                let noise = mi - ramp;
                // the noise is one sample's own ±1e-3 (up to the little the moving
                // average leaves of it), not an interpolation that halves it
                assert!((noise.abs() - 1e-3).abs() < 0.25e-3, "lag {lag} i {i}: {noise}");
            }
        }
        assert_eq!(moved(&v, 0.0, dt), v);
    }

    /// A pair started from its first effect's fit: with judder that fit (or the second's,
    /// judder first) is taken as it is (judder's band-power fit on top keeps every other
    /// coefficient), and the joint fit starts at that fit's laws and variables with the
    /// second effect at its start — shown by a pair with asymmetry, whose start is off and
    /// whose variables the braking-only runs do not see: it ends at the first's
    /// calibration cost or below.
    #[test]
    fn a_pair_starts_from_its_first_effects_fit() {
        let base = Params::default_tyre();
        let campaign = with_drag(&dry_at_three_speeds(&base), 0.005);
        let runs: Vec<&Run> = campaign.runs.iter().collect();
        let none = HashMap::new();
        // A first effect's set that its own fit from `base` would not give.
        let mut first = base.clone();
        first.effects.rolling_resistance.coefficient = 0.003;
        let with_judder = fit_pair(Candidate::RollingResistance, Candidate::Judder, &base, &runs, 10.0, &none, [Some(&first), None]).unwrap();
        assert_eq!(with_judder.effects.rolling_resistance, first.effects.rolling_resistance);
        assert_eq!((with_judder.dry.clone(), with_judder.wet.clone()), (first.dry.clone(), first.wet.clone()), "the laws as given");
        let refitted = fit_pair(Candidate::RollingResistance, Candidate::Judder, &base, &runs, 10.0, &none, [None, None]).unwrap();
        assert!((refitted.effects.rolling_resistance.coefficient - 0.005).abs() < 5e-4, "without a first fit given, the rolling resistance is fitted: {:?}", refitted.effects.rolling_resistance);
        // Judder first: the second's own fit is taken as it is.
        let judder_first = fit_pair(Candidate::Judder, Candidate::RollingResistance, &base, &runs, 10.0, &none, [None, Some(&first)]).unwrap();
        assert_eq!(judder_first.effects.rolling_resistance, first.effects.rolling_resistance);
        let own = fit(Candidate::RollingResistance, &base, &runs, 10.0, &none).unwrap();
        let own_cost = joint::calibration_cost(&own, &runs, &none).unwrap();
        let pair = fit_pair(Candidate::RollingResistance, Candidate::Asymmetry, &base, &runs, 10.0, &none, [Some(&own), None]).unwrap();
        assert!(joint::calibration_cost(&pair, &runs, &none).unwrap() <= own_cost, "the pair ends above its start");
    }

    /// A lag fitted on runs without one, cut short (2 iterations from its starts of 5 cm
    /// and 2 cm, log-scaled, so that it cannot get near 0): the fit returns the base set as
    /// it is rather than a lag that costs more than none; given its full iterations it
    /// ends no higher than the base either. The lag that is off reads back finite, at
    /// [`OFF_LAG_START_M`].
    #[test]
    fn a_fit_that_cannot_get_back_to_the_effect_off_keeps_the_base() {
        let base = Params::default_tyre();
        let clean = dry_at_three_speeds(&base);
        let runs: Vec<&Run> = clean.runs.iter().collect();
        let none = HashMap::new();
        let base_cost = joint::calibration_cost(&base, &runs, &none).unwrap();
        // Every start is cut short too (its probe is at most the fit's iterations), and
        // any lag they reach is a set other than the base.
        let short = joint::fit_weighted(&Candidate::RelaxationLag, &base, &runs, &none, 2);
        let mut stuck = base.clone();
        Candidate::RelaxationLag.apply(&mut stuck, &Candidate::RelaxationLag.start());
        assert!(joint::calibration_cost(&stuck, &runs, &none).unwrap() > base_cost, "the lag's start costs more than none");
        assert_eq!(short.as_ref(), Some(&base), "cut short, the fit keeps the base set");
        let full = joint::fit_weighted(&Candidate::RelaxationLag, &base, &runs, &none, FIT_ITERATIONS).unwrap();
        assert!(joint::calibration_cost(&full, &runs, &none).unwrap() <= base_cost);
        let read = Candidate::RelaxationLag.variables_of(&base);
        assert!(read.iter().all(|v| v.is_finite()), "{read:?}");
        let mut p = base.clone();
        Candidate::RelaxationLag.apply(&mut p, &read);
        assert!(p.dynamics.relaxation_length_m <= OFF_LAG_START_M * (1.0 + 1e-12) && p.effects.relaxation_lag.length_m <= OFF_LAG_START_M * (1.0 + 1e-12));
    }

    #[test]
    fn the_variables_read_from_a_set_write_it_back() {
        for c in Candidate::ALL {
            let mut starts = vec![c.start()];
            starts.extend(c.other_starts());
            starts.extend(c.probed_starts());
            // Fitted-like values too: the extensions beyond their dead zone, of either sign.
            let fitted = match c {
                Candidate::RollingResistance => vec![0.0031, 0.0002],
                Candidate::RelaxationLag => vec![(0.013f64).ln(), (0.14f64).ln(), 0.043],
                Candidate::Thermal => vec![-3.2, (41.0f64).ln(), -0.3],
                Candidate::SlidingVelocity => vec![0.12, 0.0, (1.7f64).ln()],
                Candidate::Asymmetry => vec![0.01, -0.02, 0.005],
                Candidate::Judder | Candidate::ChannelDelay => vec![],
            };
            starts.push(fitted);
            for x in starts {
                let mut p = Params::default_tyre();
                c.apply(&mut p, &x);
                let read = c.variables_of(&p);
                assert_eq!(read.len(), x.len(), "{c:?}");
                for (r, v) in read.iter().zip(&x) {
                    assert!((r - v).abs() <= 1e-12 * v.abs().max(1.0), "{c:?}: {x:?} read back as {read:?}");
                }
                let mut q = Params::default_tyre();
                c.apply(&mut q, &read);
                assert_eq!(q.validate().is_ok(), p.validate().is_ok(), "{c:?}");
            }
        }
    }

    #[test]
    fn shifted_moves_the_inputs_not_the_force() {
        let mut run = Run::new("r", "s");
        for i in 0..100 {
            run.time_s.push(i as f64 * 0.002);
            run.slip.push(-0.001 * i as f64);
            run.load_n.push(20_000.0);
            run.speed_mps.push(2.0);
            run.wetness.push(0.0);
            run.force_n.push(i as f64);
        }
        let s = shifted(&run, 0.003); // 1.5 samples late
        assert_eq!(s.force_n, run.force_n);
        assert!((s.slip[50] - (-0.001 * 48.5)).abs() < 1e-12, "{}", s.slip[50]);
        assert!((s.load_n[50] - 20_000.0).abs() < 1e-9);
    }
}
