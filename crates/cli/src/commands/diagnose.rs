//! `qualityrail diagnose` (the sim-to-real gap diagnosis of a campaign) and
//! `qualityrail bench-diagnosis` (its check on rig campaigns whose effect is withheld).

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::Args;
use qualityrail_campaign::{effects::parse_level, scenario, Effect};
use qualityrail_diagnosis::bench::{run_case_on, table, CaseResult, RigVariant};
use qualityrail_diagnosis::candidates::Candidate;
use qualityrail_diagnosis::{diagnose, Options};

use crate::io::{atomic::write_atomically, campaign::load_campaign, params::load_params};
use crate::markdown::Table;
use crate::progress;

/// Arguments of `qualityrail diagnose`.
#[derive(Args, Debug, Clone)]
pub struct DiagnoseArgs {
    /// Campaign CSV (the pinned campaign format).
    #[arg(long, value_name = "D.csv")]
    pub data: PathBuf,
    /// Base parameters; without it the base model is fitted on the calibration scenarios.
    #[arg(long, value_name = "P.toml")]
    pub params: Option<PathBuf>,
    /// Held-out scenarios, comma-separated; default: the validation tests and one central
    /// scenario per rail condition.
    #[arg(long, value_name = "SCENARIOS")]
    pub holdout: Option<String>,
    /// JSON output.
    #[arg(long, value_name = "out.json")]
    pub json: PathBuf,
    /// Directory for the human report (report.md and PNG figures).
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Writes the parameter file with the verdict's effect added (the base set for
    /// `none`/`unexplained`).
    #[arg(long, value_name = "OUT.toml")]
    pub augmented: Option<PathBuf>,
    /// Candidates to try (comma-separated effect names); default all.
    #[arg(long, value_name = "EFFECTS")]
    pub candidates: Option<String>,
}

/// Runs `qualityrail diagnose`.
pub fn run(args: &DiagnoseArgs) -> Result<()> {
    let campaign = load_campaign(&args.data)?;
    let params = args.params.as_deref().map(load_params).transpose()?;
    let candidates = match &args.candidates {
        None => Vec::new(),
        Some(list) => scenario::parse_list(list)
            .iter()
            .map(|n| Candidate::from_name(n).ok_or_else(|| anyhow!("unknown candidate '{n}'")))
            .collect::<Result<Vec<_>>>()?,
    };
    let options = Options {
        holdout: args.holdout.as_deref().map(scenario::parse_list),
        params,
        template: None,
        candidates,
    };
    let bar = progress::bar(options.candidates.len().max(6) + 3, "diagnosing");
    let d = diagnose(&campaign, &options, &mut |stage, done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(stage.to_string());
    })
    .map_err(|e| anyhow!(e))?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&d)?;
    write_atomically(&args.json, |out| Ok(out.write_all(json.as_bytes())?))?;
    if let Some(path) = &args.augmented {
        let p = d.augmented().ok_or_else(|| anyhow!("no parameter set"))?;
        let text = p.to_toml_string();
        write_atomically(path, |out| Ok(out.write_all(text.as_bytes())?))?;
    }
    if let Some(dir) = &args.report {
        super::diagnosis_report::write(dir, &campaign, &d)?;
    }
    println!(
        "verdict: {}  gap before {:.3} % → after {:.3} % of peak force (noise floor {:.3} %, gap/floor {:.2}), shrink {:.0} %; held out: {}",
        d.verdict_words(),
        100.0 * d.gap_before,
        100.0 * d.gap_after,
        100.0 * d.noise_floor,
        d.gap_ratio,
        100.0 * d.shrink,
        d.holdout.join(", ")
    );
    Ok(())
}


