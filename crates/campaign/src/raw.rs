//! Raw rig channels: a CSV file with the wheel's angular speed instead of the slip, as
//! a rig's data logger records it, read with located errors, written by the virtual rig
//! (`qualityrail rig --raw`), and turned into a [`Campaign`] once each run's rolling
//! radius is known ([`to_campaign`]; the radius is calibrated from free rolling by
//! `qualityrail_fit::calibration`).
//!
//! Columns (any order; names may be mapped to the file's own with [`ColumnMap`]):
//!
//! | column              | unit  | meaning                                                  |
//! |---------------------|-------|----------------------------------------------------------|
//! | `run`               | text  | optional: run identifier (absent = one run, [`RawOptions::default_run`]) |
//! | `scenario`          | text  | optional: scenario name (absent = from nominal conditions) |
//! | `time_s`            | s     | sample time, strictly increasing within a run            |
//! | `wheel_speed_radps` | rad/s | wheel angular speed ω (encoder), ≥ 0 rolling forwards    |
//! | `speed_mps`         | m/s   | travel speed V                                           |
//! | `load_N`            | N     | vertical load (> 0)                                      |
//! | `wetness`           | 1     | optional with [`RawOptions::wetness`]: rail condition in [0, 1] |
//! | `force_N`           | N     | measured longitudinal force, braking negative            |
//!
//! Extra columns are ignored. Unlike the campaign reader, which skips rows with `NaN` or
//! `inf`, every value here must be finite: a raw file is the input of a calibration, and a
//! dropout is an error naming its line and column (remove or fill the row).
//!
//! The slip of the campaign is the kinematic slip of the model crate
//! ([`qualityrail_model::kinematics::longitudinal_slip`]), the same function the FMU's
//! kinematic mode uses: s = (ω·R − V)/max(|V|, 0.3 m/s) with the run's rolling radius R,
//! per sample from that sample's ω and V.

use std::collections::HashMap;
use std::io::{self, Write};
use std::path::Path;

use qualityrail_model::kinematics::longitudinal_slip;

use crate::error::CampaignError;
use crate::format::{self, Campaign, Run};
use crate::lines::LineCursor;
use crate::read::{csv_error, number_field, open_csv, record_line, text_field, Number, BOM};
use crate::scenario::scenario_name;

/// Column: wheel angular speed (rad/s).
pub const WHEEL_SPEED: &str = "wheel_speed_radps";

/// Every raw channel's canonical name, in the order the writer uses.
pub const RAW_COLUMNS: [&str; 8] = [
    format::RUN,
    format::SCENARIO,
    format::TIME,
    WHEEL_SPEED,
    format::SPEED,
    format::LOAD,
    format::WETNESS,
    format::FORCE,
];

/// The numeric channels in [`RawSample`] field order.
const NUMERIC: [&str; 6] = [
    format::TIME,
    WHEEL_SPEED,
    format::SPEED,
    format::LOAD,
    format::WETNESS,
    format::FORCE,
];

/// One sample of the raw channels.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RawSample {
    /// Time within the run (s).
    pub time_s: f64,
    /// Wheel angular speed ω (rad/s).
    pub wheel_speed_radps: f64,
    /// Travel speed V (m/s).
    pub speed_mps: f64,
    /// Vertical load (N).
    pub load_n: f64,
    /// Rail wetness (1), 0 dry … 1 wet.
    pub wetness: f64,
    /// Measured longitudinal force (N), braking negative.
    pub force_n: f64,
}

/// One run of raw channels, one vector per channel, in time order (strictly increasing).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RawRun {
    /// The run identifier.
    pub name: String,
    /// The scenario named in the file's `scenario` column, if it has one.
    pub scenario: Option<String>,
    /// 1-based file line of the run's first row; 0 for a run made in memory.
    pub first_line: u64,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// Wheel angular speeds ω (rad/s).
    pub wheel_speed_radps: Vec<f64>,
    /// Travel speeds V (m/s).
    pub speed_mps: Vec<f64>,
    /// Vertical loads (N).
    pub load_n: Vec<f64>,
    /// Wetness values (1).
    pub wetness: Vec<f64>,
    /// Measured forces (N).
    pub force_n: Vec<f64>,
}

