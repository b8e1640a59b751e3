//! `qualityrail fit`: fit the QUALITYRAIL parameters to a campaign, report the
//! per-scenario errors and the chosen forms, and write the parameter file.
//!
//! The procedure is `qualityrail_fit`'s: defining points per scenario, load and speed
//! laws chosen by leave-one-scenario-out cross-validation, optional direct least-squares
//! refinement (`--refine`). Held-out scenarios (`--holdout`, by default the validation
//! tests named `val_…`) are not used at all. `--compare-mf` also fits a pure-longitudinal
//! Magic Formula to the same scenarios and prints both models' errors side by side as a
//! Markdown table; `--truth` compares the fit with a known truth (for rig campaigns).
//! `--samples N --samples-out DIR` adds the uncertainty of every fitted coefficient from
//! a seeded three-level bootstrap (`qualityrail_fit::bootstrap`: whole runs within
//! scenarios, scenario-level law residuals, a campaign-level model-form term) and writes
//! its N parameter sets to DIR.

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use qualityrail_campaign::scenario::{self, Scenario};
use qualityrail_campaign::Campaign;
use qualityrail_fit::metrics::{model_forces, scenario_error, ScenarioError};
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::bootstrap::{bootstrap, intervals};
use qualityrail_diagnosis::skew;
use qualityrail_fit::{default_holdout, fit_campaign, magic, Condition, Fit, FitOptions, Stage};
use qualityrail_model::{Model, Params};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::io::{atomic::write_atomically, campaign::load_campaign, params::load_params, ssv::ssv_document};
use crate::markdown::Table;
use crate::progress;

/// Arguments of `qualityrail fit`.
#[derive(Args, Debug, Clone)]
pub struct FitArgs {
    /// Campaign CSV (run, scenario (optional), time_s, slip, load_N, speed_mps, wetness, force_N).
    #[arg(long, value_name = "campaign.csv")]
    pub data: PathBuf,
    /// Output parameter file (TOML, written atomically).
    #[arg(long, value_name = "params.toml")]
    pub out: PathBuf,
    /// Scenarios not used in the fit, comma-separated names as in the scenario column (or
    /// as the tool names the groups without it); `none` uses every scenario. Default: the
    /// validation tests (names starting `val_`).
    #[arg(long, value_name = "SCENARIOS")]
    pub holdout: Option<String>,
    /// Refine all coefficients by direct least squares on the raw samples (last step),
    /// robustly: samples far off the curve (Huber weights, as the per-scenario points)
    /// count less.
    #[arg(long)]
    pub refine: bool,
    /// Take the recorded slip as exact: no noise estimate from free rolling, no slip
    /// offset correction, ordinary least squares (the default fits by errors in variables
    /// wherever the free rolling shows slip noise).
    #[arg(long)]
    pub exact_inputs: bool,
    /// Take the channels as aligned in time: no search for a skew between the input
    /// channels (slip, load, speed) and the force. By default the fit measures that skew
    /// against a first fit and, where the channels are skewed, fits again on the channels
    /// aligned by it (a slip channel 2 ms late biases the peak slip x1 by about 1 %);
    /// `--exact-inputs` takes the channels as recorded too.
    #[arg(long)]
    pub no_align: bool,
    /// Also fit a pure-longitudinal Magic Formula and print both models' errors side by side.
    #[arg(long)]
    pub compare_mf: bool,
    /// Parameter file supplying the reference load and speed, the validity ranges and the
    /// dynamics (default: the built-in data/default.toml); its coefficients are replaced.
    #[arg(long, value_name = "P.toml")]
    pub template: Option<PathBuf>,
    /// Truth parameter file to compare the fit with (for virtual-rig campaigns).
    #[arg(long, value_name = "P.toml")]
    pub truth: Option<PathBuf>,
    /// Number of bootstrap parameter sets to draw (whole runs resampled within scenarios,
    /// plus scenario-level law residuals and a campaign-level model-form term; fitted in
    /// parallel); prints every coefficient's
    /// uncertainty and writes the sets to --samples-out.
    #[arg(long, value_name = "N", requires = "samples_out")]
    pub samples: Option<usize>,
    /// Folder for the bootstrap sets (sample_000.toml, …): created; it must not exist or
    /// be empty. Written as a whole or not at all.
    #[arg(long, value_name = "DIR", requires = "samples")]
    pub samples_out: Option<PathBuf>,
    /// Format of the bootstrap sets: TOML parameter files as --out, or SSP 1.0 `.ssv`
    /// parameter sets under the FMU's variable names.
    #[arg(long, value_enum, default_value = "toml")]
    pub samples_format: SamplesFormat,
    /// Seed of the bootstrap: the same seed, data and options give the same sets.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Central probability of the printed intervals (1), in (0, 1).
    #[arg(long, default_value_t = 0.9)]
    pub level: f64,
}