/// Arguments of `qualityrail bench-diagnosis`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Seeds per effect and level (seeds 1..=N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Levels (numbers or off/weak/nominal/strong), comma-separated.
    #[arg(long, default_value = "nominal,weak")]
    pub levels: String,
    /// Effects to inject (comma-separated), default every effect.
    #[arg(long)]
    pub effects: Option<String>,
    /// Clean campaigns to run (seeds 1..=N); default = --seeds.
    #[arg(long)]
    pub clean: Option<u64>,
    /// Writes every case as JSON.
    #[arg(long, value_name = "out.json")]
    pub json: Option<PathBuf>,
    /// Rig variation: measurement profile (exact, realistic, harsh or FILE.toml); default exact.
    #[arg(long, value_name = "NAME|FILE.toml")]
    pub profile: Option<String>,
    /// Rig variation: sample rate (Hz) instead of the profile's (exact: 500 Hz).
    #[arg(long, value_name = "HZ")]
    pub sample_rate: Option<f64>,
    /// Rig variation: constant force noise RMS (N) instead of the profile's (exact: 50 N).
    #[arg(long, value_name = "N")]
    pub noise: Option<f64>,
    /// Rig variation: driving runs in every campaign, not only for asymmetry.
    #[arg(long)]
    pub drive_always: bool,
}

/// Runs `qualityrail bench-diagnosis`.
pub fn run_bench(args: &BenchArgs) -> Result<()> {
    let levels = args.levels.split(',').map(parse_level).collect::<std::result::Result<Vec<f64>, String>>().map_err(|e| anyhow!(e))?;
    let effects: Vec<Effect> = match &args.effects {
        None => Effect::ALL.to_vec(),
        Some(l) => scenario::parse_list(l).iter().map(|n| Effect::from_name(n).ok_or_else(|| anyhow!("unknown effect '{n}' (valid: {})", Effect::valid_names()))).collect::<Result<_>>()?,
    };
    let mut cases: Vec<(Option<Effect>, f64, u64)> = Vec::new();
    for e in &effects {
        for &l in &levels {
            for s in 1..=args.seeds {
                cases.push((Some(*e), l, s));
            }
        }
    }
    for s in 1..=args.clean.unwrap_or(args.seeds) {
        cases.push((None, 0.0, s));
    }
    for (what, v) in [("--sample-rate", args.sample_rate), ("--noise", args.noise)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(anyhow!("{what} {v}: must be a finite number > 0"));
            }
        }
    }
    let profile = args
        .profile
        .as_deref()
        .map(|p| qualityrail_campaign::rig::Profile::resolve(p).map_err(|e| anyhow!("--profile: {e}")))
        .transpose()?;
    let variant = RigVariant { profile, sample_rate_hz: args.sample_rate, force_noise_n: args.noise, drive_always: args.drive_always };
    let bar = progress::bar(cases.len(), "bench cases");
    let mut results: Vec<CaseResult> = Vec::new();
    for (e, l, s) in cases {
        bar.set_message(format!("{} {l} #{s}", e.map_or("clean", |e| e.name())));
        results.push(run_case_on(e, l, s, &variant).map_err(|e| anyhow!(e))?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut t = Table::new(&["effect", "level", "cases", "top-1 accuracy", "mean held-out shrink", "oracle shrink", "localised", "false verdicts", "verdicts"]);
    for r in table(&results) {
        t.row(vec![
            r.effect, format!("{}", r.level), r.cases.to_string(), format!("{:.0} %", 100.0 * r.accuracy), format!("{:.0} %", 100.0 * r.mean_shrink),
            format!("{:.0} %", 100.0 * r.mean_oracle_shrink), format!("{}/{}", r.localised, r.cases), r.false_verdicts.to_string(), r.verdicts,
        ]);
    }
    print!("{}", t.render());
    let slowest = results.iter().map(|r| r.seconds).fold(0.0, f64::max);
    println!("slowest diagnosis: {slowest:.1} s");
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&results)?;
        write_atomically(path, |out| Ok(out.write_all(json.as_bytes())?))?;
    }
    Ok(())
}
