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
    let cli = deltaspace::cli::Cli::parse();
    match deltaspace::commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(err.exit_code())
        }
    }
}
