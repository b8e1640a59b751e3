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

use rayon::prelude::*;

use crate::error::CampaignError;
use crate::lines::{header_line, LineCursor};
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

/// Finds the columns in the header (names compared after trimming whitespace), which is
/// on file line `line`.
fn layout(headers: &csv::ByteRecord, source: &str, line: u64) -> Result<Layout, CampaignError> {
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
                line,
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
            line,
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

/// Turns a csv error into a located message. (A row's field count is checked by
/// [`record_line`], at the line [`LineCursor`] counts.)
pub(crate) fn csv_error(source: &str, err: csv::Error) -> CampaignError {
    match err.position() {
        Some(pos) => CampaignError::at_line(source, pos.line(), err.to_string()),
        None => CampaignError::new(source, err.to_string()),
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

/// One data row with its fields parsed: the names borrowed from the file's text.
struct Row<'a> {
    /// 1-based file line.
    line: u64,
    run: &'a str,
    scenario: Option<&'a str>,
    /// The numeric columns' values (as [`NUMERIC_COLUMNS`]), or the first non-finite
    /// field of a row that is left out.
    values: Result<[f64; 6], SkippedRow>,
}

/// Parses the fields of data row `record` at file line `line`: the checks that need
/// the row alone (names, numbers, load, wetness).
fn parse_row<'a>(record: &'a csv::ByteRecord, layout: &Layout, source: &str, line: u64) -> Result<Row<'a>, CampaignError> {
    let run = text_field(record, layout.run, format::RUN, source, line)?;
    let scenario = match layout.scenario {
        Some(i) => Some(text_field(record, i, format::SCENARIO, source, line)?),
        None => None,
    };
    let mut values = [0.0; 6];
    let mut non_finite = None;
    for (k, (&index, name)) in layout.numeric.iter().zip(NUMERIC_COLUMNS).enumerate() {
        match number_field(record, index, name, source, line)? {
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
        return Ok(Row { line, run, scenario, values: Err(row) });
    }
    if values[2] <= 0.0 {
        return Err(CampaignError::at_field(
            source,
            line,
            layout.numeric[2],
            format::LOAD,
            format!("{} N: the vertical load must be > 0", values[2]),
        ));
    }
    if !(0.0..=1.0).contains(&values[4]) {
        return Err(CampaignError::at_field(
            source,
            line,
            layout.numeric[4],
            format::WETNESS,
            format!("{}: wetness must be in [0, 1] (0 dry, 1 wet)", values[4]),
        ));
    }
    Ok(Row { line, run, scenario, values: Ok(values) })
}

/// The rows grouped into runs so far, in file order.
#[derive(Default)]
struct Grouping {
    runs: Vec<Run>,
    run_index: HashMap<String, usize>,
    /// The run of the row before (rows of a run usually follow each other).
    last: Option<usize>,
    skipped: SkippedRows,
    /// Per run (index as in `runs`): the time order of its rows so far.
    time_order: Vec<TimeOrderOfRun>,
    /// Data rows seen, the skipped ones included.
    rows: usize,
}

impl Grouping {
    /// Adds `row` to its run (a new one at its first row); an error where the run's rows
    /// name different scenarios.
    fn add(&mut self, row: Row, layout: &Layout, source: &str) -> Result<(), CampaignError> {
        self.rows += 1;
        let values = match row.values {
            Ok(values) => values,
            Err(skipped) => {
                self.skipped.count += 1;
                self.skipped.first.get_or_insert(skipped);
                return Ok(());
            }
        };
        let (line, run_name) = (row.line, row.run);
        let r = match self.last.filter(|&r| self.runs[r].name == run_name).or_else(|| self.run_index.get(run_name).copied()) {
            Some(r) => r,
            None => {
                let mut run = Run::new(run_name, row.scenario.unwrap_or(""));
                run.first_line = line;
                self.runs.push(run);
                self.run_index.insert(run_name.to_string(), self.runs.len() - 1);
                self.time_order.push(TimeOrderOfRun::new(run_name));
                self.runs.len() - 1
            }
        };
        self.last = Some(r);
        let run = &mut self.runs[r];
        if let Some(scenario) = row.scenario {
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
        let sample = Sample {
            time_s: values[0],
            slip: values[1],
            load_n: values[2],
            speed_mps: values[3],
            wetness: values[4],
            force_n: values[5],
        };
        self.time_order[r].see(line, sample.time_s);
        run.push(sample);
        Ok(())
    }
}

/// The CSV reader of `bytes` after its header, the header and the header's file line.
/// Flexible: each row's field count is checked by [`record_line`], at the row's line as
/// counted by [`LineCursor`].
pub(crate) fn open_csv<'b>(bytes: &'b [u8], source: &str) -> Result<(csv::Reader<&'b [u8]>, csv::ByteRecord, u64), CampaignError> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(bytes);
    let headers = reader.byte_headers().map_err(|e| csv_error(source, e))?.clone();
    let line = header_line(bytes, &headers);
    Ok((reader, headers, line))
}

/// The file line of `record`, read from `text` (`lines` counting in it), or an error where
/// the record has other than the header's `fields` fields.
pub(crate) fn record_line(lines: &mut LineCursor, text: &[u8], record: &csv::ByteRecord, fields: usize, source: &str) -> Result<u64, CampaignError> {
    let line = lines.line_of(text, record.position().map_or(0, |p| p.byte() as usize));
    if record.len() != fields {
        return Err(CampaignError::at_line(source, line, format!("the row has {} fields but the header has {fields}", record.len())));
    }
    Ok(line)
}

/// A chunk of whole lines of the file: bytes `start..end`, after `lines_before` line
/// breaks.
struct Chunk {
    start: usize,
    end: usize,
    lines_before: u64,
}

/// The data part of `bytes` (from `body_start`) split into chunks of about `chunk_bytes`
/// that end after a line break, where the file is at least `chunked_from` bytes and every
/// line break ends a record: no quote anywhere in the file (a quoted field may hold one)
/// and no carriage return but before a line feed (so that the lines are those of the line
/// feeds). `None` otherwise (then the rows are parsed in one piece).
fn chunks(bytes: &[u8], body_start: usize, chunked_from: usize, chunk_bytes: usize) -> Option<Vec<Chunk>> {
    // The whole file is checked, the header included: a lone carriage return there (or a
    // quote around one) would be a line the line feeds before a chunk do not count.
    if bytes.len() < chunked_from || memchr::memchr(b'"', bytes).is_some() {
        return None;
    }
    if memchr::memchr_iter(b'\r', bytes).any(|i| bytes.get(i + 1) != Some(&b'\n')) {
        return None;
    }
    let mut out = Vec::new();
    let mut lines_before = memchr::memchr_iter(b'\n', &bytes[..body_start]).count() as u64;
    let mut start = body_start;
    while start < bytes.len() {
        let end = match memchr::memchr(b'\n', &bytes[(start + chunk_bytes.max(1)).min(bytes.len())..]) {
            Some(i) => (start + chunk_bytes.max(1)).min(bytes.len()) + i + 1,
            None => bytes.len(),
        };
        out.push(Chunk { start, end, lines_before });
        lines_before += memchr::memchr_iter(b'\n', &bytes[start..end]).count() as u64;
        start = end;
    }
    Some(out)
}

/// A row of a chunk: as [`Row`], its names as indices into the chunk's names.
struct ChunkRow {
    line: u64,
    run: usize,
    scenario: Option<usize>,
    values: Result<[f64; 6], SkippedRow>,
}

/// The rows of a chunk up to its first error, and that error.
struct ParsedChunk {
    /// The names of runs and scenarios in the chunk (a name each time it differs from the
    /// one before in its column).
    names: Vec<String>,
    rows: Vec<ChunkRow>,
    error: Option<CampaignError>,
}

/// Parses the data rows of `text`, a chunk of whole lines after `lines_before` line
/// breaks of the file, whose header has `fields` fields.
fn parse_chunk(text: &[u8], lines_before: u64, fields: usize, layout: &Layout, source: &str) -> ParsedChunk {
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text);
    let mut chunk = ParsedChunk { names: Vec::new(), rows: Vec::new(), error: None };
    let mut record = csv::ByteRecord::new();
    // The index of `name` among the chunk's names: the last one of its column if equal.
    let intern = |names: &mut Vec<String>, last: &mut Option<usize>, name: &str| -> usize {
        match *last {
            Some(i) if names[i] == name => i,
            _ => {
                names.push(name.to_string());
                *last = Some(names.len() - 1);
                names.len() - 1
            }
        }
    };
    let (mut last_run, mut last_scenario) = (None, None);
    let mut lines = LineCursor::new(lines_before + 1);
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                chunk.error = Some(csv_error(source, e));
                break;
            }
        }
        let line = match record_line(&mut lines, text, &record, fields, source) {
            Ok(line) => line,
            Err(error) => {
                chunk.error = Some(error);
                break;
            }
        };
        match parse_row(&record, layout, source, line) {
            Ok(row) => {
                let run = intern(&mut chunk.names, &mut last_run, row.run);
                let scenario = row.scenario.map(|s| intern(&mut chunk.names, &mut last_scenario, s));
                chunk.rows.push(ChunkRow { line, run, scenario, values: row.values });
            }
            Err(error) => {
                chunk.error = Some(error);
                break;
            }
        }
    }
    chunk
}

