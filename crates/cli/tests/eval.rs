//! `qualityrail eval`: results against the model's own API, column handling, and the
//! behaviour on malformed input (message, no output file left behind).

mod common;

use common::*;
use qualityrail_model::{Model, Operating};
use std::path::Path;

fn op(slip: f64, load_n: f64, speed_mps: f64, wetness: f64) -> Operating {
    Operating {
        slip,
        load_n,
        speed_mps,
        wetness,
    }
}

fn column(headers: &[String], name: &str) -> usize {
    headers
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn run_eval(params: &Path, input: &Path, output: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "eval".as_ref(),
        "--params".as_ref(),
        params.as_os_str(),
        "--input".as_ref(),
        input.as_os_str(),
        "--output".as_ref(),
        output.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    qualityrail(args)
}

#[test]
fn steady_matches_model_and_keeps_extra_columns() {
    let dir = scratch("steady");
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    // Columns in an unusual order, with extra columns (one quoted, with a comma).
    std::fs::write(
        &input,
        "id,wetness,note,speed_mps,load_N,slip\n\
         1,0,plain,2.3333,18500,0\n\
         2,0,\"braking, dry\",2.3333,18500,-0.05\n\
         3,0, spaced ,4.5,25500,-0.15\n\
         4,1,wet,2.3333,30500,-1\n\
         5,0.5,half,1.0,25500,0.3\n\
         6,1,,8.0,20000,0.12\n\
         7,0,x,2.3333,25500,-1.2\n",
    )
    .unwrap();
    let out = run_eval(&default_params_path(), &input, &output, &[]);
    assert!(out.status.success(), "eval failed: {}", stderr(&out));

    let model = Model::new(default_params()).unwrap();
    let (in_headers, in_rows) = read_csv(&input);
    let (headers, rows) = read_csv(&output);
    let mut expected_headers = in_headers.clone();
    expected_headers.push("force_N".into());
    assert_eq!(headers, expected_headers);
    assert_eq!(rows.len(), in_rows.len());
    let f = column(&headers, "force_N");
    let mut nonzero = 0;
    for (row, in_row) in rows.iter().zip(&in_rows) {
        assert_eq!(
            &row[..f],
            &in_row[..],
            "input columns must be kept verbatim"
        );
        let num = |name: &str| row[column(&headers, name)].trim().parse::<f64>().unwrap();
        let expected = model
            .steady(&op(
                num("slip"),
                num("load_N"),
                num("speed_mps"),
                num("wetness"),
            ))
            .force_n;
        let got: f64 = row[f].parse().unwrap();
        assert_eq!(
            got, expected,
            "row {}: force must equal Model::steady exactly",
            row[0]
        );
        if got != 0.0 {
            nonzero += 1;
        }
    }
    assert!(nonzero >= 5, "the table should give mostly non-zero forces");
    // Braking slip gives a braking (negative) force.
    assert!(rows[1][f].parse::<f64>().unwrap() < 0.0);
    assert!(rows[4][f].parse::<f64>().unwrap() > 0.0);
}

/// One row of a transient test table.
#[derive(Clone, Debug)]
struct Row {
    id: usize,
    run: &'static str,
    time: f64,
    op: Operating,
}

fn transient_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    // Run "a": a braking ramp, dry, irregular steps.
    let mut t = 0.0;
    for k in 0..14 {
        let slip = -0.3 * (k as f64 / 13.0).min(1.0);
        rows.push(Row {
            id: 0,
            run: "a",
            time: t,
            op: op(slip, 25500.0, 2.3333, 0.0),
        });
        t += if k % 3 == 0 { 0.02 } else { 0.05 };
    }
    // Run "b": a traction step and release, wet, with a duplicated time stamp.
    let times = [0.0, 0.04, 0.08, 0.08, 0.12, 0.2, 0.3, 0.31, 0.5, 0.7];
    let slips = [0.0, 0.2, 0.2, 0.25, 0.25, 0.25, 0.0, 0.0, -0.1, -0.1];
    for (time, slip) in times.iter().zip(slips) {
        rows.push(Row {
            id: 0,
            run: "b",
            time: *time,
            op: op(slip, 18500.0, 4.0, 1.0),
        });
    }
    // Run "c": a single row.
    rows.push(Row {
        id: 0,
        run: "c",
        time: 3.0,
        op: op(-0.1, 30500.0, 2.0, 0.5),
    });
    rows
}

