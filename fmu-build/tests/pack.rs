//! The FMU archive layout and the atomic write: success, reproducibility, and
//! every failure leaving neither a partial FMU nor a temporary file behind.

use std::io::{Read, Write};
use std::path::Path;

use fmu_build::pack::{binary_entry_name, fmu_entries, write_atomic, write_fmu, Entry};
use fmu_build::Error;

fn entries() -> Vec<Entry> {
    fmu_entries("<xml/>", "Model_X", vec![0x7f, b'E', b'L', b'F', 1, 2, 3], "parameters.toml", b"a = 1\n".to_vec(), "<html/>")
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn writes_the_fmu_layout() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    let size = write_fmu(&dest, &entries()).unwrap();
    assert_eq!(size, std::fs::metadata(&dest).unwrap().len());
    assert_eq!(listing(dir.path()), ["M.fmu"], "no temporary file left");

    let mut zip = zip::ZipArchive::new(std::fs::File::open(&dest).unwrap()).unwrap();
    let names: Vec<String> = zip.file_names().map(String::from).collect();
    assert_eq!(
        names,
        ["modelDescription.xml", "binaries/linux64/Model_X.so", "resources/parameters.toml", "documentation/index.html"]
    );
    assert_eq!(binary_entry_name("Model_X"), "binaries/linux64/Model_X.so");
    let mut read = |name: &str| {
        let mut f = zip.by_name(name).unwrap();
        let mut v = Vec::new();
        f.read_to_end(&mut v).unwrap();
        (v, f.unix_mode())
    };
    assert_eq!(read("modelDescription.xml").0, b"<xml/>");
    assert_eq!(read("resources/parameters.toml").0, b"a = 1\n");
    let (so, mode) = read("binaries/linux64/Model_X.so");
    assert_eq!(so, [0x7f, b'E', b'L', b'F', 1, 2, 3]);
    assert_eq!(mode.map(|m| m & 0o777), Some(0o755));
}

#[test]
fn archive_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    write_fmu(&dir.path().join("a.fmu"), &entries()).unwrap();
    write_fmu(&dir.path().join("b.fmu"), &entries()).unwrap();
    assert_eq!(std::fs::read(dir.path().join("a.fmu")).unwrap(), std::fs::read(dir.path().join("b.fmu")).unwrap());
}

#[test]
fn replaces_an_existing_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    std::fs::write(&dest, b"old").unwrap();
    write_fmu(&dest, &entries()).unwrap();
    assert!(zip::ZipArchive::new(std::fs::File::open(&dest).unwrap()).is_ok());
    assert_eq!(listing(dir.path()), ["M.fmu"]);
}

fn injected_failure(f: &mut std::fs::File) -> fmu_build::Result<()> {
    f.write_all(b"partial archive bytes").unwrap();
    Err(Error::io("injected failure", std::io::Error::other("boom")))
}

#[test]
fn injected_failure_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    let err = write_atomic(&dest, injected_failure).unwrap_err();
    assert!(err.to_string().contains("boom"));
    assert!(!dest.exists());
    assert!(listing(dir.path()).is_empty(), "left behind: {:?}", listing(dir.path()));
}

#[test]
fn injected_failure_keeps_the_previous_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    std::fs::write(&dest, b"previous good FMU").unwrap();
    write_atomic(&dest, injected_failure).unwrap_err();
    assert_eq!(std::fs::read(&dest).unwrap(), b"previous good FMU");
    assert_eq!(listing(dir.path()), ["M.fmu"]);
}

/// A target that is not a regular file (a named pipe here, `/dev/null` run as root) is
/// refused and left as it is: renaming the archive over it would replace it.
#[cfg(unix)]
#[test]
fn a_target_that_is_not_a_regular_file_is_refused_and_kept() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let pipe = dir.path().join("M.fmu");
    let made = std::process::Command::new("mkfifo").arg(&pipe).status().unwrap();
    assert!(made.success());
    let err = write_fmu(&pipe, &entries()).unwrap_err().to_string();
    assert!(err.contains("is not a regular file"), "{err}");
    assert!(std::fs::symlink_metadata(&pipe).unwrap().file_type().is_fifo());
    assert_eq!(listing(dir.path()), ["M.fmu"]);
}

#[test]
fn failure_inside_the_zip_writer_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    let mut bad = entries();
    bad.push(Entry { name: "../escape".into(), data: vec![], executable: false });
    assert!(write_fmu(&dest, &bad).is_err());
    let mut dup = entries();
    dup.push(dup[0].clone());
    assert!(write_fmu(&dest, &dup).is_err());
    assert!(listing(dir.path()).is_empty(), "left behind: {:?}", listing(dir.path()));
}

#[test]
fn destination_that_is_a_directory_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("M.fmu");
    std::fs::create_dir(&dest).unwrap();
    std::fs::write(dest.join("keep"), b"x").unwrap();
    let err = write_fmu(&dest, &entries()).unwrap_err();
    assert!(err.to_string().contains("it exists and is not a regular file"), "{err}");
    assert_eq!(listing(dir.path()), ["M.fmu"], "temporary file left behind");
    assert_eq!(listing(&dest), ["keep"]);
}

#[test]
fn missing_destination_directory_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("no/such/dir/M.fmu");
    let err = write_fmu(&dest, &entries()).unwrap_err();
    assert!(err.to_string().contains("temporary file"), "{err}");
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn binaries_of_several_platforms_are_packed_side_by_side() {
    use fmu_build::pack::{binary_entry_name_for, fmu_entries_for};
    use fmu_build::platform::Platform;
    let binaries = vec![(Platform::Linux64, b"\x7fELF".to_vec()), (Platform::Win64, b"MZ".to_vec())];
    let entries = fmu_entries_for("<xml/>", "Model_X", binaries, "parameters.toml", b"a = 1\n".to_vec(), "<html/>");
    let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/linux64/Model_X.so",
            "binaries/win64/Model_X.dll",
            "resources/parameters.toml",
            "documentation/index.html"
        ]
    );
    assert!(entries[1].executable && entries[2].executable);
    assert_eq!(binary_entry_name_for(Platform::Darwin64, "M"), "binaries/darwin64/M.dylib");
    let dir = tempfile::tempdir().unwrap();
    write_fmu(&dir.path().join("M.fmu"), &entries).unwrap();

    // The same platform twice is two entries with one name: refused, nothing written.
    let twice = vec![(Platform::Win64, vec![1]), (Platform::Win64, vec![2])];
    let dup = fmu_entries_for("<xml/>", "Model_X", twice, "parameters.toml", vec![], "<html/>");
    assert!(write_fmu(&dir.path().join("D.fmu"), &dup).is_err());
    assert!(!dir.path().join("D.fmu").exists());
}
