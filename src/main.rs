//! The `lookout` command: the GUI by default, and headless verbs (see `cli`).

mod cli;

use clap::Parser;

fn main() {
    if let Err(e) = cli::Cli::parse().run() {
        eprintln!("lookout: {e:#}");
        std::process::exit(2);
    }
}