/// The documented integration, written out independently: group by run, order by
/// (time, file position), first row = initial_state, then advance with the previous
/// row's inputs held over the step and output at the current row.
fn hand_rolled(model: &Model, file_rows: &[Row]) -> Vec<f64> {
    let mut forces = vec![f64::NAN; file_rows.len()];
    let mut run_names: Vec<&str> = file_rows.iter().map(|r| r.run).collect();
    run_names.sort();
    run_names.dedup();
    for name in run_names {
        let mut order: Vec<usize> = (0..file_rows.len())
            .filter(|&i| file_rows[i].run == name)
            .collect();
        order.sort_by(|&a, &b| {
            file_rows[a]
                .time
                .partial_cmp(&file_rows[b].time)
                .unwrap()
                .then(a.cmp(&b))
        });
        let mut state = model.initial_state(&file_rows[order[0]].op);
        forces[order[0]] = model.output(&state, &file_rows[order[0]].op).force_n;
        for k in 1..order.len() {
            let (prev, cur) = (&file_rows[order[k - 1]], &file_rows[order[k]]);
            let h = cur.time - prev.time;
            if h > 0.0 {
                model.advance(&mut state, &prev.op, h);
            }
            forces[order[k]] = model.output(&state, &cur.op).force_n;
        }
    }
    forces
}

fn write_transient_csv(path: &Path, rows: &[Row]) {
    let mut text = String::from("id,time_s,slip,run,load_N,speed_mps,wetness\n");
    for r in rows {
        text.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.id, r.time, r.op.slip, r.run, r.op.load_n, r.op.speed_mps, r.op.wetness
        ));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn transient_integrates_per_run_with_zero_order_hold() {
    let dir = scratch("transient");
    let mut params = default_params();
    set_coefficient(&mut params, "relaxation_length_m", 0.5);
    let params_path = write_params(&dir, "relax.toml", &params);
    let model = Model::new(params).unwrap();

    // Interleave the runs and shuffle the rows in time (a fixed permutation).
    let ordered = transient_rows();
    let n = ordered.len();
    assert!(
        n % 7 != 0,
        "7 must not divide {n} for this to be a permutation"
    );
    let mut rows: Vec<Row> = (0..n).map(|i| ordered[(i * 7 + 3) % n].clone()).collect();
    for (i, r) in rows.iter_mut().enumerate() {
        r.id = i;
    }
    let times_a: Vec<f64> = rows
        .iter()
        .filter(|r| r.run == "a")
        .map(|r| r.time)
        .collect();
    assert!(
        times_a.windows(2).any(|w| w[1] < w[0]),
        "rows must be out of time order"
    );
    assert!(
        rows.windows(2).any(|w| w[0].run != w[1].run),
        "runs must be interleaved"
    );

    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    write_transient_csv(&input, &rows);
    let out = run_eval(&params_path, &input, &output, &[]);
    assert!(out.status.success(), "eval failed: {}", stderr(&out));
    // The shuffle is reported (the sentence itself: the unit test of `time_order_note`).
    assert!(stderr(&out).contains("note: "), "{}", stderr(&out));
    assert!(stderr(&out).contains("runs are not in time order in the file: "), "{}", stderr(&out));

    let expected = hand_rolled(&model, &rows);
    let (headers, out_rows) = read_csv(&output);
    let f = column(&headers, "force_N");
    let id = column(&headers, "id");
    assert_eq!(out_rows.len(), n);
    let mut max_lag = 0.0f64;
    for (i, row) in out_rows.iter().enumerate() {
        assert_eq!(row[id], i.to_string(), "rows must stay in input order");
        let got: f64 = row[f].parse().unwrap();
        assert_eq!(got, expected[i], "row {i} ({:?})", rows[i]);
        max_lag = max_lag.max((got - model.steady(&rows[i].op).force_n).abs());
    }
    // The relaxation must matter here, or the test would not test the integration.
    assert!(
        max_lag > 100.0,
        "transient and steady differ by only {max_lag} N"
    );

    // The same runs in time order, one file each, give the same forces: runs are
    // independent of each other and of the row order.
    for name in ["a", "b"] {
        let run_rows: Vec<Row> = ordered.iter().filter(|r| r.run == name).cloned().collect();
        let single_in = dir.join(format!("{name}.csv"));
        let single_out = dir.join(format!("{name}-out.csv"));
        write_transient_csv(&single_in, &run_rows);
        let out = run_eval(&params_path, &single_in, &single_out, &[]);
        assert!(out.status.success());
        // In time order: no note for "a"; "b" repeats the time stamp 0.08 (line 5).
        let note = "note: ".to_string() + &single_in.display().to_string() + ": 1 run is not in time order in the file: 'b' (1 row at the latest time above); the first at line 5 (time_s 0.08 after 0.08 above)";
        match name {
            "a" => assert!(!stderr(&out).contains("time order"), "{}", stderr(&out)),
            _ => assert!(stderr(&out).contains(&note), "{note:?} not in {}", stderr(&out)),
        }
        let (h, r) = read_csv(&single_out);
        let single: Vec<f64> = r
            .iter()
            .map(|row| row[column(&h, "force_N")].parse().unwrap())
            .collect();
        assert_eq!(single, hand_rolled(&model, &run_rows));
    }

    // --steady ignores run/time_s.
    let steady_out = dir.join("steady.csv");
    assert!(run_eval(&params_path, &input, &steady_out, &["--steady"])
        .status
        .success());
    let (h, r) = read_csv(&steady_out);
    for (row, input_row) in r.iter().zip(&rows) {
        let got: f64 = row[column(&h, "force_N")].parse().unwrap();
        assert_eq!(got, model.steady(&input_row.op).force_n);
    }
}

