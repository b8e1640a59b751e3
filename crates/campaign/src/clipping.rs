//! A force channel held at its recorder's range: an amplifier or converter range set
//! below the brakings' force records every larger force as the range's end, so the
//! column's largest (or smallest) value repeats exactly over many samples — at the peak
//! and at lock, where the curve is measured. A fit then takes the clipped plateau for the
//! tyre (a clipped `realistic` campaign, 14 % of its samples at ±14 kN: laws 33 % off the
//! truth, the diagnosis `unexplained` at 5.3× its floor, neither saying why). Measured
//! values never repeat their extreme exactly so often, not even quantised ones (the
//! extreme of a noisy channel is a tail value, reached once or a few times).

use crate::format::Campaign;

/// Fewest samples at exactly the column's extreme for the channel to count as clipped.
pub const MIN_CLIPPED_SAMPLES: usize = 20;

/// Least share of the campaign's samples at exactly the extreme (1), beside
/// [`MIN_CLIPPED_SAMPLES`].
pub const MIN_CLIPPED_SHARE: f64 = 1e-4;

/// One end of the force channel's range that the recording was held at.
#[derive(Clone, Debug, PartialEq)]
pub struct Clipped {
    /// The force the samples were held at (N).
    pub force_n: f64,
    /// Samples at exactly that force.
    pub samples: usize,
    /// Runs with such samples.
    pub runs: usize,
    /// The first such run's name.
    pub first_run: String,
}

/// The ends of `campaign`'s force range (largest, smallest value) that more than
/// [`MIN_CLIPPED_SAMPLES`] and [`MIN_CLIPPED_SHARE`] of its samples sit at exactly.
pub fn clipped_force(campaign: &Campaign) -> Vec<Clipped> {
    let total: usize = campaign.samples();
    let forces = || campaign.runs.iter().flat_map(|r| r.force_n.iter().copied());
    let (lo, hi) = forces().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| (lo.min(f), hi.max(f)));
    let mut out = Vec::new();
    for end in [hi, lo] {
        if !end.is_finite() || end == 0.0 || out.iter().any(|c: &Clipped| c.force_n == end) {
            continue;
        }
        let per_run: Vec<(&str, usize)> = campaign.runs.iter().map(|r| (r.name.as_str(), r.force_n.iter().filter(|f| **f == end).count())).filter(|(_, n)| *n > 0).collect();
        let samples: usize = per_run.iter().map(|(_, n)| n).sum();
        if samples >= MIN_CLIPPED_SAMPLES && samples as f64 >= MIN_CLIPPED_SHARE * total as f64 {
            out.push(Clipped { force_n: end, samples, runs: per_run.len(), first_run: per_run[0].0.to_string() });
        }
    }
    out
}

impl Clipped {
    /// The note on it for the file `source` with `total` samples.
    pub fn sentence(&self, source: &str, total: usize) -> String {
        format!(
            "{source}: force_N looks clipped: {} samples ({:.2} %) in {} run{} sit at exactly {} N, the column's {} value (the first in run '{}') — a recorder range set below the brakings' force? The curve beyond it is not measured, and a fit takes the plateau for the tyre: re-record with a wider range, or leave those runs out",
            self.samples,
            100.0 * self.samples as f64 / total.max(1) as f64,
            self.runs,
            if self.runs == 1 { "" } else { "s" },
            self.force_n,
            if self.force_n > 0.0 { "largest" } else { "smallest" },
            self.first_run
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::{Run, Sample};

    /// A run of 400 samples of a braking reaching −18 kN, with a little noise.
    fn braking(name: &str, seed: u64) -> Run {
        let mut r = Run::new(name, "s");
        let mut x = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        for i in 0..400 {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let noise = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 200.0;
            let f = -18_000.0 * (i as f64 / 100.0).min(1.0) + noise;
            r.push(Sample { time_s: 0.005 * i as f64, slip: -(i as f64 / 400.0), load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: (f * 10.0).round() / 10.0 });
        }
        r
    }

    #[test]
    fn a_force_held_at_the_range_is_found_and_a_measured_extreme_is_not() {
        let campaign = Campaign { source: "c.csv".into(), runs: (0..3).map(|k| braking(&format!("r{k}"), k)).collect(), ..Campaign::default() };
        assert_eq!(clipped_force(&campaign), vec![]);
        let mut clipped = campaign.clone();
        for run in &mut clipped.runs {
            run.force_n.iter_mut().for_each(|f| *f = f.max(-15_000.0));
        }
        let found = clipped_force(&clipped);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!((found[0].force_n, found[0].runs, found[0].first_run.as_str()), (-15_000.0, 3, "r0"));
        assert!(found[0].samples > 3 * 250, "{found:?}");
        let note = found[0].sentence("c.csv", clipped.samples());
        assert!(note.starts_with("c.csv: force_N looks clipped: ") && note.contains("sit at exactly -15000 N, the column's smallest value (the first in run 'r0')"), "{note}");
    }
}
