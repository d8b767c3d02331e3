//! The nouns of the job queue: kinds, states, the job record as a store returns it, what a runner
//! hands back, and the query and statistics types the HTTP layer and the metrics read.
//! A kind is a name the application chooses; nothing here knows which kinds exist.
//!
//! Plain data with serde derives. Depends on: nothing in the crate (std, serde, serde_json,
//! thiserror and humantime only), so any store (SQLite today, PostgreSQL later) and any front
//! end can share it.

use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;
use std::time::{Duration, SystemTime};

use serde::{Deserialize, Serialize};

/// What a job computes: a name the application chose (`solve`, `sweep`, …), stored with the job
/// and shown by the API. The queue never interprets it — the runner the application plugs in
/// decides what each kind means — so it only checks that the name is one a database column and
/// a URL can hold: 1–[`MAX_KIND_LEN`] characters of `a–z`, `0–9` and `_`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct JobKind(Cow<'static, str>);

/// Longest kind name.
pub const MAX_KIND_LEN: usize = 64;

impl JobKind {
    /// A kind named by the application. `const`, so a kind declared as a constant with a bad
    /// name fails to compile; called at run time with a bad name, it panics — names read from
    /// outside go through [`JobKind::parse`].
    pub const fn new(name: &'static str) -> Self {
        assert!(is_kind_name(name), "a job kind is 1–64 of a–z, 0–9 and _");
        Self(Cow::Borrowed(name))
    }

    /// A kind name read from outside (the store, a client).
    pub fn parse(name: &str) -> Result<Self, InvalidKind> {
        if is_kind_name(name) {
            Ok(Self(Cow::Owned(name.to_string())))
        } else {
            Err(InvalidKind(name.to_string()))
        }
    }

    /// The name stored in the database and shown in the API.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

const fn is_kind_name(name: &str) -> bool {
    let bytes = name.as_bytes();
    if bytes.is_empty() || bytes.len() > MAX_KIND_LEN {
        return false;
    }
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if !(b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_') {
            return false;
        }
        i += 1;
    }
    true
}

impl fmt::Display for JobKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for JobKind {
    type Err = InvalidKind;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

impl TryFrom<String> for JobKind {
    type Error = InvalidKind;

    fn try_from(name: String) -> Result<Self, Self::Error> {
        Self::parse(&name)
    }
}

impl From<JobKind> for String {
    fn from(kind: JobKind) -> Self {
        kind.0.into_owned()
    }
}

/// A text that cannot be a [`JobKind`] name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{0}' is not a job kind name (1–64 of a–z, 0–9 and _)")]
pub struct InvalidKind(pub String);

/// Where a job is in its life. `Queued → Running → Succeeded | Failed | Cancelled`; a running job
/// goes back to `Queued` when its process shuts down or dies; a queued one may be cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobState {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobState {
    pub const ALL: [JobState; 5] = [
        JobState::Queued,
        JobState::Running,
        JobState::Succeeded,
        JobState::Failed,
        JobState::Cancelled,
    ];

    /// The name stored in the database and shown in the API.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Succeeded => "succeeded",
            Self::Failed => "failed",
            Self::Cancelled => "cancelled",
        }
    }

    /// A finished job never changes state again.
    pub fn is_terminal(self) -> bool {
        matches!(self, Self::Succeeded | Self::Failed | Self::Cancelled)
    }
}

impl fmt::Display for JobState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for JobState {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| UnknownName(s.to_string()))
    }
}

/// A state name that is not one of ours.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown name '{0}'")]
pub struct UnknownName(pub String);

/// A job as the store holds it. Serialises to the API's job shape (`id`, `kind`, `state`,
/// `progress`, `stage`, `created_at`, `started_at`, `finished_at`, `error`) plus `attempts` and
/// `cancel_requested`; the request body, idempotency key and worker stay out of the JSON, so the
/// HTTP layer decides what to reveal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobRecord {
    /// A UUID v4 in its hyphenated lowercase form.
    pub id: String,
    pub kind: JobKind,
    pub state: JobState,
    /// Fraction done, 0–1, as the runner last reported it (throttled; 1 once succeeded).
    pub progress: f64,
    /// The runner's current stage name (meshing, assembling, …), if it reported one.
    pub stage: Option<String>,
    /// RFC 3339 UTC timestamps, millisecond precision.
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// Why the job failed, for a human.
    pub error: Option<String>,
    /// Set by a cancel on a running job; the worker stops at its next checkpoint.
    pub cancel_requested: bool,
    /// How many times a worker started the job and did not hand it back cleanly.
    pub attempts: u32,
    #[serde(skip)]
    pub request: serde_json::Value,
    #[serde(skip)]
    pub idempotency_key: Option<String>,
    /// Who runs it now (`<process token>/worker-N`), while it runs.
    #[serde(skip)]
    pub worker: Option<String>,
}

impl JobRecord {
    /// Wall time of the last run, from its start to its end.
    pub fn run_duration(&self) -> Option<Duration> {
        let started = parse_timestamp(self.started_at.as_deref()?)?;
        let finished = parse_timestamp(self.finished_at.as_deref()?)?;
        finished.duration_since(started).ok()
    }

    /// Time spent waiting in the queue before the last start (or until now, when still queued).
    pub fn queued_for(&self) -> Option<Duration> {
        let created = parse_timestamp(&self.created_at)?;
        let until = match self.started_at.as_deref() {
            Some(started) => parse_timestamp(started)?,
            None => SystemTime::now(),
        };
        until.duration_since(created).ok()
    }
}

