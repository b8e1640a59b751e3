//! `qualityrail import`: a campaign from raw rig channels (wheel speed instead of slip).
//!
//! Reads the raw file (`qualityrail_campaign::raw`: time_s, wheel_speed_radps,
//! speed_mps, load_N, force_N, wetness, optional run and scenario; other names by
//! `--map`), calibrates each run's rolling radius from its free rolling
//! (`qualityrail_fit::calibration`) unless `--radius` gives it, computes the slip with
//! the model's kinematic slip (`qualityrail_model::kinematics`, the FMU's), and writes
//! the campaign CSV that `fit` and `diagnose` read. Every output is written atomically:
//! on an error nothing is written.

use anyhow::{anyhow, bail, Result};
use clap::Args;
use qualityrail_campaign::raw::{read_raw_path, to_campaign, ColumnMap, RawCampaign, RawOptions};
use qualityrail_campaign::write::write_campaign;
use qualityrail_fit::calibration::{calibrate_all, RadiusCalibration};
use std::path::PathBuf;

use crate::io::atomic::write_atomically;

/// Long help of `qualityrail import`.
pub const LONG_ABOUT: &str = "\
Make a campaign CSV (run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N) from raw rig \
channels: the wheel's angular speed instead of the slip.

COLUMNS (any order, extra columns ignored; every value finite; time strictly increasing per run):
  time_s             s      sample time
  wheel_speed_radps  rad/s  wheel angular speed (encoder), > 0 rolling forwards
  speed_mps          m/s    travel speed V
  load_N             N      vertical load, > 0
  force_N            N      longitudinal force, braking negative (load cell zeroed)
  wetness            1      0 dry .. 1 wet (or --wetness W for the whole file)
  run, scenario      text   optional: without run the file is one run named after it; without \
scenario, scenarios are named after the nominal load, speed and wetness
--map CHANNEL=COLUMN,... gives the file's own names, e.g. --map time_s=t,wheel_speed_radps=omega.

ROLLING RADIUS: per run from free rolling (slip 0 by definition): R = median of V/omega over the \
free-rolling stretches, found as the fit's noise estimate finds them (steady slip and force near \
the run's smallest |force|; stretches of >= 0.25 s, >= 0.4 s in all). A run without free rolling \
is an error naming it; --radius R (m) skips the calibration and uses R for every run.

SLIP: s = (omega R - V) / max(|V|, 0.3 m/s) per sample (ISO 8855, braking negative, -1 locked), the \
model's kinematic slip, as the FMU computes it.

The calibrated radii are printed per run (and written as JSON with --radii).";

/// Arguments of `qualityrail import`.
#[derive(Args, Debug, Clone)]
pub struct ImportArgs {
    /// Raw channels CSV.
    #[arg(value_name = "RAW.csv")]
    pub raw: PathBuf,
    /// Output campaign CSV (written atomically).
    #[arg(long, value_name = "campaign.csv")]
    pub out: PathBuf,
    /// The file's column names: CHANNEL=COLUMN,... (channels: run, scenario, time_s,
    /// wheel_speed_radps, speed_mps, load_N, wetness, force_N).
    #[arg(long, value_name = "CHANNEL=COLUMN,...")]
    pub map: Option<String>,
    /// Rolling radius (m) of every run: skips the calibration from free rolling.
    #[arg(long, value_name = "M")]
    pub radius: Option<f64>,
    /// Wetness (1, 0-1) of every row, for a file without a wetness column.
    #[arg(long, value_name = "W")]
    pub wetness: Option<f64>,
    /// Also write the radius of every run as JSON (written atomically).
    #[arg(long, value_name = "radii.json")]
    pub radii: Option<PathBuf>,
}

/// The radius used for one run, and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRadius {
    /// The run's name.
    pub run: String,
    /// The radius used (m).
    pub radius_m: f64,
    /// The calibration, `None` when `--radius` gave it.
    pub calibration: Option<RadiusCalibration>,
}

