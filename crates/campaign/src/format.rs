//! The campaign CSV format (pinned: the diagnosis and outside tools use it too) and its
//! in-memory form.
//!
//! A CSV file with a header row; one row per sample. Columns (any order):
//!
//! | column      | unit | meaning                                                        |
//! |-------------|------|----------------------------------------------------------------|
//! | `run`       | text | run identifier; rows of one run may be interleaved with others |
//! | `scenario`  | text | optional: scenario name; absent = group by nominal conditions  |
//! | `time_s`    | s    | sample time within the run                                     |
//! | `slip`      | 1    | longitudinal slip (ω·R − V)/|V|, braking negative, −1 = locked |
//! | `load_N`    | N    | vertical load (> 0)                                            |
//! | `speed_mps` | m/s  | travel speed V                                                 |
//! | `wetness`   | 1    | rail condition in [0, 1]: 0 dry, 1 wet                         |
//! | `force_N`   | N    | measured longitudinal force, braking negative                  |
//!
//! Extra columns are ignored. Sign convention ISO 8855, as the FMU.

/// Column: run identifier (text).
pub const RUN: &str = "run";
/// Column: scenario name (text, optional).
pub const SCENARIO: &str = "scenario";
/// Column: sample time (s).
pub const TIME: &str = "time_s";
/// Column: longitudinal slip (1).
pub const SLIP: &str = "slip";
/// Column: vertical load (N).
pub const LOAD: &str = "load_N";
/// Column: travel speed (m/s).
pub const SPEED: &str = "speed_mps";
/// Column: rail wetness (1).
pub const WETNESS: &str = "wetness";
/// Column: measured longitudinal force (N).
pub const FORCE: &str = "force_N";

/// The numeric columns, in [`Sample`] field order.
pub const NUMERIC_COLUMNS: [&str; 6] = [TIME, SLIP, LOAD, SPEED, WETNESS, FORCE];

/// All columns in the order the writer uses.
pub const WRITTEN_COLUMNS: [&str; 8] = [RUN, SCENARIO, TIME, SLIP, LOAD, SPEED, WETNESS, FORCE];

/// One sample (one row) of a run.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Time within the run (s).
    pub time_s: f64,
    /// Longitudinal slip (1), ISO 8855.
    pub slip: f64,
    /// Vertical load (N).
    pub load_n: f64,
    /// Travel speed (m/s).
    pub speed_mps: f64,
    /// Rail wetness (1), 0 dry … 1 wet.
    pub wetness: f64,
    /// Measured longitudinal force (N), braking negative.
    pub force_n: f64,
}

/// Median sample steps beyond which a step between two samples is a gap in the recording
/// ([`Run::largest_time_gap`]).
pub const GAP_STEPS: f64 = 10.0;

/// Shortest gap in a recording (s) ([`Run::largest_time_gap`]).
pub const GAP_MIN_S: f64 = 0.05;

/// One run: the samples of one pass of the rig, one vector per column, ordered by time
/// (equal times keep their file order).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Run {
    /// The run identifier as in the `run` column (surrounding whitespace removed).
    pub name: String,
    /// The scenario the run belongs to: the `scenario` column's text, or the name derived
    /// from the nominal conditions ([`crate::scenario::scenario_name`]).
    pub scenario: String,
    /// 1-based file line of the run's first row; 0 for a run made in memory.
    pub first_line: u64,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// Slips (1).
    pub slip: Vec<f64>,
    /// Vertical loads (N).
    pub load_n: Vec<f64>,
    /// Travel speeds (m/s).
    pub speed_mps: Vec<f64>,
    /// Wetness values (1).
    pub wetness: Vec<f64>,
    /// Measured forces (N).
    pub force_n: Vec<f64>,
}

