//! Checks that a campaign's columns are in the format's units and sign convention
//! ([`crate::format`]): the mistakes a data file from another tool most often carries
//! — the force with the other sign convention, the slip in percent, the time in
//! milliseconds, the load or the force in kN — each an error naming the file, the
//! column, a run and its first line, and what to change. Each would otherwise be fitted
//! without complaint into a curve that means nothing.
//!
//! The thresholds are far from any real braking: a friction coefficient between 0.02
//! and 3 at the peak of a run, a recorder faster than 10 Hz, slips within ±2 but for a
//! few samples (a spinning driven wheel at walking pace). Runs of fewer than
//! [`MIN_SAMPLES`] samples are not judged.

use crate::error::CampaignError;
use crate::format::{Campaign, Run};

/// Samples with |slip| above this and |force| above [`SIGN_FORCE_SHARE`] of the load
/// vote on the sign convention (1).
pub const SIGN_SLIP: f64 = 0.05;
/// See [`SIGN_SLIP`] (1, fraction of the load).
pub const SIGN_FORCE_SHARE: f64 = 0.05;
/// Share of the voting samples of a run with the force against the slip that makes its
/// sign convention the other one (1).
pub const OPPOSITE_SHARE: f64 = 0.9;
/// Fewest voting samples for a run's sign to be judged.
pub const MIN_VOTES: usize = 20;
/// |slip| beyond which a sample looks like percent (1).
pub const PERCENT_SLIP: f64 = 2.0;
/// Share of a run's samples beyond [`PERCENT_SLIP`] that makes its slip percent (1).
pub const PERCENT_SHARE: f64 = 0.05;
/// Largest median sample step of a run (s): slower than 10 Hz is not a braking record.
pub const MAX_SAMPLE_STEP_S: f64 = 0.1;
/// Fewest samples for a run to be judged: a shorter one is not a braking record (a
/// hand-written example, a fragment).
pub const MIN_SAMPLES: usize = 50;
/// Plausible range of a run's largest |force| / median load (1).
pub const PEAK_RATIO_RANGE: (f64, f64) = (0.02, 3.0);

/// The error for `run` of `campaign`: "FILE:LINE: run 'R': WHAT".
fn error(campaign: &Campaign, run: &Run, what: String) -> CampaignError {
    let message = format!("run '{}': {what}", run.name);
    if run.first_line > 0 {
        CampaignError::at_line(&campaign.source, run.first_line, message)
    } else {
        CampaignError::new(&campaign.source, message)
    }
}

/// Checks every run of `campaign` against the format's units and sign convention; the
/// first run found wrong gives the error.
pub fn check_units(campaign: &Campaign) -> Result<(), CampaignError> {
    for run in &campaign.runs {
        check_run(campaign, run)?;
    }
    Ok(())
}

