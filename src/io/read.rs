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
        let p = dir.path().join("broken.npy");
        fs::write(&p, b"garbage").unwrap();
        let e = read_npy(&p).unwrap_err();
        assert!(matches!(e, Error::InvalidFile { .. }));
        assert!(e.to_string().contains("broken.npy"), "{e}");
        let missing = dir.path().join("missing.exr");
        let e = read_exr(&missing).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("missing.exr"), "{e}");
        let p = dir.path().join("broken.png");
        fs::write(&p, b"garbage").unwrap();
        assert!(read_png(&p).unwrap_err().to_string().contains("broken.png"));
    }
}
