//! Spawning the `tuvcast` binary from a test on the driver the test itself runs on.
//!
//! A test binary started through `scripts/with-mesa26.sh` runs on sid's unpacked loader and
//! glibc; a child it spawns directly would start on the host's loader, where the sid driver
//! named by `VK_ICD_FILENAMES` does not load, and find no adapter. The script therefore names
//! itself in [`SPAWN_THROUGH`], and [`tuvcast`] starts the CLI through it: the child runs on
//! the same Mesa 26 as its parent, never on another driver. Elsewhere the variable is unset and
//! the binary is started as it is.

use std::process::Command;

/// The environment variable naming a runner that starts a program on the test's own driver
/// (set by scripts/with-mesa26.sh to itself).
pub const SPAWN_THROUGH: &str = "TUVCAST_SPAWN_THROUGH";

/// A command that runs the `tuvcast` binary of this build, through [`SPAWN_THROUGH`]'s runner
/// where one is set.
pub fn tuvcast() -> Command {
    let bin = env!("CARGO_BIN_EXE_tuvcast");
    match std::env::var_os(SPAWN_THROUGH) {
        Some(runner) if !runner.is_empty() => {
            let mut c = Command::new(runner);
            c.arg(bin);
            c
        }
        _ => Command::new(bin),
    }
}
