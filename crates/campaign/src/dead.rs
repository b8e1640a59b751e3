//! Runs with a dead channel: the slip or the force recorded as one constant value over
//! the whole run while the other channel shows the wheel braked or driven — a sensor
//! that dropped out, an unplugged amplifier, a column the logger filled with a fixed
//! value. Such a run carries no information on the curve and would bend every fit it
//! entered (a braking recorded at zero slip looks like a curve with an infinite
//! slope), so it is left out of every analysis, and the note
//! ([`DeadChannel::sentence`]) names the run, its first line and the channel.
//!
//! A run at constant slip whose force stays within noise (free rolling on a rig that
//! records the slip exactly) is not dead, nor is a run whose load, speed or wetness is
//! constant (a rig holds them).

use crate::format::{Campaign, Run};

/// Fewest samples for a run's channel to count as constant.
pub const MIN_SAMPLES: usize = 10;

/// A slip channel constant over the run is dead when the force spans more than this
/// fraction of the run's median load (1): the wheel was braked or driven.
pub const FORCE_SPAN_SHARE: f64 = 0.05;

/// A force channel constant over the run is dead when the slip spans more than this
/// (1, absolute).
pub const SLIP_SPAN: f64 = 0.01;

/// A run left out because one of its channels is dead.
#[derive(Clone, Debug, PartialEq)]
pub struct DeadChannel {
    /// The run's name.
    pub run: String,
    /// 1-based file line of the run's first row (0 for a run made in memory).
    pub first_line: u64,
    /// The dead channel's column: `slip` or `force_N`.
    pub channel: &'static str,
    /// The value the channel holds (1 for the slip, N for the force).
    pub value: f64,
    /// The run's samples.
    pub samples: usize,
    /// The other channel's span over the run (N for the force, 1 for the slip).
    pub other_span: f64,
}

impl DeadChannel {
    /// The note, e.g. "run 'a' (from line 2) left out: its slip channel is constant
    /// (0) over 3866 samples while the force spans 11200 N — a dead sensor?".
    pub fn sentence(&self) -> String {
        let line = if self.first_line > 0 {
            format!(" (from line {})", self.first_line)
        } else {
            String::new()
        };
        let other = if self.channel == "slip" {
            format!("the force spans {:.0} N", self.other_span)
        } else {
            format!("the slip spans {:.4}", self.other_span)
        };
        format!(
            "run '{}'{line} left out: its {} channel is constant ({}) over {} samples while {other} \
             — a dead sensor or a column filled with a fixed value",
            self.run, self.channel, self.value, self.samples
        )
    }
}

/// The smallest and largest of `values` (`None` if empty).
fn span(values: &[f64]) -> Option<(f64, f64)> {
    let first = *values.first()?;
    Some(values.iter().fold((first, first), |(lo, hi), &v| (lo.min(v), hi.max(v))))
}

/// The dead channel of `run`, if it has one (the slip checked first).
pub fn dead_channel(run: &Run) -> Option<DeadChannel> {
    if run.len() < MIN_SAMPLES {
        return None;
    }
    let (slip_lo, slip_hi) = span(&run.slip)?;
    let (force_lo, force_hi) = span(&run.force_n)?;
    let load = run.nominal().map(|(load, _, _)| load)?;
    let dead = |channel, value, other_span| DeadChannel {
        run: run.name.clone(),
        first_line: run.first_line,
        channel,
        value,
        samples: run.len(),
        other_span,
    };
    if slip_lo == slip_hi && force_hi - force_lo > FORCE_SPAN_SHARE * load {
        return Some(dead("slip", slip_lo, force_hi - force_lo));
    }
    if force_lo == force_hi && slip_hi - slip_lo > SLIP_SPAN {
        return Some(dead("force_N", force_lo, slip_hi - slip_lo));
    }
    None
}

impl Campaign {
    /// The campaign without its runs that have a dead channel, and those channels in the
    /// runs' order.
    pub fn without_dead_channels(mut self) -> (Campaign, Vec<DeadChannel>) {
        let mut dead = Vec::new();
        self.runs.retain(|run| match dead_channel(run) {
            Some(d) => {
                dead.push(d);
                false
            }
            None => true,
        });
        (self, dead)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A braking run of `n` samples at 20 kN from line 7: slip 0 → −0.5, force following it.
    fn braking(name: &str, n: usize) -> Run {
        crate::test_runs::braking_run(name, n, 7, 1.0)
    }

    #[test]
    fn a_braking_recorded_at_constant_slip_is_dead() {
        let mut run = braking("r1", 50);
        run.slip.iter_mut().for_each(|s| *s = 0.0);
        let d = dead_channel(&run).expect("dead slip");
        assert_eq!((d.channel, d.value, d.samples, d.first_line), ("slip", 0.0, 50, 7));
        let text = d.sentence();
        assert!(text.contains("run 'r1' (from line 7) left out: its slip channel is constant (0) over 50 samples"), "{text}");
    }

    #[test]
    fn a_constant_force_while_the_slip_varies_is_dead() {
        let mut run = braking("r1", 50);
        run.force_n.iter_mut().for_each(|f| *f = 12.5);
        let d = dead_channel(&run).expect("dead force");
        assert_eq!((d.channel, d.value), ("force_N", 12.5));
        assert!(d.sentence().contains("force_N channel is constant (12.5)"));
    }

    #[test]
    fn live_runs_free_rolling_and_short_runs_are_kept() {
        assert_eq!(dead_channel(&braking("r", 50)), None);
        // Exact zero slip with force noise only: free rolling on an exact rig.
        let mut free = braking("r", 50);
        free.slip.iter_mut().for_each(|s| *s = 0.0);
        free.force_n.iter_mut().enumerate().for_each(|(i, f)| *f = if i % 2 == 0 { 60.0 } else { -60.0 });
        assert_eq!(dead_channel(&free), None);
        // Constant load, speed and wetness are what a rig holds.
        let mut short = braking("r", MIN_SAMPLES - 1);
        short.slip.iter_mut().for_each(|s| *s = 0.0);
        assert_eq!(dead_channel(&short), None);
    }

    #[test]
    fn the_campaign_loses_only_its_dead_runs_in_order() {
        let mut dead_a = braking("a", 40);
        dead_a.slip.iter_mut().for_each(|s| *s = 0.0);
        let mut dead_c = braking("c", 40);
        dead_c.force_n.iter_mut().for_each(|f| *f = 0.0);
        let campaign = Campaign {
            source: "t.csv".into(),
            runs: vec![dead_a, braking("b", 40), dead_c, braking("d", 40)],
            ..Campaign::default()
        };
        let (kept, dead) = campaign.without_dead_channels();
        let names: Vec<&str> = kept.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["b", "d"]);
        let gone: Vec<(&str, &str)> = dead.iter().map(|d| (d.run.as_str(), d.channel)).collect();
        assert_eq!(gone, [("a", "slip"), ("c", "force_N")]);
    }
}
