//! Command-line and environment configuration (clap). Every flag of `serve` is also an
//! environment variable `ELBOW_EFFORT_*`; `--help` lists both. An edge beside `cli`: clap types
//! only, turned into the service's settings (`http::serve::ServiceSettings`, `HttpPolicy`) here
//! and into the application's inputs by `cli`. Depends on: `http` for those two types and the
//! API keys, `app::batch` for the default body limit of the batch route, and
//! `dataset::segments_cache` for the default size of the cache of condensed segments.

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
    /// Answer many effort questions offline (the same answers as POST /effort/batch): points as
    /// CSV (header muscle,angle,load; optional id, flexion_deg, mass_kg) or as the route's JSON
    /// body on stdin, one CSV row per point × muscle on stdout.
    Batch(BatchArgs),
    /// The angle ranges where a muscle stays within an effort limit at a load (GET /limits).
    Limits(LimitsArgs),
    /// The largest wrist load at an angle within an effort limit (GET /capacity).
    Capacity(CapacityArgs),
    /// Print a dataset's fitted curves the way the paper's Table 3 lays them out.
    Fit(FitArgs),
    /// Run the FE sweep (angles × both load cases) offline, with a progress bar, and write it
    /// in the fixture format.
    Sweep(SweepArgs),
    /// Print our FE sweep beside the paper's Table 2 (forces and lengths, Markdown), as
    /// docs/MODEL.md quotes it.
    Compare(CompareArgs),
    /// Run the FE verification manual (patch tests, bars, cantilever, RBE2, equilibrium, …)
    /// against closed-form answers; exit non-zero if any case fails.
    Verify(VerifyArgs),
    /// Run one FE solve in the foreground with a progress bar (the same engine as POST /solve).
    Solve(SolveArgs),
    /// Print the OpenAPI document (the committed openapi.yaml is this output).
    Openapi,
    /// Exit 0 when the service answers /healthz with 200 (a container HEALTHCHECK without a shell).
    Healthcheck(HealthcheckArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    Text,
    Json,
}