/// File format of the bootstrap parameter sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SamplesFormat {
    /// TOML parameter files (as `fit --out`).
    Toml,
    /// SSP 1.0 parameter sets (`.ssv`, as `export-ssv`).
    Ssv,
}

/// The scenario names a `--holdout`/`--scenarios` value lists (`none` = no scenario).
pub fn scenario_list(text: &str) -> Vec<String> {
    if text.trim() == "none" {
        Vec::new()
    } else {
        scenario::parse_list(text)
    }
}

/// Runs `qualityrail fit`.
pub fn run(args: &FitArgs) -> Result<()> {
    let (campaign, load_notes) = load_campaign(&args.data)?;
    let template = match &args.template {
        Some(path) => load_params(path)?,
        None => Params::default_tyre(),
    };
    let groups = scenario::group(&campaign);
    let holdout = match &args.holdout {
        Some(text) => scenario_list(text),
        None => default_holdout(&groups),
    };
    let options = FitOptions {
        holdout,
        refine: args.refine,
        exact_inputs: args.exact_inputs,
        ..Default::default()
    };
    let bar = progress::bar(groups.len(), "fitting scenarios");
    let fit = fit_campaign(&campaign, &template, &options, &mut |stage, done, total| {
        if stage == Stage::Refinement {
            bar.set_message("refining");
        }
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let fit = fit?;
    let (campaign, fit) = if args.no_align || args.exact_inputs {
        (campaign, fit)
    } else {
        aligned_fit(campaign, fit, &template, &options)?
    };
    let mut fit = fit;
    fit.notes.splice(0..0, load_notes);
    let model = Model::new(fit.params.clone()).context("the fitted parameters")?;

    let mut report = fit_report(&campaign, &groups, &fit, &model);
    if let Some(path) = &args.truth {
        report.push_str(&truth_report(
            &groups,
            &fit,
            &model,
            &load_params(path)?,
            path,
        ));
    }
    if args.compare_mf {
        let spinner = progress::spinner("fitting Magic Formula");
        let mf = magic::fit_campaign(&campaign, &fit);
        spinner.finish_and_clear();
        report.push_str(&comparison_report(&campaign, &groups, &fit, &model, &mf));
    }
    let samples = match (args.samples, &args.samples_out) {
        (Some(n), Some(dir)) => Some(bootstrap_samples(args, &campaign, &template, &options, &fit, n, dir, &mut report)?),
        _ => None,
    };
    let text = params_file(&fit, &args.data, args.template.as_deref(), args.refine);
    Params::from_toml_str(&text, &args.out.display().to_string())
        .context("the written parameter file reads back")?;
    if let Some((dir, files)) = &samples {
        write_dir_atomically(dir, files)?;
    }
    write_atomically(&args.out, |out| Ok(out.write_all(text.as_bytes())?))?;
    print!("{report}");
    if let Some((dir, files)) = &samples {
        println!("wrote {} bootstrap parameter sets to {}", files.len(), dir.display());
    }
    println!(
        "wrote {} ({} coefficients fitted)",
        args.out.display(),
        fit.coefficients()
    );
    Ok(())
}

/// Smallest channel skew the fit undoes (samples): on recordings without a skew the
/// search finds up to 1/8 of a sample (125 Hz, moving-average decimation: −0.5 to −1 ms
/// on 10 campaigns), the recorder's filter and the sample hold, not a skew.
const MIN_SKEW_SAMPLES: f64 = 0.25;

/// Rounds of [`aligned_fit`]: the skew is measured against a fit that has absorbed part of
/// it, so a second measurement on the aligned channels finds some of the rest.
const SKEW_ROUNDS: usize = 2;

/// The fit on channels aligned for the recording's skew: the skew between the input
/// channels and the force measured against `first`, the fit of `campaign` as recorded
/// ([`skew::channel_skew`]); where it is at least [`MIN_SKEW_SAMPLES`] of the campaign's
/// sample step ([`skew::sample_step`]), the campaign aligned by it ([`skew::aligned`]) and
/// fitted again, the rest of the skew measured against that fit, up to [`SKEW_ROUNDS`]
/// times; a note gives the skew undone. Where the skew cannot be measured or the aligned
/// channels cannot be fitted, the fit as recorded stands, with a note saying why. Returns
/// the campaign and the fit to use from here on.
fn aligned_fit(campaign: Campaign, mut first: Fit, template: &Params, options: &FitOptions) -> Result<(Campaign, Fit)> {
    let Some(step) = skew::sample_step(&campaign) else { return Ok((campaign, first)) };
    let spinner = progress::spinner("measuring the channel skew");
    let (mut total, mut current) = (0.0, None::<(Campaign, Fit)>);
    let mut failed = None;
    for _ in 0..SKEW_ROUNDS {
        let (data, fit) = current.as_ref().map_or((&campaign, &first), |(c, f)| (c, f));
        let delay = match skew::channel_skew(data, &fit.params, &options.holdout) {
            Ok(d) => d,
            Err(why) => {
                failed = Some(format!("the channel skew could not be measured ({why})"));
                break;
            }
        };
        if delay.abs() < MIN_SKEW_SAMPLES * step {
            break;
        }
        let aligned = skew::aligned(&campaign, total + delay);
        match fit_campaign(&aligned, template, options, &mut |_, _, _| {}) {
            Ok(fit) => {
                total += delay;
                current = Some((aligned, fit));
            }
            Err(why) => {
                failed = Some(format!("the channels aligned for a skew of {:.2} ms could not be fitted ({why})", 1e3 * (total + delay)));
                break;
            }
        }
    }
    spinner.finish_and_clear();
    match current {
        Some((aligned, mut fit)) => {
            fit.notes.push(format!(
                "channel skew: the force channel runs {:.2} ms behind the slip, load and speed channels (negative: ahead), measured against the fit; the fit, its errors above and the written parameter file are of the channels aligned by it — align the channels of data compared with it (validate, an FMU run); the bootstrap sets, if any, keep this skew fixed; --no-align fits the channels as recorded",
                1e3 * total
            ));
            fit.notes.extend(failed.map(|why| format!("channel skew: a further round stopped: {why}")));
            Ok((aligned, fit))
        }
        None => {
            first.notes.extend(failed.map(|why| format!("channel skew: the channels are fitted as recorded: {why}")));
            Ok((campaign, first))
        }
    }
}

/// `x` as a percentage with `d` decimals.
fn pct(x: f64, d: usize) -> String {
    format!("{:.*} %", d, 100.0 * x)
}

/// The errors of `model` on `scenario`.
pub fn model_error(campaign: &Campaign, scenario: &Scenario, model: &Model) -> ScenarioError {
    scenario_error(campaign, scenario, &|run| model_forces(model, run))
}

/// The report of the fit: data, points, laws, refinement, errors per scenario, notes.
pub fn fit_report(campaign: &Campaign, groups: &[Scenario], fit: &Fit, model: &Model) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} samples in {} runs, {} scenarios; {} rows left out (non-finite values)",
        campaign.source,
        campaign.samples(),
        campaign.runs.len(),
        groups.len(),
        campaign.skipped.count
    );
    let held = if fit.held_out.is_empty() {
        "none".to_string()
    } else {
        fit.held_out.join(", ")
    };
    let _ = writeln!(out, "held out (not used in the fit): {held}\n");

    let _ = writeln!(
        out,
        "Step 1: defining points per scenario (robust curve fit to all samples)\n"
    );
    let mut t = Table::new(&[
        "scenario",
        ">samples",
        ">x1",
        ">y1",
        ">y2",
        ">curve RMSE (N)",
    ]);
    for s in &fit.scenarios {
        let p = s.extracted.points;
        t.row(vec![
            s.name.clone(),
            s.extracted.samples.to_string(),
            format!("{:.4}", p.x1),
            format!("{:.4}", p.y1),
            format!("{:.4}", p.y2),
            format!("{:.1}", s.extracted.rmse_n),
        ]);
    }
    out.push_str(&t.render());

    let _ = writeln!(
        out,
        "\nStep 2: load and speed laws, forms chosen by leave-one-scenario-out cross-validation \
         (one-standard-error rule)\n"
    );
    let mut t = Table::new(&[
        "law",
        "load",
        "speed",
        ">at reference",
        ">CV RMS (chosen)",
        "CV RMS of load/speed forms lin/lin, lin/quad, quad/lin, quad/quad",
    ]);
    for l in &fit.laws {
        let chosen = l
            .choice
            .candidates
            .iter()
            .find(|c| c.forms == l.choice.forms)
            .map_or(f64::NAN, |c| c.cv_rms());
        let all: Vec<String> = l
            .choice
            .candidates
            .iter()
            .map(|c| pct(c.cv_rms(), 3))
            .collect();
        t.row(vec![
            format!("{}.{}", l.condition.name(), l.coordinate.name()),
            l.choice.forms.load.name().to_string() + if l.forced_linear { " (forced)" } else { "" },
            l.choice.forms.speed.name().to_string(),
            format!("{:.4}", l.choice.law.at_reference),
            pct(chosen, 3),
            all.join(", "),
        ]);
    }
    out.push_str(&t.render());

    if !fit.refinements.is_empty() {
        let _ = writeln!(
            out,
            "\nStep 3: direct least-squares refinement on the raw samples (robust, Huber weights; the RMSE columns unweighted)\n"
        );
        let mut t = Table::new(&[
            "condition",
            ">samples",
            ">RMSE before (N)",
            ">RMSE after (N)",
            ">iterations",
        ]);
        for r in &fit.refinements {
            t.row(vec![
                r.condition.name().to_string(),
                r.samples.to_string(),
                format!("{:.2}", r.rmse_before_n),
                format!("{:.2}", r.rmse_after_n),
                r.iterations.to_string(),
            ]);
        }
        out.push_str(&t.render());
    }

    let _ = writeln!(
        out,
        "\nErrors of the fitted parameters per scenario (model − data)\n"
    );
    out.push_str(&error_table(campaign, groups, fit, model).render());
    for note in &fit.notes {
        let _ = writeln!(out, "note: {note}");
    }
    out.push('\n');
    out
}

