//! `qualityrail validate`: the errors of a parameter file on scenarios not used in its
//! fit (by default the validation tests, names starting `val_`), with PNG figures.
//!
//! Printed: per scenario the RMSE (N), the peak force (99.5 % quantile of |F|), RMSE /
//! peak, the bias, and RMSE against the noise level estimated from the free-rolling
//! samples of those scenarios. Written to `--plots DIR`: one figure per speed and rail
//! condition, measured force against slip in black and the model's steady curve at each
//! scenario's load in red (like the paper's figures), named e.g. `dry_15kmh.png`, and
//! `parity.png` (model against measured force of every sample).

use anyhow::{bail, Context, Result};
use clap::Args;
use qualityrail_campaign::scenario::{self, condition_word, Scenario};
use qualityrail_fit::metrics::{model_forces, noise_estimate};
use qualityrail_model::{Model, Operating};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use crate::commands::fit::{model_error, scenario_list};
use crate::figures::{self, Series};
use crate::io::{atomic::write_atomically, campaign::load_campaign, params::load_model};
use crate::markdown::Table;
use crate::progress;

/// Arguments of `qualityrail validate`.
#[derive(Args, Debug, Clone)]
pub struct ValidateArgs {
    /// Parameter file (TOML), e.g. the output of `qualityrail fit`.
    #[arg(long, value_name = "P.toml")]
    pub params: PathBuf,
    /// Campaign CSV with the scenarios to validate on.
    #[arg(long, value_name = "campaign.csv")]
    pub data: PathBuf,
    /// Scenarios to validate on, comma-separated (default: the validation tests, `val_…`).
    #[arg(long, value_name = "SCENARIOS")]
    pub scenarios: Option<String>,
    /// Directory for the PNG figures (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/validate")]
    pub plots: PathBuf,
}

