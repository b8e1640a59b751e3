//! Helpers shared by the integration tests that load the packed FMU.

#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};

/// The packed FMU: `$QUALITYRAIL_FMU`, else `<target>/fmu/QualityRail.fmu` (where
/// `scripts/test.sh` packs it; `CARGO_TARGET_DIR` honoured). Panics with the remedy when
/// it is missing.
pub fn fmu_path() -> PathBuf {
    if let Ok(p) = std::env::var("QUALITYRAIL_FMU") {
        return p.into();
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let path = target.join("fmu").join("QualityRail.fmu");
    assert!(path.is_file(), "{} not found: run scripts/test.sh, which packs it first", path.display());
    path
}

/// `dir` as a `file://` URI (every byte outside the unreserved set and `/` percent-encoded),
/// as fmi2Instantiate's `fmuResourceLocation` expects it.
pub fn url_of(dir: &Path) -> String {
    let mut s = String::from("file://");
    for byte in dir.to_str().unwrap().bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => s.push(byte as char),
            _ => s.push_str(&format!("%{byte:02X}")),
        }
    }
    s
}
