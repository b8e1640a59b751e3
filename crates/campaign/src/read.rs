//! Reading a campaign CSV file (format: [`crate::format`]).
//!
//! Every malformed input is an error located by line and column ([`CampaignError`]):
//! an empty file, a header without data rows, a missing or duplicated column, a row
//! with the wrong number of fields, an empty field, text where a number belongs, a
//! load ≤ 0, a wetness outside [0, 1], an empty run or scenario name, a run whose rows
//! name different scenarios, invalid UTF-8, a run in other units or the other sign
//! convention ([`crate::units`]). Nothing is dropped silently: rows with a
//! non-finite number (`NaN`, `inf`, as data loggers write for dropouts) are left out
//! on purpose and counted in [`Campaign::skipped`].
//!
//! Rows of different runs may be interleaved; each run's rows are sorted by `time_s`
//! (stable), and a run whose rows were not in time order in the file (a row earlier
//! than one of the run's rows above it, or at their latest time) is listed in
//! [`Campaign::time_order`] for the report. Without a `scenario` column, every run is assigned the name of its nominal
//! conditions ([`crate::scenario::scenario_name`]).

use std::collections::HashMap;
use std::path::Path;

use crate::error::CampaignError;
use crate::format::{self, Campaign, Run, Sample, SkippedRow, SkippedRows, TimeOrderOfRun, NUMERIC_COLUMNS};
use crate::scenario::scenario_name;

/// UTF-8 byte order mark, ignored at the start of the file.
pub(crate) const BOM: &[u8] = b"\xEF\xBB\xBF";

/// Reads the campaign file at `path`; messages name it as given.
pub fn read_path(path: &Path) -> Result<Campaign, CampaignError> {
    let source = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| CampaignError::new(&source, format!("cannot read the file: {e}")))?;
    read_bytes(&bytes, &source)
}

/// Where each column is: 0-based field indices.
struct Layout {
    run: usize,
    scenario: Option<usize>,
    numeric: [usize; 6],
}

/// Finds the columns in the header (names compared after trimming whitespace).
fn layout(headers: &csv::ByteRecord, source: &str) -> Result<Layout, CampaignError> {
    let names: Vec<String> = headers
        .iter()
        .map(|h| String::from_utf8_lossy(h).trim().to_string())
        .collect();
    let find = |name: &str| -> Result<Option<usize>, CampaignError> {
        let hits: Vec<usize> = (0..names.len()).filter(|&i| names[i] == name).collect();
        match hits.as_slice() {
            [] => Ok(None),
            [i] => Ok(Some(*i)),
            [a, b, ..] => Err(CampaignError::at_field(
                source,
                1,
                *b,
                name,
                format!("appears more than once (columns {} and {})", a + 1, b + 1),
            )),
        }
    };
    let mut missing = Vec::new();
    let mut required = |name: &'static str| -> Result<usize, CampaignError> {
        Ok(find(name)?.unwrap_or_else(|| {
            missing.push(format!("'{name}'"));
            usize::MAX
        }))
    };
    let run = required(format::RUN)?;
    let mut numeric = [0; 6];
    for (slot, name) in numeric.iter_mut().zip(NUMERIC_COLUMNS) {
        *slot = required(name)?;
    }
    if !missing.is_empty() {
        return Err(CampaignError::at_line(
            source,
            1,
            format!(
                "missing column{} {} (the header has: {}; required: run, time_s, slip, load_N, \
                 speed_mps, wetness, force_N; optional: scenario){}",
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", "),
                names.join(", "),
                separator_hint(&names)
            ),
        ));
    }
    Ok(Layout {
        run,
        scenario: find(format::SCENARIO)?,
        numeric,
    })
}

/// For a header read as one field that holds a semicolon or a tab (a file written with
/// another separator, e.g. by a spreadsheet set to a decimal comma): what to change;
/// empty otherwise.
pub(crate) fn separator_hint(names: &[String]) -> String {
    let [only] = names else {
        return String::new();
    };
    match [(';', "semicolons"), ('\t', "tabs")].iter().find(|(c, _)| only.contains(*c)) {
        Some((_, what)) => format!(
            "; the header is one field separated by {what}: the format is comma-separated with a \
             decimal point — write the file with commas between the fields"
        ),
        None => String::new(),
    }
}

/// Turns a csv error into a located message.
pub(crate) fn csv_error(source: &str, err: csv::Error) -> CampaignError {
    match err.kind() {
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => {
            let line = pos.as_ref().map_or(0, |p| p.line());
            CampaignError::at_line(
                source,
                line,
                format!("the row has {len} fields but the header has {expected_len}"),
            )
        }
        _ => match err.position() {
            Some(pos) => CampaignError::at_line(source, pos.line(), err.to_string()),
            None => CampaignError::new(source, err.to_string()),
        },
    }
}