#[test]
fn relaxation_zero_transient_equals_steady() {
    let dir = scratch("transient-zero");
    let mut params = default_params();
    set_coefficient(&mut params, "relaxation_length_m", 0.0);
    let params_path = write_params(&dir, "norelax.toml", &params);
    let model = Model::new(params).unwrap();
    let rows = transient_rows();
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    write_transient_csv(&input, &rows);
    assert!(run_eval(&params_path, &input, &output, &[])
        .status
        .success());
    let (h, r) = read_csv(&output);
    for (row, input_row) in r.iter().zip(&rows) {
        let got: f64 = row[column(&h, "force_N")].parse().unwrap();
        assert_eq!(got, model.steady(&input_row.op).force_n);
    }
}

/// Runs eval on `csv` and checks that it fails with a message containing `expected`,
/// leaving no output file (and no temporary file) behind.
fn assert_rejected(test: &str, csv: &[u8], expected: &str) {
    let dir = scratch(test);
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, csv).unwrap();
    let out = run_eval(&default_params_path(), &input, &output, &[]);
    let message = stderr(&out);
    assert!(!out.status.success(), "{test}: eval should fail");
    assert_eq!(out.status.code(), Some(1), "{test}: {message}");
    assert!(
        message.contains(expected),
        "{test}: expected {expected:?} in {message:?}"
    );
    assert_eq!(
        files_in(&dir),
        vec!["in.csv".to_string()],
        "{test}: files left behind"
    );
}

const HEADER: &str = "slip,load_N,speed_mps,wetness\n";

fn with_header(body: &str) -> Vec<u8> {
    format!("{HEADER}{body}").into_bytes()
}

#[test]
fn missing_column_is_named() {
    assert_rejected(
        "missing-column",
        b"slip,load_N,speed_mps\n0.1,20000,2\n",
        "in.csv:1: missing column 'wetness'",
    );
    assert_rejected(
        "missing-columns",
        b"slip,speed\n0.1,2\n",
        "missing columns 'load_N', 'speed_mps', 'wetness'",
    );
}