/// How a scenario was used.
fn role(fit: &Fit, name: &str) -> &'static str {
    if fit.scenarios.iter().any(|s| s.name == name) {
        "fit"
    } else if fit.held_out.iter().any(|h| h == name) {
        "held out"
    } else {
        "not used"
    }
}

/// Per-scenario RMSE, RMSE/peak and bias of `model` on every scenario.
fn error_table(campaign: &Campaign, groups: &[Scenario], fit: &Fit, model: &Model) -> Table {
    let mut t = Table::new(&[
        "scenario",
        "used",
        ">samples",
        ">RMSE (N)",
        ">peak (N)",
        ">RMSE / peak",
        ">bias (N)",
    ]);
    for g in groups {
        let e = model_error(campaign, g, model);
        t.row(vec![
            g.name.clone(),
            role(fit, &g.name).to_string(),
            e.samples.to_string(),
            format!("{:.1}", e.rmse_n),
            format!("{:.0}", e.peak_n),
            pct(e.relative(), 2),
            format!("{:+.1}", e.bias_n),
        ]);
    }
    t
}

/// The fitted points (step 1) and surfaces against a known truth, per scenario.
pub fn truth_report(
    groups: &[Scenario],
    fit: &Fit,
    model: &Model,
    truth: &Params,
    path: &Path,
) -> String {
    let truth_model = match Model::new(truth.clone()) {
        Ok(m) => m,
        Err(e) => return format!("truth {}: {e}\n", path.display()),
    };
    let mut out = format!(
        "Fit against the truth {}: relative error of x1, y1, y2 per scenario, from step 1 (points) \
         and from the fitted surfaces\n\n",
        path.display()
    );
    let mut t = Table::new(&[
        "scenario",
        "used",
        ">x1 points",
        ">y1 points",
        ">y2 points",
        ">x1 surface",
        ">y1 surface",
        ">y2 surface",
    ]);
    let mut worst: f64 = 0.0;
    for g in groups {
        let Some(_) = Condition::of_wetness(g.wetness) else {
            continue;
        };
        let want = truth_model.points(g.load_n, g.speed_mps, g.wetness);
        let got = model.points(g.load_n, g.speed_mps, g.wetness);
        let extracted = fit
            .scenarios
            .iter()
            .find(|s| s.name == g.name)
            .map(|s| s.extracted.points);
        let mut row = vec![g.name.clone(), role(fit, &g.name).to_string()];
        for c in Coordinate::ALL {
            row.push(match extracted {
                Some(p) => {
                    let e = c.of(&p) / c.of(&want) - 1.0;
                    worst = worst.max(e.abs());
                    format!("{:+.3} %", 100.0 * e)
                }
                None => "-".to_string(),
            });
        }
        for c in Coordinate::ALL {
            let e = c.of(&got) / c.of(&want) - 1.0;
            worst = worst.max(e.abs());
            row.push(format!("{:+.3} %", 100.0 * e));
        }
        t.row(row);
    }
    out.push_str(&t.render());
    let _ = writeln!(
        out,
        "\nlargest deviation from the truth: {}\n",
        pct(worst, 3)
    );
    out
}

