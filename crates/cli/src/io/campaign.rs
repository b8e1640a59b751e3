//! Loading a campaign file with a progress spinner and notes on what was left out.

use anyhow::{bail, Result};
use qualityrail_campaign::{read::read_path, Campaign};
use std::path::Path;

use crate::progress;

/// Reads the campaign at `path` and leaves out its runs with a dead channel
/// ([`qualityrail_campaign::dead`]); prints a note on standard error for rows left out
/// on purpose (non-finite values) and for each run left out. The notes are returned
/// too, for a command's report. Every run dead is an error.
pub fn load_campaign(path: &Path) -> Result<(Campaign, Vec<String>)> {
    let spinner = progress::spinner("reading campaign");
    let campaign = read_path(path);
    spinner.finish_and_clear();
    let campaign = campaign?;
    let mut notes = Vec::new();
    if let Some(first) = &campaign.skipped.first {
        notes.push(skipped_note(&campaign, first));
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
