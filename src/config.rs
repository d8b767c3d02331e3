//! Command-line and environment configuration (clap). Every flag of `serve` is also an
//! environment variable `ELBOW_EFFORT_*`; `--help` lists both.

use std::net::IpAddr;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(
    name = "elbow-effort",
    version,
    about = "Elbow muscle efforts for a load at the wrist: HTTP service, FE engine and CLI"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the HTTP service.
    Serve(ServeConfig),
    /// Answer one effort query offline (the same answer as GET /effort).
    Effort(EffortArgs),
    /// Print a dataset's fitted curves the way the paper's Table 3 lays them out.
    Fit(FitArgs),
    /// Print the OpenAPI document (the committed openapi.yaml is this output).
    Openapi,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    Text,
    Json,
}

#[derive(Debug, Clone, Args)]
pub struct ServeConfig {
    /// Address to listen on (loopback by default; 0.0.0.0 inside a container).
    #[arg(long, env = "ELBOW_EFFORT_BIND", default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// TCP port (0 picks a free one and logs it).
    #[arg(long, env = "ELBOW_EFFORT_PORT", default_value_t = 8080)]
    pub port: u16,
    /// Where the service keeps what it computes (caches, jobs).
    #[arg(long, env = "ELBOW_EFFORT_DATA_DIR", default_value = "./data")]
    pub data_dir: PathBuf,
    /// Log line format on stderr.
    #[arg(long, env = "ELBOW_EFFORT_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
}

#[derive(Debug, Clone, Args)]
pub struct EffortArgs {
    /// Muscle id, alias, or group (flexors, extensors, all).
    #[arg(long)]
    pub muscle: String,
    /// Aperture angle in degrees (180 = fully extended).
    #[arg(long)]
    pub angle: f64,
    /// External vertical wrist load in N.
    #[arg(long, conflicts_with = "mass_kg", required_unless_present = "mass_kg")]
    pub load: Option<f64>,
    /// The load as a mass in kg.
    #[arg(long)]
    pub mass_kg: Option<f64>,
    /// Dataset id (default: the best one available).
    #[arg(long)]
    pub dataset: Option<String>,
    /// curve (Eq. 4 × W/150) or surface (Eq. 12).
    #[arg(long, default_value = "curve")]
    pub method: String,
    /// Do not add the forearm's weight: `load` already is the equivalent wrist load.
    #[arg(long)]
    pub no_forearm: bool,
    /// Evaluate outside the dataset's angle range.
    #[arg(long)]
    pub extrapolate: bool,
    /// Print the JSON the API returns instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// Dataset id.
    #[arg(long, default_value = "paper")]
    pub dataset: String,
    /// Print the coefficients JSON the API returns instead of the table.
    #[arg(long)]
    pub json: bool,
}