/// [`check_units`] for one run.
fn check_run(campaign: &Campaign, run: &Run) -> Result<(), CampaignError> {
    let Some((load, _, _)) = run.nominal().filter(|_| run.len() >= MIN_SAMPLES) else {
        return Ok(());
    };
    let beyond = run.slip.iter().filter(|s| s.abs() > PERCENT_SLIP).count();
    if beyond as f64 > PERCENT_SHARE * run.len() as f64 {
        let largest = run.slip.iter().copied().fold(0.0_f64, |m, s| if s.abs() > m.abs() { s } else { m });
        return Err(error(
            campaign,
            run,
            format!(
                "{beyond} of its {} samples have |slip| > {PERCENT_SLIP} (up to {largest}): the slip column is a \
                 fraction (−1 = locked wheel), not percent — divide it by 100",
                run.len()
            ),
        ));
    }
    if let Some(step) = run.median_step() {
        if step > MAX_SAMPLE_STEP_S {
            return Err(error(
                campaign,
                run,
                format!(
                    "its median sample step is {step} s ({:.3} Hz): time_s is in seconds — are these milliseconds?",
                    1.0 / step
                ),
            ));
        }
    }
    let peak = run.force_n.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    let ratio = peak / load;
    let live = run.slip.iter().any(|s| s.abs() > SIGN_SLIP);
    if live && ratio > PEAK_RATIO_RANGE.1 {
        if let Some(glitch) = isolated_force_glitch(run, load) {
            return Err(error(campaign, run, glitch));
        }
    }
    if live && !(PEAK_RATIO_RANGE.0..=PEAK_RATIO_RANGE.1).contains(&ratio) {
        return Err(error(
            campaign,
            run,
            format!(
                "its largest |force_N| is {peak:.1} at a median load_N of {load:.3}, a friction coefficient of {ratio:.3} \
                 (a braking shows {}–{}): force_N and load_N are both in N — is one of them in kN?",
                PEAK_RATIO_RANGE.0, PEAK_RATIO_RANGE.1
            ),
        ));
    }
    let (mut with, mut against) = (0usize, 0usize);
    for (s, f) in run.slip.iter().zip(&run.force_n) {
        if s.abs() > SIGN_SLIP && f.abs() > SIGN_FORCE_SHARE * load {
            if (*s > 0.0) == (*f > 0.0) {
                with += 1;
            } else {
                against += 1;
            }
        }
    }
    let votes = with + against;
    if votes >= MIN_VOTES && against as f64 > OPPOSITE_SHARE * votes as f64 {
        return Err(error(
            campaign,
            run,
            format!(
                "the force has the opposite sign to the slip in {against} of its {votes} samples with |slip| > {SIGN_SLIP}: \
                 the format's convention (ISO 8855) is braking = negative slip and negative force — flip the sign of \
                 force_N (or of the slip)"
            ),
        ));
    }
    Ok(())
}

/// Largest share of a run's samples whose |force| beyond [`PEAK_RATIO_RANGE`]'s top times
/// the load counts as isolated glitches rather than the column's unit (1).
pub const GLITCH_SHARE: f64 = 0.01;

/// Longest stretch of consecutive samples beyond [`PEAK_RATIO_RANGE`]'s top times the load
/// that counts as a glitch (samples).
pub const GLITCH_MAX_SAMPLES: usize = 2;

