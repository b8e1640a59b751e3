//! The human report of `qualityrail diagnose --report DIR`: `report.md` with PNG figures.
//!
//! - the verdict, the gaps and the noise;
//! - WHERE, and the residual map of the base model over slip × (load, speed) per rail
//!   condition and direction (heat maps of the excess over the noise, in σ²) with its
//!   largest bins as a table;
//! - the residual against time of the held-out run with the largest base gap, coloured by
//!   braking phase, before and after adding the verdict's effect, and the RMS low-band
//!   residual per phase over every held-out run;
//! - the residual spectrum (outside free rolling) before and after, against
//!   the free-rolling spectrum of the same runs (noise only);
//! - the comparison of the candidates;
//! - the curves before and after, per held-out scenario.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use plotters::style::RGBColor;
use qualityrail_campaign::{Campaign, Run};
use qualityrail_diagnosis::spectrum;
use qualityrail_diagnosis::locate::SLIP_EDGES;
use qualityrail_diagnosis::metric::{bands_of, pooled_gap_sq, units};
use qualityrail_diagnosis::phases::{classify, Phase, FREE_SLIP};
use qualityrail_diagnosis::series::{predict, sample_step};
use qualityrail_diagnosis::Diagnosis;
use qualityrail_model::Model;

use crate::diagnosis_figures::{heat_map, lines, Line};
use crate::figures::{force_slip, thin, Series, MAX_POINTS};
use crate::io::atomic::write_atomically;
use crate::markdown::Table;

/// Colours of the braking phases, in [`Phase::ALL`] order.
const PHASE_COLOURS: [RGBColor; 4] = [
    RGBColor(0x88, 0x88, 0x88),
    RGBColor(0xe0, 0x80, 0x00),
    RGBColor(0xd0, 0x10, 0x10),
    RGBColor(0x20, 0x60, 0xd0),
];
/// Colour of the model with the verdict's effect.
const AFTER: RGBColor = RGBColor(0x00, 0x00, 0x00);

fn save(dir: &Path, file: &str, png: &[u8]) -> Result<()> {
    write_atomically(&dir.join(file), |out| Ok(out.write_all(png)?))
}

/// The label of the model with the verdict's effect (the base model again for
/// `none`/`unexplained`).
fn after_label(d: &Diagnosis) -> String {
    match d.verdict.as_str() {
        "none" | "unexplained" => format!("{}: no effect added", d.verdict),
        _ => format!("with {}", d.verdict_words()),
    }
}

