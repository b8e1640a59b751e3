//! Rolling-radius calibration of raw rig channels ([`qualityrail_campaign::raw`]) from
//! free rolling, per run.
//!
//! The rolling radius R is defined by free rolling: where the wheel carries no brake or
//! drive torque its slip is 0 by definition, so R = V/ω there (the free-rolling radius;
//! a bearing drag or rolling resistance then shows as force, not as slip). Per run:
//!
//! 1. a provisional radius R₀: the median of V/ω over the [`LOW_FORCE_SHARE`] of the
//!    samples with the smallest |force| and ω > 0 (on a braked-wheel rig mostly free
//!    rolling, the rest early ramp at tiny slip), good to a few 0.1 %;
//! 2. the provisional slip s₀ = kinematic slip(ω, R₀, V) finds the free-rolling stretches
//!    exactly as the noise estimate does ([`crate::noise::free_rolling`]: slip and force
//!    both within bands about their free-rolling levels, contiguous stretches of at least
//!    0.25 s after 0.15 s are cut off both ends, at least 0.4 s in all);
//! 3. R = the median of V/ω over the stretches' samples (robust to a spike, unbiased to
//!    second order in the encoder noise);
//! 4. steps 2–3 once more with R in place of R₀ (the stretches hardly move).
//!
//! The spread of V/ω in the stretches is reported with R (its robust relative standard
//! deviation, and the median's standard error for independent samples).
//!
//! Limits: free rolling is told from braking by steady slip and force near the run's
//! smallest |force|, so the load cell must be zeroed (a steadily braked stretch with a
//! force offset would pass for free rolling), and a run needs free rolling (≥ 0.4 s in stretches of ≥ 0.25 s); a run that
//! starts and stays braked cannot be calibrated (give the radius). The radius is constant
//! within a run: a radius that changes with load or speed within a run is not followed.
//! A slowly varying speed is fine (the ratio is per sample); the speed channel's own noise
//! enters the slip computed from it.

use qualityrail_campaign::raw::{RawCampaign, RawRun};
use qualityrail_campaign::Run;

use crate::noise::{free_rolling, median};

/// Share of a run's samples (1), those of smallest |force|, that give the provisional
/// radius R₀.
pub const LOW_FORCE_SHARE: f64 = 0.2;

/// The calibrated rolling radius of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RadiusCalibration {
    /// The run's name.
    pub run: String,
    /// The calibrated rolling radius R (m).
    pub radius_m: f64,
    /// Relative robust scatter of V/ω in the free-rolling stretches (1): 1.4826·MAD/R.
    pub spread: f64,
    /// Relative standard error of R (1): 1.2533·spread/√samples (the median of
    /// independent Gaussian scatter; correlated noise makes it larger).
    pub standard_error: f64,
    /// Free-rolling samples used.
    pub free_samples: usize,
    /// Free rolling used (s).
    pub free_s: f64,
    /// The free-rolling stretches, as sample ranges (start, end exclusive).
    pub stretches: Vec<(usize, usize)>,
}

/// Why a run's radius cannot be calibrated: the message names the file, the run's first
/// line, the run and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationError(pub String);

impl std::fmt::Display for CalibrationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CalibrationError {}

/// The ratios V/ω (m) of the samples `idx` of `raw` with ω > 0.
fn ratios(raw: &RawRun, idx: impl Iterator<Item = usize>) -> Vec<f64> {
    idx.filter(|&i| raw.wheel_speed_radps[i] > 0.0)
        .map(|i| raw.speed_mps[i] / raw.wheel_speed_radps[i])
        .collect()
}

