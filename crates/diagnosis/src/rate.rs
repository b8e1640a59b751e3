//! The analysis rate: a campaign recorded much faster than the diagnosis needs is diagnosed
//! on block means of its samples.
//!
//! Nothing the diagnosis looks for needs more than a few hundred samples per second: the
//! judder band ends at 25 Hz, the shortest relaxation time constants (σ/V, 0.1 m at
//! 16.3 km/h) are ≈ 20 ms, and the channel delay is aligned to a sixteenth of a sample. The
//! cost of the joint fits grows with the samples (each one integrates the model along every
//! calibration run), so a 1000 Hz campaign cost 5× a 200 Hz one. A campaign whose recorded
//! rate is [`TARGET_RATE_HZ`] times m ≥ 2 (rounded) has every run replaced by the means of
//! consecutive blocks of m samples — every channel, the time included — so a 1000 Hz
//! campaign is diagnosed at 500 Hz, a 2000 Hz one at 500 Hz, a 500 Hz one as recorded; the
//! rate analysed lies between 375 and 750 Hz. One m for the whole campaign, so that every run
//! keeps the same noise per sample (the noise model pools it over the runs). The block mean
//! is the recorder's own kind of decimation (an averaging converter): it keeps the band up to
//! the judder's within 2 % at 1000 Hz and lowers white noise by √m, which the noise model
//! then measures on the block means as on any recording.

use std::borrow::Cow;

use qualityrail_campaign::{format::median, Campaign, Run};

/// The rate the block length aims at (Hz): m = round(recorded rate / this).
pub const TARGET_RATE_HZ: f64 = 500.0;

/// Lowest recorded rate that is averaged (Hz): m = round(rate / [`TARGET_RATE_HZ`]) ≥ 2.
pub const AVERAGED_FROM_HZ: f64 = 1.5 * TARGET_RATE_HZ;

/// The recorded rate of `run` (Hz): (samples − 1) over its time span, which quantised or
/// jittered time stamps hardly move; `None` for fewer than 2 samples or no span.
pub fn run_rate_hz(run: &Run) -> Option<f64> {
    let (first, last) = (run.time_s.first()?, run.time_s.last()?);
    let span = last - first;
    (run.len() >= 2 && span > 0.0).then(|| (run.len() - 1) as f64 / span)
}

/// The recorded rate of `campaign` (Hz): the median of its runs' [`run_rate_hz`]; `None`
/// without a run that has one.
pub fn campaign_rate_hz(campaign: &Campaign) -> Option<f64> {
    let rates: Vec<f64> = campaign.runs.iter().filter_map(run_rate_hz).collect();
    median(&rates)
}

/// The block length m (samples, ≥ 1) for a campaign recorded at `rate_hz`
/// ([`campaign_rate_hz`]): the rate over [`TARGET_RATE_HZ`], rounded; 1 without a rate.
pub fn block_factor(rate_hz: Option<f64>) -> usize {
    rate_hz.map_or(1, |rate| (rate / TARGET_RATE_HZ).round().max(1.0) as usize)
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

/// `campaign` with every run replaced by its [`block_means`] of `m` samples; `campaign`
/// itself for `m` ≤ 1. A [`crate::Diagnosis`]'s per-sample weights belong to the runs of
/// `with_block(campaign, d.analysis_block)`, so whoever pairs them with runs (the bench's
/// oracle, the report) takes the runs from here.
pub fn with_block(campaign: &Campaign, m: usize) -> Cow<'_, Campaign> {
    if m <= 1 {
        return Cow::Borrowed(campaign);
    }
    Cow::Owned(Campaign {
        source: campaign.source.clone(),
        runs: campaign.runs.iter().map(|r| block_means(r, m)).collect(),
        scenario_column: campaign.scenario_column,
        skipped: campaign.skipped.clone(),
        time_order: campaign.time_order.clone(),
    })
}