/// Writes report.md and its figures into `dir`.
pub fn write(dir: &Path, campaign: &Campaign, d: &Diagnosis) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut md = String::new();
    md.push_str(&format!("# Sim-to-real gap diagnosis of {}\n\n", campaign.source));
    md.push_str(&format!(
        "**Verdict: {}.** Held-out gap {:.3} % → {:.3} % of the peak force {:.0} N (noise floor {:.3} %, gap/floor {:.2} with the model-form and repeat allowances), shrink {:.0} %.\n\n",
        d.verdict_words(), 100.0 * d.gap_before, 100.0 * d.gap_after, d.peak_force_n, 100.0 * d.noise_floor, d.gap_ratio, 100.0 * d.shrink
    ));
    if let Some(p) = &d.pair {
        md.push_str(&format!(
            "Best pair tried: {} + {}, shrink {:.0} % together (t = {:.1} over {} alone){}.\n\n",
            p.effects[0].name(),
            p.effects[1].name(),
            100.0 * p.shrink,
            p.t_over_first,
            p.effects[0].name(),
            if d.effects.len() == 2 { "" } else { ": not enough to name the second" }
        ));
    }
    md.push_str(&format!(
        "Held out: {}. Force noise σ = {:.1} N (per run {:.1}–{:.1} N), slip noise σ_s = {:.4}, largest slip offset {:.4} (undone where ≥ 0.0005), all from free rolling.\n\n",
        d.holdout.join(", "),
        d.noise_sigma_n,
        d.noise_sigma_range_n[0],
        d.noise_sigma_range_n[1],
        d.slip_noise_sigma,
        d.slip_offset_max
    ));
    for n in &d.notes {
        md.push_str(&format!("- {n}\n"));
    }
    where_section(dir, d, &mut md)?;
    let models = match (d.base.as_ref(), d.augmented()) {
        (Some(b), Some(a)) => Some((Model::new(b.clone())?, Model::new(a.clone())?)),
        _ => None,
    };
    // The held-out runs as the diagnosis scored them (slip offsets undone, free rolling
    // pinned), the verdict's model on them aligned by its channel delay where it names one.
    let held: Vec<&Run> = d.held_runs.iter().collect();
    let aligned = d.held_runs_after();
    let held_after: Vec<&Run> = aligned.iter().collect();
    if let Some((base, after)) = &models {
        let scored = Scored { d, base, after, held: &held, held_after: &held_after };
        time_section(dir, &scored, &mut md)?;
        spectrum_section(dir, &scored, &mut md)?;
    }
    candidates_section(d, &mut md);
    if let Some((base, after)) = &models {
        md.push_str("## Held-out scenarios: data (black), base model (red), with the effect\n\n");
        for name in &d.holdout {
            let runs: Vec<usize> = (0..held.len()).filter(|&k| &held[k].scenario == name).collect();
            if runs.is_empty() {
                continue;
            }
            let (mut data, mut base_pts, mut after_pts) = (Vec::new(), Vec::new(), Vec::new());
            for k in runs {
                let (run, run_after) = (held[k], held_after[k]);
                let (pb, pa) = (predict(base, run), predict(after, run_after));
                for i in 0..run.len() {
                    data.push((run.slip[i], run.force_n[i] / 1000.0));
                    base_pts.push((run.slip[i], pb.smooth_n[i] / 1000.0));
                }
                for i in 0..run_after.len() {
                    after_pts.push((run_after.slip[i], pa.smooth_n[i] / 1000.0));
                }
            }
            let series = [
                Series { label: "base".into(), data: thin(&data, MAX_POINTS), model: thin(&base_pts, MAX_POINTS) },
                Series { label: after_label(d), data: Vec::new(), model: thin(&after_pts, MAX_POINTS) },
            ];
            let file = format!("curves_{name}.png");
            save(dir, &file, &force_slip(&format!("{name}: before and after"), &series)?)?;
            md.push_str(&format!("![{name}]({file})\n\n"));
        }
    }
    write_atomically(&dir.join("report.md"), |out| Ok(out.write_all(md.as_bytes())?))
}

/// One heat map: rows keyed by (load N, speed mm/s), each row the per-slip-column
/// (excess/σ², samples) cells.
type HeatRows = BTreeMap<(u64, u64), Vec<(f64, usize)>>;