impl RawRun {
    /// An empty run called `name`, in `scenario` if given.
    pub fn new(name: &str, scenario: Option<&str>) -> RawRun {
        RawRun {
            name: name.to_string(),
            scenario: scenario.map(str::to_string),
            ..RawRun::default()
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
    pub fn push(&mut self, s: RawSample) {
        self.time_s.push(s.time_s);
        self.wheel_speed_radps.push(s.wheel_speed_radps);
        self.speed_mps.push(s.speed_mps);
        self.load_n.push(s.load_n);
        self.wetness.push(s.wetness);
        self.force_n.push(s.force_n);
    }

    /// The campaign run of these channels with rolling radius `radius_m` (m): the slip of
    /// every sample by [`longitudinal_slip`] from its ω and V; load, speed, wetness and
    /// force as recorded. The scenario is the file's, else named after the nominal
    /// conditions ([`scenario_name`]).
    pub fn to_run(&self, radius_m: f64) -> Run {
        let mut run = Run::new(&self.name, self.scenario.as_deref().unwrap_or(""));
        run.first_line = self.first_line;
        run.time_s.clone_from(&self.time_s);
        run.slip = self
            .wheel_speed_radps
            .iter()
            .zip(&self.speed_mps)
            .map(|(&w, &v)| longitudinal_slip(w, radius_m, v))
            .collect();
        run.load_n.clone_from(&self.load_n);
        run.speed_mps.clone_from(&self.speed_mps);
        run.wetness.clone_from(&self.wetness);
        run.force_n.clone_from(&self.force_n);
        if self.scenario.is_none() {
            if let Some((load, speed, wetness)) = run.nominal() {
                run.scenario = scenario_name(load, speed, wetness);
            }
        }
        run
    }
}

/// A file of raw channels: its runs in order of first appearance.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RawCampaign {
    /// Name of the source in messages (the path as given).
    pub source: String,
    /// The runs, in order of their first row.
    pub runs: Vec<RawRun>,
    /// Whether the file had a `scenario` column.
    pub scenario_column: bool,
}

impl RawCampaign {
    /// Total number of samples over all runs.
    pub fn samples(&self) -> usize {
        self.runs.iter().map(RawRun::len).sum()
    }
}

/// The campaign of `raw` with run `i`'s rolling radius `radii_m[i]` (m): every run by
/// [`RawRun::to_run`]. Panics if `radii_m` is shorter than the runs.
pub fn to_campaign(raw: &RawCampaign, radii_m: &[f64]) -> Campaign {
    Campaign {
        source: raw.source.clone(),
        runs: raw
            .runs
            .iter()
            .zip(radii_m)
            .map(|(run, &r)| run.to_run(r))
            .collect(),
        scenario_column: raw.scenario_column,
        ..Default::default()
    }
}

/// The file's own names of the raw channels: canonical name → the file's column name.
/// Unmapped channels keep their canonical names.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ColumnMap {
    /// (canonical name, file column name) pairs.
    pub pairs: Vec<(String, String)>,
}

impl ColumnMap {
    /// Parses `canonical=file,canonical=file,…`, e.g. `time_s=t,wheel_speed_radps=omega`.
    /// An unknown canonical name, a pair without `=`, an empty name or a channel mapped
    /// twice is an error naming it.
    pub fn parse(text: &str) -> Result<ColumnMap, String> {
        let mut map = ColumnMap::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((from, to)) = item.split_once('=') else {
                return Err(format!(
                    "{item:?} is not CHANNEL=COLUMN (e.g. wheel_speed_radps=omega)"
                ));
            };
            let (from, to) = (from.trim(), to.trim());
            if !RAW_COLUMNS.contains(&from) {
                return Err(format!(
                    "{from:?} is not a raw channel (valid: {})",
                    RAW_COLUMNS.join(", ")
                ));
            }
            if to.is_empty() {
                return Err(format!("{item:?}: empty column name"));
            }
            if map.pairs.iter().any(|(f, _)| f == from) {
                return Err(format!("{from:?} is mapped more than once"));
            }
            map.pairs.push((from.to_string(), to.to_string()));
        }
        Ok(map)
    }

    /// The file's column name of channel `canonical`.
    pub fn column<'a>(&'a self, canonical: &'a str) -> &'a str {
        self.pairs
            .iter()
            .find(|(f, _)| f == canonical)
            .map_or(canonical, |(_, t)| t.as_str())
    }

    /// How a channel is named in messages: `'omega' (wheel_speed_radps)` when mapped,
    /// `'wheel_speed_radps'` otherwise.
    fn describe(&self, canonical: &str) -> String {
        let column = self.column(canonical);
        if column == canonical {
            format!("'{column}'")
        } else {
            format!("'{column}' ({canonical})")
        }
    }
}