/// The side-by-side comparison with the Magic Formula, as a Markdown table.
pub fn comparison_report(
    campaign: &Campaign,
    groups: &[Scenario],
    fit: &Fit,
    model: &Model,
    mf: &magic::MagicFit,
) -> String {
    let mut out = String::from(
        "Comparison with a pure-longitudinal Magic Formula (B, C, D, E with load dependence, one per \
         rail condition) fitted to the same scenarios\n\n",
    );
    let mut t = Table::new(&[
        "scenario",
        "used",
        ">QUALITYRAIL RMSE (N)",
        ">RMSE / peak",
        ">Magic Formula RMSE (N)",
        ">RMSE / peak",
    ]);
    let mut fit_sums = [(0.0, 0usize); 2];
    let mf_forces = |run: &qualityrail_campaign::Run| -> Vec<f64> {
        (0..run.len())
            .map(|i| mf.force(run.slip[i], run.load_n[i], run.wetness[i]))
            .collect()
    };
    let mut rows = Vec::new();
    for g in groups {
        let q = model_error(campaign, g, model);
        let m = scenario_error(campaign, g, &mf_forces);
        let used = role(fit, &g.name);
        if used == "fit" {
            fit_sums[0].0 += q.rmse_n * q.rmse_n * q.samples as f64;
            fit_sums[0].1 += q.samples;
            fit_sums[1].0 += m.rmse_n * m.rmse_n * m.samples as f64;
            fit_sums[1].1 += m.samples;
        }
        rows.push((
            used,
            vec![
                g.name.clone(),
                used.to_string(),
                format!("{:.1}", q.rmse_n),
                pct(q.relative(), 2),
                format!("{:.1}", m.rmse_n),
                pct(m.relative(), 2),
            ],
        ));
    }
    // Held-out scenarios first: they are the comparison that counts.
    rows.sort_by_key(|(used, _)| *used != "held out");
    for (_, row) in rows {
        t.row(row);
    }
    let rms = |(sum, n): (f64, usize)| (sum / n.max(1) as f64).sqrt();
    t.row(vec![
        "all fit scenarios".into(),
        "fit".into(),
        format!("{:.1}", rms(fit_sums[0])),
        String::new(),
        format!("{:.1}", rms(fit_sums[1])),
        String::new(),
    ]);
    t.row(vec![
        "coefficients fitted".into(),
        String::new(),
        fit.coefficients().to_string(),
        String::new(),
        mf.coefficients().to_string(),
        String::new(),
    ]);
    out.push_str(&t.render());
    out.push('\n');
    out
}