/// WHERE, the residual heat maps and the table of the largest bins.
fn where_section(dir: &Path, d: &Diagnosis, md: &mut String) -> Result<()> {
    let w = &d.where_;
    md.push_str(&format!(
        "\n## Where\n\ncondition {}, |slip| {:.2}–{:.2}, direction {}, speed {:.2}–{:.2} m/s, load {:.0}–{:.0} N, phases {:?}, oscillation {}\n\n",
        w.condition, w.slip_min, w.slip_max, w.direction, w.speed_min_mps, w.speed_max_mps, w.load_min_n, w.load_max_n,
        w.phases.iter().map(|p| p.name()).collect::<Vec<_>>(),
        w.frequency_hz.map_or("none".to_string(), |f| format!("{f:.1} Hz"))
    ));
    let s2 = d.noise_sigma_n.powi(2).max(f64::MIN_POSITIVE);
    // Heat maps: excess / σ², sample-weighted over phases, per condition and direction.
    let columns: Vec<String> = SLIP_EDGES.windows(2).map(|e| format!("{:.2}–{:.2}", e[0], e[1].min(1.0))).collect();
    let mut maps: BTreeMap<(String, String), HeatRows> = BTreeMap::new();
    for b in &d.residual_map {
        let direction = if b.direction == "driving" { "driving" } else { "braking" };
        let column = SLIP_EDGES.iter().position(|e| *e == b.slip_lo).unwrap_or(0);
        let row = maps
            .entry((b.condition.clone(), direction.to_string()))
            .or_default()
            .entry(((b.load_n.round() as u64), (b.speed_mps * 1000.0).round() as u64))
            .or_insert_with(|| vec![(0.0, 0); columns.len()]);
        row[column].0 += b.excess_n2 * b.samples as f64;
        row[column].1 += b.samples;
    }
    for ((condition, direction), rows) in &maps {
        let labels: Vec<String> = rows.keys().map(|(l, v)| format!("{:.1} kN, {:.1} km/h", *l as f64 / 1000.0, *v as f64 / 1000.0 * 3.6)).collect();
        let values: Vec<Vec<f64>> = rows
            .values()
            .map(|r| r.iter().map(|(e, n)| if *n >= 100 { e / *n as f64 / s2 } else { f64::NAN }).collect())
            .collect();
        let file = format!("residual_map_{condition}_{direction}.png");
        let png = heat_map(
            &format!("Residual map, base model: {condition} rail, {direction}"),
            &labels,
            &columns,
            &values,
            "cells: excess of the residual over the noise, in units of σ², per |slip| bin (columns) and load, speed (rows); grey: < 100 samples",
        )?;
        save(dir, &file, &png)?;
        md.push_str(&format!("![residual map {condition} {direction}]({file})\n\n"));
    }
    let mut t = Table::new(&["condition", "direction", "phase", "|slip|", "speed m/s", "load N", "samples", "mean residual N", "excess N²"]);
    let mut bins: Vec<_> = d.residual_map.iter().filter(|b| b.samples >= 100).collect();
    bins.sort_by(|a, b| b.excess_n2.total_cmp(&a.excess_n2));
    for b in bins.iter().take(25) {
        t.row(vec![
            b.condition.clone(),
            b.direction.clone(),
            b.phase.name().into(),
            format!("{:.2}–{:.2}", b.slip_lo, b.slip_hi),
            format!("{:.2}", b.speed_mps),
            format!("{:.0}", b.load_n),
            b.samples.to_string(),
            format!("{:.1}", b.mean_residual_n),
            format!("{:.0}", b.excess_n2),
        ]);
    }
    md.push_str(&format!("Largest bins of the residual map (σ² = {s2:.0} N²):\n\n{}\n", t.render()));
    Ok(())
}

/// The held-out runs and the two models as the diagnosis scored them.
struct Scored<'a> {
    d: &'a Diagnosis,
    base: &'a Model,
    after: &'a Model,
    /// The held-out runs as scored ([`Diagnosis::held_runs`]).
    held: &'a [&'a Run],
    /// The same runs as the verdict's model was scored on them
    /// ([`Diagnosis::held_runs_after`]).
    held_after: &'a [&'a Run],
}

impl Scored<'_> {
    /// Data less the base model's and the verdict's model's smooth force (N) per held-out
    /// run, each predicted as the held-out scores predict it ([`Diagnosis::predictions`]);
    /// at a sample the scores give no weight (an isolated force spike, gain 0) the mean of
    /// its neighbours' residuals, so that the plots do not show what the gaps left out.
    fn residuals(&self) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let of = |runs: &[&Run], model: &Model| -> Vec<Vec<f64>> {
            let preds = self.d.predictions(model, runs);
            runs.iter()
                .zip(&preds)
                .map(|(run, p)| {
                    let mut r: Vec<f64> = run.force_n.iter().zip(&p.smooth_n).map(|(f, m)| f - m).collect();
                    let gain = self.d.weights_of(run).gain;
                    for i in (1..r.len().saturating_sub(1)).filter(|&i| gain[i] == 0.0) {
                        r[i] = 0.5 * (r[i - 1] + r[i + 1]);
                    }
                    r
                })
                .collect()
        };
        (of(self.held, self.base), of(self.held_after, self.after))
    }
}