impl Run {
    /// An empty run called `name` in `scenario`.
    pub fn new(name: &str, scenario: &str) -> Run {
        Run {
            name: name.to_string(),
            scenario: scenario.to_string(),
            ..Run::default()
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether the run has no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Appends one sample.
    pub fn push(&mut self, s: Sample) {
        self.time_s.push(s.time_s);
        self.slip.push(s.slip);
        self.load_n.push(s.load_n);
        self.speed_mps.push(s.speed_mps);
        self.wetness.push(s.wetness);
        self.force_n.push(s.force_n);
    }

    /// Sample `i`.
    pub fn sample(&self, i: usize) -> Sample {
        Sample {
            time_s: self.time_s[i],
            slip: self.slip[i],
            load_n: self.load_n[i],
            speed_mps: self.speed_mps[i],
            wetness: self.wetness[i],
            force_n: self.force_n[i],
        }
    }

    /// The nominal conditions of the run: the medians of load (N), speed (m/s) and
    /// wetness (1) over its samples (robust to a few odd rows). `None` if empty.
    pub fn nominal(&self) -> Option<(f64, f64, f64)> {
        Some((
            median(&self.load_n)?,
            median(&self.speed_mps)?,
            median(&self.wetness)?,
        ))
    }

    /// The median of the positive steps between consecutive sample times (s); `None`
    /// without one.
    pub fn median_step(&self) -> Option<f64> {
        let steps: Vec<f64> = self.time_s.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
        median(&steps)
    }

    /// The run's largest gap in time: (its start time s, its length s) when a step between
    /// consecutive samples exceeds [`GAP_STEPS`] median steps and [`GAP_MIN_S`] — the
    /// recording stopped or lost samples; `None` otherwise (single dropped samples are no
    /// gap).
    pub fn largest_time_gap(&self) -> Option<(f64, f64)> {
        let step = self.median_step()?;
        let limit = (GAP_STEPS * step).max(GAP_MIN_S);
        self.time_s
            .windows(2)
            .map(|w| (w[0], w[1] - w[0]))
            .filter(|(_, d)| *d > limit)
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Sorts the samples by time with a stable sort (equal times keep their order).
    pub fn sort_by_time(&mut self) {
        if self.time_s.windows(2).all(|w| w[0] <= w[1]) {
            return;
        }
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by(|&a, &b| self.time_s[a].total_cmp(&self.time_s[b]));
        for column in [
            &mut self.time_s,
            &mut self.slip,
            &mut self.load_n,
            &mut self.speed_mps,
            &mut self.wetness,
            &mut self.force_n,
        ] {
            let sorted: Vec<f64> = order.iter().map(|&i| column[i]).collect();
            *column = sorted;
        }
    }
}

/// The median of `values` (mean of the two middle values for an even count); `None`
/// if empty.
pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    let mid = v.len() / 2;
    let (_, upper, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let upper = *upper;
    if v.len() % 2 == 1 {
        return Some(upper);
    }
    let lower = v[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(0.5 * (lower + upper))
}

/// One row the reader left out on purpose.
#[derive(Clone, Debug, PartialEq)]
pub struct SkippedRow {
    /// 1-based file line.
    pub line: u64,
    /// 1-based column (field number).
    pub column: usize,
    /// The column's name.
    pub name: String,
    /// The field's text (e.g. `NaN`).
    pub text: String,
}

/// The rows the reader left out on purpose: those with a non-finite number (`NaN`,
/// `inf`), e.g. data-logger dropouts.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SkippedRows {
    /// How many rows were left out.
    pub count: usize,
    /// The first of them, for the report.
    pub first: Option<SkippedRow>,
}

/// The rows of one run whose time did not increase beyond the latest time of the run's
/// rows before them in the file: the reader sorts them into time order, and a report says
/// so.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeOrder {
    /// The run's name.
    pub run: String,
    /// Rows with a time below the latest of the run's rows before them (sorted into place).
    pub earlier: usize,
    /// Rows at the latest time of the run's rows before them (kept in file order).
    pub repeated: usize,
    /// 1-based file line of the first such row.
    pub first_line: u64,
    /// That row's time (s).
    pub first_time_s: f64,
    /// The latest time of the run's rows before it (s).
    pub previous_time_s: f64,
}

/// A run's rows as they are read in file order, for its [`TimeOrder`]: the latest time
/// so far and the rows that did not increase beyond it.
#[derive(Clone, Debug)]
pub struct TimeOrderOfRun {
    run: String,
    latest_s: Option<f64>,
    order: Option<TimeOrder>,
}

impl TimeOrderOfRun {
    /// The time order of the run named `run`, before any of its rows.
    pub fn new(run: &str) -> TimeOrderOfRun {
        TimeOrderOfRun { run: run.to_string(), latest_s: None, order: None }
    }

    /// Takes the run's row at `line` with time `time_s` (s): counted if it does not
    /// increase beyond the latest time of the run's rows before it, so that a second
    /// recording appended under one run name counts every row the sort moves. A NaN time
    /// is not counted and leaves the latest as it was.
    pub fn see(&mut self, line: u64, time_s: f64) {
        if time_s.is_nan() {
            return;
        }
        let latest_s = match self.latest_s {
            Some(latest) if time_s <= latest => latest,
            _ => {
                self.latest_s = Some(time_s);
                return;
            }
        };
        let run = &self.run;
        let o = self.order.get_or_insert_with(|| TimeOrder {
            run: run.clone(),
            earlier: 0,
            repeated: 0,
            first_line: line,
            first_time_s: time_s,
            previous_time_s: latest_s,
        });
        if time_s < latest_s {
            o.earlier += 1;
        } else {
            o.repeated += 1;
        }
    }

    /// The run's rows out of time order, if any.
    pub fn finish(self) -> Option<TimeOrder> {
        self.order
    }
}

/// A whole campaign: its runs in order of first appearance.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Campaign {
    /// Name of the source in messages (the path as given, or a description).
    pub source: String,
    /// The runs, in order of their first row.
    pub runs: Vec<Run>,
    /// Whether the data had a `scenario` column (otherwise scenarios are derived).
    pub scenario_column: bool,
    /// Rows left out on purpose by the reader.
    pub skipped: SkippedRows,
    /// The runs whose rows were not in time order in the file (none in a run made in
    /// memory), in order of their first row.
    pub time_order: Vec<TimeOrder>,
}

impl Campaign {
    /// Total number of samples over all runs.
    pub fn samples(&self) -> usize {
        self.runs.iter().map(Run::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_odd_even() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn stable_time_sort() {
        let mut run = Run::new("r", "s");
        for (t, f) in [(2.0, 1.0), (1.0, 2.0), (1.0, 3.0), (0.0, 4.0)] {
            run.push(Sample {
                time_s: t,
                force_n: f,
                ..Sample::default()
            });
        }
        run.sort_by_time();
        assert_eq!(run.time_s, vec![0.0, 1.0, 1.0, 2.0]);
        assert_eq!(run.force_n, vec![4.0, 2.0, 3.0, 1.0]);
    }
}