#[test]
fn text_in_a_number_is_located() {
    assert_rejected(
        "text-in-number",
        &with_header("0.1,20000,2,0\n0.1,20 kN,2,0\n"),
        "in.csv:3: column 'load_N': \"20 kN\" is not a number",
    );
    assert_rejected(
        "decimal-comma",
        &with_header("\"0,1\",20000,2,0\n"),
        "in.csv:2: column 'slip': \"0,1\" is not a number",
    );
    assert_rejected(
        "empty-field",
        &with_header("0.1,20000,,0\n"),
        "in.csv:2: column 'speed_mps': empty field",
    );
}

#[test]
fn non_finite_values_are_rejected() {
    for (name, text) in [
        ("inf", "inf"),
        ("nan", "NaN"),
        ("overflow", "1e999"),
        ("neg-inf", "-infinity"),
    ] {
        assert_rejected(
            &format!("non-finite-{name}"),
            &with_header(&format!("0.1,20000,2,0\n0.2,20000,2,0\n{text},20000,2,0\n")),
            &format!("in.csv:4: column 'slip': \"{text}\" is not a finite number"),
        );
    }
    assert_rejected(
        "non-finite-time",
        b"run,time_s,slip,load_N,speed_mps,wetness\n1,0,0.1,20000,2,0\n1,NaN,0.1,20000,2,0\n",
        "in.csv:3: column 'time_s': \"NaN\" is not a finite number",
    );
}

#[test]
fn empty_and_truncated_files_are_rejected() {
    assert_rejected("empty", b"", "in.csv: empty file");
    assert_rejected("blank", b"\n\n", "in.csv: empty file");
    assert_rejected("header-only", HEADER.as_bytes(), "in.csv: no data rows");
    assert_rejected(
        "ragged",
        &with_header("0.1,20000,2,0\n0.1,20000\n"),
        "in.csv:3: row has 2 fields but the header has 4",
    );
    assert_rejected(
        "time-text",
        b"run,time_s,slip,load_N,speed_mps,wetness\n1,0,0.1,20000,2,0\n1,later,0.1,20000,2,0\n",
        "in.csv:3: column 'time_s': \"later\" is not a number",
    );
    assert_rejected(
        "force-present",
        b"slip,load_N,speed_mps,wetness,force_N\n0.1,20000,2,0,5\n",
        "already has a column 'force_N'",
    );
    assert_rejected(
        "duplicate-column",
        b"slip,load_N,speed_mps,wetness,slip\n0.1,20000,2,0,0.2\n",
        "column 'slip' appears more than once",
    );
}

#[test]
fn failure_keeps_an_existing_output_untouched() {
    let dir = scratch("keep-old-output");
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, with_header("0.1,20000,2,0\n0.1,x,2,0\n")).unwrap();
    std::fs::write(&output, "previous result\n").unwrap();
    let out = run_eval(&default_params_path(), &input, &output, &[]);
    assert!(!out.status.success());
    assert_eq!(
        std::fs::read_to_string(&output).unwrap(),
        "previous result\n"
    );
    assert_eq!(
        files_in(&dir),
        vec!["in.csv".to_string(), "out.csv".to_string()]
    );
}

#[test]
fn missing_files_are_reported() {
    let dir = scratch("missing-files");
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, with_header("0.1,20000,2,0\n")).unwrap();
    let out = run_eval(&dir.join("nope.toml"), &input, &output, &[]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("nope.toml"), "{}", stderr(&out));
    let out = run_eval(&default_params_path(), &dir.join("nope.csv"), &output, &[]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("nope.csv: cannot read input file"),
        "{}",
        stderr(&out)
    );
    assert!(!output.exists());
}

#[test]
fn help_documents_the_time_integration() {
    let out = qualityrail(["eval", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for phrase in [
        "zero-order hold",
        "initial_state(op_0)",
        "advance(state, op_(k-1), h)",
        "time_s",
    ] {
        assert!(help.contains(phrase), "help lacks {phrase:?}:\n{help}");
    }
}
