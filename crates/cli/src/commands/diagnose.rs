//! `qualityrail diagnose` (the sim-to-real gap diagnosis of a campaign) and
//! `qualityrail bench-diagnosis` (its check on rig campaigns whose effect is withheld).

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::Args;
use qualityrail_campaign::rig::Profile;
use qualityrail_campaign::{effects::parse_level, scenario, RigEffect};
use qualityrail_diagnosis::bench::{plan, run_cases, summaries, table, CaseResult, FormMode, Plan, RigVariant};
use qualityrail_diagnosis::candidates::Candidate;
use qualityrail_diagnosis::{diagnose, rate, Options};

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
    /// Diagnoses every sample as recorded; by default a campaign recorded at 750 Hz or
    /// faster is diagnosed on block means of round(rate / 500 Hz) samples (faster, the same
    /// band).
    #[arg(long)]
    pub full_rate: bool,
}

/// Runs `qualityrail diagnose`.
pub fn run(args: &DiagnoseArgs) -> Result<()> {
    let (campaign, load_notes) = load_campaign(&args.data)?;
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
        full_rate: args.full_rate,
    };
    let bar = progress::bar(options.candidates.len().max(6) + 3, "diagnosing");
    let d = diagnose(&campaign, &options, &mut |stage, done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(stage.to_string());
    })
    .map_err(|e| anyhow!(e))?;
    bar.finish_and_clear();
    let mut d = d;
    // The diagnosis's own notes (a unit or range warning, a single load level, what the
    // noise model found) on standard error, as `fit` prints its notes; the reader's were
    // printed as it read. The unexplained verdict's note follows the verdict below.
    for note in d.notes.iter().filter(|n| !n.starts_with("unexplained: ")) {
        eprintln!("note: {note}");
    }
    d.notes.splice(0..0, load_notes);
    let json = serde_json::to_string_pretty(&d)?;
    write_atomically(&args.json, |out| Ok(out.write_all(json.as_bytes())?))?;
    if let Some(path) = &args.augmented {
        let p = d.augmented().ok_or_else(|| anyhow!("no parameter set"))?;
        let text = p.to_toml_string();
        write_atomically(path, |out| Ok(out.write_all(text.as_bytes())?))?;
    }
    if let Some(dir) = &args.report {
        // The runs the diagnosis worked on, whose weights the report uses.
        super::diagnosis_report::write(dir, &rate::with_block(&campaign, d.analysis_block), &d)?;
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
    // An unexplained gap: what came closest (the JSON's note of it).
    if let Some(note) = d.notes.iter().find(|n| d.verdict == "unexplained" && n.starts_with("unexplained: ")) {
        println!("{note}");
    }
    Ok(())
}


/// The pairs `--pairs` runs when given without a list.
pub const DEFAULT_PAIRS: &str = "relaxation_lag+thermal,rolling_resistance+judder,thermal+asymmetry";