/// What to say of `run` (median load `load`, N) when a few samples' |force| lies beyond
/// [`PEAK_RATIO_RANGE`]'s top times the load, in stretches of at most
/// [`GLITCH_MAX_SAMPLES`], while the rest of the run's largest |force| / load lies within
/// [`PEAK_RATIO_RANGE`]: a recorder's glitch, named by its time and value, not a unit
/// mistake, which moves every sample. `None` otherwise (more than [`GLITCH_SHARE`] of the
/// samples beyond, a longer stretch, or the rest out of range too).
fn isolated_force_glitch(run: &Run, load: f64) -> Option<String> {
    let limit = PEAK_RATIO_RANGE.1 * load;
    let far = |i: usize| run.force_n[i].abs() > limit;
    let beyond: Vec<usize> = (0..run.len()).filter(|&i| far(i)).collect();
    if beyond.is_empty() || beyond.len() as f64 > GLITCH_SHARE * run.len() as f64 {
        return None;
    }
    // Each stretch of far-off samples at most GLITCH_MAX_SAMPLES long.
    let mut stretch = 0usize;
    for i in 0..run.len() {
        stretch = if far(i) { stretch + 1 } else { 0 };
        if stretch > GLITCH_MAX_SAMPLES {
            return None;
        }
    }
    let worst = beyond.iter().copied().max_by(|&a, &b| run.force_n[a].abs().total_cmp(&run.force_n[b].abs()))?;
    let rest = run.force_n.iter().filter(|f| f.abs() <= limit).fold(0.0_f64, |m, f| m.max(f.abs()));
    if rest / load < PEAK_RATIO_RANGE.0 {
        return None;
    }
    Some(format!(
        "{} of its {} samples have |force_N| above {} times its median load_N of {load:.0} N, the largest {:.4e} N at time_s {} \
         (the rest of the run reaches {rest:.0} N, a friction coefficient of {:.2}): a glitch in the recording — \
         correct or remove {}",
        beyond.len(),
        run.len(),
        PEAK_RATIO_RANGE.1,
        run.force_n[worst],
        run.time_s[worst],
        rest / load,
        if beyond.len() == 1 { "that row" } else { "those rows" }
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A braking run at 20 kN and 100 Hz from line 12: slip 0 → −0.5, force −20 kN·0.8·|s|/0.5.
    fn braking() -> Run {
        crate::test_runs::braking_run("r1", 200, 12, 0.8 / 0.5)
    }

    fn check(run: Run) -> Result<(), String> {
        let campaign = Campaign { source: "c.csv".into(), runs: vec![run], ..Campaign::default() };
        check_units(&campaign).map_err(|e| e.to_string())
    }

    #[test]
    fn a_braking_in_the_format_passes() {
        assert_eq!(check(braking()), Ok(()));
        // Free rolling only: no vote on the sign, no peak to judge.
        let mut free = braking();
        free.slip.iter_mut().for_each(|s| *s = 0.001);
        free.force_n.iter_mut().for_each(|f| *f = 30.0);
        assert_eq!(check(free), Ok(()));
    }

    #[test]
    fn each_unit_mistake_is_named_with_file_line_and_run() {
        let mut flipped = braking();
        flipped.force_n.iter_mut().for_each(|f| *f = -*f);
        let e = check(flipped).unwrap_err();
        assert!(e.starts_with("c.csv:12: run 'r1': the force has the opposite sign"), "{e}");

        let mut percent = braking();
        percent.slip.iter_mut().for_each(|s| *s *= 100.0);
        assert!(check(percent).unwrap_err().contains("not percent — divide it by 100"));

        let mut ms = braking();
        ms.time_s.iter_mut().for_each(|t| *t *= 1000.0);
        assert!(check(ms).unwrap_err().contains("median sample step is 10 s"));

        let mut kn = braking();
        kn.load_n.iter_mut().for_each(|l| *l /= 1000.0);
        assert!(check(kn).unwrap_err().contains("friction coefficient of 796.000"), "kN load");
        let mut kn_force = braking();
        kn_force.force_n.iter_mut().for_each(|f| *f /= 1000.0);
        assert!(check(kn_force).unwrap_err().contains("is one of them in kN?"));
    }

    /// A single corrupted force sample (finite, far beyond any friction) is named as a
    /// glitch with its time and value, not as a column in kN; a force column in N against
    /// a load in kN still is the unit mistake.
    #[test]
    fn an_isolated_force_glitch_is_named_by_its_time_not_taken_for_a_unit() {
        let mut glitch = braking();
        glitch.force_n[120] = 1e300;
        let e = check(glitch).unwrap_err();
        assert!(e.starts_with("c.csv:12: run 'r1': 1 of its 200 samples have |force_N| above 3 times its median load_N of 20000 N, the largest 1.0000e300 N at time_s 1.2"), "{e}");
        assert!(e.contains("correct or remove that row") && !e.contains("kN"), "{e}");
        let mut two = braking();
        two.force_n[50] = -2e5;
        two.force_n[51] = -3e5;
        assert!(check(two).unwrap_err().contains("2 of its 200 samples have |force_N| above 3 times"));
        let mut kn = braking();
        kn.load_n.iter_mut().for_each(|l| *l /= 1000.0);
        assert!(check(kn).unwrap_err().contains("is one of them in kN?"));
        // The load in kN and a force whose rest lies below any braking's friction: one
        // sample past 3 × that load is the unit, not a glitch; nor is a stretch of three
        // with the rest in range.
        let mut kn_short = braking();
        kn_short.load_n.iter_mut().for_each(|l| *l /= 1000.0);
        kn_short.force_n.iter_mut().for_each(|f| *f = -0.1);
        kn_short.force_n[100] = -200.0;
        assert!(check(kn_short.clone()).unwrap_err().contains("is one of them in kN?"));
        let mut three = braking();
        three.force_n[100..103].iter_mut().for_each(|f| *f = -2e5);
        assert!(check(three).unwrap_err().contains("is one of them in kN?"), "a stretch of three is no glitch");
    }
}
