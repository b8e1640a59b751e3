//! The FMU archive: its layout ([`fmu_entries`]), the zip writer ([`write_zip`])
//! and the atomic file replacement ([`write_atomic`], [`write_fmu`]).
//!
//! The archive is reproducible: entries in a fixed order, deflate-compressed, all
//! with the zip epoch (1980-01-01) as timestamp and fixed Unix permissions.
//!
//! Atomicity: the archive is written to a temporary file in the destination's
//! directory (same file system), flushed and synced, and renamed over the
//! destination only when everything succeeded. On any error the temporary file is
//! removed (the `tempfile` crate deletes it on drop) and an existing destination
//! is left untouched.

use std::fs::File;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::platform::Platform;
use crate::{Error, Result};

/// One file inside the FMU.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// Path inside the archive, with `/` separators, e.g. `binaries/linux64/QualityRail.so`.
    pub name: String,
    /// File contents.
    pub data: Vec<u8>,
    /// Whether to mark the file executable (mode 0755 instead of 0644).
    pub executable: bool,
}

/// The FMU's platform folder for this build (`binaries/<platform>/`), e.g. `linux64`.
pub fn platform_folder() -> &'static str {
    Platform::host().folder()
}

/// File name extension of shared libraries on this platform.
pub fn shared_library_extension() -> &'static str {
    std::env::consts::DLL_EXTENSION
}

/// The archive path of the FMU binary for this machine's platform:
/// `binaries/<platform>/<modelIdentifier>.<ext>` (named after the modelIdentifier,
/// which is what importers look for).
pub fn binary_entry_name(model_identifier: &str) -> String {
    binary_entry_name_for(Platform::host(), model_identifier)
}

/// The archive path of the FMU binary for `platform`, e.g.
/// `binaries/win64/QualityRail.dll`.
pub fn binary_entry_name_for(platform: Platform, model_identifier: &str) -> String {
    format!("binaries/{}/{}.{}", platform.folder(), model_identifier, platform.library_extension())
}

/// The entries of an FMU with this machine's platform's binary, in archive
/// order: `modelDescription.xml`, the binary, `resources/<params_resource>`,
/// `documentation/index.html`.
pub fn fmu_entries(
    model_description: &str,
    model_identifier: &str,
    binary: Vec<u8>,
    params_resource: &str,
    params: Vec<u8>,
    documentation: &str,
) -> Vec<Entry> {
    fmu_entries_for(model_description, model_identifier, vec![(Platform::host(), binary)], params_resource, params, documentation)
}

/// Like [`fmu_entries`], with one binary per platform, in the order given (the
/// same platform twice is refused by [`write_zip`] as a duplicate name).
pub fn fmu_entries_for(
    model_description: &str,
    model_identifier: &str,
    binaries: Vec<(Platform, Vec<u8>)>,
    params_resource: &str,
    params: Vec<u8>,
    documentation: &str,
) -> Vec<Entry> {
    let mut entries =
        vec![Entry { name: "modelDescription.xml".into(), data: model_description.as_bytes().to_vec(), executable: false }];
    for (platform, data) in binaries {
        entries.push(Entry { name: binary_entry_name_for(platform, model_identifier), data, executable: true });
    }
    entries.push(Entry { name: format!("resources/{params_resource}"), data: params, executable: false });
    entries.push(Entry { name: "documentation/index.html".into(), data: documentation.as_bytes().to_vec(), executable: false });
    entries
}

/// Writes `entries` as a zip archive to `writer` and returns the writer.
/// Duplicate or unsafe names (absolute, `..`, backslashes) are rejected.
pub fn write_zip<W: Write + Seek>(writer: W, entries: &[Entry]) -> Result<W> {
    let mut seen = std::collections::HashSet::new();
    for e in entries {
        let bad = e.name.is_empty()
            || e.name.starts_with('/')
            || e.name.contains('\\')
            || e.name.split('/').any(|part| part.is_empty() || part == "." || part == "..");
        if bad || !seen.insert(e.name.as_str()) {
            return Err(Error::InvalidInterface(format!("bad or duplicate archive entry name {:?}", e.name)));
        }
    }
    let zip_err = |context: String| move |source| Error::Zip { context, source };
    let mut zip = ZipWriter::new(writer);
    for e in entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(if e.executable { 0o755 } else { 0o644 });
        zip.start_file(e.name.as_str(), options).map_err(zip_err(format!("adding {}", e.name)))?;
        zip.write_all(&e.data).map_err(|source| Error::io(format!("compressing {}", e.name), source))?;
    }
    zip.finish().map_err(zip_err("finishing the zip archive".into()))
}