/// Bytes of campaign text below which the rows are parsed in one piece: splitting pays
/// only for large files (a 54 MB campaign parses in ≈ 0.35 s on one core).
const CHUNKED_FROM_BYTES: usize = 1 << 20;

/// Bytes of a chunk the rows of a large file are parsed in, in parallel ([`chunks`]); a
/// batch of one chunk per thread is grouped into runs before the next is parsed (the
/// threads wait meanwhile), so that the parsed rows held at a time are those of one batch:
/// at 96 bytes a row, about 4 MB for a chunk of the rig's rows of 94 bytes, more for
/// shorter rows (16 MB at 25 bytes), times the threads.
const CHUNK_BYTES: usize = 4 << 20;

/// Parses campaign CSV text; `source` names it in messages.
///
/// The rows are parsed in two stages: each row's fields on its own, then
/// the rows grouped into runs in file order. A large file without quotes
/// and lone carriage returns (so that every line break ends a record) is parsed in chunks
/// of whole lines in parallel, its line numbers offset by the line breaks before each
/// chunk; the result and any error are those of the one-piece parse (the first error in
/// file order: a chunk's error is reported only after the rows before it were grouped).
pub fn read_bytes(bytes: &[u8], source: &str) -> Result<Campaign, CampaignError> {
    read_bytes_chunked(bytes, source, CHUNKED_FROM_BYTES, CHUNK_BYTES)
}