/// The parameter file: a header naming the data and the choices, then the TOML.
pub fn params_file(fit: &Fit, data: &Path, template: Option<&Path>, refined: bool) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# QUALITYRAIL parameters fitted by `qualityrail fit` to {}.",
        data.display()
    );
    let held = if fit.held_out.is_empty() {
        "none".to_string()
    } else {
        fit.held_out.join(", ")
    };
    let _ = writeln!(
        out,
        "# Scenarios used: {}; held out: {held}.",
        fit.scenarios.len()
    );
    let _ =
        writeln!(
        out,
        "# Forms chosen by leave-one-scenario-out cross-validation (one-standard-error rule){}:",
        if refined { ", then refined by robust least squares on the raw samples" } else { "" }
    );
    for l in &fit.laws {
        let _ = writeln!(
            out,
            "#   {}.{}: load {}, speed {}",
            l.condition.name(),
            l.coordinate.name(),
            l.choice.forms.load.name(),
            l.choice.forms.speed.name()
        );
    }
    let _ = writeln!(
        out,
        "# Reference, validity ranges and dynamics from {}; scaling factors 1.",
        template.map_or("the built-in data/default.toml".to_string(), |p| p
            .display()
            .to_string())
    );
    for note in &fit.notes {
        let _ = writeln!(out, "# Note: {note}");
    }
    out.push('\n');
    out.push_str(&fit.params.to_toml_string());
    out
}