/// The radii of `raw`'s runs: `--radius` for all, or each calibrated.
pub fn radii(raw: &RawCampaign, radius: Option<f64>) -> Result<Vec<RunRadius>> {
    if let Some(r) = radius {
        if !(r.is_finite() && r > 0.0) {
            bail!("--radius: {r} is not a rolling radius > 0 m");
        }
        return Ok(raw
            .runs
            .iter()
            .map(|run| RunRadius {
                run: run.name.clone(),
                radius_m: r,
                calibration: None,
            })
            .collect());
    }
    let calibrations = calibrate_all(raw).map_err(|e| anyhow!("{e}"))?;
    Ok(calibrations
        .into_iter()
        .map(|c| RunRadius {
            run: c.run.clone(),
            radius_m: c.radius_m,
            calibration: Some(c),
        })
        .collect())
}

/// The radii as JSON: `{"source": …, "runs": [{"run", "radius_m", "calibrated",
/// "spread", "standard_error", "free_s"}, …]}` (spread and standard error relative,
/// free rolling in s; null without calibration).
pub fn radii_json(source: &str, radii: &[RunRadius]) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = radii
        .iter()
        .map(|r| {
            let c = r.calibration.as_ref();
            serde_json::json!({
                "run": r.run,
                "radius_m": r.radius_m,
                "calibrated": c.is_some(),
                "spread": c.map(|c| c.spread),
                "standard_error": c.map(|c| c.standard_error),
                "free_s": c.map(|c| c.free_s),
            })
        })
        .collect();
    serde_json::json!({ "source": source, "runs": runs })
}

/// The table printed after the import.
pub fn summary(raw: &RawCampaign, out: &str, radii: &[RunRadius]) -> String {
    let mut text = format!(
        "{out}: {} runs, {} samples imported from {}\n",
        raw.runs.len(),
        raw.samples(),
        raw.source
    );
    if radii.iter().all(|r| r.calibration.is_none()) {
        if let Some(r) = radii.first() {
            text.push_str(&format!(
                "rolling radius {} m for every run (--radius, not calibrated)\n",
                r.radius_m
            ));
        }
        return text;
    }
    text.push_str("rolling radius per run, calibrated from free rolling:\n");
    text.push_str(
        "  run                                   R (m)      spread  std.err.  free (s)\n",
    );
    for r in radii {
        if let Some(c) = &r.calibration {
            text.push_str(&format!(
                "  {:<36}  {:.6}  {:.1e}  {:.1e}  {:>8.2}\n",
                r.run, r.radius_m, c.spread, c.standard_error, c.free_s
            ));
        }
    }
    text
}

/// Runs `qualityrail import`.
pub fn run(args: &ImportArgs) -> Result<()> {
    let map = match &args.map {
        Some(text) => ColumnMap::parse(text).map_err(|e| anyhow!("--map: {e}"))?,
        None => ColumnMap::default(),
    };
    if let Some(w) = args.wetness {
        if !(0.0..=1.0).contains(&w) {
            bail!("--wetness: {w} is not in [0, 1]");
        }
    }
    let default_run = args
        .raw
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run1".to_string());
    let options = RawOptions {
        map,
        wetness: args.wetness,
        default_run,
    };
    let raw = read_raw_path(&args.raw, &options)?;
    let radii = radii(&raw, args.radius)?;
    let values: Vec<f64> = radii.iter().map(|r| r.radius_m).collect();
    let mut campaign = to_campaign(&raw, &values);
    campaign.source = args.out.display().to_string();
    write_atomically(&args.out, |out| Ok(write_campaign(out, &campaign)?))?;
    if let Some(path) = &args.radii {
        let json = serde_json::to_string_pretty(&radii_json(&raw.source, &radii))?;
        write_atomically(path, |out| Ok(out.write_all(json.as_bytes())?))?;
    }
    print!("{}", summary(&raw, &campaign.source, &radii));
    Ok(())
}