/// [`read_bytes`] with the size from which a file is parsed in chunks and the chunks'
/// size (bytes) given: the tests split small files at every line.
fn read_bytes_chunked(bytes: &[u8], source: &str, chunked_from: usize, chunk_bytes: usize) -> Result<Campaign, CampaignError> {
    let bytes = bytes.strip_prefix(BOM).unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(CampaignError::at_line(
            source,
            1,
            "empty file (expected a header row: run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N)",
        ));
    }
    let (mut reader, headers, header_line) = open_csv(bytes, source)?;
    let layout = layout(&headers, source, header_line)?;
    let fields = headers.len();
    let mut grouping = Grouping::default();
    let body_start = reader.position().byte() as usize;
    match chunks(bytes, body_start, chunked_from, chunk_bytes) {
        None => {
            let mut record = csv::ByteRecord::new();
            let mut lines = LineCursor::new(1);
            while reader
                .read_byte_record(&mut record)
                .map_err(|e| csv_error(source, e))?
            {
                let line = record_line(&mut lines, bytes, &record, fields, source)?;
                grouping.add(parse_row(&record, &layout, source, line)?, &layout, source)?;
            }
        }
        Some(chunks) => {
            for batch in chunks.chunks(rayon::current_num_threads().max(1)) {
                let parsed: Vec<ParsedChunk> = batch
                    .par_iter()
                    .map(|c| parse_chunk(&bytes[c.start..c.end], c.lines_before, fields, &layout, source))
                    .collect();
                for ParsedChunk { names, rows, error } in parsed {
                    for r in rows {
                        let run = &names[r.run];
                        let scenario = r.scenario.map(|i| names[i].as_str());
                        grouping.add(Row { line: r.line, run, scenario, values: r.values }, &layout, source)?;
                    }
                    if let Some(e) = error {
                        return Err(e);
                    }
                }
            }
        }
    }
    let Grouping { mut runs, skipped, time_order, rows, .. } = grouping;
    if rows == 0 {
        return Err(CampaignError::at_line(
            source,
            header_line,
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

    /// Campaign texts for the chunked reader: valid ones (interleaved runs, rows out of
    /// time order, skipped rows, blank lines, CRLF, a BOM, no scenario column) and ones
    /// with an error in a late row (a field count, a number, a load, a scenario that
    /// changes, an empty name).
    fn chunking_cases() -> Vec<String> {
        let valid = [
            format!("{HEADER}a,s,0.1,-0.1,1000,1,0,-50\nb,s,0,0,1000,1,0,0\na,s,0,0,1000,1,0,1\n"),
            format!("{HEADER}a,s,0,0,1000,1,0,0\nb,s,0,0,1000,1,0,0\na,s,0.2,0,1000,1,0,0\nb,s,0.1,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\n\na,s,0.1,0,1000,1,0,7\nc,s,0,0,1000,1,0,0\n"),
            format!("{HEADER}a,s,0,0,1000,1,0,0\na,s,1,NaN,1000,1,0,0\na,s,2,0,1000,1,0,inf\na,s,3,0,1000,1,0,5\nb,t,0, 0 ,1000,1,1,0"),
            format!("\u{feff}{HEADER}a,s,0,0,1000,1,0,0\n\n\nb,s,0,0,1000,1,0,0\n").replace('\n', "\r\n"),
            "time_s,run,slip,load_N,speed_mps,wetness,force_N,extra\n0,1,0,25500,2.3333,0,0,x\n0,2,0,23000,1.3889,1,0,y\n0.1,1,0,25500,2.3333,0,0,x\n".to_string(),
        ];
        let body = "a,s,0,0,1000,1,0,0\nb,s,0,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\n";
        let errors = [
            format!("{HEADER}{body}a,s,0.2,0,1000,1,0\nb,s,1,0,1000,1,0,0\n"),
            format!("{HEADER}{body}a,s,0.2,0,1000,1,0,0,9\n"),
            format!("{HEADER}{body}a,s,0.2,x1,1000,1,0,0\nb,s,1,0,1000,1,0\n"),
            format!("{HEADER}{body}b,s,0.2,0,0,1,0,0\n"),
            format!("{HEADER}{body}b,t,0.2,0,1000,1,0,0\na,s,1,0,1000,1,0,x\n"),
            format!("{HEADER}{body}\n , s,0.2,0,1000,1,0,0\n"),
            format!("{HEADER}{body}b,s,0.2,0,1000,1,2,0\n").replace('\n', "\r\n"),
        ];
        valid.into_iter().chain(errors).collect()
    }

    /// A file parsed in chunks of whole lines, in parallel, gives the one-piece parse's
    /// campaign, or its error (the first in file order, at the same line), for every
    /// chunk size from one line per chunk to the whole file.
    #[test]
    fn chunked_parsing_gives_the_one_piece_result() {
        for text in chunking_cases() {
            let bytes = text.as_bytes();
            let whole = read_bytes_chunked(bytes, "c.csv", usize::MAX, 1);
            let stripped = bytes.strip_prefix(BOM).unwrap_or(bytes);
            let body_start = stripped.iter().position(|&b| b == b'\n').unwrap() + 1;
            assert!(chunks(stripped, body_start, 0, 1).is_some_and(|c| c.len() > 1), "{text:?} is split");
            for size in 1..=bytes.len() + 1 {
                assert_eq!(read_bytes_chunked(bytes, "c.csv", 0, size), whole, "{text:?} in chunks of {size} bytes");
            }
        }
        let errors = chunking_cases().iter().filter(|t| read_bytes_chunked(t.as_bytes(), "c.csv", 0, 1).is_err()).count();
        assert_eq!(errors, 7, "each of the error cases fails");
    }

    /// A quote (a quoted field may hold a line break) or a lone carriage return (a record
    /// end the line numbers do not count) keeps a file in one piece.
    #[test]
    fn quotes_and_lone_carriage_returns_keep_a_file_in_one_piece() {
        let split = |text: &str| chunks(text.as_bytes(), HEADER.len(), 0, 1).is_some();
        assert!(split(&format!("{HEADER}a,s,0,0,1000,1,0,0\r\na,s,1,0,1000,1,0,0\n")));
        assert!(!split(&format!("{HEADER}\"a\",s,0,0,1000,1,0,0\na,s,1,0,1000,1,0,0\n")));
        assert!(!split(&format!("{HEADER}a,s,0,0,1000,1,0,0\ra,s,1,0,1000,1,0,0\n")));
        assert!(!split(&format!("{HEADER}a,s,0,0,1000,1,0,0\na,s,1,0,1000,1,0,0\r")));
        // In the header too: its lone carriage return is a line the chunks would miss.
        let header_cr = format!("{}\r\r\n a ,t,0.1,0,1000,1,0,0\r\n", HEADER.trim_end());
        assert!(!split(&header_cr));
        assert_eq!(read_bytes_chunked(header_cr.as_bytes(), "c.csv", 0, 1).unwrap().runs[0].first_line, 3);
        assert!(chunks(format!("\"x\",{HEADER}a,s,0,0,1000,1,0,0\n").as_bytes(), HEADER.len() + 4, 0, 1).is_none());
        let quoted = format!("{HEADER}\"a\nb\",s,0,0,1000,1,0,0\n\"a\nb\",s,1,0,1000,1,0,0\n");
        let c = read_bytes_chunked(quoted.as_bytes(), "c.csv", 0, 1).unwrap();
        assert_eq!((c.runs.len(), c.runs[0].name.as_str(), c.runs[0].len()), (1, "a\nb", 2));
    }

    /// Errors and runs' first lines name the file's lines with CRLF line ends, blank
    /// lines and lone carriage returns alike (the csv reader's own count was one short
    /// with CRLF and skipped blank lines).
    #[test]
    fn lines_are_the_files_whatever_the_line_ends() {
        let rows = "a,s,0,0,1000,1,0,0\n\nb,s,0,0,1000,1,0,0\na,s,0.1,0,1000,1,0,0\nb,s,0.2,0,1000,1,2,0\n";
        for end in ["\n", "\r\n", "\r"] {
            let text = format!("{HEADER}{rows}").replace('\n', end);
            let e = read(&text).unwrap_err().to_string();
            assert!(e.starts_with("c.csv:6:7: column 'wetness'"), "{end:?}: {e}");
            let fine = text.replace(",2,0", ",1,0");
            let c = read(&fine).unwrap();
            assert_eq!([c.runs[0].first_line, c.runs[1].first_line], [2, 4], "{end:?}");
            let short = text.replace("b,s,0.2,0,1000,1,2,0", "b,s,0.2,0,1000,1,0");
            assert_eq!(read(&short).unwrap_err().to_string(), "c.csv:6: the row has 7 fields but the header has 8", "{end:?}");
        }
    }

    /// The header's errors name its line where blank lines come before it.
    #[test]
    fn header_errors_name_the_headers_line() {
        let e = read("\n\r\nrun,time_s,slip,load_N,wetness\na,0,0,1,0\n").unwrap_err().to_string();
        assert!(e.starts_with("c.csv:3: missing columns 'speed_mps', 'force_N'"), "{e}");
        let e = read("\n\nrun,run,time_s\n").unwrap_err().to_string();
        assert!(e.starts_with("c.csv:3:2: column 'run': appears more than once"), "{e}");
        assert_eq!(read(&format!("\n{HEADER}")).unwrap_err().to_string(), "c.csv:2: no data rows (the file has only a header)");
        let c = read(&format!("\n\n{HEADER}a,s,0,0,1000,1,0,0\n")).unwrap();
        assert_eq!(c.runs[0].first_line, 4);
    }
}
