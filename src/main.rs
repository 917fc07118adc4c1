use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = deltaspace::cli::Cli::parse();
    match deltaspace::commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(err.exit_code())
        }
    }
}
