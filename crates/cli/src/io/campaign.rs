//! Loading a campaign file with a progress spinner and notes on what was left out.

use anyhow::{bail, Result};
use qualityrail_campaign::{read::read_path, Campaign, TimeOrder};
use std::path::Path;

use crate::progress;

/// Reads the campaign at `path` and leaves out its runs with a dead channel
/// ([`qualityrail_campaign::dead`]); prints a note on standard error for rows left out
/// on purpose (non-finite values), for runs whose rows were not in time order in the
/// file, for runs with a gap in time, for a force channel held at its range
/// ([`qualityrail_campaign::clipping`]), and for each run left out. The notes are returned too, for a command's report.
/// Every run dead is an error.
pub fn load_campaign(path: &Path) -> Result<(Campaign, Vec<String>)> {
    let spinner = progress::spinner("reading campaign");
    let campaign = read_path(path);
    spinner.finish_and_clear();
    let campaign = campaign?;
    let mut notes = Vec::new();
    if let Some(first) = &campaign.skipped.first {
        notes.push(skipped_note(&campaign, first));
    }
    if let Some(note) = time_order_note(&campaign.source, &campaign.time_order, "each run's rows are used sorted by time (equal times in file order)") {
        notes.push(note);
    }
    notes.extend(time_gap_note(&campaign));
    let total = campaign.samples();
    notes.extend(qualityrail_campaign::clipping::clipped_force(&campaign).iter().map(|c| c.sentence(&campaign.source, total)));
    let runs = campaign.runs.len();
    let (campaign, dead) = campaign.without_dead_channels();
    if campaign.runs.is_empty() {
        bail!(
            "{}: every one of the {runs} runs has a dead channel, nothing is left to analyse; the first: {}",
            campaign.source,
            dead[0].sentence()
        );
    }
    notes.extend(dead.iter().map(|d| format!("{}: {}", campaign.source, d.sentence())));
    for note in &notes {
        eprintln!("note: {note}");
    }
    Ok((campaign, notes))
}

/// The sentence reporting the rows left out of `campaign`.
pub fn skipped_note(campaign: &Campaign, first: &qualityrail_campaign::SkippedRow) -> String {
    format!(
        "{}: {} row{} left out on purpose (non-finite values), the first at line {}, column {} '{}' ({})",
        campaign.source,
        campaign.skipped.count,
        if campaign.skipped.count == 1 { "" } else { "s" },
        first.line,
        first.column,
        first.name,
        first.text
    )
}

/// The sentence reporting the runs of `campaign` with a gap in time
/// ([`qualityrail_campaign::Run::largest_time_gap`]), the longest first; `None` if none has one.
pub fn time_gap_note(campaign: &Campaign) -> Option<String> {
    let mut gaps: Vec<(&str, f64, f64)> = campaign.runs.iter().filter_map(|r| r.largest_time_gap().map(|(t, d)| (r.name.as_str(), t, d))).collect();
    gaps.sort_by(|a, b| b.2.total_cmp(&a.2));
    let named: Vec<String> = gaps.iter().take(TIME_ORDER_RUNS_NAMED).map(|(run, t, d)| format!("'{run}' ({d:.3} s from time_s {t:.3})")).collect();
    let more = gaps.len().saturating_sub(TIME_ORDER_RUNS_NAMED);
    (!gaps.is_empty()).then(|| {
        format!(
            "{}: {} run{} a gap in time (a step over {} sample steps and {} s): {}{}; the samples either side are used as neighbours (the model holds the inputs over the gap) — if the recording stopped there, give each part its own run name",
            campaign.source,
            gaps.len(),
            if gaps.len() == 1 { " has" } else { "s have" },
            qualityrail_campaign::format::GAP_STEPS,
            qualityrail_campaign::format::GAP_MIN_S,
            named.join(", "),
            if more > 0 { format!(" and {more} more") } else { String::new() },
        )
    })
}

/// Most runs a [`time_order_note`] names one by one.
const TIME_ORDER_RUNS_NAMED: usize = 3;

