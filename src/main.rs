//! The `elbow-effort` binary: wiring only — parse the command line, start tracing, run the
//! service or a subcommand, print what it answers and exit with its code. The service is
//! `elbow_effort::http::serve`; offline commands are `elbow_effort::cli`.
//!
//! Depends on: `cli`, `config` (the command line) and `http` (the service).

use std::io::IsTerminal;
use std::process::ExitCode;

use clap::Parser;

use elbow_effort::cli;
use elbow_effort::config::{Cli, Command, LogFormat, ServeConfig};
use elbow_effort::http;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Serve(config) => return serve(&config),
        Command::Effort(args) => cli::effort(&args),
        Command::Batch(args) => cli::batch(&args),
        Command::Limits(args) => cli::limits(&args),
        Command::Capacity(args) => cli::capacity(&args),
        Command::Fit(args) => cli::fit(&args),
        Command::Openapi => Ok(http::openapi_yaml()),
        Command::Healthcheck(args) => cli::healthcheck(&args),
        Command::Verify(args) => cli::verify(&args),
        Command::Sweep(args) => cli::sweep(&args),
        Command::Compare(args) => cli::compare(&args),
        Command::Solve(args) => cli::solve(&args),
    };
    match outcome {
        Ok(text) => {
            if !text.is_empty() {
                println!("{text}");
            }
            ExitCode::SUCCESS
        }
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(err.exit_code())
        }
    }
}

fn serve(config: &ServeConfig) -> ExitCode {
    init_tracing(config.log_format);
    let settings = match config.service_settings() {
        Ok(settings) => settings,
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::FAILURE;
        }
    };
    match http::serve::serve(settings) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::FAILURE
        }
    }
}

fn init_tracing(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,tower_http=info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal());
    match format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().init(),
    }
}