/// How to read a raw file.
#[derive(Clone, Debug, PartialEq)]
pub struct RawOptions {
    /// The file's names of the channels.
    pub map: ColumnMap,
    /// The wetness (1, in [0, 1]) of every row of a file without a `wetness` column;
    /// `None` = the column is required.
    pub wetness: Option<f64>,
    /// The run name of a file without a `run` column (all rows one run).
    pub default_run: String,
}

impl Default for RawOptions {
    /// Canonical names, the wetness column required; a file without a `run` column is
    /// one run called `run1`.
    fn default() -> Self {
        RawOptions {
            map: ColumnMap::default(),
            wetness: None,
            default_run: "run1".to_string(),
        }
    }
}

/// Reads the raw file at `path`; messages name it as given.
pub fn read_raw_path(path: &Path, options: &RawOptions) -> Result<RawCampaign, CampaignError> {
    let source = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| CampaignError::new(&source, format!("cannot read the file: {e}")))?;
    read_raw_bytes(&bytes, &source, options)
}

/// Parses raw-channel CSV text; `source` names it in messages. Errors, each located by
/// line and column where it has one: an empty file, no data rows, a missing or
/// duplicated column, a row with the wrong number of fields, an empty or non-numeric
/// field, a non-finite value, time not strictly increasing within a run, a load ≤ 0, a
/// wetness outside [0, 1], a run whose rows name different scenarios.
pub fn read_raw_bytes(
    bytes: &[u8],
    source: &str,
    options: &RawOptions,
) -> Result<RawCampaign, CampaignError> {
    let bytes = bytes.strip_prefix(BOM).unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(CampaignError::at_line(
            source,
            1,
            format!(
                "empty file (expected a header row: {})",
                RAW_COLUMNS.join(",")
            ),
        ));
    }
    if let Some(w) = options.wetness {
        if !(0.0..=1.0).contains(&w) {
            return Err(CampaignError::new(
                source,
                format!("wetness {w} for the whole file is not in [0, 1]"),
            ));
        }
    }
    let (mut reader, headers, header_line) = open_csv(bytes, source)?;
    let names: Vec<String> = headers
        .iter()
        .map(|h| String::from_utf8_lossy(h).trim().to_string())
        .collect();
    let map = &options.map;
    let find = |canonical: &str| -> Result<Option<usize>, CampaignError> {
        let name = map.column(canonical);
        let hits: Vec<usize> = (0..names.len()).filter(|&i| names[i] == name).collect();
        match hits.as_slice() {
            [] => Ok(None),
            [i] => Ok(Some(*i)),
            [a, b, ..] => Err(CampaignError::at_field(
                source,
                header_line,
                *b,
                name,
                format!("appears more than once (columns {} and {})", a + 1, b + 1),
            )),
        }
    };
    let mut numeric = [None; 6];
    for (slot, name) in numeric.iter_mut().zip(NUMERIC) {
        *slot = find(name)?;
    }
    let run_col = find(format::RUN)?;
    let scenario_col = find(format::SCENARIO)?;
    let missing: Vec<String> = NUMERIC
        .iter()
        .zip(&numeric)
        .filter(|(name, i)| {
            i.is_none() && !(**name == format::WETNESS && options.wetness.is_some())
        })
        .map(|(name, _)| map.describe(name))
        .collect();
    if !missing.is_empty() {
        return Err(CampaignError::at_line(
            source,
            header_line,
            format!(
                "missing column{} {} (the header has: {}; required: time_s, wheel_speed_radps, \
                 speed_mps, load_N, force_N and wetness (or --wetness); optional: run, scenario; \
                 other names via --map CHANNEL=COLUMN){}",
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", "),
                names.join(", "),
                crate::read::separator_hint(&names)
            ),
        ));
    }

    let mut runs: Vec<RawRun> = Vec::new();
    let mut run_index: HashMap<String, usize> = HashMap::new();
    // Per run: the last time (s) and its line.
    let mut last: Vec<(f64, u64)> = Vec::new();
    let mut record = csv::ByteRecord::new();
    let mut lines = LineCursor::new(1);
    while reader
        .read_byte_record(&mut record)
        .map_err(|e| csv_error(source, e))?
    {
        let line = record_line(&mut lines, bytes, &record, headers.len(), source)?;
        let run_name = match run_col {
            Some(i) => text_field(&record, i, map.column(format::RUN), source, line)?,
            None => options.default_run.as_str(),
        };
        let scenario = match scenario_col {
            Some(i) => Some(text_field(
                &record,
                i,
                map.column(format::SCENARIO),
                source,
                line,
            )?),
            None => None,
        };
        let mut values = [0.0; 6];
        for (k, (index, name)) in numeric.iter().zip(NUMERIC).enumerate() {
            let Some(index) = *index else {
                values[k] = options.wetness.unwrap_or_default();
                continue;
            };
            let column = map.column(name);
            values[k] = match number_field(&record, index, column, source, line)? {
                Number::Finite(v) => v,
                Number::NonFinite(text) => {
                    return Err(CampaignError::at_field(
                        source,
                        line,
                        index,
                        column,
                        format!(
                            "{text}: raw channels must be finite (a dropout cannot be \
                             calibrated: remove or fill the row)"
                        ),
                    ))
                }
            };
        }
        let sample = RawSample {
            time_s: values[0],
            wheel_speed_radps: values[1],
            speed_mps: values[2],
            load_n: values[3],
            wetness: values[4],
            force_n: values[5],
        };
        let field = |k: usize| numeric[k].unwrap_or(0);
        if sample.load_n <= 0.0 {
            return Err(CampaignError::at_field(
                source,
                line,
                field(3),
                map.column(format::LOAD),
                format!("{} N: the vertical load must be > 0", sample.load_n),
            ));
        }
        if !(0.0..=1.0).contains(&sample.wetness) {
            return Err(CampaignError::at_field(
                source,
                line,
                field(4),
                map.column(format::WETNESS),
                format!(
                    "{}: wetness must be in [0, 1] (0 dry, 1 wet)",
                    sample.wetness
                ),
            ));
        }
        let r = match run_index.get(run_name) {
            Some(&r) => r,
            None => {
                let mut run = RawRun::new(run_name, scenario);
                run.first_line = line;
                runs.push(run);
                last.push((f64::NEG_INFINITY, line));
                run_index.insert(run_name.to_string(), runs.len() - 1);
                runs.len() - 1
            }
        };
        let run = &mut runs[r];
        if let (Some(scenario), Some(have)) = (scenario, &run.scenario) {
            if have != scenario {
                return Err(CampaignError::at_field(
                    source,
                    line,
                    scenario_col.unwrap_or(0),
                    map.column(format::SCENARIO),
                    format!(
                        "run '{run_name}' is in scenario '{have}' at line {} but in '{scenario}' here",
                        run.first_line
                    ),
                ));
            }
        }
        let (t_prev, line_prev) = last[r];
        if sample.time_s <= t_prev {
            return Err(CampaignError::at_field(
                source,
                line,
                field(0),
                map.column(format::TIME),
                format!(
                    "{} s does not follow {t_prev} s of line {line_prev} in run '{run_name}': \
                     time must increase strictly within a run",
                    sample.time_s
                ),
            ));
        }
        last[r] = (sample.time_s, line);
        run.push(sample);
    }
    if runs.is_empty() {
        return Err(CampaignError::at_line(
            source,
            header_line,
            "no data rows (the file has only a header)",
        ));
    }
    Ok(RawCampaign {
        source: source.to_string(),
        runs,
        scenario_column: scenario_col.is_some(),
    })
}