/// Creates `dest` atomically: `write` fills a temporary file created next to
/// `dest`; only if it and the final flush/sync succeed is the file renamed to
/// `dest` (replacing an existing file). On error nothing is left behind: no
/// partial `dest`, no temporary file, and a previous `dest` is unchanged.
/// Returns the size of the written file. The parent directory must exist.
pub fn write_atomic<F>(dest: &Path, write: F) -> Result<u64>
where
    F: FnOnce(&mut File) -> Result<()>,
{
    write_atomic_checked(dest, write, |_| Ok(())).map(|(size, ())| size)
}

/// Like [`write_atomic`], but before the rename `check` is given the path of the
/// complete temporary file (e.g. to load the FMU back); if it fails, nothing is
/// renamed and the temporary file is removed. Returns the size and `check`'s value.
pub fn write_atomic_checked<F, C, T>(dest: &Path, write: F, check: C) -> Result<(u64, T)>
where
    F: FnOnce(&mut File) -> Result<()>,
    C: FnOnce(&Path) -> Result<T>,
{
    // Renaming over a device or a pipe (run as root, `--out /dev/null`) would replace
    // it with a regular file, and a zip archive cannot be streamed into one.
    if std::fs::metadata(dest).is_ok_and(|m| !m.is_file()) {
        return Err(Error::io(
            format!(
                "writing {}: it exists and is not a regular file (a directory, a device or a pipe); \
                 the archive is renamed into place when complete — give a file path",
                dest.display()
            ),
            std::io::ErrorKind::InvalidInput.into(),
        ));
    }
    let dir = match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = dest
        .file_name()
        .ok_or_else(|| Error::io(format!("writing {}", dest.display()), std::io::ErrorKind::InvalidInput.into()))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", file_name.to_string_lossy()))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|e| Error::io(format!("creating a temporary file in {}", dir.display()), e))?;
    write(tmp.as_file_mut())?;
    let tmp_path = tmp.path().to_path_buf();
    let file = tmp.as_file_mut();
    file.flush().map_err(|e| Error::io(format!("writing {}", tmp_path.display()), e))?;
    file.sync_all().map_err(|e| Error::io(format!("syncing {}", tmp_path.display()), e))?;
    let size = file.metadata().map_err(|e| Error::io(format!("reading {}", tmp_path.display()), e))?.len();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&tmp_path, std::fs::Permissions::from_mode(0o644))
            .map_err(|e| Error::io(format!("setting permissions of {}", tmp_path.display()), e))?;
    }
    let checked = check(&tmp_path)?;
    // On failure `persist` hands the temporary file back inside the error; dropping
    // it deletes it.
    tmp.persist(dest).map_err(|e| Error::io(format!("renaming the temporary file to {}", dest.display()), e.error))?;
    Ok((size, checked))
}

/// Writes the FMU archive of `entries` to `dest` atomically (see [`write_atomic`]).
pub fn write_fmu(dest: &Path, entries: &[Entry]) -> Result<u64> {
    write_atomic(dest, |file| write_zip(file, entries).map(|_| ()))
}

/// Writes the FMU archive of `entries` to `dest` atomically, renaming it into
/// place only if `check` (given the complete temporary archive) succeeds.
pub fn write_fmu_checked<T>(dest: &Path, entries: &[Entry], check: impl FnOnce(&Path) -> Result<T>) -> Result<(u64, T)> {
    write_atomic_checked(dest, |file| write_zip(file, entries).map(|_| ()), check)
}