/// Runs `qualityrail validate`.
pub fn run(args: &ValidateArgs) -> Result<()> {
    let model = load_model(&args.params)?;
    let (campaign, _notes) = load_campaign(&args.data)?;
    let groups = scenario::group(&campaign);
    let names = match &args.scenarios {
        Some(text) => scenario_list(text),
        None => {
            let v: Vec<String> = groups
                .iter()
                .filter(|s| s.is_validation())
                .map(|s| s.name.clone())
                .collect();
            if v.is_empty() {
                let all: Vec<&str> = groups.iter().map(|s| s.name.as_str()).collect();
                bail!(
                    "{}: no validation tests (scenarios named val_...) in the data; name the scenarios \
                     to validate on with --scenarios (the data has: {})",
                    campaign.source,
                    all.join(", ")
                );
            }
            v
        }
    };
    if names.is_empty() {
        bail!("--scenarios: give at least one scenario name");
    }
    let chosen: Vec<&Scenario> = scenario::select(&groups, &names, &campaign.source)?
        .into_iter()
        .map(|i| &groups[i])
        .collect();
    print!(
        "{}",
        report(
            &campaign,
            &chosen,
            &model,
            &args.params.display().to_string()
        )
    );
    let written = draw(&campaign, &chosen, &model, args)?;
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The error table of `model` on `chosen`, with the noise estimate.
fn report(
    campaign: &qualityrail_campaign::Campaign,
    chosen: &[&Scenario],
    model: &Model,
    params: &str,
) -> String {
    let noise = noise_estimate(campaign, chosen);
    let mut out = format!(
        "{params} on {} ({} scenarios)\n",
        campaign.source,
        chosen.len()
    );
    match noise {
        Some(n) => {
            let _ = writeln!(
                out,
                "noise level estimated from {} free-rolling samples: {:.1} N RMS\n",
                n.samples, n.rms_n
            );
        }
        None => out.push_str("noise level: too few free-rolling samples to estimate it\n\n"),
    }
    let mut t = Table::new(&[
        "scenario",
        ">samples",
        ">RMSE (N)",
        ">peak (N)",
        ">RMSE / peak",
        ">bias (N)",
        ">RMSE / noise",
    ]);
    for s in chosen {
        let e = model_error(campaign, s, model);
        t.row(vec![
            s.name.clone(),
            e.samples.to_string(),
            format!("{:.1}", e.rmse_n),
            format!("{:.0}", e.peak_n),
            format!("{:.2} %", 100.0 * e.relative()),
            format!("{:+.1}", e.bias_n),
            noise.map_or("-".to_string(), |n| format!("{:.3}", e.rmse_n / n.rms_n)),
        ]);
    }
    out.push_str(&t.render());
    out.push('\n');
    out
}

/// Draws the figures; returns the paths written.
fn draw(
    campaign: &qualityrail_campaign::Campaign,
    chosen: &[&Scenario],
    model: &Model,
    args: &ValidateArgs,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(&args.plots)
        .with_context(|| format!("{}: cannot create the directory", args.plots.display()))?;
    // Scenarios by (condition, speed in km/h to 0.1), like the paper's figures.
    let mut figures: BTreeMap<(String, i64), Vec<&Scenario>> = BTreeMap::new();
    for s in chosen {
        let key = (
            condition_word(s.wetness),
            (s.speed_mps.abs() * 36.0).round() as i64,
        );
        figures.entry(key).or_default().push(s);
    }
    let bar = progress::bar(figures.len() + 1, "drawing figures");
    let mut written = Vec::new();
    let mut parity = Vec::new();
    let (mut sum_sq, mut n) = (0.0, 0usize);
    for ((condition, speed_tenths), scenarios) in &figures {
        let speed_kmh = *speed_tenths as f64 / 10.0;
        let mut series = Vec::new();
        for s in scenarios {
            let mut data = Vec::with_capacity(s.samples);
            let (mut lo, mut hi) = (0.0f64, 0.0f64);
            let (mut sq, mut count) = (0.0, 0usize);
            for &r in &s.runs {
                let run = &campaign.runs[r];
                let predicted = model_forces(model, run);
                for ((&slip, &force), &model_n) in run.slip.iter().zip(&run.force_n).zip(&predicted) {
                    data.push((slip, force / 1000.0));
                    parity.push((force / 1000.0, model_n / 1000.0));
                    let e = model_n - force;
                    sq += e * e;
                    count += 1;
                    lo = lo.min(slip);
                    hi = hi.max(slip);
                }
            }
            sum_sq += sq;
            n += count;
            let curve = (0..=400)
                .map(|k| {
                    let slip = lo + (hi - lo) * k as f64 / 400.0;
                    let op = Operating {
                        slip,
                        load_n: s.load_n,
                        speed_mps: s.speed_mps,
                        wetness: s.wetness,
                    };
                    (slip, model.steady(&op).force_n / 1000.0)
                })
                .collect();
            let label = format!(
                "{} kN (RMSE {:.1} N)",
                (s.load_n / 100.0).round() / 10.0,
                (sq / count.max(1) as f64).sqrt()
            );
            series.push(Series {
                label,
                data,
                model: curve,
            });
        }
        let title = format!("{condition} rail, {speed_kmh} km/h: data (black) and model (red)");
        let png = figures::force_slip(&title, &series)?;
        let path = args.plots.join(format!("{condition}_{speed_kmh}kmh.png"));
        write_atomically(&path, |out| Ok(out.write_all(&png)?))?;
        written.push(path);
        bar.inc(1);
    }
    let note = format!(
        "{} samples, RMSE {:.1} N",
        n,
        (sum_sq / n.max(1) as f64).sqrt()
    );
    let png = figures::parity("Parity: model against the data", &parity, &note)?;
    let path = args.plots.join("parity.png");
    write_atomically(&path, |out| Ok(out.write_all(&png)?))?;
    written.push(path);
    bar.finish_and_clear();
    Ok(written)
}