/// The bootstrap of `fit`: appends the coefficients' intervals to `report` and returns
/// the folder and its files (name, content), nothing written yet. Replicates are not
/// refined (`--refine` would add about a second per replicate), which the report says.
#[allow(clippy::too_many_arguments)]
fn bootstrap_samples(
    args: &FitArgs,
    campaign: &Campaign,
    template: &Params,
    options: &FitOptions,
    fit: &Fit,
    n: usize,
    dir: &Path,
    report: &mut String,
) -> Result<(PathBuf, Vec<(String, String)>)> {
    if n == 0 {
        bail!("--samples: 0 sets asked for; give at least 1");
    }
    if !(args.level > 0.0 && args.level < 1.0) {
        bail!("--level: {} is not in (0, 1)", args.level);
    }
    check_empty_dir(dir)?;
    let boot_options = FitOptions { refine: false, ..options.clone() };
    // The level-2 residuals come from the unrefined fit, the one the replicates repeat.
    let unrefined;
    let nominal = if options.refine {
        unrefined = fit_campaign(campaign, template, &boot_options, &mut |_, _, _| {}).map_err(anyhow::Error::msg)?;
        &unrefined
    } else {
        fit
    };
    let bar = progress::bar(n, "bootstrap");
    let start = std::time::Instant::now();
    let boot = bootstrap(campaign, template, &boot_options, nominal, n, args.seed, &|done| bar.set_position(done as u64))
        .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let _ = writeln!(
        report,
        "Uncertainty: {} bootstrap replicates (seed {}; whole runs resampled within scenarios, plus scenario-level \
         residuals of the laws, plus a campaign-level model-form term of σ = {:.2e} per unit peak friction sized \
         from the curve residuals common to the scenarios; forms re-chosen per replicate{}) in {seconds:.1} s on {} threads\n",
        boot.replicates.len(),
        args.seed,
        boot.form.sigma,
        if options.refine { "; replicates not refined" } else { "" },
        rayon_threads()
    );
    for (i, e) in &boot.failed {
        let _ = writeln!(report, "note: bootstrap replicate {i} could not be fitted and is left out: {e}");
    }
    let pct_level = format!("{:.0} % interval", 100.0 * args.level);
    let mut t = Table::new(&["coefficient", ">estimate", ">std. error", &format!(">{pct_level} low"), &format!(">{pct_level} high")]);
    for i in intervals(&fit.params, &boot, args.level) {
        if i.upper > i.lower || i.estimate != 0.0 {
            t.row(vec![
                i.name.to_string(),
                format!("{:.5}", i.estimate),
                format!("{:.5}", i.std_error),
                format!("{:.5}", i.lower),
                format!("{:.5}", i.upper),
            ]);
        }
    }
    report.push_str(&t.render());
    report.push('\n');
    let width = (n.max(2) - 1).to_string().len().max(3);
    let mut files = Vec::new();
    for (i, params) in &boot.replicates {
        let stem = format!("sample_{i:0width$}");
        let header = format!(
            "bootstrap replicate {i} of {n} (seed {}) of the fit to {}",
            args.seed,
            args.data.display()
        );
        let (name, text) = match args.samples_format {
            SamplesFormat::Toml => {
                let text = format!("# QUALITYRAIL parameters: {header}.\n\n{}", params.to_toml_string());
                Params::from_toml_str(&text, &stem).context("a bootstrap parameter file reads back")?;
                (format!("{stem}.toml"), text)
            }
            SamplesFormat::Ssv => (format!("{stem}.ssv"), ssv_document(params, &stem, &header)?),
        };
        files.push((name, text));
    }
    Ok((dir.to_path_buf(), files))
}

