//! Decoding `fmuResourceLocation` (an RFC 3986 `file` URI) to a local directory.
//!
//! Accepted forms, as masters write them in practice:
//! * `file:/dir`, `file:///dir`, `file:////dir` (extra slashes are collapsed on
//!   POSIX; on Windows `file:////server/share` is a UNC path),
//! * `file://localhost/dir`, and on Windows `file://server/share` (UNC),
//! * Windows drive letters: `file:///C:/dir`, `file:/C:/dir`,
//! * percent-encoding of any byte, including UTF-8 multi-byte sequences (`%C3%BC`),
//!   as well as raw non-ASCII bytes and spaces that a master did not encode,
//! * a plain path without a scheme (`/dir`, `C:\dir`), taken literally.
//!
//! A query or fragment (`?…`, `#…`) is ignored. Other schemes (`http:` …) are errors.

use std::fmt;
use std::path::PathBuf;

/// Why a resource location could not be turned into a local path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResourceUriError(pub String);

impl fmt::Display for ResourceUriError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ResourceUriError {}

/// Path conventions of the target platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Flavor {
    /// `/`-separated paths; on Windows only the tests use it.
    #[cfg_attr(windows, allow(dead_code))]
    Posix,
    /// Drive-letter paths: `/C:/dir` (or `/C|/dir`) becomes `C:/dir`.
    Windows,
}

#[cfg(windows)]
const NATIVE: Flavor = Flavor::Windows;
#[cfg(not(windows))]
const NATIVE: Flavor = Flavor::Posix;

/// Decode `fmuResourceLocation` (raw bytes of the C string) to a local path.
pub fn to_path(location: &[u8]) -> Result<PathBuf, ResourceUriError> {
    let bytes = decode(location, NATIVE)?;
    bytes_to_path(bytes)
}

#[cfg(unix)]
fn bytes_to_path(bytes: Vec<u8>) -> Result<PathBuf, ResourceUriError> {
    use std::os::unix::ffi::OsStringExt;
    Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn bytes_to_path(bytes: Vec<u8>) -> Result<PathBuf, ResourceUriError> {
    String::from_utf8(bytes).map(PathBuf::from).map_err(|_| {
        ResourceUriError("resource location is not valid UTF-8 after percent-decoding".into())
    })
}

/// Length of the URI scheme (without the `:`), if `s` starts with one. A single
/// letter is a Windows drive, not a scheme.
fn scheme_len(s: &[u8]) -> Option<usize> {
    let colon = s.iter().position(|&b| b == b':')?;
    let scheme = &s[..colon];
    let valid = scheme.len() >= 2
        && scheme[0].is_ascii_alphabetic()
        && scheme
            .iter()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'+' | b'-' | b'.'));
    valid.then_some(colon)
}

fn hex(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'a'..=b'f' => Some(b - b'a' + 10),
        b'A'..=b'F' => Some(b - b'A' + 10),
        _ => None,
    }
}