/// A text field (run, scenario): trimmed, valid UTF-8, not empty.
pub(crate) fn text_field<'a>(
    record: &'a csv::ByteRecord,
    index: usize,
    name: &str,
    source: &str,
    line: u64,
) -> Result<&'a str, CampaignError> {
    let raw = record.get(index).unwrap_or_default();
    let text = std::str::from_utf8(raw)
        .map_err(|_| CampaignError::at_field(source, line, index, name, "not valid UTF-8"))?
        .trim();
    if text.is_empty() {
        return Err(CampaignError::at_field(
            source,
            line,
            index,
            name,
            "empty field, expected a name",
        ));
    }
    Ok(text)
}

/// The outcome of parsing one numeric field.
pub(crate) enum Number {
    Finite(f64),
    /// A number that parses but is not finite (`NaN`, `inf`): the row is skipped.
    NonFinite(String),
}

pub(crate) fn number_field(
    record: &csv::ByteRecord,
    index: usize,
    name: &str,
    source: &str,
    line: u64,
) -> Result<Number, CampaignError> {
    let raw = record.get(index).unwrap_or_default();
    let text = String::from_utf8_lossy(raw);
    let text = text.trim();
    if text.is_empty() {
        return Err(CampaignError::at_field(
            source,
            line,
            index,
            name,
            "empty field, expected a number",
        ));
    }
    let value: f64 = text.parse().map_err(|_| {
        CampaignError::at_field(
            source,
            line,
            index,
            name,
            format!("{text:?} is not a number"),
        )
    })?;
    Ok(if value.is_finite() {
        Number::Finite(value)
    } else {
        Number::NonFinite(text.to_string())
    })
}

