// NOTE (io branch): a minimal front end so that `tuvcast diff` can be tested end to end; the
// lead's main.rs replaces this on merge (keep `mod cli { pub mod diff; }` and the Diff arm).
mod cli {
    pub mod diff;
}

use clap::{Parser, Subcommand};

/// tuvcast: GPU ray caster (glTF → depth, barycentric and triangle-id images).
#[derive(Parser, Debug)]
#[command(name = "tuvcast", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    Diff(cli::diff::DiffArgs),
}

fn main() {
    let cli = Cli::parse();
    let code = match &cli.command {
        Command::Diff(args) => cli::diff::run(args),
    };
    std::process::exit(match code {
        Ok(c) => c,
        Err(e) => {
            eprintln!("tuvcast: error: {e:#}");
            2
        }
    });
}
