//! Loading a campaign file with a progress spinner and notes on what was left out.

use anyhow::{bail, Result};
use qualityrail_campaign::{read::read_path, Campaign, TimeOrder};
use std::path::Path;

use crate::progress;

/// Reads the campaign at `path` and leaves out its runs with a dead channel
/// ([`qualityrail_campaign::dead`]); prints a note on standard error for rows left out
/// on purpose (non-finite values), for runs whose rows were not in time order in the
/// file, and for each run left out. The notes are returned too, for a command's report.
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
}
