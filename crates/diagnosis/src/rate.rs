//! The analysis rate: a run recorded much faster than the diagnosis needs is diagnosed on
//! block means of its samples.
//!
//! Nothing the diagnosis looks for needs more than a few hundred samples per second: the
//! judder band ends at 25 Hz, the shortest relaxation time constants (σ/V, 0.1 m at
//! 16.3 km/h) are ≈ 20 ms, and the channel delay is aligned to a sixteenth of a sample. The
//! cost of the joint fits grows with the samples (each one integrates the model along every
//! calibration run), so a 1000 Hz campaign cost 5× a 200 Hz one. A run whose median sample
//! step is shorter than 1 / [`MAX_ANALYSIS_RATE_HZ`] by a factor m ≥ 2 (rounded) is replaced
//! by the means of consecutive blocks of m samples — every channel, the time included — so a
//! 1000 Hz run is diagnosed at 500 Hz and a 500 Hz run as recorded. The block mean is the
//! recorder's own kind of decimation (an averaging converter): it keeps the band up to the
//! judder's within 2 % at 1000 Hz and lowers white noise by √m, which the noise model then
//! measures on the block means as on any recording.

use std::borrow::Cow;

use qualityrail_campaign::{Campaign, Run};

/// Highest sample rate the diagnosis works at (Hz): faster runs are averaged in blocks
/// ([`block_factor`]).
pub const MAX_ANALYSIS_RATE_HZ: f64 = 500.0;

/// The block length m (samples, ≥ 1) for `run`: its recorded rate (1 / median sample step)
/// over [`MAX_ANALYSIS_RATE_HZ`], rounded; 1 for a run without a positive step.
pub fn block_factor(run: &Run) -> usize {
    match run.median_step() {
        Some(step) if step > 0.0 => ((1.0 / step) / MAX_ANALYSIS_RATE_HZ).round().max(1.0) as usize,
        _ => 1,
    }
}

/// `run` with every `m` consecutive samples replaced by their mean (each channel and the
/// time; a shorter last block by the mean of what it has). `m` ≤ 1 returns a copy.
pub fn block_means(run: &Run, m: usize) -> Run {
    if m <= 1 {
        return run.clone();
    }
    let means = |x: &[f64]| -> Vec<f64> { x.chunks(m).map(|c| c.iter().sum::<f64>() / c.len() as f64).collect() };
    Run {
        name: run.name.clone(),
        scenario: run.scenario.clone(),
        first_line: run.first_line,
        time_s: means(&run.time_s),
        slip: means(&run.slip),
        load_n: means(&run.load_n),
        speed_mps: means(&run.speed_mps),
        wetness: means(&run.wetness),
        force_n: means(&run.force_n),
    }
}

/// `campaign` at the analysis rate: every run with a [`block_factor`] above 1 replaced by
/// its [`block_means`], and a note saying so; `None` when every run is kept as recorded.
pub fn at_analysis_rate(campaign: &Campaign) -> Option<(Campaign, String)> {
    let factors: Vec<usize> = campaign.runs.iter().map(block_factor).collect();
    let averaged = factors.iter().filter(|&&m| m > 1).count();
    if averaged == 0 {
        return None;
    }
    let runs = campaign.runs.iter().zip(&factors).map(|(r, &m)| block_means(r, m)).collect();
    let (lo, hi) = (factors.iter().filter(|&&m| m > 1).min(), factors.iter().max());
    let blocks = match (lo, hi) {
        (Some(lo), Some(hi)) if lo != hi => format!("{lo}–{hi}"),
        (_, Some(hi)) => hi.to_string(),
        _ => unreachable!("some run is averaged"),
    };
    let note = format!(
        "{averaged} of {} runs were recorded faster than the diagnosis needs (at {:.0} Hz or more): they are diagnosed on the means of blocks of {blocks} samples, at most {MAX_ANALYSIS_RATE_HZ:.0} Hz (`--full-rate` uses every sample)",
        campaign.runs.len(),
        1.5 * MAX_ANALYSIS_RATE_HZ,
    );
    Some((Campaign { runs, ..campaign.clone() }, note))
}