/// Arguments of `qualityrail bench-diagnosis`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Seeds per effect, level and form (seeds 1..=N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Levels (numbers or off/weak/nominal/strong), comma-separated.
    #[arg(long, default_value = "nominal,weak")]
    pub levels: String,
    /// Effects to inject (comma-separated), default every effect: the library's,
    /// load_oscillation and channel_delay.
    #[arg(long)]
    pub effects: Option<String>,
    /// Pairs of library effects injected together (comma-separated `a+b`); without a
    /// list: relaxation_lag+thermal, rolling_resistance+judder, thermal+asymmetry.
    #[arg(long, value_name = "A+B,...", num_args = 0..=1, default_missing_value = DEFAULT_PAIRS)]
    pub pairs: Option<String>,
    /// The truth effect's form: default, tuning (one of the tuning forms drawn from the
    /// seed), held_out, or all (every form).
    #[arg(long, value_name = "MODE", default_value = "tuning")]
    pub forms: String,
    /// Clean campaigns to run per profile (seeds 1..=N); default = --seeds.
    #[arg(long)]
    pub clean: Option<u64>,
    /// Writes every case as JSON.
    #[arg(long, value_name = "out.json")]
    pub json: Option<PathBuf>,
    /// Rig variation: measurement profile (exact, realistic, harsh or FILE.toml); default exact.
    #[arg(long, value_name = "NAME|FILE.toml", conflicts_with = "profiles")]
    pub profile: Option<String>,
    /// Several measurement profiles, comma-separated (each as --profile), run one after
    /// the other.
    #[arg(long, value_name = "P1,P2,...")]
    pub profiles: Option<String>,
    /// Rig variation: sample rate (Hz) instead of the profile's (exact: 500 Hz).
    #[arg(long, value_name = "HZ")]
    pub sample_rate: Option<f64>,
    /// Rig variation: constant force noise RMS (N) instead of the profile's (exact: 50 N).
    #[arg(long, value_name = "N")]
    pub noise: Option<f64>,
    /// Rig variation: driving runs in every campaign, not only for asymmetry.
    #[arg(long)]
    pub drive_always: bool,
    /// Diagnoses every sample as recorded (as `diagnose --full-rate`).
    #[arg(long)]
    pub full_rate: bool,
    /// Cases run at once (threads); default: every core; 1 = serial.
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
}

/// A fraction as a whole percentage, `–` when there is none.
fn percent(x: Option<f64>) -> String {
    x.map_or_else(|| "–".to_string(), |x| format!("{:.0} %", 100.0 * x))
}

/// The effect called `name` for option `what`.
fn rig_effect(name: &str, what: &str) -> Result<RigEffect> {
    RigEffect::from_name(name).ok_or_else(|| anyhow!("{what}: unknown effect '{name}' (valid: {})", RigEffect::valid_names()))
}

/// The bench's plan from `args` (no case is run).
pub fn bench_plan(args: &BenchArgs) -> Result<Plan> {
    let levels = args
        .levels
        .split(',')
        .map(parse_level)
        .collect::<std::result::Result<Vec<f64>, String>>()
        .map_err(|e| anyhow!("--levels: {e}"))?;
    let effects: Vec<RigEffect> = match &args.effects {
        None => RigEffect::ALL.to_vec(),
        Some(l) => scenario::parse_list(l).iter().map(|n| rig_effect(n, "--effects")).collect::<Result<_>>()?,
    };
    let pairs: Vec<[RigEffect; 2]> = match &args.pairs {
        None => Vec::new(),
        Some(l) => scenario::parse_list(l)
            .iter()
            .map(|p| match p.split('+').map(str::trim).collect::<Vec<_>>()[..] {
                [a, b] if a != b => Ok([rig_effect(a, "--pairs")?, rig_effect(b, "--pairs")?]),
                _ => Err(anyhow!("--pairs: '{p}' is not two different effects joined by '+' (e.g. relaxation_lag+thermal)")),
            })
            .collect::<Result<_>>()?,
    };
    let forms = FormMode::from_name(&args.forms).ok_or_else(|| {
        anyhow!("--forms: unknown mode '{}' (valid: {})", args.forms, FormMode::ALL.map(FormMode::name).join(", "))
    })?;
    for (what, v) in [("--sample-rate", args.sample_rate), ("--noise", args.noise)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(anyhow!("{what} {v}: must be a finite number > 0"));
            }
        }
    }
    let (what, names): (&str, Vec<Option<String>>) = match (&args.profiles, &args.profile) {
        (Some(l), _) => ("--profiles", scenario::parse_list(l).into_iter().map(Some).collect()),
        (None, p) => ("--profile", vec![p.clone()]),
    };
    if names.is_empty() {
        return Err(anyhow!("--profiles: no profile given"));
    }
    let variants = names
        .iter()
        .map(|p| {
            let profile = p.as_deref().map(|p| Profile::resolve(p).map_err(|e| anyhow!("{what}: {e}"))).transpose()?;
            Ok(RigVariant { profile, sample_rate_hz: args.sample_rate, force_noise_n: args.noise, drive_always: args.drive_always, full_rate: args.full_rate })
        })
        .collect::<Result<Vec<_>>>()?;
    if args.jobs == Some(0) {
        return Err(anyhow!("--jobs 0: must be at least 1"));
    }
    Ok(Plan { variants, effects, pairs, levels, seeds: args.seeds, clean: args.clean.unwrap_or(args.seeds), forms })
}

