//! Shared by the job tests of this binary: a store in a fresh place — a temporary directory for
//! SQLite, a fresh database for PostgreSQL — quick pool settings, and a [`Gate`] that lets a
//! test runner and the test take turns deterministically (channels, no sleeps).
//!
//! The store's contract tests run on both backends ([`on_both_stores!`]). The PostgreSQL ones
//! need a server: `ELBOW_EFFORT_TEST_DATABASE_URL` (a role that may create databases; `.ci/run`
//! starts a throwaway cluster with `scripts/pg-cluster.sh` and sets it). Without it each of them
//! says so on stderr and passes without running, so `cargo test` works on a fresh machine; CI
//! always sets it.
#![allow(dead_code)]

use std::path::Path;
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::json;

use elbow_effort::jobs::{
    JobContext, JobFailure, JobKind, JobOutput, JobQueue, JobRecord, JobRunner, JobStore, NewJob,
    PoolConfig, PostgresJobStore, PostgresOptions, QueueConfig, SqliteJobStore,
};

/// The server the PostgreSQL tests create their databases on.
pub const DATABASE_URL_ENV: &str = "ELBOW_EFFORT_TEST_DATABASE_URL";

/// Which store a contract test runs on.
#[derive(Debug, Clone)]
pub enum Backend {
    Sqlite,
    /// The server's URL; every test gets a database of its own on it.
    Postgres(String),
}

impl Backend {
    /// The PostgreSQL backend, or `None` (said on stderr) when no server is configured.
    pub fn postgres(test: &str) -> Option<Self> {
        match std::env::var(DATABASE_URL_ENV) {
            Ok(url) if !url.is_empty() => Some(Self::Postgres(url)),
            _ => {
                // Straight to the stream, not `eprintln!`: the harness hides what a passing
                // test prints, and this must be seen.
                use std::io::Write;
                let _ = writeln!(
                    std::io::stderr(),
                    "PostgreSQL test NOT RUN: {test} (set {DATABASE_URL_ENV}; .ci/run does)"
                );
                None
            }
        }
    }
}

/// Where a test's store lives: a temporary directory, and for PostgreSQL a fresh database.
pub struct Place {
    dir: tempfile::TempDir,
    database_url: Option<String>,
}

impl Place {
    pub fn database_url(&self) -> Option<&str> {
        self.database_url.as_deref()
    }
}

/// A fresh place for `backend`'s store.
pub fn place(backend: &Backend) -> Place {
    let database_url = match backend {
        Backend::Sqlite => None,
        Backend::Postgres(server) => Some(fresh_database(server)),
    };
    Place {
        dir: temp_dir(),
        database_url,
    }
}

/// Creates an empty database on `server` and returns its URL (the server URL with another
/// database name).
pub fn fresh_database(server: &str) -> String {
    let name = format!("jobs_test_{}", uuid::Uuid::new_v4().simple());
    let mut admin = postgres::Client::connect(server, postgres::NoTls).expect("the test server");
    admin
        .batch_execute(&format!("CREATE DATABASE {name}"))
        .expect("a test database");
    let (base, query) = match server.split_once('?') {
        Some((base, query)) => (base, format!("?{query}")),
        None => (server, String::new()),
    };
    let authority_end = base.find("://").map_or(0, |i| i + 3);
    let base = match base[authority_end..].find('/') {
        Some(slash) => &base[..authority_end + slash],
        None => base,
    };
    format!("{base}/{name}{query}")
}

pub fn open_store(place: &Place) -> Arc<dyn JobStore> {
    open_store_with_lease(place, PostgresOptions::default().lease)
}

/// With PostgreSQL, claims last `lease` (zero: every running job counts as orphaned at once,
/// as SQLite's start-up recovery treats them). SQLite has no leases and ignores it.
pub fn open_store_with_lease(place: &Place, lease: Duration) -> Arc<dyn JobStore> {
    match &place.database_url {
        None => open_sqlite_store(place.dir.path()),
        Some(url) => {
            let options = PostgresOptions {
                lease,
                ..PostgresOptions::default()
            };
            Arc::new(PostgresJobStore::open(url, options).expect("the store opens"))
        }
    }
}