/// Calibrates the rolling radius of `raw` (see the module documentation); `source`
/// names the file in messages.
pub fn calibrate_run(raw: &RawRun, source: &str) -> Result<RadiusCalibration, CalibrationError> {
    let fail = |why: String| {
        Err(CalibrationError(format!(
            "{source}:{}: run '{}': {why}; the rolling radius cannot be calibrated (give --radius R \
             to skip the calibration)",
            raw.first_line, raw.name
        )))
    };
    let n = raw.len();
    if n == 0 {
        return fail("no samples".into());
    }
    // 1. Provisional radius from the lowest-force samples.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| raw.force_n[a].abs().total_cmp(&raw.force_n[b].abs()));
    let low = ((LOW_FORCE_SHARE * n as f64).ceil() as usize).clamp(1, n);
    let candidates = ratios(raw, order[..low].iter().copied());
    if candidates.is_empty() {
        return fail(format!(
            "wheel_speed_radps <= 0 in all {low} samples of smallest |force_N| (where the wheel \
             rolls freely it turns forwards, ω > 0: check the channel's sign and unit)"
        ));
    }
    let mut radius = median(candidates);
    // 2.–4. Free rolling from the provisional slip, the radius from it, once more.
    let mut found = None;
    for _ in 0..2 {
        let run: Run = raw.to_run(radius);
        let free = match free_rolling(&run) {
            Ok(f) => f,
            Err(e) => {
                let why =
                    e.0.strip_prefix(&format!("run '{}': ", raw.name))
                        .unwrap_or(&e.0);
                let why = why.replace(" to estimate the slip and force noise", "");
                return fail(format!("no free rolling: {why}"));
            }
        };
        let r = ratios(raw, free.stretches.iter().flat_map(|&(a, b)| a..b));
        if r.is_empty() {
            return fail("wheel_speed_radps <= 0 everywhere in free rolling".into());
        }
        radius = median(r.clone());
        found = Some((free, r));
    }
    let (free, r) = found.expect("two rounds ran");
    let count = r.len();
    let mad = median(r.into_iter().map(|x| (x - radius).abs()).collect());
    let spread = 1.4826 * mad / radius;
    Ok(RadiusCalibration {
        run: raw.name.clone(),
        radius_m: radius,
        spread,
        standard_error: 1.2533 * spread / (count as f64).sqrt(),
        free_samples: free.samples,
        free_s: free.free_s,
        stretches: free.stretches,
    })
}

/// Calibrates every run of `raw`, in run order. An error lists every run that cannot be
/// calibrated, one per line.
pub fn calibrate_all(raw: &RawCampaign) -> Result<Vec<RadiusCalibration>, CalibrationError> {
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for run in &raw.runs {
        match calibrate_run(run, &raw.source) {
            Ok(c) => ok.push(c),
            Err(e) => bad.push(e.0),
        }
    }
    if bad.is_empty() {
        Ok(ok)
    } else {
        Err(CalibrationError(bad.join("\n")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::raw::RawSample;

    /// 200 Hz: 1 s free, 1 s braking ramp to slip −0.3 with the force, 0.5 s back, 1 s free;
    /// true radius `r`, force ≈ 80 kN per unit slip, deterministic small noise.
    fn raw(r: f64) -> RawRun {
        let mut run = RawRun::new("a/brake1", Some("s"));
        run.first_line = 2;
        let mut state = 5u64;
        let mut noise = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..700 {
            let t = i as f64 * 0.005;
            let s = if t < 1.0 {
                0.0
            } else if t < 2.0 {
                -0.3 * (t - 1.0)
            } else if t < 2.5 {
                -0.3 * (1.0 - (t - 2.0) / 0.5)
            } else {
                0.0
            };
            run.push(RawSample {
                time_s: t,
                wheel_speed_radps: (1.0 + s) * 2.0 / r * (1.0 + 0.002 * noise()),
                speed_mps: 2.0,
                load_n: 20_000.0,
                wetness: 0.0,
                force_n: 80_000.0 * s + 100.0 * noise(),
            });
        }
        run
    }

    #[test]
    fn radius_from_free_rolling() {
        for r in [0.3, 0.49, 0.5123] {
            let c = calibrate_run(&raw(r), "raw.csv").unwrap();
            assert!((c.radius_m / r - 1.0).abs() < 2e-4, "{c:?}");
            assert!(
                c.free_s > 1.0 && c.spread > 1e-4 && c.spread < 2e-3,
                "{c:?}"
            );
        }
    }

    #[test]
    fn errors_name_file_line_run_and_reason() {
        // Only the ramp and the release: never steady, no free rolling.
        let whole = raw(0.49);
        let mut braked = RawRun::new("a/brake1", Some("s"));
        braked.first_line = 2;
        for i in 200..500 {
            braked.push(RawSample {
                time_s: whole.time_s[i],
                wheel_speed_radps: whole.wheel_speed_radps[i],
                speed_mps: whole.speed_mps[i],
                load_n: whole.load_n[i],
                wetness: whole.wetness[i],
                force_n: whole.force_n[i],
            });
        }
        let e = calibrate_run(&braked, "raw.csv").unwrap_err().to_string();
        assert!(
            e.starts_with("raw.csv:2: run 'a/brake1': no free rolling: "),
            "{e}"
        );
        assert!(
            e.ends_with("(give --radius R to skip the calibration)"),
            "{e}"
        );
        let mut backwards = raw(0.49);
        for w in backwards.wheel_speed_radps.iter_mut() {
            *w = -*w;
        }
        let e = calibrate_run(&backwards, "raw.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("raw.csv:2: run 'a/brake1': wheel_speed_radps <= 0 in all 140 samples of smallest |force_N|"),
            "{e}"
        );
    }
}