/// What one `serve` process does (`--role`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RoleArg {
    /// Answer HTTP and run jobs (one process is the whole service).
    All,
    /// Answer HTTP and submit jobs, run none (workers elsewhere share the store).
    Api,
    /// Run jobs; serve only /healthz, /readyz and /metrics.
    Worker,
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
    /// Longest a request may take, in seconds, before it is answered 503 (above the 60 s that a
    /// job's `?wait=` may ask for).
    #[arg(long, env = "ELBOW_EFFORT_REQUEST_TIMEOUT_SECS", default_value_t = 90)]
    pub request_timeout_secs: u64,
    /// Largest request body accepted, in bytes (413 beyond).
    #[arg(long, env = "ELBOW_EFFORT_BODY_LIMIT_BYTES", default_value_t = 1 << 20)]
    pub body_limit_bytes: usize,
    /// Largest body of POST /effort/batch, in bytes (413 beyond); the default, 32 000 000, is
    /// 100 000 points × 320 bytes (the route's point limit × a generous point).
    #[arg(long, env = "ELBOW_EFFORT_BATCH_BODY_LIMIT_BYTES", default_value_t = crate::app::batch::BATCH_BODY_LIMIT_BYTES)]
    pub batch_body_limit_bytes: usize,
    /// Requests served at once; beyond it new requests are shed with 503 and Retry-After.
    #[arg(long, env = "ELBOW_EFFORT_CONCURRENCY_LIMIT", default_value_t = 1024)]
    pub concurrency_limit: usize,
    /// Origins allowed by CORS, comma-separated ("*" for any); none by default.
    #[arg(long, env = "ELBOW_EFFORT_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,
    /// Seconds from the first SIGTERM/SIGINT to the exit: the drain delay, in-flight requests
    /// and the jobs' checkpoints all fit in it. Under Kubernetes' default 30 s; `docker stop`
    /// waits only 10 s unless told more (`-t 25`, compose `stop_grace_period`).
    #[arg(
        long,
        alias = "shutdown-grace",
        env = "ELBOW_EFFORT_SHUTDOWN_GRACE_SECS",
        default_value_t = 20
    )]
    pub shutdown_grace_secs: u64,
    /// Seconds after the stop signal during which the socket still accepts while /readyz
    /// answers 503, so a load balancer stops routing here first (within the grace period).
    #[arg(long, env = "ELBOW_EFFORT_DRAIN_DELAY_SECS", default_value_t = 5)]
    pub drain_delay_secs: u64,
    /// FE job worker threads (default: one per core minus one, at least one).
    #[arg(long, env = "ELBOW_EFFORT_WORKERS")]
    pub workers: Option<usize>,
    /// Most jobs waiting at once; beyond it submissions get 503 with Retry-After.
    #[arg(long, env = "ELBOW_EFFORT_QUEUE_CAPACITY", default_value_t = 64)]
    pub queue_capacity: usize,
    /// Longest one FE job may run, seconds, before it is failed.
    #[arg(long, env = "ELBOW_EFFORT_JOB_TIME_LIMIT_SECS", default_value_t = 3600)]
    pub job_time_limit_secs: u64,
    /// Memory one FE job may use, GiB; requests estimated above it (too small h) get 422.
    #[arg(long, env = "ELBOW_EFFORT_JOB_MEMORY_GIB", default_value_t = 12.0)]
    pub job_memory_gib: f64,
    /// Memory all the FE job workers of this process may use at once, GiB (default: the value of
    /// --job-memory-gib): a job starts only when its estimate fits beside the running jobs'
    /// (it waits in the stage "waiting for memory"); one estimated above it gets 422.
    #[arg(long, env = "ELBOW_EFFORT_JOB_MEMORY_BUDGET")]
    pub job_memory_budget: Option<f64>,
    /// Models whose condensed FE segments are kept in memory for `method=fe` and immediate
    /// `/solve`s (least recently used dropped beyond it; each about 5 kB, docs/PERFORMANCE.md);
    /// dropped ones are read back from the data dir.
    #[arg(long, env = "ELBOW_EFFORT_FE_CACHE_ENTRIES", default_value_t = crate::dataset::segments_cache::DEFAULT_CAPACITY as u64, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub fe_cache_entries: u64,
    /// A PostgreSQL job store shared by every replica (`postgres://user:password@host:port/db`);
    /// without it, jobs live in SQLite under --data-dir, for this process alone.
    #[arg(long, env = "ELBOW_EFFORT_DATABASE_URL", hide_env_values = true)]
    pub database_url: Option<String>,
    /// With --database-url: seconds a running job's claim lasts without renewal (renewed three
    /// times per lease); a replica that dies loses its jobs to the others after about this long.
    #[arg(long, env = "ELBOW_EFFORT_JOB_LEASE_SECS", default_value_t = 30.0)]
    pub job_lease_secs: f64,
    /// What this process does: all (HTTP and jobs), api (HTTP, submits jobs, runs none) or
    /// worker (runs jobs; serves only /healthz, /readyz, /metrics).
    #[arg(long, env = "ELBOW_EFFORT_ROLE", value_enum, default_value_t = RoleArg::All)]
    pub role: RoleArg,
    /// An effort-only replica: no job store at all; the job routes answer 404 problems that
    /// say jobs are disabled here.
    #[arg(long, env = "ELBOW_EFFORT_NO_JOBS", conflicts_with = "role")]
    pub no_jobs: bool,
    /// A file of API keys, one per line (`#` comments, blank lines allowed): the job routes
    /// then need `Authorization: Bearer <key>` or `X-Api-Key: <key>` (401 without).
    #[arg(long, env = "ELBOW_EFFORT_API_KEYS_FILE")]
    pub api_keys_file: Option<PathBuf>,
    /// API keys, comma-separated (prefer the environment variable to the flag: a flag shows in
    /// `ps`); added to those of --api-keys-file.
    #[arg(long, env = "ELBOW_EFFORT_API_KEYS", hide_env_values = true)]
    pub api_keys: Option<String>,
    /// With API keys: protect every API route, not only the job routes (/healthz, /readyz and
    /// /metrics stay open for probes and scrapers).
    #[arg(long, env = "ELBOW_EFFORT_PROTECT_ALL")]
    pub protect_all: bool,
}

