//! The recording's channel skew, for the fit (`qualityrail fit`): a slip channel recorded
//! a few milliseconds late or early moves every ramp sample along the curve by the slip
//! rate times the skew, and biases the fitted peak slip x1 by about that much (the
//! `realistic` rig's 2 ms cost up to 1 % of x1, the `harsh` rig's 8 ms several %).
//!
//! [`channel_skew`] is the delay (s) between the input channels and the force that best
//! aligns the calibration runs with a fitted parameter set — the diagnosis's channel-delay
//! search ([`candidates::fit_delay`]) with the same noise model and whitening — and
//! [`aligned`] the campaign with its input channels moved by it ([`candidates::shifted`]),
//! ready to be fitted again.

use std::collections::HashMap;

use qualityrail_campaign::{scenario, Campaign, Run};
use qualityrail_model::{Model, Params};

use crate::candidates;
use crate::diagnose::measurement_noise;
use crate::noise::RunWeights;
use crate::series;

/// The delay (s) by which the force channel of `campaign` runs behind its input channels
/// (negative: ahead), against the model `params` fitted to it: searched on the runs of the
/// scenarios not in `holdout`, after the runs' slip offsets are undone, with the residual
/// whitened by each run's noise. Within ±30 ms, to 1/16 of a sample.
pub fn channel_skew(campaign: &Campaign, params: &Params, holdout: &[String]) -> Result<f64, String> {
    let groups = scenario::group(campaign);
    let calib: Vec<&Run> = groups
        .iter()
        .filter(|g| !holdout.contains(&g.name))
        .flat_map(|g| g.runs.iter().map(|&r| &campaign.runs[r]))
        .collect();
    if calib.is_empty() {
        return Err(format!("{}: no calibration runs to measure the channel skew on", campaign.source));
    }
    let noise = measurement_noise(&calib, &campaign.source, &mut Vec::new())?;
    let model = Model::new(params.clone()).map_err(|e| e.to_string())?;
    let corrected: Vec<Run> = calib.iter().map(|r| noise.corrected(r)).collect();
    let weights: HashMap<String, RunWeights> = corrected.iter().map(|r| (r.name.clone(), noise.weights(r, &model))).collect();
    candidates::fit_delay(params, &corrected.iter().collect::<Vec<_>>(), &weights)
}

/// The campaign's sample step (s): that of its first run with two or more samples (the
/// median of its positive time steps, [`series::sample_step`]); `None` without such a run.
pub fn sample_step(campaign: &Campaign) -> Option<f64> {
    campaign.runs.iter().find(|r| r.len() >= 2).map(series::sample_step)
}

/// `campaign` with every run's input channels (slip, load, speed, wetness) read `delay_s`
/// (s) earlier, the force as recorded ([`candidates::shifted`]): aligned for a force channel
/// that runs `delay_s` behind.
pub fn aligned(campaign: &Campaign, delay_s: f64) -> Campaign {
    Campaign { runs: campaign.runs.iter().map(|r| candidates::shifted(r, delay_s)).collect(), ..campaign.clone() }
}