/// The block length the diagnosis uses for `campaign` (1 with `full_rate`, else
/// [`block_factor`] of its [`campaign_rate_hz`]) and the note that says so when it averages.
pub fn analysis_block(campaign: &Campaign, full_rate: bool) -> (usize, Option<String>) {
    if full_rate {
        return (1, None);
    }
    let rate = campaign_rate_hz(campaign);
    let m = block_factor(rate);
    let note = rate.filter(|_| m > 1).map(|rate| {
        format!(
            "the campaign was recorded at {rate:.0} Hz, faster than the diagnosis needs (it averages from {AVERAGED_FROM_HZ:.0} Hz): every run is diagnosed on the means of blocks of {m} samples ({:.0} Hz), and the gaps, RMSE and noise σ are those of the block means (`--full-rate` uses every sample)",
            rate / m as f64
        )
    });
    (m, note)
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::Sample;

    /// A run of `n` samples at `rate_hz` from `start_s`, its time stamps rounded to 0.1 ms
    /// (the CSV writer's precision).
    fn run_at(rate_hz: f64, n: usize, start_s: f64) -> Run {
        let mut r = Run::new("r", "dry_25.5kN_8.4kmh");
        for i in 0..n {
            let t = ((start_s + i as f64 / rate_hz) * 1e4).round() / 1e4;
            r.push(Sample { time_s: t, slip: -0.1 * t, load_n: 25_500.0 + i as f64, speed_mps: 2.3, wetness: 0.0, force_n: -1000.0 * t });
        }
        r
    }

    fn campaign(runs: Vec<Run>) -> Campaign {
        Campaign { source: "c.csv".into(), runs, ..Campaign::default() }
    }

    #[test]
    fn the_block_is_the_rate_over_500_hz_rounded_for_quantised_stamps_too() {
        for (rate, m) in [(1000.0, 2), (2000.0, 4), (500.0, 1), (700.0, 1), (740.0, 1), (760.0, 2), (800.0, 2), (1300.0, 3), (4000.0, 8), (8000.0, 16), (20_000.0, 40), (200.0, 1)] {
            for start in [0.0, 0.37, 1.2345] {
                let c = campaign(vec![run_at(rate, 3000, start)]);
                assert_eq!(block_factor(campaign_rate_hz(&c)), m, "{rate} Hz from {start} s");
            }
        }
        assert_eq!(block_factor(campaign_rate_hz(&campaign(vec![run_at(1000.0, 1, 0.0)]))), 1);
        assert_eq!(block_factor(campaign_rate_hz(&campaign(Vec::new()))), 1);
    }

    #[test]
    fn one_block_for_the_whole_campaign_from_its_median_rate() {
        let c = campaign(vec![run_at(1000.0, 50, 0.0), run_at(1000.0, 50, 0.0), run_at(200.0, 50, 0.0)]);
        assert_eq!(block_factor(campaign_rate_hz(&c)), 2);
        let w = with_block(&c, 2);
        assert_eq!(w.runs.iter().map(Run::len).collect::<Vec<_>>(), [25, 25, 25]);
        assert!(matches!(with_block(&c, 1), Cow::Borrowed(_)));
    }

    #[test]
    fn block_means_average_every_channel_and_keep_a_short_last_block() {
        let r = run_at(1000.0, 5, 0.0);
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
    fn a_campaign_below_750_hz_or_at_full_rate_is_kept_and_a_faster_one_noted() {
        let slow = campaign(vec![run_at(500.0, 50, 0.0), run_at(700.0, 50, 0.0)]);
        assert_eq!(analysis_block(&slow, false), (1, None));
        let fast = campaign(vec![run_at(1000.0, 50, 0.0)]);
        assert_eq!(analysis_block(&fast, true), (1, None));
        let (m, note) = analysis_block(&fast, false);
        let note = note.expect("a note");
        assert_eq!(m, 2);
        assert!(note.contains("recorded at 1000 Hz") && note.contains("blocks of 2 samples (500 Hz)"), "{note}");
    }
}
