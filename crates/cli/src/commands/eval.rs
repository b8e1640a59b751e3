//! `qualityrail eval`: evaluate the model for every row of a CSV table.
//!
//! # Input
//!
//! A CSV file with a header row. Required columns (any order): `slip` (1), `load_N` (N),
//! `speed_mps` (m/s) and `wetness` (1, 0 = dry … 1 = wet). Sign convention ISO 8855: slip
//! is negative when braking (−1 = locked wheel), force positive forward. Other columns
//! are allowed and are copied to the output unchanged. Every number must parse as a finite
//! `f64`; otherwise the error names the file, the line, the column and the text.
//!
//! # Steady state (default)
//!
//! Without both a `run` and a `time_s` column (or with `--steady`), every row is an
//! independent steady state: `force_N = model.steady(op).force_n`.
//!
//! # Time integration (columns `run` and `time_s`)
//!
//! Rows are grouped by the text of `run` (surrounding whitespace ignored; rows of
//! different runs may be interleaved). Within a run they are ordered by `time_s` with a
//! stable sort, so rows with equal times keep their file order; a run whose rows are not
//! in time order in the file (a row earlier than one of the run's rows above it, or at
//! their latest time) gets a note on standard error naming it and the first such line. For the rows
//! r₀, r₁, … of one run in that order, with operating points opₖ (slip, load, speed,
//! wetness of rₖ) and times tₖ:
//!
//! - k = 0: `state = model.initial_state(op₀)` (steady state at op₀) and
//!   `force₀ = model.output(&state, op₀).force_n`;
//! - k > 0: `h = tₖ − tₖ₋₁` (≥ 0 after sorting); if h > 0,
//!   `model.advance(&mut state, opₖ₋₁, h)`: the inputs of the previous row are held
//!   over the interval (zero-order hold, as an FMI co-simulation master does); with
//!   h = 0 (duplicate times) there is no advance; then
//!   `forceₖ = model.output(&state, opₖ).force_n`.
//!
//! Runs are integrated independently of each other. The result is written back in the
//! original row order.
//!
//! # Output
//!
//! All input columns, verbatim and in the original row order, plus `force_N` (N), written
//! with the shortest decimal text that reads back to the same `f64` (never rounded). The
//! file is written atomically (temporary file, then rename), so an error never leaves a
//! partial output file behind.

use anyhow::{bail, Result};
use clap::Args;
use qualityrail_campaign::{TimeOrder, TimeOrderOfRun};
use qualityrail_model::{Model, Operating};
use std::collections::HashMap;
use std::path::PathBuf;

use crate::io::{atomic::write_atomically, campaign::time_order_note, params::load_model, table::Column, table::Table};

/// Long help of `qualityrail eval` (shown by `qualityrail eval --help`).
pub const LONG_ABOUT: &str = "\
Evaluate the model for every row of a CSV table and write the table back with a force_N column.

INPUT: a CSV file with a header row and the columns slip (1), load_N (N), speed_mps (m/s) and \
wetness (1; 0 = dry, 1 = wet), in any order. Sign convention ISO 8855: slip is negative when \
braking (-1 = locked wheel), force is positive forward. Extra columns are allowed and copied \
to the output unchanged.

STEADY STATE: without both a `run` and a `time_s` column (or with --steady), every row is an \
independent steady state.

TIME INTEGRATION: with columns `run` and `time_s`, the stateful terms (relaxation lag) are \
integrated in time per run. Rows are grouped by the text of `run` (rows of different runs may \
be interleaved) and ordered by time_s within a run (stable sort: equal times keep their file \
order; a run whose rows are not in time order in the file gets a note on standard error). \
For the rows r0, r1, ... of a run in that order, with operating points op_k and times \
t_k:
  k = 0: state = initial_state(op_0) (steady state at op_0); force_0 = output(state, op_0)
  k > 0: h = t_k - t_(k-1); if h > 0, advance(state, op_(k-1), h), i.e. the inputs of the \
previous row are held over the interval (zero-order hold, as an FMI co-simulation master \
does); duplicate times give h = 0 and no advance; then force_k = output(state, op_k).

OUTPUT: all input columns verbatim in the original row order, plus force_N (N) written with \
full round-trip precision. The file is written atomically: on any error no output file is \
left behind.";

/// Name of the column appended to the output.
pub const FORCE_COLUMN: &str = "force_N";

/// The input columns that make up an operating point, in [`Operating`] field order.
pub const OPERATING_COLUMNS: [&str; 4] = ["slip", "load_N", "speed_mps", "wetness"];

/// Column naming the run a row belongs to (time integration).
pub const RUN_COLUMN: &str = "run";

/// Column holding the time of a row in seconds (time integration).
pub const TIME_COLUMN: &str = "time_s";

/// Arguments of `qualityrail eval`.
#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Parameter file (TOML), e.g. data/default.toml.
    #[arg(long, value_name = "P.toml")]
    pub params: PathBuf,
    /// Input table (CSV with header): slip, load_N, speed_mps, wetness [, run, time_s, ...].
    #[arg(long, value_name = "IN.csv")]
    pub input: PathBuf,
    /// Output table: the input columns plus force_N (written atomically).
    #[arg(long, value_name = "OUT.csv")]
    pub output: PathBuf,
    /// Evaluate every row in steady state even if the table has run and time_s columns.
    #[arg(long)]
    pub steady: bool,
}

/// How the rows of a table are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Every row independently, in steady state.
    Steady,
    /// Integrated in time per run (columns `run` and `time_s`).
    Transient,
}