/// The sentence reporting the runs `order` of the file `source` whose rows were not in
/// time order (two recordings under one run name, a time base reset within a run, or a
/// logger's repeated time stamps), `used` saying how the command uses them; `None` if
/// every run's were.
pub fn time_order_note(source: &str, order: &[TimeOrder], used: &str) -> Option<String> {
    // The file's first such line (the runs are in the order of their first row).
    let first = order.iter().min_by_key(|o| o.first_line)?;
    let rows = |n: usize| format!("{n} row{}", if n == 1 { "" } else { "s" });
    let runs: Vec<String> = order
        .iter()
        .take(TIME_ORDER_RUNS_NAMED)
        .map(|o| {
            let mut what = Vec::new();
            if o.earlier > 0 {
                what.push(format!("{} earlier than a row above", rows(o.earlier)));
            }
            if o.repeated > 0 {
                what.push(format!("{} at the latest time above", rows(o.repeated)));
            }
            format!("'{}' ({})", o.run, what.join(", "))
        })
        .collect();
    let more = order.len().saturating_sub(TIME_ORDER_RUNS_NAMED);
    Some(format!(
        "{}: {} run{} not in time order in the file: {}{}; the first at line {} (time_s {} after {} above); \
         {used} — if a run name holds two recordings or the time \
         base restarts within a run, give each recording its own run name",
        source,
        order.len(),
        if order.len() == 1 { " is" } else { "s are" },
        runs.join(", "),
        if more > 0 { format!(" and {more} more") } else { String::new() },
        first.first_line,
        first.first_time_s,
        first.previous_time_s,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn order(run: &str, earlier: usize, repeated: usize, first_line: u64) -> TimeOrder {
        TimeOrder { run: run.into(), earlier, repeated, first_line, first_time_s: 0.5, previous_time_s: 1.0 }
    }

    /// The runs in their order, the file's first such line quoted (not the first run's).
    #[test]
    fn the_note_quotes_the_files_first_line_out_of_order() {
        let note = time_order_note("c.csv", &[order("a", 2, 0, 70), order("b", 1, 1, 50)], "used sorted").unwrap();
        assert_eq!(
            note,
            "c.csv: 2 runs are not in time order in the file: 'a' (2 rows earlier than a row above), 'b' (1 row earlier than a row above, \
             1 row at the latest time above); the first at line 50 (time_s 0.5 after 1 above); used sorted — if a run name holds two \
             recordings or the time base restarts within a run, give each recording its own run name"
        );
        assert_eq!(time_order_note("c.csv", &[], "used sorted"), None);
    }

    /// A run whose recording stops for 0.5 s at 200 Hz is named with the gap; a dropped
    /// sample (two steps) is no gap.
    #[test]
    fn a_gap_in_time_is_named_and_a_dropped_sample_is_not() {
        let run = |name: &str, times: Vec<f64>| {
            let mut r = qualityrail_campaign::Run::new(name, "s");
            for t in times {
                r.push(qualityrail_campaign::Sample { time_s: t, slip: 0.0, load_n: 20_000.0, speed_mps: 2.0, wetness: 0.0, force_n: 0.0 });
            }
            r
        };
        let steady: Vec<f64> = (0..400).map(|i| i as f64 * 0.005).collect();
        let dropped: Vec<f64> = steady.iter().copied().filter(|t| (t - 1.0).abs() > 1e-9).collect();
        let stopped: Vec<f64> = steady.iter().map(|t| if *t >= 1.0 { t + 0.5 } else { *t }).collect();
        let campaign = |runs| Campaign { source: "c.csv".into(), runs, ..Campaign::default() };
        assert_eq!(time_gap_note(&campaign(vec![run("a", steady.clone()), run("b", dropped)])), None);
        let note = time_gap_note(&campaign(vec![run("a", steady), run("c", stopped)])).unwrap();
        assert!(note.starts_with("c.csv: 1 run has a gap in time (a step over 10 sample steps and 0.05 s): 'c' (0.505 s from time_s 0.995)"), "{note}");
    }
}