/// Writes `raw` as CSV to `out` (buffer it): the columns of [`RAW_COLUMNS`] in that order,
/// runs one after the other (a run without a scenario gets an empty field: give every
/// run one, or none), lines ending in `\n`. Time 0.1 ms (4 decimals), wheel speed
/// 10⁻⁷ rad/s, force 0.1 N; load, speed and wetness with the shortest text that reads
/// back exactly.
pub fn write_raw(out: &mut dyn Write, raw: &RawCampaign) -> io::Result<()> {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    writer.write_record(RAW_COLUMNS)?;
    let mut fields: [String; 8] = Default::default();
    for run in &raw.runs {
        fields[0].clone_from(&run.name);
        fields[1] = run.scenario.clone().unwrap_or_default();
        for i in 0..run.len() {
            use std::fmt::Write as _;
            for f in &mut fields[2..] {
                f.clear();
            }
            let _ = write!(fields[2], "{:.4}", run.time_s[i]);
            let _ = write!(fields[3], "{:.7}", run.wheel_speed_radps[i]);
            let _ = write!(fields[4], "{}", run.speed_mps[i]);
            let _ = write!(fields[5], "{}", run.load_n[i]);
            let _ = write!(fields[6], "{}", run.wetness[i]);
            let _ = write!(fields[7], "{:.1}", run.force_n[i]);
            writer.write_record(&fields)?;
        }
    }
    writer.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "run,scenario,time_s,wheel_speed_radps,speed_mps,load_N,wetness,force_N\n";

    fn read(text: &str) -> Result<RawCampaign, CampaignError> {
        read_raw_bytes(text.as_bytes(), "raw.csv", &RawOptions::default())
    }

    #[test]
    fn round_trip_and_slip() {
        let mut run = RawRun::new("a/brake1", Some("s"));
        for i in 0..3 {
            run.push(RawSample {
                time_s: i as f64 * 0.005,
                wheel_speed_radps: 4.0 * (1.0 - 0.1 * i as f64),
                speed_mps: 2.0,
                load_n: 25_500.0,
                wetness: 0.0,
                force_n: -1000.0 * i as f64,
            });
        }
        let raw = RawCampaign {
            source: "mem".into(),
            runs: vec![run],
            scenario_column: true,
        };
        let mut out = Vec::new();
        write_raw(&mut out, &raw).unwrap();
        let text = String::from_utf8(out.clone()).unwrap();
        assert!(text.starts_with(HEADER), "{text}");
        assert!(
            text.contains("a/brake1,s,0.0100,3.2000000,2,25500,0,-2000.0\n"),
            "{text}"
        );
        let back = read_raw_bytes(&out, "mem", &RawOptions::default()).unwrap();
        assert_eq!(
            back.runs,
            raw.runs
                .iter()
                .map(|r| RawRun {
                    first_line: 2,
                    ..r.clone()
                })
                .collect::<Vec<_>>()
        );
        let c = to_campaign(&back, &[0.5]);
        assert_eq!(c.runs[0].scenario, "s");
        assert_eq!(c.runs[0].slip[0], 0.0);
        assert!((c.runs[0].slip[2] + 0.2).abs() < 1e-12);
    }

    #[test]
    fn mapped_names_optional_columns() {
        let options = RawOptions {
            map: ColumnMap::parse("time_s=t, wheel_speed_radps=omega,force_N=Fx").unwrap(),
            wetness: Some(1.0),
            default_run: "log7".into(),
        };
        let raw = read_raw_bytes(
            b"t,omega,speed_mps,load_N,Fx\n0,4,2,23000,0\n0.01,3.9,2,23000,-500\n",
            "log7.csv",
            &options,
        )
        .unwrap();
        assert_eq!(raw.runs.len(), 1);
        assert_eq!(raw.runs[0].name, "log7");
        assert_eq!(raw.runs[0].wetness, vec![1.0, 1.0]);
        assert!(!raw.scenario_column);
        assert_eq!(
            to_campaign(&raw, &[0.5]).runs[0].scenario,
            "wet_23kN_7.2kmh"
        );
        let e = ColumnMap::parse("omega=w").unwrap_err();
        assert!(
            e.starts_with("\"omega\" is not a raw channel (valid: run,"),
            "{e}"
        );
        assert!(ColumnMap::parse("time_s").is_err());
        assert!(ColumnMap::parse("time_s=a,time_s=b").is_err());
    }

    #[test]
    fn located_errors() {
        let e = read("run,time_s,speed_mps,load_N,wetness\na,0,1,1,0\n").unwrap_err();
        assert!(
            e.to_string().starts_with(
                "raw.csv:1: missing columns 'wheel_speed_radps', 'force_N' (the header has: run, time_s, speed_mps, load_N, wetness;"
            ),
            "{e}"
        );
        let e = read("time_s;wheel_speed_radps;speed_mps;load_N;wetness;force_N\n0;1;1;1;0;0\n").unwrap_err();
        assert!(e.to_string().contains("the header is one field separated by semicolons"), "{e}");
        let options = RawOptions {
            map: ColumnMap::parse("wheel_speed_radps=omega").unwrap(),
            ..RawOptions::default()
        };
        let e = read_raw_bytes(
            b"run,time_s,speed_mps,load_N,wetness,force_N\na,0,1,1,0,0\n",
            "raw.csv",
            &options,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("missing column 'omega' (wheel_speed_radps)"),
            "{e}"
        );
        let e = read(&format!("{HEADER}a,s,0,NaN,2,1000,0,0\n")).unwrap_err();
        assert!(
            e.to_string().starts_with(
                "raw.csv:2:4: column 'wheel_speed_radps': NaN: raw channels must be finite"
            ),
            "{e}"
        );
        let e = read(&format!(
            "{HEADER}a,s,0,4,2,1000,0,0\nb,s,0,4,2,1000,0,0\na,s,0,4,2,1000,0,0\n"
        ))
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "raw.csv:4:3: column 'time_s': 0 s does not follow 0 s of line 2 in run 'a': time must increase strictly within a run"
        );
        let e = read(&format!("{HEADER}a,s,0,4,2,0,0,0\n")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("raw.csv:2:6: column 'load_N': 0 N"),
            "{e}"
        );
        let e = read(&format!("{HEADER}a,s,0,4,2,10,1.5,0\n")).unwrap_err();
        assert!(
            e.to_string().starts_with("raw.csv:2:7: column 'wetness'"),
            "{e}"
        );
        let e = read(&format!("{HEADER}a,s,0,x,2,10,1,0\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "raw.csv:2:4: column 'wheel_speed_radps': \"x\" is not a number"
        );
        let e = read(HEADER).unwrap_err();
        assert!(e.to_string().contains("no data rows"), "{e}");
        // Lines are the file's, after blank lines and with CRLF line ends alike.
        let e = read(&format!("\n{HEADER}").replace('\n', "\r\n")).unwrap_err();
        assert_eq!(e.to_string(), "raw.csv:2: no data rows (the file has only a header)");
        let e = read(&format!("\n{HEADER}a,s,0,x,2,10,1,0\n").replace('\n', "\r\n")).unwrap_err();
        assert!(e.to_string().starts_with("raw.csv:3:4: column 'wheel_speed_radps'"), "{e}");
        let e = read("").unwrap_err();
        assert!(e.to_string().starts_with("raw.csv:1: empty file"), "{e}");
        let e = read(&format!("{HEADER}a,s,0,4,2,10,1,0\na,t,1,4,2,10,1,0\n")).unwrap_err();
        assert!(
            e.to_string()
                .contains("run 'a' is in scenario 's' at line 2 but in 't' here"),
            "{e}"
        );
    }
}
