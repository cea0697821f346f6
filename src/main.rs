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
        eprintln!("lookout: {}", said_once(&e));
        std::process::exit(2);
    }
}

/// The error and its causes, each once: many of Lookout's errors already say their cause
/// ("cannot read: No such file or directory"), and anyhow's chain would say it again.
fn said_once(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain().map(|c| c.to_string()) {
        if !text.contains(&cause) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&cause);
        }
    }
    text
}
