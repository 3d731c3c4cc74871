//! The integration tests of the `tuvcast` binary end to end (`render`, `rays`, `diff`, output
//! files and their source ids, exit codes, no half-written output, the docs' generated tables),
//! in one binary. They spawn
//! the CLI as a child process, so they are apart from the in-process library tests in
//! `tests/cpu` and `tests/gpu`.

#[path = "../common/mod.rs"]
mod common;

mod atomic_output;
mod cli;
mod cli_diff;
mod docs_tables;
mod error_messages;
mod outputs;
mod query;
mod rays_queries;
mod source_ids;
mod views;
