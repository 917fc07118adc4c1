//! The `deltaspace` command line (DESIGN §4, layer 4): clap arguments, one library call per
//! command, printing. Only this layer knows flag names and exit codes.

mod args;
mod cli;
mod commands;
mod errors;
mod progress;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // Like other Unix filters: `deltaspace ik --input F.csv | head` ends quietly when the
    // reader closes the pipe, instead of panicking in println!.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    fixed_mmap_threshold();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // clap quotes a refused value whole; help and version are not errors.
            let text = err.render().to_string();
            let text = if err.use_stderr() {
                errors::bounded(&text)
            } else {
                text
            };
            if err.use_stderr() {
                eprint!("{text}");
            } else {
                print!("{text}");
            }
            return ExitCode::from(err.exit_code() as u8);
        }
    };
    match cli.command.run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", errors::bounded(&err.to_string()));
            ExitCode::from(err.exit_code())
        }
    }
}

/// Allocations of 4 MiB and more come from their own mappings, whatever was freed before.
/// glibc raises its mmap threshold each time it frees a mapped block (up to 32 MiB), after
/// which large blocks come from the heap and stay resident once freed: after `map --mesh`
/// had freed its mesh buffers, the figures' peak grew by 160 MiB over the memory estimate
/// (tests/memory.rs). A fixed threshold keeps the behaviour the estimate assumes.
fn fixed_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes the allocator's policy for later allocations; it is
    // called before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 4 << 20);
    }
}