/// Runs `qualityrail eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let model = load_model(&args.params)?;
    let table = Table::read(&args.input)?;
    let mode = choose_mode(&table, args.steady)?;
    let forces = evaluate(&model, &table, mode)?;
    write_atomically(&args.output, |out| {
        table.write_with_columns(out, &[FORCE_COLUMN], |i| vec![forces[i].to_string()])
    })
}

/// Picks the evaluation mode: [`Mode::Transient`] when the table has both `run` and
/// `time_s` and `force_steady` is false. A table with only one of the two is evaluated in
/// steady state, with a note on standard error.
pub fn choose_mode(table: &Table, force_steady: bool) -> Result<Mode> {
    let run = table.find(RUN_COLUMN)?;
    let time = table.find(TIME_COLUMN)?;
    Ok(match (run, time) {
        (Some(_), Some(_)) if !force_steady => Mode::Transient,
        (Some(_), None) | (None, Some(_)) if !force_steady => {
            let (has, lacks) = if run.is_some() {
                (RUN_COLUMN, TIME_COLUMN)
            } else {
                (TIME_COLUMN, RUN_COLUMN)
            };
            eprintln!(
                "note: {} has a '{has}' column but no '{lacks}' column: \
                 every row is evaluated in steady state",
                table.source
            );
            Mode::Steady
        }
        _ => Mode::Steady,
    })
}

/// Evaluates every row of `table` and returns the forces (N) in row order.
///
/// Fails with a located message on a missing column, a bad number, a non-finite time step
/// or a non-finite force from the model, and if the input already has a `force_N` column.
pub fn evaluate(model: &Model, table: &Table, mode: Mode) -> Result<Vec<f64>> {
    let columns = table.require(&OPERATING_COLUMNS)?;
    if let Some(c) = table.find(FORCE_COLUMN)? {
        bail!(
            "{}:1: the input already has a column '{FORCE_COLUMN}' (field {}); \
             rename or remove it",
            table.source,
            c.index + 1
        );
    }
    let ops = operating_points(table, &columns)?;
    let forces = match mode {
        Mode::Steady => ops.iter().map(|op| model.steady(op).force_n).collect(),
        Mode::Transient => {
            let run = table.require(&[RUN_COLUMN])?[0];
            let time = table.require(&[TIME_COLUMN])?[0];
            integrate(model, table, &ops, run, time)?
        }
    };
    for ((row, op), force) in table.rows.iter().zip(&ops).zip(&forces) {
        if !force.is_finite() {
            bail!(
                "{}:{}: the model gave a non-finite force ({force}) at slip = {}, \
                 load_N = {}, speed_mps = {}, wetness = {}",
                table.source,
                row.line,
                op.slip,
                op.load_n,
                op.speed_mps,
                op.wetness
            );
        }
    }
    Ok(forces)
}

/// Parses the operating point of every row; `columns` are those of [`OPERATING_COLUMNS`].
fn operating_points(table: &Table, columns: &[Column<'_>]) -> Result<Vec<Operating>> {
    table
        .rows
        .iter()
        .map(|row| {
            Ok(Operating {
                slip: table.number(row, columns[0])?,
                load_n: table.number(row, columns[1])?,
                speed_mps: table.number(row, columns[2])?,
                wetness: table.number(row, columns[3])?,
            })
        })
        .collect()
}

/// Time integration per run, as described in the module documentation.
fn integrate(
    model: &Model,
    table: &Table,
    ops: &[Operating],
    run: Column<'_>,
    time: Column<'_>,
) -> Result<Vec<f64>> {
    let times = table
        .rows
        .iter()
        .map(|row| table.number(row, time))
        .collect::<Result<Vec<f64>>>()?;

    // Group row indices by run, runs in order of first appearance, rows in file order;
    // the runs whose rows are not in time order in the file, for a note.
    let mut runs: Vec<Vec<usize>> = Vec::new();
    let mut order: Vec<TimeOrderOfRun> = Vec::new();
    let mut run_of: HashMap<&[u8], usize> = HashMap::new();
    for (i, row) in table.rows.iter().enumerate() {
        let key = table.field(row, run).trim_ascii();
        let r = *run_of.entry(key).or_insert_with(|| {
            runs.push(Vec::new());
            order.push(TimeOrderOfRun::new(&String::from_utf8_lossy(key)));
            runs.len() - 1
        });
        order[r].see(row.line, times[i]);
        runs[r].push(i);
    }
    let order: Vec<TimeOrder> = order.into_iter().filter_map(TimeOrderOfRun::finish).collect();
    if let Some(note) = time_order_note(&table.source, &order, "each run is integrated in time order (equal times in file order), its forces written in the file's row order") {
        eprintln!("note: {note}");
    }

    let mut forces = vec![f64::NAN; ops.len()];
    for mut rows in runs {
        // Stable: rows with equal times keep their file order.
        rows.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
        let first = rows[0];
        let mut state = model.initial_state(&ops[first]);
        forces[first] = model.output(&state, &ops[first]).force_n;
        for pair in rows.windows(2) {
            let (prev, cur) = (pair[0], pair[1]);
            let h = times[cur] - times[prev];
            if !h.is_finite() {
                bail!(
                    "{}:{}: column '{TIME_COLUMN}': the step from {} (line {}) is not finite",
                    table.source,
                    table.rows[cur].line,
                    times[prev],
                    table.rows[prev].line
                );
            }
            if h > 0.0 {
                // Zero-order hold: the previous row's inputs over [t_prev, t_cur].
                model.advance(&mut state, &ops[prev], h);
            }
            forces[cur] = model.output(&state, &ops[cur]).force_n;
        }
    }
    Ok(forces)
}
