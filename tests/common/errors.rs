//! Naming `tuvcast::Error` variants in test expectations.

use std::path::Path;

use tuvcast::Error;

/// How a file is expected to fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fail {
    Io,
    InvalidGltf,
    BadScene,
    /// A buffer URI that cannot be resolved (missing file, bad data URI).
    Buffer,
    /// A required extension tuvcast does not implement, by name.
    Unsupported(&'static str),
}

/// The variant's name, for messages.
pub fn kind(e: &Error) -> &'static str {
    match e {
        Error::Io { .. } => "Io",
        Error::InvalidGltf { .. } => "InvalidGltf",
        Error::BadScene { .. } => "BadScene",
        Error::Buffer { .. } => "Buffer",
        Error::UnsupportedExtension { .. } => "UnsupportedExtension",
        Error::LimitExceeded { .. } => "LimitExceeded",
        Error::NotFound(_) => "NotFound",
        Error::InvalidArgument(_) => "InvalidArgument",
        _ => "another variant",
    }
}

/// Checks that `err` is the `want`ed kind and that its message names `path`. Returns a
/// description of the mismatch, if any.
pub fn check(path: &Path, err: &Error, want: Fail) -> Result<(), String> {
    let ok = match (want, err) {
        (Fail::Io, Error::Io { .. }) => true,
        (Fail::InvalidGltf, Error::InvalidGltf { .. }) => true,
        (Fail::BadScene, Error::BadScene { .. }) => true,
        (Fail::Buffer, Error::Buffer { .. }) => true,
        (Fail::Unsupported(name), Error::UnsupportedExtension { extension, .. }) => {
            extension == name
        }
        _ => false,
    };
    if !ok {
        return Err(format!(
            "{}: expected {want:?}, got {} ({err})",
            path.display(),
            kind(err)
        ));
    }
    let msg = err.to_string();
    if !msg.contains(&path.display().to_string()) {
        return Err(format!(
            "{}: the message does not name the file: {msg}",
            path.display()
        ));
    }
    Ok(())
}
