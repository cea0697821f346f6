//! The `lookout` command: the GUI by default, and headless verbs (see `cli`).

mod cli;

use clap::Parser;

fn main() {
    // Rust ignores SIGPIPE, so a CSV piped into `head` would end in a panic from println!
    // once head has read enough; a Unix tool ends quietly there.
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition, before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    if let Err(e) = cli::Cli::parse().run() {
        eprintln!("lookout: {e:#}");
        std::process::exit(2);
    }
}
