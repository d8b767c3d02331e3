//! The `elbow-effort` binary: wiring only — parse the command line, start tracing, run the
//! subcommand. The service itself is `elbow_effort::http`; offline commands are
//! `elbow_effort::cli`.

use std::future::IntoFuture;
use std::io::IsTerminal;
use std::process::ExitCode;
use std::sync::Arc;

use clap::Parser;
use tokio::net::TcpListener;

use elbow_effort::app::jobs::{FeHooks, FeRunner, JobLimits};
use elbow_effort::app::startup::{jobs_dir, load_startup_datasets, register_finished_sweeps};
use elbow_effort::cli;
use elbow_effort::config::{Cli, Command, LogFormat, ServeConfig};
use elbow_effort::dataset::DatasetRegistry;
use elbow_effort::http::{self, AppState};
use elbow_effort::jobs::{default_workers, JobQueue, PoolConfig, QueueConfig, WorkerPool};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Serve(config) => serve(config),
        Command::Effort(args) => cli::effort(&args),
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
        Err(message) => {
            eprintln!("error: {message}");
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

fn serve(config: ServeConfig) -> Result<String, String> {
    init_tracing(config.log_format);
    std::fs::create_dir_all(&config.data_dir)
        .map_err(|e| format!("cannot create data dir {}: {e}", config.data_dir.display()))?;
    let runtime = tokio::runtime::Runtime::new().map_err(|e| e.to_string())?;
    runtime.block_on(run_service(config))?;
    Ok(String::new())
}

async fn run_service(config: ServeConfig) -> Result<(), String> {
    let registry = Arc::new(DatasetRegistry::new());
    let limits = JobLimits {
        memory_bytes: (config.job_memory_gib.max(0.1) * (1u64 << 30) as f64) as u64,
    };
    let queue = JobQueue::open_sqlite(
        jobs_dir(&config.data_dir),
        QueueConfig {
            capacity: config.queue_capacity.max(1),
            ..QueueConfig::default()
        },
    )
    .map_err(|e| format!("cannot open the job store: {e}"))?;
    let recovery = queue.recovery().clone();
    tracing::info!(?recovery, "job store open");
    let state = AppState::new(Arc::clone(&registry)).with_jobs(queue.clone(), limits);
    let listener = TcpListener::bind((config.bind, config.port))
        .await
        .map_err(|e| format!("cannot listen on {}:{}: {e}", config.bind, config.port))?;
    let address = listener.local_addr().map_err(|e| e.to_string())?;

    // Datasets load off the async runtime; the socket answers /healthz meanwhile.
    let loader_state = state.clone();
    let data_dir = config.data_dir.clone();
    let loader_queue = queue.clone();
    let loader = tokio::task::spawn_blocking(move || -> Result<(), String> {
        load_startup_datasets(&loader_state.registry, &data_dir).map_err(|e| e.to_string())?;
        let restored = register_finished_sweeps(&loader_queue, &loader_state.registry);
        if restored > 0 {
            tracing::info!(restored, "sweep datasets of earlier jobs registered");
        }
        loader_state.mark_ready();
        Ok(())
    });
    // FE work runs on the pool's own threads, never on the async runtime.
    let pool = WorkerPool::start(
        &queue,
        Arc::new(FeRunner { limits }),
        Arc::new(FeHooks {
            registry: Arc::clone(&registry),
        }),
        PoolConfig {
            workers: config.workers.unwrap_or_else(default_workers).max(1),
            time_limit: Some(std::time::Duration::from_secs(
                config.job_time_limit_secs.max(1),
            )),
            ..PoolConfig::default()
        },
    )
    .map_err(|e| format!("cannot start the job workers: {e}"))?;
    tracing::info!(%address, data_dir = %config.data_dir.display(), "listening on http://{address}");

    // One signal, two listeners: the server stops accepting, and a deadline bounds how long
    // in-flight requests may still take.
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    tokio::spawn(async move {
        shutdown_signal().await;
        let _ = stop_tx.send(true);
    });
    let app = http::router_with(state, &config.http_policy());
    let mut server_stop = stop_rx.clone();
    let server = axum::serve(listener, app).with_graceful_shutdown(async move {
        let _ = server_stop.wait_for(|stop| *stop).await;
    });
    let mut server = tokio::spawn(server.into_future());

    // A dataset that cannot be built is a broken installation: stop rather than serve unready.
    loader
        .await
        .map_err(|e| format!("dataset loader crashed: {e}"))?
        .map_err(|e| format!("cannot load the start-up datasets: {e}"))?;
    tracing::info!(datasets = ?registry.ids(), "ready");

    let grace = std::time::Duration::from_secs(config.shutdown_grace_secs);
    let mut deadline_stop = stop_rx;
    let deadline = async move {
        let _ = deadline_stop.wait_for(|stop| *stop).await;
        tokio::time::sleep(grace).await;
    };
    tokio::select! {
        served = &mut server => {
            served.map_err(|e| e.to_string())?.map_err(|e| e.to_string())?;
        }
        _ = deadline => {
            tracing::warn!(grace_secs = grace.as_secs(), "shutdown deadline passed with requests in flight; closing them");
            server.abort();
        }
    }
    // Running jobs stop at their next checkpoint and go back to the queue: nothing is lost.
    let report = tokio::task::spawn_blocking(move || pool.shutdown(grace))
        .await
        .map_err(|e| e.to_string())?;
    tracing::info!(requeued = ?report.requeued, still_running = ?report.still_running, "job workers stopped");
    tracing::info!("stopped");
    Ok(())
}

/// Resolves on Ctrl-C or SIGTERM (PID 1 in a container gets SIGTERM).
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut signal) => {
                signal.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = terminate => {},
    }
    tracing::info!("shutdown signal received");
}
