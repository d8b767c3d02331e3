//! Shared by the job tests of this binary: a store in a fresh temporary directory, quick pool
//! settings, and a [`Gate`] that lets a test runner and the test take turns deterministically
//! (channels, no sleeps).
#![allow(dead_code)]

use std::path::Path;
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::json;

use elbow_effort::jobs::{
    JobContext, JobFailure, JobKind, JobOutput, JobQueue, JobRecord, JobRunner, JobStore, NewJob,
    PoolConfig, QueueConfig, SqliteJobStore,
};

/// Longest any test waits for something that should happen at once; only a broken queue
/// reaches it, and then the test fails instead of hanging.
pub const PATIENCE: Duration = Duration::from_secs(10);

pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

pub fn open_store(dir: &Path) -> Arc<dyn JobStore> {
    Arc::new(SqliteJobStore::open(dir).expect("the store opens"))
}

pub fn open_queue(dir: &Path, config: QueueConfig) -> JobQueue {
    JobQueue::open(open_store(dir), config).expect("the queue opens")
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