impl ServeConfig {
    /// What the service runs with; an error when the API keys cannot be read.
    pub fn service_settings(
        &self,
    ) -> Result<crate::http::serve::ServiceSettings, crate::http::auth::ApiKeysError> {
        Ok(crate::http::serve::ServiceSettings {
            bind: self.bind,
            port: self.port,
            data_dir: self.data_dir.clone(),
            workers: self.workers,
            queue_capacity: self.queue_capacity,
            job_time_limit: std::time::Duration::from_secs(self.job_time_limit_secs),
            job_memory_gib: self.job_memory_gib,
            job_memory_budget_gib: self.job_memory_budget,
            fe_cache_entries: self.fe_cache_entries as usize,
            shutdown_grace: std::time::Duration::from_secs(self.shutdown_grace_secs),
            database_url: self.database_url.clone(),
            // At least a second: leases are renewed a third of a lease apart, over the network.
            job_lease: std::time::Duration::from_secs_f64(self.job_lease_secs.clamp(1.0, 86_400.0)),
            drain_delay: std::time::Duration::from_secs(self.drain_delay_secs),
            role: match (self.no_jobs, self.role) {
                (true, _) => crate::http::serve::Role::EffortOnly,
                (false, RoleArg::All) => crate::http::serve::Role::All,
                (false, RoleArg::Api) => crate::http::serve::Role::Api,
                (false, RoleArg::Worker) => crate::http::serve::Role::Worker,
            },
            policy: self.http_policy()?,
        })
    }

    pub fn http_policy(&self) -> Result<crate::http::HttpPolicy, crate::http::auth::ApiKeysError> {
        Ok(crate::http::HttpPolicy {
            request_timeout: std::time::Duration::from_secs(self.request_timeout_secs),
            body_limit_bytes: self.body_limit_bytes,
            batch_body_limit_bytes: self.batch_body_limit_bytes,
            concurrency_limit: self.concurrency_limit.max(1),
            cors_origins: self
                .cors_origins
                .iter()
                .map(|o| o.trim().to_string())
                .filter(|o| !o.is_empty())
                .collect(),
            auth: self.auth_policy()?,
        })
    }

    /// The keys of the file and of the variable together; `None` when neither is given.
    fn auth_policy(
        &self,
    ) -> Result<Option<crate::http::auth::AuthPolicy>, crate::http::auth::ApiKeysError> {
        use crate::http::auth::ApiKeys;
        let mut keys = match &self.api_keys_file {
            Some(path) => Some(ApiKeys::read(path)?),
            None => None,
        };
        if let Some(text) = &self.api_keys {
            let given = ApiKeys::parse(text, "ELBOW_EFFORT_API_KEYS")?;
            keys = Some(match keys {
                Some(from_file) => from_file.and(given),
                None => given,
            });
        }
        Ok(keys.map(|keys| crate::http::auth::AuthPolicy {
            keys,
            protect_all: self.protect_all,
        }))
    }
}

#[derive(Debug, Clone, Args)]
pub struct HealthcheckArgs {
    /// URL to probe; by default /healthz on the port the service would listen on.
    #[arg(long)]
    pub url: Option<String>,
    /// Port of the default URL.
    #[arg(long, env = "ELBOW_EFFORT_PORT", default_value_t = 8080)]
    pub port: u16,
    /// Seconds to wait for the answer.
    #[arg(long, default_value_t = 3)]
    pub timeout_secs: u64,
}