pub fn open_queue(place: &Place, config: QueueConfig) -> JobQueue {
    JobQueue::open(open_store(place), config).expect("the queue opens")
}

/// The contract tests named, each as `sqlite::<name>` and `postgres::<name>`: every one is a
/// `fn name(backend: Backend)` in the module that invokes this.
#[macro_export]
macro_rules! on_both_stores {
    ($($name:ident),* $(,)?) => {
        mod sqlite {
            $(#[test]
            fn $name() {
                super::$name($crate::support::Backend::Sqlite)
            })*
        }
        mod postgres {
            $(#[test]
            fn $name() {
                if let Some(backend) = $crate::support::Backend::postgres(stringify!($name)) {
                    super::$name(backend)
                }
            })*
        }
    };
}

/// Longest any test waits for something that should happen at once; only a broken queue
/// reaches it, and then the test fails instead of hanging.
pub const PATIENCE: Duration = Duration::from_secs(10);

pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

pub fn open_sqlite_store(dir: &Path) -> Arc<dyn JobStore> {
    Arc::new(SqliteJobStore::open(dir).expect("the store opens"))
}

pub fn open_sqlite_queue(dir: &Path, config: QueueConfig) -> JobQueue {
    JobQueue::open(open_sqlite_store(dir), config).expect("the queue opens")
}

/// A solve request that tells jobs apart by its angle.
pub fn solve(angle: u32) -> NewJob {
    NewJob::new(
        JobKind::new("solve"),
        json!({ "angle": angle, "load": 150 }),
    )
}

/// A runner from a closure (the bound gives the closure its argument types).
pub fn runner<F>(f: F) -> Arc<dyn JobRunner>
where
    F: Fn(&JobRecord, &JobContext) -> Result<JobOutput, JobFailure> + Send + Sync + 'static,
{
    Arc::new(f)
}

/// Pool settings for tests: `workers` threads, no time limit, every progress value and every
/// checkpoint goes to the store (no throttling), idle workers rely on wake-ups.
pub fn pool_config(workers: usize) -> PoolConfig {
    PoolConfig {
        workers,
        time_limit: None,
        progress_interval: Duration::ZERO,
        heartbeat_interval: Duration::ZERO,
        idle_poll: Duration::from_secs(3600),
        memory_budget: None,
    }
}

/// Two one-way channels between a runner and its test: the runner says where it is
/// ([`Gate::arrive`]) and waits for permission to go on ([`Gate::wait_for_go`]); the test waits
/// for the runner to arrive ([`Gate::arrival`]) and lets it go ([`Gate::go`]).
pub struct Gate {
    arrivals_tx: Mutex<Sender<String>>,
    arrivals_rx: Mutex<Receiver<String>>,
    go_tx: Mutex<Sender<()>>,
    go_rx: Mutex<Receiver<()>>,
}

impl Gate {
    pub fn new() -> Arc<Self> {
        let (arrivals_tx, arrivals_rx) = channel();
        let (go_tx, go_rx) = channel();
        Arc::new(Self {
            arrivals_tx: Mutex::new(arrivals_tx),
            arrivals_rx: Mutex::new(arrivals_rx),
            go_tx: Mutex::new(go_tx),
            go_rx: Mutex::new(go_rx),
        })
    }

    /// Runner side: announce `what` (a job id, a stage name…).
    pub fn arrive(&self, what: impl Into<String>) {
        let _ = self.arrivals_tx.lock().unwrap().send(what.into());
    }

    /// Runner side: block until the test says go.
    pub fn wait_for_go(&self) {
        match self.go_rx.lock().unwrap().recv_timeout(PATIENCE) {
            Ok(()) => {}
            Err(RecvTimeoutError::Timeout) => panic!("the test never said go"),
            Err(RecvTimeoutError::Disconnected) => panic!("the gate is gone"),
        }
    }

    /// Test side: the next announcement.
    pub fn arrival(&self) -> String {
        self.arrivals_rx
            .lock()
            .unwrap()
            .recv_timeout(PATIENCE)
            .expect("the runner arrives")
    }

    /// Test side: let the runner go on.
    pub fn go(&self) {
        self.go_tx.lock().unwrap().send(()).unwrap();
    }
}
