//! Writing a campaign CSV file (format: [`crate::format`]).
//!
//! Columns in the order `run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N`, one
//! row per sample, runs one after the other, lines ending in `\n`. Numbers have fixed
//! decimal places, so equal campaigns give byte-identical files: time 0.1 ms (4
//! decimals), slip 10⁻⁶, force 0.1 N; load, speed and wetness (constant within a rig
//! run) are written with the shortest text that reads back exactly.

use std::io::{self, Write};

use crate::format::{Campaign, WRITTEN_COLUMNS};

/// Writes `campaign` as CSV to `out` (buffer it: it makes many small writes).
pub fn write_campaign(out: &mut dyn Write, campaign: &Campaign) -> io::Result<()> {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    writer.write_record(WRITTEN_COLUMNS)?;
    let mut fields: [String; 8] = Default::default();
    for run in &campaign.runs {
        fields[0].clone_from(&run.name);
        fields[1].clone_from(&run.scenario);
        for i in 0..run.len() {
            use std::fmt::Write as _;
            for f in &mut fields[2..] {
                f.clear();
            }
            let _ = write!(fields[2], "{:.4}", run.time_s[i]);
            let _ = write!(fields[3], "{:.6}", run.slip[i]);
            let _ = write!(fields[4], "{}", run.load_n[i]);
            let _ = write!(fields[5], "{}", run.speed_mps[i]);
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
    use crate::format::{Run, Sample};
    use crate::read::read_bytes;

    #[test]
    fn round_trip() {
        let mut run = Run::new("dry_1/brake1", "dry, odd \"name\"");
        for i in 0..3 {
            run.push(Sample {
                time_s: i as f64 * 0.002,
                slip: -0.1234567 * i as f64,
                load_n: 25_500.0,
                speed_mps: 8.4 / 3.6,
                wetness: 0.0,
                force_n: -1234.56 * i as f64,
            });
        }
        let campaign = Campaign {
            source: "mem".into(),
            runs: vec![run],
            scenario_column: true,
            ..Default::default()
        };
        let mut out = Vec::new();
        write_campaign(&mut out, &campaign).unwrap();
        let text = String::from_utf8(out.clone()).unwrap();
        assert!(text.starts_with("run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\n"));
        assert!(text.contains("dry_1/brake1,\"dry, odd \"\"name\"\"\",0.0020,-0.123457,25500,2.3333333333333335,0,-1234.6\n"), "{text}");
        let back = read_bytes(&out, "mem").unwrap();
        let r = &back.runs[0];
        assert_eq!(r.scenario, "dry, odd \"name\"");
        assert_eq!(r.speed_mps[2], 8.4 / 3.6);
        assert!((r.slip[2] + 0.246913).abs() < 1e-12);
        assert!((r.force_n[2] + 2469.1).abs() < 1e-9);
    }
}