/// Residual against time per braking phase.
fn time_section(dir: &Path, s: &Scored, md: &mut String) -> Result<()> {
    let (d, held) = (s.d, s.held);
    if held.is_empty() {
        return Ok(());
    }
    let (before, after) = s.residuals();
    let low = |run: &Run, r: &[f64]| bands_of(r, sample_step(run));
    // The held-out run with the largest base gap.
    let preds = d.predictions(s.base, held);
    let gaps: Vec<f64> = held.iter().zip(&preds).map(|(run, p)| pooled_gap_sq(&units(run, p, &d.weights_of(run)))).collect();
    let worst = (0..held.len()).max_by(|&a, &b| gaps[a].total_cmp(&gaps[b])).expect("held-out runs");
    let run = held[worst];
    let (phases, _) = classify(&run.slip);
    let (bb, ba) = (low(run, &before[worst]), low(s.held_after[worst], &after[worst]));
    let mut plot: Vec<Line> = Phase::ALL
        .iter()
        .zip(PHASE_COLOURS)
        .map(|(phase, colour)| Line {
            label: format!("base, {}", phase.name()),
            colour,
            points: run
                .time_s
                .iter()
                .zip(&bb.low)
                .zip(&phases)
                .map(|((t, r), p)| (*t, if p == phase { *r } else { f64::NAN }))
                .collect(),
        })
        .collect();
    plot.insert(
        0,
        Line {
            label: after_label(d),
            colour: AFTER,
            points: s.held_after[worst].time_s.iter().copied().zip(ba.low.iter().copied()).collect(),
        },
    );
    let file = "residual_time.png";
    let png = lines(
        &format!("Low-band residual against time, held-out run {}", run.name),
        "time (s)",
        "residual data − model (N)",
        &plot,
        false,
    )?;
    save(dir, file, &png)?;
    md.push_str(&format!(
        "## Residual against time\n\nThe held-out run with the largest base gap, {}: low-band residual (data − model, as the diagnosis scores it: slip offset undone, free-rolling slip taken as 0{}) coloured by braking phase for the base model, black: {}.\n\n![residual against time]({file})\n\n",
        run.name,
        if d.force_filter_hz.is_some() { ", the model's transients through the force channel's response" } else { "" },
        after_label(d)
    ));
    // RMS low-band residual per phase over every held-out run.
    let mut sums = [[0.0f64; 2]; 4];
    let mut counts = [0usize; 4];
    for (k, run) in held.iter().enumerate() {
        let (phases, _) = classify(&run.slip);
        let (b0, b1) = (low(run, &before[k]), low(s.held_after[k], &after[k]));
        for ((phase, r0), r1) in phases.iter().zip(&b0.low).zip(&b1.low) {
            let k = Phase::ALL.iter().position(|p| p == phase).expect("a phase");
            sums[k][0] += r0 * r0;
            sums[k][1] += r1 * r1;
            counts[k] += 1;
        }
    }
    let noise_low = d.noise_sigma_n * bb.noise_low.sqrt();
    let mut t = Table::new(&["phase", "samples", "RMS residual, base (N)", &format!("RMS residual, {} (N)", after_label(d))]);
    for (k, phase) in Phase::ALL.iter().enumerate() {
        let n = counts[k].max(1) as f64;
        t.row(vec![
            phase.name().into(),
            counts[k].to_string(),
            format!("{:.1}", (sums[k][0] / n).sqrt()),
            format!("{:.1}", (sums[k][1] / n).sqrt()),
        ]);
    }
    md.push_str(&format!(
        "RMS low-band residual per braking phase over every held-out run (the noise alone gives ≈ {noise_low:.1} N):\n\n{}\n",
        t.render()
    ));
    Ok(())
}