/// The campaign the diagnosis works on and the note for it: `campaign` itself with
/// `full_rate` or when no run is faster than the analysis rate, else [`at_analysis_rate`].
/// A [`crate::Diagnosis`]'s per-sample weights belong to these runs, so whoever pairs them
/// with runs (the bench's oracle, the report) takes the runs from here.
pub fn analysed(campaign: &Campaign, full_rate: bool) -> (Cow<'_, Campaign>, Option<String>) {
    match (!full_rate).then(|| at_analysis_rate(campaign)).flatten() {
        Some((c, note)) => (Cow::Owned(c), Some(note)),
        None => (Cow::Borrowed(campaign), None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::Sample;

    fn run_at(rate_hz: f64, n: usize) -> Run {
        let mut r = Run::new("r", "dry_25.5kN_8.4kmh");
        for i in 0..n {
            let t = i as f64 / rate_hz;
            r.push(Sample { time_s: t, slip: -0.1 * t, load_n: 25_500.0 + i as f64, speed_mps: 2.3, wetness: 0.0, force_n: -1000.0 * t });
        }
        r
    }

    #[test]
    fn the_block_is_the_rate_over_the_analysis_rate_rounded() {
        assert_eq!(block_factor(&run_at(1000.0, 100)), 2);
        assert_eq!(block_factor(&run_at(2000.0, 100)), 4);
        assert_eq!(block_factor(&run_at(500.0, 100)), 1);
        assert_eq!(block_factor(&run_at(700.0, 100)), 1);
        assert_eq!(block_factor(&run_at(800.0, 100)), 2);
        assert_eq!(block_factor(&run_at(200.0, 100)), 1);
        assert_eq!(block_factor(&run_at(1000.0, 1)), 1);
    }

    #[test]
    fn block_means_average_every_channel_and_keep_a_short_last_block() {
        let r = run_at(1000.0, 5);
        let b = block_means(&r, 2);
        assert_eq!(b.len(), 3);
        assert_eq!((b.name.as_str(), b.scenario.as_str(), b.first_line), (r.name.as_str(), r.scenario.as_str(), r.first_line));
        assert!((b.time_s[0] - 0.0005).abs() < 1e-15 && (b.time_s[1] - 0.0025).abs() < 1e-15);
        assert_eq!(b.time_s[2], r.time_s[4]);
        assert_eq!(b.load_n, vec![25_500.5, 25_502.5, 25_504.0]);
        // Linear channels stay on their line at the mean times.
        for i in 0..3 {
            assert!((b.slip[i] + 0.1 * b.time_s[i]).abs() < 1e-15);
            assert!((b.force_n[i] + 1000.0 * b.time_s[i]).abs() < 1e-12);
        }
        assert_eq!(block_means(&r, 1), r);
    }

    #[test]
    fn a_campaign_at_or_below_the_analysis_rate_is_kept_and_a_faster_one_noted() {
        let slow = Campaign { source: "c.csv".into(), runs: vec![run_at(500.0, 50), run_at(200.0, 50)], ..Campaign::default() };
        assert!(at_analysis_rate(&slow).is_none());
        let mixed = Campaign { source: "c.csv".into(), runs: vec![run_at(1000.0, 50), run_at(200.0, 50)], ..Campaign::default() };
        let (c, note) = at_analysis_rate(&mixed).expect("one fast run");
        assert_eq!((c.runs[0].len(), c.runs[1].len()), (25, 50));
        assert_eq!(c.runs[1], mixed.runs[1]);
        assert!(note.starts_with("1 of 2 runs") && note.contains("blocks of 2 samples"), "{note}");
        assert!(matches!(analysed(&mixed, true), (Cow::Borrowed(_), None)));
        assert!(matches!(analysed(&slow, false), (Cow::Borrowed(_), None)));
        let (c2, note2) = analysed(&mixed, false);
        assert_eq!((&*c2, note2.as_deref()), (&c, Some(note.as_str())));
    }
}
