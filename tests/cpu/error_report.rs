//! [`tuvcast::error::report`]: an error and its sources, each said once, and tuvcast's own
//! variants that hold a source do not also print it.

use std::error::Error as _;
use std::fmt;

use tuvcast::error::report;
use tuvcast::Error;

/// A third-party error that breaks the convention: it prints its source and returns it.
#[derive(Debug)]
struct Both(std::io::Error);

impl fmt::Display for Both {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "opening: {}", self.0)
    }
}

impl std::error::Error for Both {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

fn os_not_found() -> std::io::Error {
    std::fs::metadata("/no/such/tuvcast/file").unwrap_err()
}

#[test]
fn a_missing_file_reads_the_os_error_once() {
    let os = os_not_found().to_string();
    let err =
        tuvcast::load(std::path::Path::new("/no/such/x.glb"), &Default::default()).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    // The variant's own message names the file, its source is the OS error: printed once.
    assert_eq!(err.to_string(), "/no/such/x.glb: cannot read file");
    assert_eq!(err.source().map(|s| s.to_string()), Some(os.clone()));
    assert_eq!(
        report(&err),
        format!("/no/such/x.glb: cannot read file: {os}")
    );
}

#[test]
fn a_source_already_printed_is_not_repeated() {
    let os = os_not_found().to_string();
    let both = Both(os_not_found());
    assert_eq!(report(&both), format!("opening: {os}"));
    // Under a context that keeps the convention (as anyhow's `context` does in the CLI).
    let wrapped = Context("loading the scene", both);
    assert_eq!(
        report(&wrapped),
        format!("loading the scene: opening: {os}")
    );
}

/// A context that prints only itself and returns the rest as its source.
#[derive(Debug)]
struct Context(&'static str, Both);

impl fmt::Display for Context {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

impl std::error::Error for Context {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.1)
    }
}