/// The bench table (Markdown) of `results`: one row per profile, effect, form and level.
pub fn bench_table(results: &[CaseResult]) -> String {
    let mut t = Table::new(&[
        "profile", "effect", "form", "held out", ">level", ">cases", ">top-1 accuracy", ">mean held-out shrink", ">true candidate shrink",
        ">oracle shrink", ">localised", ">false verdicts", ">none above 2× floor", ">mean s", "verdicts",
    ]);
    for r in table(results) {
        let cand = r.mean_true_candidate_shrinks.iter().map(|x| format!("{:.0} %", 100.0 * x)).collect::<Vec<_>>().join(" / ");
        t.row(vec![
            r.profile, r.effect, r.form, if r.held_out { "yes" } else { "no" }.to_string(), format!("{}", r.level), r.cases.to_string(),
            format!("{:.0} %", 100.0 * r.accuracy), format!("{:.0} %", 100.0 * r.mean_shrink), if cand.is_empty() { "–".to_string() } else { cand },
            format!("{:.0} %", 100.0 * r.mean_oracle_shrink), format!("{}/{}", r.localised, r.cases), r.false_verdicts.to_string(),
            r.none_above_floor.to_string(), format!("{:.1}", r.mean_seconds), r.verdicts,
        ]);
    }
    t.render()
}

/// The per-profile summary blocks (Markdown) of `results`.
pub fn bench_summary(results: &[CaseResult]) -> String {
    let mut out = String::new();
    for s in summaries(results) {
        out.push_str(&format!(
            "\n### {}\n\nclean → none: {} of {}; out-of-library, no library claim: {} of {}; mean held-out shrink over {} library cases: {}; none above 2× floor: {}\n\n",
            s.profile,
            percent(s.clean_none_rate),
            s.clean_cases,
            percent(s.outside_no_claim_rate),
            s.outside_cases,
            s.library_cases,
            percent(s.mean_shrink),
            s.none_above_floor
        ));
        let mut t = Table::new(&["library effect", ">top-1 tuning forms", ">tuning cases", ">top-1 held-out forms", ">held-out cases", ">top-1 above floor", ">cases above floor"]);
        for e in s.library {
            t.row(vec![e.effect, percent(e.tuning_accuracy), e.tuning_cases.to_string(), percent(e.held_out_accuracy), e.held_out_cases.to_string(), percent(e.above_floor_accuracy), e.above_floor_cases.to_string()]);
        }
        out.push_str(&t.render());
    }
    out
}

/// Runs `qualityrail bench-diagnosis`.
pub fn run_bench(args: &BenchArgs) -> Result<()> {
    let cases = plan(&bench_plan(args)?);
    let jobs = args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = progress::bar(cases.len(), "bench cases");
    let results = run_cases(&cases, jobs, &|i| {
        bar.set_message(cases[i].label());
        bar.inc(1);
    })
    .map_err(|e| anyhow!(e))?;
    bar.finish_and_clear();
    print!("{}", bench_table(&results));
    print!("{}", bench_summary(&results));
    let slowest = results.iter().map(|r| r.seconds).fold(0.0, f64::max);
    println!("\nslowest diagnosis: {slowest:.1} s ({} cases on {jobs} threads)", results.len());
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&results)?;
        write_atomically(path, |out| Ok(out.write_all(json.as_bytes())?))?;
    }
    Ok(())
}