/// Percent-decode `s` byte-wise.
fn percent_decode(s: &[u8]) -> Result<Vec<u8>, ResourceUriError> {
    let mut out = Vec::with_capacity(s.len());
    let mut i = 0;
    while i < s.len() {
        if s[i] == b'%' {
            let pair = s
                .get(i + 1..i + 3)
                .and_then(|p| Some(hex(p[0])? << 4 | hex(p[1])?));
            match pair {
                Some(b) => out.push(b),
                None => {
                    let shown = String::from_utf8_lossy(&s[i..s.len().min(i + 3)]).into_owned();
                    return Err(ResourceUriError(format!(
                        "invalid percent-encoding \"{shown}\" in resource location"
                    )));
                }
            }
            i += 3;
        } else {
            out.push(s[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// `/C:/x` or `/C|/x` → `C:/x` (Windows drive letter after the URI's root slash).
fn strip_drive_slash(path: &[u8]) -> &[u8] {
    match path {
        [b'/', d, b':' | b'|', rest @ ..]
            if d.is_ascii_alphabetic() && (rest.is_empty() || rest[0] == b'/') =>
        {
            &path[1..]
        }
        _ => path,
    }
}

fn decode(location: &[u8], flavor: Flavor) -> Result<Vec<u8>, ResourceUriError> {
    if location.is_empty() {
        return Err(ResourceUriError("resource location is empty".into()));
    }
    let Some(colon) = scheme_len(location) else {
        // A plain path; taken literally (a '%' may be part of a file name).
        return Ok(location.to_vec());
    };
    let scheme = &location[..colon];
    if !scheme.eq_ignore_ascii_case(b"file") {
        return Err(ResourceUriError(format!(
            "unsupported scheme \"{}\" in resource location (only file: URIs are local)",
            String::from_utf8_lossy(scheme)
        )));
    }
    let mut rest = &location[colon + 1..];
    if let Some(end) = rest.iter().position(|&b| b == b'?' || b == b'#') {
        rest = &rest[..end];
    }

    // Authority: `file://host/path`. Four or more slashes mean an empty authority
    // followed by a path that itself starts with slashes (UNC on Windows).
    let mut unc_host: Option<Vec<u8>> = None;
    let path: &[u8] = if let Some(after) = rest.strip_prefix(b"//") {
        if after.starts_with(b"/") {
            after
        } else {
            let end = after.iter().position(|&b| b == b'/').unwrap_or(after.len());
            let host = percent_decode(&after[..end])?;
            let path = &after[end..];
            if !host.is_empty() && !host.eq_ignore_ascii_case(b"localhost") {
                if flavor == Flavor::Windows {
                    unc_host = Some(host);
                } else {
                    return Err(ResourceUriError(format!(
                        "resource location names the remote host \"{}\"",
                        String::from_utf8_lossy(&host)
                    )));
                }
            }
            path
        }
    } else {
        rest
    };

    let mut decoded = percent_decode(path)?;
    if let Some(host) = unc_host {
        let mut unc = b"//".to_vec();
        unc.extend_from_slice(&host);
        unc.extend_from_slice(&decoded);
        decoded = unc;
    } else {
        match flavor {
            Flavor::Posix => {
                // `//dir` and `///dir` are `/dir` on POSIX systems.
                let slashes = decoded.iter().take_while(|&&b| b == b'/').count();
                if slashes > 1 {
                    decoded.drain(..slashes - 1);
                }
            }
            Flavor::Windows => {
                let stripped = strip_drive_slash(&decoded);
                if stripped.len() != decoded.len() {
                    decoded = stripped.to_vec();
                    if decoded[1] == b'|' {
                        decoded[1] = b':';
                    }
                }
            }
        }
    }
    if decoded.is_empty() {
        return Err(ResourceUriError(
            "resource location has an empty path".into(),
        ));
    }
    Ok(decoded)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn posix(s: &str) -> Result<String, ResourceUriError> {
        decode(s.as_bytes(), Flavor::Posix).map(|b| String::from_utf8(b).unwrap())
    }

    fn windows(s: &str) -> Result<String, ResourceUriError> {
        decode(s.as_bytes(), Flavor::Windows).map(|b| String::from_utf8(b).unwrap())
    }

    #[test]
    fn slash_variants() {
        assert_eq!(
            posix("file:/tmp/fmu/resources").unwrap(),
            "/tmp/fmu/resources"
        );
        assert_eq!(
            posix("file:///tmp/fmu/resources/").unwrap(),
            "/tmp/fmu/resources/"
        );
        assert_eq!(
            posix("file:////tmp/fmu/resources").unwrap(),
            "/tmp/fmu/resources"
        );
        assert_eq!(posix("file://localhost/tmp/fmu").unwrap(), "/tmp/fmu");
        assert_eq!(posix("file://LOCALHOST/tmp/fmu").unwrap(), "/tmp/fmu");
        assert_eq!(posix("FILE:///tmp/x").unwrap(), "/tmp/x");
    }

    #[test]
    fn percent_encoding() {
        assert_eq!(
            posix("file:///tmp/my%20fmu/res").unwrap(),
            "/tmp/my fmu/res"
        );
        assert_eq!(
            posix("file:///tmp/M%C3%BCller/%E2%82%AC").unwrap(),
            "/tmp/Müller/€"
        );
        assert_eq!(
            posix("file:///tmp/%e6%97%a5%e6%9c%ac").unwrap(),
            "/tmp/日本"
        );
        assert_eq!(posix("file:///tmp/100%25").unwrap(), "/tmp/100%");
        assert_eq!(posix("file:///tmp/%F0%9F%9A%82").unwrap(), "/tmp/🚂");
    }

    #[test]
    fn unencoded_spaces_and_non_ascii_are_accepted() {
        assert_eq!(
            posix("file:///tmp/my fmu/Müller").unwrap(),
            "/tmp/my fmu/Müller"
        );
    }

    #[test]
    fn invalid_percent_encoding() {
        assert!(posix("file:///tmp/%G1").unwrap_err().0.contains("%G1"));
        assert!(posix("file:///tmp/%4").is_err());
        assert!(posix("file:///tmp/%").is_err());
    }

    #[test]
    fn plain_paths_are_literal() {
        assert_eq!(posix("/tmp/fmu/resources").unwrap(), "/tmp/fmu/resources");
        assert_eq!(posix("/tmp/100%25").unwrap(), "/tmp/100%25");
        assert_eq!(posix("relative/dir").unwrap(), "relative/dir");
        assert_eq!(windows(r"C:\fmu\resources").unwrap(), r"C:\fmu\resources");
    }

    #[test]
    fn query_and_fragment_are_ignored() {
        assert_eq!(posix("file:///tmp/x?a=b").unwrap(), "/tmp/x");
        assert_eq!(posix("file:///tmp/x#frag").unwrap(), "/tmp/x");
    }

    #[test]
    fn rejected() {
        assert!(posix("").is_err());
        assert!(posix("http://example.org/x")
            .unwrap_err()
            .0
            .contains("http"));
        assert!(posix("file://server/share")
            .unwrap_err()
            .0
            .contains("server"));
        assert!(posix("file://").is_err());
        assert!(posix("file:").is_err());
    }

    #[test]
    fn windows_forms() {
        assert_eq!(windows("file:///C:/Temp/fmu").unwrap(), "C:/Temp/fmu");
        assert_eq!(windows("file:/C:/Temp/fmu").unwrap(), "C:/Temp/fmu");
        assert_eq!(windows("file://localhost/D:/x%20y").unwrap(), "D:/x y");
        assert_eq!(windows("file:///C|/Temp").unwrap(), "C:/Temp");
        assert_eq!(
            windows("file://server/share/fmu").unwrap(),
            "//server/share/fmu"
        );
        assert_eq!(
            windows("file:////server/share/fmu").unwrap(),
            "//server/share/fmu"
        );
    }

    #[test]
    fn native_path() {
        #[cfg(unix)]
        {
            assert_eq!(
                to_path(b"file:///tmp/a%20b").unwrap(),
                PathBuf::from("/tmp/a b")
            );
            // Invalid UTF-8 is still a valid POSIX path.
            use std::os::unix::ffi::OsStrExt;
            let p = to_path(b"file:///tmp/%FF").unwrap();
            assert_eq!(p.as_os_str().as_bytes(), b"/tmp/\xFF");
        }
    }
}