/// The number of threads rayon's global pool uses.
fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Fails unless `dir` does not exist or is an empty folder.
fn check_empty_dir(dir: &Path) -> Result<()> {
    match std::fs::read_dir(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(anyhow::anyhow!("{}: cannot read the --samples-out folder: {e}", dir.display())),
        Ok(mut entries) => {
            if entries.next().is_some() {
                bail!("{}: the --samples-out folder is not empty; remove it or give another", dir.display());
            }
            Ok(())
        }
    }
}

/// Writes `files` (name, content) into the new folder `dir` as a whole: into a hidden
/// temporary folder beside it, renamed to `dir` only when every file is written and
/// synced; on failure the temporary folder is removed and `dir` is left as it was.
pub fn write_dir_atomically(dir: &Path, files: &[(String, String)]) -> Result<()> {
    check_empty_dir(dir)?;
    let name = dir.file_name().with_context(|| format!("{}: not a folder name", dir.display()))?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".tmp-{}", std::process::id()));
    let temp = dir.with_file_name(temp_name);
    let result = (|| -> Result<()> {
        std::fs::create_dir_all(&temp).with_context(|| format!("{}: cannot create folder", temp.display()))?;
        for (file, text) in files {
            let path = temp.join(file);
            let mut f = std::fs::File::create(&path).with_context(|| format!("{}: cannot create", path.display()))?;
            std::io::Write::write_all(&mut f, text.as_bytes()).with_context(|| format!("{}: cannot write", path.display()))?;
            f.sync_all().with_context(|| format!("{}: cannot write", path.display()))?;
        }
        if dir.exists() {
            std::fs::remove_dir(dir).with_context(|| format!("{}: cannot replace the empty folder", dir.display()))?;
        }
        std::fs::rename(&temp, dir).with_context(|| format!("{}: cannot move the samples into place", dir.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&temp);
    }
    result
}
