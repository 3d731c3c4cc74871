//! Reading a file whole and decoding it, with errors that name the file: what every reader of
//! [`crate::io`] shares.

use std::fs;
use std::path::Path;

use crate::error::{Error, Result};

/// Reads `path` and decodes it with `decode`, whose bare reason becomes [`Error::InvalidFile`]
/// naming the file; a file that cannot be read is [`Error::Io`].
pub(crate) fn read_file<T>(
    path: &Path,
    decode: impl FnOnce(&[u8]) -> std::result::Result<T, String>,
) -> Result<T> {
    let bytes = fs::read(path).map_err(|e| Error::io(path, e))?;
    decode(&bytes).map_err(|reason| Error::InvalidFile {
        path: path.to_path_buf(),
        reason,
    })
}

#[cfg(test)]
mod tests {
    use crate::error::Error;
    use crate::io::{read_exr, read_npy, read_png};
    use std::fs;

    #[test]
    fn reader_errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["broken.npy", "broken.png"] {
            fs::write(dir.path().join(name), b"garbage").unwrap();
        }
        let errors = [
            read_npy(&dir.path().join("broken.npy")).unwrap_err(),
            read_exr(&dir.path().join("missing.exr")).unwrap_err(),
            read_png(&dir.path().join("broken.png")).unwrap_err(),
        ];
        assert!(matches!(errors[0], Error::InvalidFile { .. }));
        assert!(matches!(errors[1], Error::Io { .. }));
        assert!(matches!(errors[2], Error::InvalidFile { .. }));
        for (e, name) in errors
            .iter()
            .zip(["broken.npy", "missing.exr", "broken.png"])
        {
            assert!(e.to_string().contains(name), "{e}");
        }
    }
}