/// The residual spectrum before and after, against the free-rolling (noise) spectrum.
fn spectrum_section(dir: &Path, s: &Scored, md: &mut String) -> Result<()> {
    let d = s.d;
    let braking = |run: &Run, i: usize| run.slip[i].abs() >= FREE_SLIP;
    let free = |run: &Run, i: usize| run.slip[i].abs() < FREE_SLIP;
    let (before, after) = s.residuals();
    let of = |runs: &[&Run], residuals: &[Vec<f64>], keep: &dyn Fn(&Run, usize) -> bool| {
        let by_name: BTreeMap<&str, &Vec<f64>> = runs.iter().map(|r| r.name.as_str()).zip(residuals).collect();
        spectrum::residual_of(runs, keep, &|run: &Run| by_name[run.name.as_str()].clone())
    };
    let (f, before_p) = of(s.held, &before, &braking);
    let (_, with) = of(s.held_after, &after, &braking);
    let (_, noise) = of(s.held, &before, &free);
    let to = |p: &[f64]| f.iter().copied().zip(p.iter().copied()).collect::<Vec<_>>();
    let plot = [
        Line { label: "base, outside free rolling".into(), colour: RGBColor(0xd0, 0x10, 0x10), points: to(&before_p) },
        Line { label: after_label(d), colour: AFTER, points: to(&with) },
        Line { label: "free rolling (noise only)".into(), colour: RGBColor(0x88, 0x88, 0x88), points: to(&noise) },
    ];
    let file = "residual_spectrum.png";
    save(dir, file, &lines("Spectrum of the residual, held-out runs", "frequency (Hz)", "periodogram (N²)", &plot, true)?)?;
    md.push_str(&format!(
        "## Residual spectrum\n\nPeriodogram (Hann-windowed, each segment's mean removed) of the residual of the held-out runs outside free rolling, before (red) and after (black); grey is the free-rolling part of the same runs, where only the noise is (σ² = {:.0} N²). Oscillation found: {}. No model can predict the phase of a random oscillation such as judder, so its line stays in the residual; the gap metric compares its band power with the model's instead.\n\n![residual spectrum]({file})\n\n",
        d.noise_sigma_n.powi(2),
        d.where_.frequency_hz.map_or("none".to_string(), |f| format!("{f:.1} Hz"))
    ));
    Ok(())
}

/// The comparison of the candidates.
fn candidates_section(d: &Diagnosis, md: &mut String) {
    md.push_str(&format!(
        "## Candidates\n\nEach fitted on the calibration scenarios with the base laws, scored on the held-out ones. t: paired t of the improvement over the base; t refit: over the base refitted without an effect (held-out gap {:.3} %). Random allowance: what an exact model of a random oscillation of the fitted mean power would still leave (judder only), counted as removed in the shrink. Significant: both t ≥ 3 and a shrink ≥ 20 %.\n\n",
        100.0 * d.gap_refit_base
    ));
    let mut c = Table::new(&["effect", "gap after %", "random allowance %", "shrink %", "t", "t refit", "significant", "indistinguishable from", "params"]);
    for r in &d.candidates {
        c.row(vec![
            r.effect.name().into(),
            format!("{:.3}", 100.0 * r.gap_after),
            format!("{:.3}", 100.0 * r.random_allowance),
            format!("{:.0}", 100.0 * r.shrink),
            format!("{:.1}", r.t_statistic),
            format!("{:.1}", r.t_over_refit),
            r.significant.to_string(),
            r.indistinguishable_from.iter().map(|e| e.name()).collect::<Vec<_>>().join(", "),
            r.note.clone().unwrap_or_else(|| r.params.iter().map(|(k, v)| format!("{k} = {v:.4}")).collect::<Vec<_>>().join("; ")),
        ]);
    }
    md.push_str(&format!("{}\n", c.render()));
    for r in &d.candidates {
        for (other, test) in &r.separating_tests {
            md.push_str(&format!("- {} vs {other}: {test}\n", r.effect.name()));
        }
    }
    md.push('\n');
}
