//! Atomic file output: write everything to a temporary file beside the target, flush and
//! sync it, then rename it over the target. A failure (or a panic) at any point before the
//! rename removes the temporary file and leaves the target as it was: no half-written
//! output, and no output at all when there was none before.

use anyhow::{Context, Result};
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Removes the temporary file on drop unless it has been renamed into place.
struct TempGuard {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// The temporary file used for `target`: a hidden name in the same directory (so the
/// final rename stays on one file system), made unique by the process id.
fn temp_path_for(target: &Path) -> Result<PathBuf> {
    let name = target
        .file_name()
        .with_context(|| format!("{}: not a file name", target.display()))?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".tmp-{}", std::process::id()));
    Ok(target.with_file_name(temp_name))
}

/// Writes `target` atomically: `fill` writes the whole content into the given writer;
/// only if it and the flush succeed is the result renamed to `target`. A target that
/// exists and is not a regular file (a device such as `/dev/null`, a named pipe) is
/// written directly: renaming over it would replace the device with a file.
pub fn write_atomically<F>(target: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    if fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        let file = fs::OpenOptions::new()
            .write(true)
            .open(target)
            .with_context(|| format!("{}: cannot open for writing", target.display()))?;
        let mut writer = BufWriter::new(file);
        fill(&mut writer)?;
        return writer
            .flush()
            .with_context(|| format!("{}: cannot write output", target.display()));
    }
    let temp = temp_path_for(target)?;
    let file = File::create(&temp)
        .with_context(|| format!("{}: cannot create output file", target.display()))?;
    let mut guard = TempGuard {
        path: temp.clone(),
        armed: true,
    };
    let mut writer = BufWriter::new(file);
    fill(&mut writer)?;
    let file = writer
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("{}: cannot write output file", target.display()))?;
    file.sync_all()
        .with_context(|| format!("{}: cannot write output file", target.display()))?;
    drop(file);
    fs::rename(&temp, target).with_context(|| {
        format!(
            "{}: cannot move the finished output into place",
            target.display()
        )
    })?;
    guard.armed = false;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A target that is not a regular file is written in place: `--out /dev/null` had
    /// renamed a temporary file over the device (as root), leaving a regular file that
    /// later reads of /dev/null returned the written text from. Checked on a named pipe,
    /// which a failure cannot harm.
    #[cfg(unix)]
    #[test]
    fn a_named_pipe_target_is_written_in_place() {
        use std::io::Read;
        use std::os::unix::fs::FileTypeExt;
        let dir = std::env::temp_dir().join(format!("qr-atomic-fifo-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("out.csv");
        let _ = fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            return; // no mkfifo here
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                let mut text = String::new();
                File::open(&fifo).unwrap().read_to_string(&mut text).unwrap();
                text
            })
        };
        write_atomically(&fifo, |w| Ok(w.write_all(b"through the pipe")?)).unwrap();
        // Checked before joining: had the pipe been replaced, its reader would wait forever.
        assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the pipe was replaced");
        assert_eq!(reader.join().unwrap(), "through the pipe");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn failure_leaves_no_file_and_no_temp() {
        let dir = std::env::temp_dir().join(format!("qr-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.csv");
        let err = write_atomically(&target, |w| {
            w.write_all(b"partial")?;
            anyhow::bail!("boom")
        });
        assert!(err.is_err());
        assert!(!target.exists());
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            0,
            "temporary file left behind"
        );

        write_atomically(&target, |w| Ok(w.write_all(b"whole")?)).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"whole");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