/// Parses campaign CSV text; `source` names it in messages.
pub fn read_bytes(bytes: &[u8], source: &str) -> Result<Campaign, CampaignError> {
    let bytes = bytes.strip_prefix(BOM).unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(CampaignError::at_line(
            source,
            1,
            "empty file (expected a header row: run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N)",
        ));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(bytes);
    let headers = reader
        .byte_headers()
        .map_err(|e| csv_error(source, e))?
        .clone();
    let layout = layout(&headers, source)?;

    let mut runs: Vec<Run> = Vec::new();
    let mut run_index: HashMap<String, usize> = HashMap::new();
    let mut skipped = SkippedRows::default();
    // Per run (index as in `runs`): the time order of its rows so far.
    let mut time_order: Vec<TimeOrderOfRun> = Vec::new();
    let mut record = csv::ByteRecord::new();
    let mut rows = 0usize;
    while reader
        .read_byte_record(&mut record)
        .map_err(|e| csv_error(source, e))?
    {
        rows += 1;
        let line = record.position().map_or(0, |p| p.line());
        let run_name = text_field(&record, layout.run, format::RUN, source, line)?;
        let scenario = match layout.scenario {
            Some(i) => Some(text_field(&record, i, format::SCENARIO, source, line)?),
            None => None,
        };
        let mut values = [0.0; 6];
        let mut non_finite = None;
        for (k, (&index, name)) in layout.numeric.iter().zip(NUMERIC_COLUMNS).enumerate() {
            match number_field(&record, index, name, source, line)? {
                Number::Finite(v) => values[k] = v,
                Number::NonFinite(text) => {
                    non_finite.get_or_insert(SkippedRow {
                        line,
                        column: index + 1,
                        name: name.to_string(),
                        text,
                    });
                }
            }
        }
        if let Some(row) = non_finite {
            skipped.count += 1;
            skipped.first.get_or_insert(row);
            continue;
        }
        let sample = Sample {
            time_s: values[0],
            slip: values[1],
            load_n: values[2],
            speed_mps: values[3],
            wetness: values[4],
            force_n: values[5],
        };
        if sample.load_n <= 0.0 {
            return Err(CampaignError::at_field(
                source,
                line,
                layout.numeric[2],
                format::LOAD,
                format!("{} N: the vertical load must be > 0", sample.load_n),
            ));
        }
        if !(0.0..=1.0).contains(&sample.wetness) {
            return Err(CampaignError::at_field(
                source,
                line,
                layout.numeric[4],
                format::WETNESS,
                format!(
                    "{}: wetness must be in [0, 1] (0 dry, 1 wet)",
                    sample.wetness
                ),
            ));
        }
        let r = match run_index.get(run_name) {
            Some(&r) => r,
            None => {
                let mut run = Run::new(run_name, scenario.unwrap_or(""));
                run.first_line = line;
                runs.push(run);
                run_index.insert(run_name.to_string(), runs.len() - 1);
                time_order.push(TimeOrderOfRun::new(run_name));
                runs.len() - 1
            }
        };
        let run = &mut runs[r];
        if let Some(scenario) = scenario {
            if run.scenario != scenario {
                return Err(CampaignError::at_field(
                    source,
                    line,
                    layout.scenario.unwrap_or(0),
                    format::SCENARIO,
                    format!(
                        "run '{run_name}' is in scenario '{}' at line {} but in '{scenario}' here",
                        run.scenario, run.first_line
                    ),
                ));
            }
        }
        time_order[r].see(line, sample.time_s);
        run.push(sample);
    }
    if rows == 0 {
        return Err(CampaignError::at_line(
            source,
            1,
            "no data rows (the file has only a header)",
        ));
    }
    if runs.is_empty() {
        return Err(CampaignError::new(
            source,
            format!(
                "no usable rows: all {} rows have a non-finite value",
                skipped.count
            ),
        ));
    }
    for run in &mut runs {
        run.sort_by_time();
        if layout.scenario.is_none() {
            let (load, speed, wetness) = run.nominal().expect("runs are never empty");
            run.scenario = scenario_name(load, speed, wetness);
        }
    }
    let campaign = Campaign {
        source: source.to_string(),
        runs,
        scenario_column: layout.scenario.is_some(),
        skipped,
        time_order: time_order.into_iter().filter_map(TimeOrderOfRun::finish).collect(),
    };
    crate::units::check_units(&campaign)?;
    Ok(campaign)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::TimeOrder;

    const HEADER: &str = "run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\n";

    fn read(text: &str) -> Result<Campaign, CampaignError> {
        read_bytes(text.as_bytes(), "c.csv")
    }

    #[test]
    fn interleaved_runs_and_sorting() {
        let c = read(&format!(
            "{HEADER}a,s,0.1,-0.1,1000,1,0,-50\nb,s,0,0,1000,1,0,0\na,s,0,0,1000,1,0,1\n"
        ))
        .unwrap();
        assert_eq!(c.runs.len(), 2);
        assert_eq!(c.runs[0].name, "a");
        assert_eq!(c.runs[0].time_s, vec![0.0, 0.1]);
        assert_eq!(c.runs[0].force_n, vec![1.0, -50.0]);
        assert_eq!(c.runs[0].first_line, 2);
        assert!(c.scenario_column);
    }

    #[test]
    fn rows_out_of_time_order_are_listed_per_run_with_the_first_line() {
        let c = read(&format!(
            "{HEADER}a,s,0,0,1000,1,0,0\nb,s,0,0,1000,1,0,0\na,s,0.2,0,1000,1,0,0\nb,s,0.1,0,1000,1,0,0\n\
             a,s,0.1,0,1000,1,0,0\na,s,0.1,0,1000,1,0,7\nc,s,0,0,1000,1,0,0\nc,s,0.1,0,1000,1,0,0\na,s,0.05,0,1000,1,0,0\n"
        ))
        .unwrap();
        // Run a: lines 6, 7 and 10 earlier than its latest time before them (0.2, line
        // 4; line 7 repeats line 6's time but not the latest); b and c in order
        // (interleaving with other runs does not count).
        assert_eq!(
            c.time_order,
            vec![TimeOrder { run: "a".into(), earlier: 3, repeated: 0, first_line: 6, first_time_s: 0.1, previous_time_s: 0.2 }]
        );
        assert_eq!(c.runs[0].time_s, vec![0.0, 0.05, 0.1, 0.1, 0.2]);
        assert_eq!(c.runs[0].force_n, vec![0.0, 0.0, 0.0, 7.0, 0.0], "equal times keep their file order");
        let in_order = read(&format!("{HEADER}a,s,0,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\n")).unwrap();
        assert!(in_order.time_order.is_empty());
        // A row at the latest time (line 5), then a second recording from 0 appended under
        // the name: each of its rows is earlier than the latest before it, not only the first.
        let appended = read(&format!(
            "{HEADER}a,s,0,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\na,s,0.2,0,1000,1,0,0\na,s,0.2,0,1000,1,0,1\na,s,0,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\n"
        ))
        .unwrap();
        assert_eq!(
            appended.time_order,
            vec![TimeOrder { run: "a".into(), earlier: 2, repeated: 1, first_line: 5, first_time_s: 0.2, previous_time_s: 0.2 }]
        );
    }

    #[test]
    fn a_file_with_another_separator_is_told_so() {
        for (separator, what) in [(";", "semicolons"), ("\t", "tabs")] {
            let text = format!("{HEADER}a,s,0,0,1000,1,0,0\n").replace(',', separator);
            let e = read(&text).unwrap_err().to_string();
            assert!(e.starts_with("c.csv:1: missing columns 'run'"), "{e}");
            assert!(e.ends_with(&format!("the header is one field separated by {what}: the format is comma-separated with a decimal point — write the file with commas between the fields")), "{e}");
        }
        let e = read("run,time_s\na,0\n").unwrap_err().to_string();
        assert!(!e.contains("separated by"), "{e}");
    }

    #[test]
    fn located_errors() {
        let e = read(&format!("{HEADER}a,s,0,x1,1000,1,0,0\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv:2:4: column 'slip': \"x1\" is not a number"
        );
        let e = read(&format!("{HEADER}a,s,0,0,1000,1,0,0\na,s,0,0,1000,1,0\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv:3: the row has 7 fields but the header has 8"
        );
        let e = read(&format!("{HEADER}a,s,0,0,0,1,0,0\n")).unwrap_err();
        assert!(
            e.to_string().starts_with("c.csv:2:5: column 'load_N': 0 N"),
            "{e}"
        );
        let e = read(&format!("{HEADER}a,s,0,0,10,1,2,0\n")).unwrap_err();
        assert!(
            e.to_string().starts_with("c.csv:2:7: column 'wetness'"),
            "{e}"
        );
        let e = read(&format!("{HEADER}a,s,0,0,10,1,0,\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv:2:8: column 'force_N': empty field, expected a number"
        );
        let e = read(&format!("{HEADER} ,s,0,0,10,1,0,1\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv:2:1: column 'run': empty field, expected a name"
        );
        let e = read(&format!("{HEADER}a,s,0,0,10,1,0,1\na,t,1,0,10,1,0,1\n")).unwrap_err();
        assert!(
            e.to_string()
                .contains("run 'a' is in scenario 's' at line 2 but in 't' here"),
            "{e}"
        );
        let e = read("run,run,time_s\n").unwrap_err();
        assert!(e.to_string().contains("appears more than once"), "{e}");
    }

    #[test]
    fn header_problems() {
        let e = read("").unwrap_err();
        assert!(e.to_string().starts_with("c.csv:1: empty file"), "{e}");
        let e = read(HEADER).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv:1: no data rows (the file has only a header)"
        );
        let e = read("run,time_s,slip,load_N,wetness\na,0,0,1,0\n").unwrap_err();
        assert!(
            e.to_string().starts_with(
                "c.csv:1: missing columns 'speed_mps', 'force_N' (the header has: run, time_s, slip, load_N, wetness;"
            ),
            "{e}"
        );
    }

    /// The reader's last step checks units and sign ([`crate::units`]): a braking with
    /// the force's sign flipped is an error at the run's first line.
    #[test]
    fn a_run_in_the_other_sign_convention_is_an_error() {
        let rows = |sign: f64| -> String {
            (0..60)
                .map(|i| {
                    let slip = -0.01 * i as f64;
                    format!("a,s,{},{slip},20000,2,0,{}\n", 0.01 * i as f64, sign * 8000.0 * slip / 0.3)
                })
                .collect()
        };
        assert!(read(&format!("{HEADER}{}", rows(1.0))).is_ok());
        let e = read(&format!("{HEADER}{}", rows(-1.0))).unwrap_err().to_string();
        assert!(e.starts_with("c.csv:2: run 'a': the force has the opposite sign to the slip"), "{e}");
    }

    #[test]
    fn non_finite_rows_are_counted() {
        let c = read(&format!(
            "{HEADER}a,s,0,0,1000,1,0,0\na,s,1,NaN,1000,1,0,0\na,s,2,0,1000,1,0,inf\na,s,3,0,1000,1,0,5\n"
        ))
        .unwrap();
        assert_eq!(c.samples(), 2);
        assert_eq!(c.skipped.count, 2);
        let first = c.skipped.first.unwrap();
        assert_eq!(
            (
                first.line,
                first.column,
                first.name.as_str(),
                first.text.as_str()
            ),
            (3, 4, "slip", "NaN")
        );
        let e = read(&format!("{HEADER}a,s,0,NaN,1000,1,0,0\n")).unwrap_err();
        assert!(
            e.to_string().contains("all 1 rows have a non-finite value"),
            "{e}"
        );
    }

    #[test]
    fn scenario_derived_without_column() {
        let c = read(
            "time_s,run,slip,load_N,speed_mps,wetness,force_N,extra\n\
             0,1,0,25500,2.3333,0,0,x\n0,2,0,23000,1.3889,1,0,y\n",
        )
        .unwrap();
        assert!(!c.scenario_column);
        assert_eq!(c.runs[0].scenario, "dry_25.5kN_8.4kmh");
        assert_eq!(c.runs[1].scenario, "wet_23kN_5kmh");
    }
}