#[derive(Debug, Clone, Args)]
pub struct EffortArgs {
    /// Muscle id, alias, or group (flexors, extensors, all).
    #[arg(long)]
    pub muscle: String,
    /// Aperture angle in degrees (180 = fully extended); exactly one of --angle and
    /// --flexion-deg.
    #[arg(long, allow_negative_numbers = true)]
    pub angle: Option<f64>,
    /// The angle as OpenSim's flexion in degrees (0 = extended): 180 − aperture.
    #[arg(long, allow_negative_numbers = true)]
    pub flexion_deg: Option<f64>,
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
    /// How the moment is shared: fe (the FE sweep's rod forces), rigid (rods on rigid bones)
    /// or static_optimization (minimise Σ (F/Fmax)², F ≤ Fmax).
    #[arg(long, default_value = "fe")]
    pub sharing: String,
    /// Muscles left out of the sharing, comma-separated (rigid and static_optimization only).
    #[arg(long)]
    pub without: Option<String>,
    /// Print the JSON the API returns instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// Dataset id (default: the best one available).
    #[arg(long)]
    pub dataset: Option<String>,
    /// curve (Eq. 4 × W/150) or surface (Eq. 12); default curve.
    #[arg(long)]
    pub method: Option<String>,
    /// Do not add the forearm's weight: every load already is the equivalent wrist load.
    #[arg(long)]
    pub no_forearm: bool,
    /// Evaluate outside the dataset's angle range.
    #[arg(long)]
    pub extrapolate: bool,
    /// How the moment is shared: fe (default), rigid or static_optimization.
    #[arg(long)]
    pub sharing: Option<String>,
    /// Muscles left out of the sharing, comma-separated (rigid and static_optimization only).
    #[arg(long)]
    pub without: Option<String>,
    /// Read the points from this file instead of stdin.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Print JSON, {"results": [...]} as the API answers it (a point's error as
    /// {"error": {"parameter", "detail"}}), instead of CSV.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct LimitsArgs {
    /// Muscle id, alias, or group (flexors, extensors, all).
    #[arg(long)]
    pub muscle: String,
    /// External vertical wrist load in N.
    #[arg(long, conflicts_with = "mass_kg", required_unless_present = "mass_kg")]
    pub load: Option<f64>,
    /// The load as a mass in kg.
    #[arg(long)]
    pub mass_kg: Option<f64>,
    /// The effort limit in N; exactly one of --max-effort and --max-utilization.
    #[arg(long)]
    pub max_effort: Option<f64>,
    /// The limit as a fraction (0, 1] of each muscle's Fmax.
    #[arg(long)]
    pub max_utilization: Option<f64>,
    /// Dataset id (default: the best one available).
    #[arg(long)]
    pub dataset: Option<String>,
    /// curve (Eq. 4 × W/150) or surface (Eq. 12).
    #[arg(long, default_value = "curve")]
    pub method: String,
    /// Do not add the forearm's weight: `load` already is the equivalent wrist load.
    #[arg(long)]
    pub no_forearm: bool,
    /// Search 0–180° instead of the dataset's angle range.
    #[arg(long)]
    pub extrapolate: bool,
    /// How the moment is shared: fe (the FE sweep's rod forces), rigid (rods on rigid bones)
    /// or static_optimization (minimise Σ (F/Fmax)², F ≤ Fmax).
    #[arg(long, default_value = "fe")]
    pub sharing: String,
    /// Muscles left out of the sharing, comma-separated (rigid and static_optimization only).
    #[arg(long)]
    pub without: Option<String>,
    /// Print the JSON the API returns instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct CapacityArgs {
    /// Muscle id, alias, or group (flexors, extensors, all).
    #[arg(long)]
    pub muscle: String,
    /// Aperture angle in degrees; exactly one of --angle and --flexion-deg.
    #[arg(long, allow_negative_numbers = true)]
    pub angle: Option<f64>,
    /// The angle as OpenSim's flexion in degrees (0 = extended).
    #[arg(long, allow_negative_numbers = true)]
    pub flexion_deg: Option<f64>,
    /// The effort limit in N (default: each muscle's Fmax).
    #[arg(long)]
    pub max_effort: Option<f64>,
    /// The limit as a fraction (0, 1] of each muscle's Fmax (default 1).
    #[arg(long)]
    pub max_utilization: Option<f64>,
    /// Dataset id (default: the best one available).
    #[arg(long)]
    pub dataset: Option<String>,
    /// curve (Eq. 4 × W/150) or surface (Eq. 12).
    #[arg(long, default_value = "curve")]
    pub method: String,
    /// Do not add the forearm's weight.
    #[arg(long)]
    pub no_forearm: bool,
    /// Allow an angle outside the dataset's range.
    #[arg(long)]
    pub extrapolate: bool,
    /// How the moment is shared: fe (the FE sweep's rod forces), rigid (rods on rigid bones)
    /// or static_optimization (minimise Σ (F/Fmax)², F ≤ Fmax).
    #[arg(long, default_value = "fe")]
    pub sharing: String,
    /// Muscles left out of the sharing, comma-separated (rigid and static_optimization only).
    #[arg(long)]
    pub without: Option<String>,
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

#[derive(Debug, Clone, Args)]
pub struct VerifyArgs {
    /// Print the report as JSON: {"cases": [{"name", "computed", "expected", "rel_error",
    /// "tolerance", "passed"}, …]}.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum JointArg {
    /// Ideal hinge: two ball joints on the elbow axis (the default model's).
    Hinge,
    /// The paper's cartilage ties: RBE2 links between facing cartilage nodes.
    CartilageTies,
}

/// The method of a sweep's sparse solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// Sparse Cholesky (the default).
    Direct,
    /// PCG with the two-level p-multigrid preconditioner: memory grows like the mesh, for
    /// meshes whose factor does not fit (h below about 1.7 mm here).
    Iterative,
}

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Model file (JSON); default: the shipped default model.
    #[arg(long)]
    pub model: Option<std::path::PathBuf>,
    /// Mesh size in mm (default: the model's).
    #[arg(long)]
    pub h: Option<f64>,
    /// Apertures in degrees, comma-separated (default: the model's, 44…164 every 10).
    #[arg(long, value_delimiter = ',')]
    pub angles: Option<Vec<f64>>,
    /// Joint model (default: the model's).
    #[arg(long, value_enum)]
    pub joint: Option<JointArg>,
    /// Method of the sparse solves (default: direct).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Skip the stress recovery and the field file (forces, lengths and statics only).
    #[arg(long)]
    pub no_fields: bool,
    /// Write the sweep and its fits here (the format of fixtures/fe_sweep.json).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print the sweep JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    /// A sweep file written by `sweep --out` (default: the shipped fixtures/fe_sweep.json).
    #[arg(long)]
    pub sweep: Option<std::path::PathBuf>,
}

#[derive(Debug, Clone, Args)]
pub struct SolveArgs {
    /// Aperture, degrees (or --angles).
    #[arg(long, conflicts_with = "angles")]
    pub angle: Option<f64>,
    /// Apertures, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub angles: Option<Vec<f64>>,
    /// External wrist load, N.
    #[arg(long, default_value_t = 150.0)]
    pub load: f64,
    /// down (flexors), up (extensors) or both.
    #[arg(long, default_value = "both")]
    pub direction: String,
    /// Mesh size, mm.
    #[arg(long)]
    pub h: Option<f64>,
    /// linear (default) or nonlinear (large rotation: each pose re-solved geometrically
    /// nonlinearly; slower, no --vtu field).
    #[arg(long, default_value = "linear")]
    pub geometry: String,
    /// Model overrides as JSON (the `model` object of POST /solve), e.g. '{"forearm_scale": 1.1}'.
    #[arg(long)]
    pub model: Option<String>,
    /// Write the field of the first configuration here (VTK .vtu for ParaView).
    #[arg(long)]
    pub vtu: Option<std::path::PathBuf>,
    /// Print the result JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}