/// A job to enqueue.
#[derive(Debug, Clone, PartialEq)]
pub struct NewJob {
    pub kind: JobKind,
    /// The validated request body; the runner reads it back from [`JobRecord::request`].
    pub request: serde_json::Value,
    /// The client's `Idempotency-Key`, if it sent one.
    pub idempotency_key: Option<String>,
}

impl NewJob {
    pub fn new(kind: JobKind, request: serde_json::Value) -> Self {
        Self {
            kind,
            request,
            idempotency_key: None,
        }
    }

    pub fn with_idempotency_key(mut self, key: impl Into<String>) -> Self {
        self.idempotency_key = Some(key.into());
        self
    }
}

/// What a successful run produces: a JSON result and named binary artifacts (`result.vtu`, …).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JobOutput {
    pub result: serde_json::Value,
    pub artifacts: Vec<(String, Vec<u8>)>,
}

impl JobOutput {
    pub fn new(result: serde_json::Value) -> Self {
        Self {
            result,
            artifacts: Vec::new(),
        }
    }

    pub fn with_artifact(mut self, name: impl Into<String>, bytes: Vec<u8>) -> Self {
        self.artifacts.push((name.into(), bytes));
        self
    }
}

/// A stored artifact's name and size, without its bytes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ArtifactInfo {
    pub name: String,
    pub size_bytes: u64,
}

/// A succeeded job's result as stored: the JSON and the list of its artifacts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobResult {
    pub result: serde_json::Value,
    pub artifacts: Vec<ArtifactInfo>,
}

/// What a submit did: a new job, or the one an earlier request with the same idempotency key
/// and body created (`created == false`).
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    pub job: JobRecord,
    pub created: bool,
}

/// Largest page [`ListQuery`] returns; larger limits are clamped to it.
pub const MAX_LIST_LIMIT: usize = 500;

/// A page request for listing jobs, newest first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ListQuery {
    pub state: Option<JobState>,
    pub kind: Option<JobKind>,
    /// At most this many jobs (clamped to 1…[`MAX_LIST_LIMIT`]).
    pub limit: usize,
    /// The `next_cursor` of the previous page; `None` for the first page.
    pub cursor: Option<String>,
}

impl Default for ListQuery {
    fn default() -> Self {
        Self {
            state: None,
            kind: None,
            limit: 50,
            cursor: None,
        }
    }
}

impl ListQuery {
    pub fn effective_limit(&self) -> usize {
        self.limit.clamp(1, MAX_LIST_LIMIT)
    }
}

/// One page of jobs, newest first, and the cursor of the next (older) page if there is one.
/// Cursors are opaque strings and stay valid while jobs are added.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobPage {
    pub jobs: Vec<JobRecord>,
    pub next_cursor: Option<String>,
}

/// Counts by state and recent run times, for `/metrics`, `/readyz` and Retry-After estimates.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct QueueStats {
    pub queued: u64,
    pub running: u64,
    pub succeeded: u64,
    pub failed: u64,
    pub cancelled: u64,
    /// Mean run time of the most recent succeeded jobs ([`RECENT_RUNS`] of them), in seconds.
    pub mean_run_secs: Option<f64>,
    /// Workers of every process sharing the store that hold a claim whose lease has not
    /// expired; `None` for a store one process owns, whose queue counts its own workers.
    pub busy_workers: Option<u64>,
}

/// How many recent succeeded runs [`QueueStats::mean_run_secs`] averages.
pub const RECENT_RUNS: usize = 20;

impl QueueStats {
    /// Jobs waiting to be claimed.
    pub fn queue_depth(&self) -> u64 {
        self.queued
    }

    pub fn count(&self, state: JobState) -> u64 {
        match state {
            JobState::Queued => self.queued,
            JobState::Running => self.running,
            JobState::Succeeded => self.succeeded,
            JobState::Failed => self.failed,
            JobState::Cancelled => self.cancelled,
        }
    }

    /// `(state, count)` for every state, in lifecycle order (one gauge per state).
    pub fn by_state(&self) -> [(JobState, u64); 5] {
        JobState::ALL.map(|s| (s, self.count(s)))
    }
}

/// What start-up recovery did with the jobs a dead process left running.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Recovery {
    /// Put back in the queue.
    pub requeued: Vec<String>,
    /// Failed because they had already been started `max_attempts` times.
    pub given_up: Vec<String>,
    /// Their cancel had been requested before the process died: now cancelled.
    pub cancelled: Vec<String>,
}

/// The current time as an RFC 3339 UTC timestamp with milliseconds (fixed width, so strings sort
/// like the times they name).
pub fn now_timestamp() -> String {
    humantime::format_rfc3339_millis(SystemTime::now()).to_string()
}

/// Parses a timestamp written by [`now_timestamp`].
pub fn parse_timestamp(text: &str) -> Option<SystemTime> {
    humantime::parse_rfc3339(text).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_names_are_checked_and_kept_as_given() {
        assert_eq!(JobKind::parse("sweep").unwrap(), JobKind::new("sweep"));
        assert_eq!(JobKind::new("fe_solve_2").as_str(), "fe_solve_2");
        for bad in ["", "Solve", "a b", "é", &"x".repeat(MAX_KIND_LEN + 1)] {
            assert!(JobKind::parse(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn a_kind_serialises_as_its_name() {
        let kind = JobKind::new("solve");
        assert_eq!(serde_json::to_value(&kind).unwrap(), "solve");
        let back: JobKind = serde_json::from_value("solve".into()).unwrap();
        assert_eq!(back, kind);
        assert!(serde_json::from_value::<JobKind>("no way".into()).is_err());
    }
}
