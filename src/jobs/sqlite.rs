//! [`SqliteJobStore`]: the embedded [`JobStore`], one SQLite file `jobs.sqlite3` under the data
//! dir (WAL journal, full sync, busy timeout, schema migrations keyed by `PRAGMA user_version`).
//!
//! One connection behind a mutex: every operation is a short statement or transaction, jobs run
//! for seconds to minutes and progress writes are throttled by the workers, so contention is
//! negligible and the single writer SQLite allows anyway is explicit. The connection runs in
//! exclusive locking mode, which makes the file one process's: a second service started on the
//! same data dir fails with [`JobError::StoreInUse`] instead of "recovering" the first one's
//! running jobs. Depends on: rusqlite, serde_json, sha2 and the rest of `jobs`.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::{Duration, SystemTime};

use rusqlite::types::{FromSql, FromSqlError, FromSqlResult, ToSqlOutput, ValueRef};
use rusqlite::{params, Connection, ErrorCode, OptionalExtension, ToSql, TransactionBehavior};
use sha2::{Digest, Sha256};

use super::error::JobError;
use super::record::{
    now_timestamp, parse_timestamp, ArtifactInfo, JobKind, JobPage, JobRecord, JobResult, JobState,
    ListQuery, NewJob, QueueStats, Recovery, RECENT_RUNS,
};
use super::store::{JobStore, Outcome, Submission};

/// The store's file name inside the data dir.
pub const DB_FILE: &str = "jobs.sqlite3";

/// Schema migrations; entry `i` takes `user_version` from `i` to `i + 1`. Append, never edit.
const MIGRATIONS: &[&str] = &[
    // 1: jobs, their results and their artifacts.
    "CREATE TABLE jobs (
        -- Submission order: claims take the smallest, listings show the largest first.
        seq INTEGER PRIMARY KEY AUTOINCREMENT,
        id TEXT NOT NULL UNIQUE,
        kind TEXT NOT NULL,
        request TEXT NOT NULL,
        -- SHA-256 of the kind and the canonical request JSON, for idempotent resubmission.
        request_hash TEXT NOT NULL,
        idempotency_key TEXT UNIQUE,
        state TEXT NOT NULL
            CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
        progress REAL NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
        stage TEXT,
        created_at TEXT NOT NULL,
        started_at TEXT,
        finished_at TEXT,
        run_secs REAL,
        error TEXT,
        cancel_requested INTEGER NOT NULL DEFAULT 0,
        attempts INTEGER NOT NULL DEFAULT 0,
        worker TEXT,
        heartbeat_at TEXT
    );
    CREATE INDEX jobs_by_state ON jobs (state, seq);
    CREATE TABLE job_results (
        job_id TEXT PRIMARY KEY REFERENCES jobs (id),
        result TEXT NOT NULL
    );
    CREATE TABLE job_artifacts (
        job_id TEXT NOT NULL REFERENCES jobs (id),
        name TEXT NOT NULL,
        content BLOB NOT NULL,
        PRIMARY KEY (job_id, name)
    );",
];

/// The columns [`read_record`] expects, in its order.
const COLUMNS: &str = "id, kind, state, progress, stage, created_at, started_at, finished_at, \
                       error, cancel_requested, attempts, request, idempotency_key, worker";

/// How to open the store.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SqliteOptions {
    /// How long a statement waits for a lock held by someone else before failing. With the
    /// exclusive locking mode only another process can hold one, so this bounds how long a
    /// second process waits at open before [`JobError::StoreInUse`].
    pub busy_timeout: Duration,
}

impl Default for SqliteOptions {
    fn default() -> Self {
        Self {
            busy_timeout: Duration::from_secs(5),
        }
    }
}

/// The embedded job store.
#[derive(Debug)]
pub struct SqliteJobStore {
    path: PathBuf,
    conn: Mutex<Connection>,
}

impl SqliteJobStore {
    /// Opens (creating if needed) `data_dir/jobs.sqlite3` and migrates its schema.
    pub fn open(data_dir: impl AsRef<Path>) -> Result<Self, JobError> {
        Self::open_with(data_dir, SqliteOptions::default())
    }

    pub fn open_with(data_dir: impl AsRef<Path>, options: SqliteOptions) -> Result<Self, JobError> {
        let dir = data_dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|source| JobError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let path = dir.join(DB_FILE);
        let in_use = |err: rusqlite::Error| {
            if is_busy(&err) {
                JobError::StoreInUse { path: path.clone() }
            } else {
                JobError::from(err)
            }
        };
        let mut conn = Connection::open(&path).map_err(in_use)?;
        conn.busy_timeout(options.busy_timeout).map_err(in_use)?;
        // Exclusive before WAL: the connection then keeps its file locks until it closes and
        // WAL needs no shared-memory index (SQLite's WAL docs, "exclusive locking mode").
        conn.pragma_update_and_check(None, "locking_mode", "EXCLUSIVE", |r| r.get::<_, String>(0))
            .map_err(in_use)?;
        let mode: String = conn
            .pragma_update_and_check(None, "journal_mode", "WAL", |r| r.get(0))
            .map_err(in_use)?;
        if !mode.eq_ignore_ascii_case("wal") {
            tracing::warn!(path = %path.display(), mode, "job store: WAL mode unavailable");
        }
        // FULL, not NORMAL: a job acknowledged with 202 must survive a power cut, and the
        // extra fsync per commit is cheap next to an FE solve.
        conn.pragma_update(None, "synchronous", "FULL")
            .map_err(in_use)?;
        conn.pragma_update(None, "foreign_keys", "ON")
            .map_err(in_use)?;
        migrate(&mut conn, &path).map_err(|err| match err {
            JobError::Store(source) => match source.downcast::<rusqlite::Error>() {
                Ok(sqlite) => in_use(*sqlite),
                Err(other) => JobError::Store(other),
            },
            other => other,
        })?;
        tracing::debug!(path = %path.display(), "job store open");
        Ok(Self {
            path,
            conn: Mutex::new(conn),
        })
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn conn(&self) -> MutexGuard<'_, Connection> {
        // No code that can panic runs while the guard is held, and SQLite rolls back any
        // transaction left open, so a poisoned lock still guards a consistent connection.
        self.conn.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The schema version this build writes.
pub const SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

fn migrate(conn: &mut Connection, path: &Path) -> Result<(), JobError> {
    let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
    let found: i64 = tx.pragma_query_value(None, "user_version", |r| r.get(0))?;
    if found > SCHEMA_VERSION {
        return Err(JobError::SchemaTooNew {
            path: path.to_path_buf(),
            found,
            supported: SCHEMA_VERSION,
        });
    }
    for (from, sql) in MIGRATIONS.iter().enumerate().skip(found as usize) {
        tx.execute_batch(sql)?;
        tracing::info!(from, to = from + 1, "job store schema migrated");
    }
    tx.pragma_update(None, "user_version", SCHEMA_VERSION)?;
    tx.commit()?;
    Ok(())
}

fn is_busy(err: &rusqlite::Error) -> bool {
    matches!(
        err.sqlite_error_code(),
        Some(ErrorCode::DatabaseBusy | ErrorCode::DatabaseLocked)
    )
}

impl ToSql for JobState {
    fn to_sql(&self) -> rusqlite::Result<ToSqlOutput<'_>> {
        Ok(ToSqlOutput::from(self.as_str()))
    }
}

impl FromSql for JobState {
    fn column_result(value: ValueRef<'_>) -> FromSqlResult<Self> {
        value
            .as_str()?
            .parse()
            .map_err(|e| FromSqlError::Other(Box::new(e)))
    }
}

impl ToSql for JobKind {
    fn to_sql(&self) -> rusqlite::Result<ToSqlOutput<'_>> {
        Ok(ToSqlOutput::from(self.as_str()))
    }
}

impl FromSql for JobKind {
    fn column_result(value: ValueRef<'_>) -> FromSqlResult<Self> {
        JobKind::parse(value.as_str()?).map_err(|e| FromSqlError::Other(Box::new(e)))
    }
}

/// Reads a row selected with [`COLUMNS`] (starting at column `at`).
fn read_record_at(row: &rusqlite::Row<'_>, at: usize) -> rusqlite::Result<JobRecord> {
    let request: String = row.get(at + 11)?;
    let request = serde_json::from_str(&request).map_err(|e| {
        rusqlite::Error::FromSqlConversionFailure(at + 11, rusqlite::types::Type::Text, e.into())
    })?;
    Ok(JobRecord {
        id: row.get(at)?,
        kind: row.get(at + 1)?,
        state: row.get(at + 2)?,
        progress: row.get(at + 3)?,
        stage: row.get(at + 4)?,
        created_at: row.get(at + 5)?,
        started_at: row.get(at + 6)?,
        finished_at: row.get(at + 7)?,
        error: row.get(at + 8)?,
        cancel_requested: row.get(at + 9)?,
        attempts: row.get(at + 10)?,
        request,
        idempotency_key: row.get(at + 12)?,
        worker: row.get(at + 13)?,
    })
}

fn read_record(row: &rusqlite::Row<'_>) -> rusqlite::Result<JobRecord> {
    read_record_at(row, 0)
}

fn fetch(conn: &Connection, id: &str) -> Result<JobRecord, JobError> {
    conn.query_row(
        &format!("SELECT {COLUMNS} FROM jobs WHERE id = ?1"),
        [id],
        read_record,
    )
    .optional()?
    .ok_or_else(|| JobError::NotFound { id: id.to_string() })
}

/// The job, if `worker` holds it (it is running under that worker's name).
fn held(conn: &Connection, id: &str, worker: &str) -> Result<JobRecord, JobError> {
    let job = fetch(conn, id)?;
    if job.state == JobState::Running && job.worker.as_deref() == Some(worker) {
        Ok(job)
    } else {
        Err(lease_lost(job, worker))
    }
}

fn lease_lost(job: JobRecord, worker: &str) -> JobError {
    JobError::LeaseLost {
        id: job.id,
        worker: worker.to_string(),
        state: job.state,
    }
}

/// The error for a worker's update that matched no row: unknown id, or not held by it.
fn not_held(conn: &Connection, id: &str, worker: &str) -> JobError {
    match held(conn, id, worker) {
        Ok(job) => lease_lost(job, worker),
        Err(err) => err,
    }
}

/// SHA-256 (hex) of the kind and the request's canonical JSON (object keys sorted at every
/// level), so that key order in the client's body does not make "another request".
pub(crate) fn request_hash(kind: &JobKind, request: &serde_json::Value) -> String {
    let mut hasher = Sha256::new();
    hasher.update(kind.as_str().as_bytes());
    hasher.update(b"\n");
    hasher.update(canonical(request).to_string().as_bytes());
    hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn canonical(value: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            // Inserted in sorted order: sorted whether or not serde_json preserves order.
            Value::Object(
                keys.into_iter()
                    .map(|k| (k.clone(), canonical(&map[k])))
                    .collect(),
            )
        }
        Value::Array(items) => Value::Array(items.iter().map(canonical).collect()),
        other => other.clone(),
    }
}

/// SQLite counts and lengths are i64 and never negative.
fn count(n: i64) -> u64 {
    u64::try_from(n).unwrap_or(0)
}

fn seconds_since(started_at: Option<&str>, now: SystemTime) -> Option<f64> {
    let started = parse_timestamp(started_at?)?;
    Some(now.duration_since(started).ok()?.as_secs_f64())
}

impl JobStore for SqliteJobStore {
    fn submit(&self, job: &NewJob, capacity: usize) -> Result<Submission, JobError> {
        let hash = request_hash(&job.kind, &job.request);
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        if let Some(key) = &job.idempotency_key {
            let earlier = tx
                .query_row(
                    &format!("SELECT request_hash, {COLUMNS} FROM jobs WHERE idempotency_key = ?1"),
                    [key],
                    |row| Ok((row.get::<_, String>(0)?, read_record_at(row, 1)?)),
                )
                .optional()?;
            if let Some((earlier_hash, earlier)) = earlier {
                return if earlier_hash == hash {
                    Ok(Submission::Existing(earlier))
                } else {
                    Err(JobError::IdempotencyConflict {
                        key: key.clone(),
                        existing: earlier.id,
                    })
                };
            }
        }
        let queued = count(tx.query_row(
            "SELECT COUNT(*) FROM jobs WHERE state = 'queued'",
            [],
            |r| r.get(0),
        )?);
        if queued >= capacity as u64 {
            return Ok(Submission::QueueFull { queued });
        }
        let id = uuid::Uuid::new_v4().to_string();
        tx.execute(
            "INSERT INTO jobs (id, kind, request, request_hash, idempotency_key, state, created_at)
             VALUES (?1, ?2, ?3, ?4, ?5, 'queued', ?6)",
            params![
                id,
                job.kind,
                job.request.to_string(),
                hash,
                job.idempotency_key,
                now_timestamp()
            ],
        )?;
        let created = fetch(&tx, &id)?;
        tx.commit()?;
        Ok(Submission::Created(created))
    }

    fn get(&self, id: &str) -> Result<JobRecord, JobError> {
        fetch(&self.conn(), id)
    }

    fn list(&self, query: &ListQuery) -> Result<JobPage, JobError> {
        let before: Option<i64> = match &query.cursor {
            None => None,
            Some(text) => match cursor_seq(text) {
                Some(seq) => Some(seq),
                None => return Err(JobError::InvalidCursor(text.clone())),
            },
        };
        let limit = query.effective_limit();
        let conn = self.conn();
        let mut statement = conn.prepare_cached(&format!(
            "SELECT seq, {COLUMNS} FROM jobs
             WHERE (?1 IS NULL OR state = ?1) AND (?2 IS NULL OR kind = ?2)
               AND (?3 IS NULL OR seq < ?3)
             ORDER BY seq DESC LIMIT ?4"
        ))?;
        // One more than asked tells whether an older page exists.
        let rows = statement.query_map(
            params![query.state, query.kind, before, (limit + 1) as i64],
            |row| Ok((row.get::<_, i64>(0)?, read_record_at(row, 1)?)),
        )?;
        let mut jobs = Vec::with_capacity(limit + 1);
        let mut last_seq = None;
        for row in rows {
            let (seq, job) = row?;
            if jobs.len() == limit {
                return Ok(JobPage {
                    jobs,
                    next_cursor: last_seq.map(|s: i64| s.to_string()),
                });
            }
            last_seq = Some(seq);
            jobs.push(job);
        }
        Ok(JobPage {
            jobs,
            next_cursor: None,
        })
    }

    fn claim_next(&self, worker: &str) -> Result<Option<JobRecord>, JobError> {
        let conn = self.conn();
        // One statement: the choice of the oldest queued job and its move to running cannot be
        // separated, whatever connection or process runs it.
        let claimed = conn
            .query_row(
                &format!(
                    "UPDATE jobs SET state = 'running', started_at = ?1, heartbeat_at = ?1,
                         finished_at = NULL, worker = ?2, attempts = attempts + 1,
                         progress = 0, stage = NULL, error = NULL
                     WHERE seq = (SELECT seq FROM jobs WHERE state = 'queued'
                                  ORDER BY seq LIMIT 1)
                     RETURNING {COLUMNS}"
                ),
                params![now_timestamp(), worker],
                read_record,
            )
            .optional()?;
        Ok(claimed)
    }

    fn update_progress(
        &self,
        id: &str,
        worker: &str,
        stage: &str,
        fraction: f64,
    ) -> Result<(), JobError> {
        let fraction = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let conn = self.conn();
        let changed = conn.execute(
            "UPDATE jobs SET progress = ?1, stage = ?2, heartbeat_at = ?3
             WHERE id = ?4 AND state = 'running' AND worker = ?5",
            params![fraction, stage, now_timestamp(), id, worker],
        )?;
        if changed == 0 {
            return Err(not_held(&conn, id, worker));
        }
        Ok(())
    }

    fn heartbeat(&self, id: &str, worker: &str) -> Result<bool, JobError> {
        let conn = self.conn();
        let cancel = conn
            .query_row(
                "UPDATE jobs SET heartbeat_at = ?1
                 WHERE id = ?2 AND state = 'running' AND worker = ?3
                 RETURNING cancel_requested",
                params![now_timestamp(), id, worker],
                |r| r.get::<_, bool>(0),
            )
            .optional()?;
        cancel.ok_or_else(|| not_held(&conn, id, worker))
    }

    fn request_cancel(&self, id: &str) -> Result<JobRecord, JobError> {
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        tx.execute(
            "UPDATE jobs SET state = 'cancelled', cancel_requested = 1, finished_at = ?1
             WHERE id = ?2 AND state = 'queued'",
            params![now_timestamp(), id],
        )?;
        tx.execute(
            "UPDATE jobs SET cancel_requested = 1 WHERE id = ?1 AND state = 'running'",
            [id],
        )?;
        let job = fetch(&tx, id)?;
        tx.commit()?;
        Ok(job)
    }

    fn finish(&self, id: &str, worker: &str, outcome: Outcome<'_>) -> Result<JobRecord, JobError> {
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let job = held(&tx, id, worker)?;
        let now = SystemTime::now();
        let finished_at = humantime::format_rfc3339_millis(now).to_string();
        let run_secs = seconds_since(job.started_at.as_deref(), now);
        match outcome {
            Outcome::Succeeded(output) => {
                tx.execute(
                    "UPDATE jobs SET state = 'succeeded', progress = 1, finished_at = ?1,
                         run_secs = ?2, worker = NULL WHERE id = ?3",
                    params![finished_at, run_secs, id],
                )?;
                tx.execute(
                    "INSERT OR REPLACE INTO job_results (job_id, result) VALUES (?1, ?2)",
                    params![id, output.result.to_string()],
                )?;
                tx.execute("DELETE FROM job_artifacts WHERE job_id = ?1", [id])?;
                for (name, bytes) in &output.artifacts {
                    tx.execute(
                        "INSERT OR REPLACE INTO job_artifacts (job_id, name, content)
                         VALUES (?1, ?2, ?3)",
                        params![id, name, bytes],
                    )?;
                }
            }
            Outcome::Failed(error) => {
                tx.execute(
                    "UPDATE jobs SET state = 'failed', error = ?1, finished_at = ?2,
                         run_secs = ?3, worker = NULL WHERE id = ?4",
                    params![error, finished_at, run_secs, id],
                )?;
            }
            Outcome::Cancelled => {
                tx.execute(
                    "UPDATE jobs SET state = 'cancelled', finished_at = ?1, run_secs = ?2,
                         worker = NULL WHERE id = ?3",
                    params![finished_at, run_secs, id],
                )?;
            }
        }
        let job = fetch(&tx, id)?;
        tx.commit()?;
        Ok(job)
    }

    fn release(&self, id: &str, worker: &str) -> Result<JobRecord, JobError> {
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let job = held(&tx, id, worker)?;
        if job.cancel_requested {
            tx.execute(
                "UPDATE jobs SET state = 'cancelled', finished_at = ?1, worker = NULL
                 WHERE id = ?2",
                params![now_timestamp(), id],
            )?;
        } else {
            // Handed back cleanly: the attempt does not count towards the crash limit.
            tx.execute(
                "UPDATE jobs SET state = 'queued', attempts = MAX(attempts - 1, 0),
                     started_at = NULL, heartbeat_at = NULL, worker = NULL,
                     progress = 0, stage = NULL
                 WHERE id = ?1",
                [id],
            )?;
        }
        let job = fetch(&tx, id)?;
        tx.commit()?;
        Ok(job)
    }

    fn requeue_running(&self, max_attempts: u32) -> Result<Recovery, JobError> {
        let max_attempts = max_attempts.max(1);
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let orphans: Vec<(String, u32, bool)> = {
            let mut statement = tx.prepare(
                "SELECT id, attempts, cancel_requested FROM jobs WHERE state = 'running'
                 ORDER BY seq",
            )?;
            let rows = statement.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?;
            rows.collect::<Result<_, _>>()?
        };
        let now = now_timestamp();
        let mut recovery = Recovery::default();
        for (id, attempts, cancel_requested) in orphans {
            if cancel_requested {
                tx.execute(
                    "UPDATE jobs SET state = 'cancelled', finished_at = ?1, worker = NULL
                     WHERE id = ?2",
                    params![now, id],
                )?;
                recovery.cancelled.push(id);
            } else if attempts >= max_attempts {
                let error = format!(
                    "abandoned after {attempts} attempts: the process running it stopped \
                     each time (limit {max_attempts})"
                );
                tx.execute(
                    "UPDATE jobs SET state = 'failed', error = ?1, finished_at = ?2,
                         worker = NULL WHERE id = ?3",
                    params![error, now, id],
                )?;
                recovery.given_up.push(id);
            } else {
                tx.execute(
                    "UPDATE jobs SET state = 'queued', started_at = NULL, heartbeat_at = NULL,
                         worker = NULL, progress = 0, stage = NULL
                     WHERE id = ?1",
                    [&id],
                )?;
                recovery.requeued.push(id);
            }
        }
        tx.commit()?;
        Ok(recovery)
    }

    fn result(&self, id: &str) -> Result<JobResult, JobError> {
        let conn = self.conn();
        let job = fetch(&conn, id)?;
        if job.state != JobState::Succeeded {
            return Err(JobError::InvalidState {
                id: id.to_string(),
                state: job.state,
                expected: "succeeded",
            });
        }
        let text: String = conn
            .query_row(
                "SELECT result FROM job_results WHERE job_id = ?1",
                [id],
                |r| r.get(0),
            )
            .optional()?
            .ok_or_else(|| JobError::Corrupt(format!("succeeded job '{id}' has no result")))?;
        let result = serde_json::from_str(&text)
            .map_err(|e| JobError::Corrupt(format!("result of job '{id}': {e}")))?;
        let mut statement = conn.prepare_cached(
            "SELECT name, length(content) FROM job_artifacts WHERE job_id = ?1 ORDER BY name",
        )?;
        let artifacts = statement
            .query_map([id], |r| {
                Ok(ArtifactInfo {
                    name: r.get(0)?,
                    size_bytes: count(r.get(1)?),
                })
            })?
            .collect::<Result<_, _>>()?;
        Ok(JobResult { result, artifacts })
    }

    fn artifact(&self, id: &str, name: &str) -> Result<Vec<u8>, JobError> {
        let conn = self.conn();
        fetch(&conn, id)?;
        let bytes = conn
            .query_row(
                "SELECT content FROM job_artifacts WHERE job_id = ?1 AND name = ?2",
                [id, name],
                |r| r.get(0),
            )
            .optional()?;
        match bytes {
            Some(bytes) => Ok(bytes),
            None => {
                let mut statement = conn.prepare_cached(
                    "SELECT name FROM job_artifacts WHERE job_id = ?1 ORDER BY name",
                )?;
                let available = statement
                    .query_map([id], |r| r.get(0))?
                    .collect::<Result<_, _>>()?;
                Err(JobError::ArtifactNotFound {
                    id: id.to_string(),
                    name: name.to_string(),
                    available,
                })
            }
        }
    }

    fn stats(&self) -> Result<QueueStats, JobError> {
        let conn = self.conn();
        let mut stats = QueueStats::default();
        let mut statement =
            conn.prepare_cached("SELECT state, COUNT(*) FROM jobs GROUP BY state")?;
        let rows = statement.query_map([], |r| Ok((r.get::<_, JobState>(0)?, r.get(1)?)))?;
        for row in rows {
            let (state, n): (JobState, i64) = row?;
            let count = count(n);
            match state {
                JobState::Queued => stats.queued = count,
                JobState::Running => stats.running = count,
                JobState::Succeeded => stats.succeeded = count,
                JobState::Failed => stats.failed = count,
                JobState::Cancelled => stats.cancelled = count,
            }
        }
        stats.mean_run_secs = conn.query_row(
            "SELECT AVG(run_secs) FROM (SELECT run_secs FROM jobs
             WHERE state = 'succeeded' AND run_secs IS NOT NULL
             ORDER BY finished_at DESC LIMIT ?1)",
            [RECENT_RUNS as i64],
            |r| r.get(0),
        )?;
        Ok(stats)
    }
}

/// The sequence number a cursor stands for: a positive decimal integer, as `next_cursor` writes
/// it — no sign, no leading zero, at most 18 digits (the API documents exactly this pattern).
pub(crate) fn cursor_seq(text: &str) -> Option<i64> {
    let well_formed = (1..=18).contains(&text.len())
        && text.bytes().all(|b| b.is_ascii_digit())
        && !text.starts_with('0');
    well_formed.then(|| text.parse().ok()).flatten()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_request_hash_ignores_key_order_but_not_values_or_kind() {
        let a = json!({"angle": 94, "model": {"h": 4.0, "e": 1}});
        let b = json!({"model": {"e": 1, "h": 4.0}, "angle": 94});
        let c = json!({"angle": 95, "model": {"h": 4.0, "e": 1}});
        assert_eq!(
            request_hash(&JobKind::new("solve"), &a),
            request_hash(&JobKind::new("solve"), &b)
        );
        assert_ne!(
            request_hash(&JobKind::new("solve"), &a),
            request_hash(&JobKind::new("solve"), &c)
        );
        assert_ne!(
            request_hash(&JobKind::new("solve"), &a),
            request_hash(&JobKind::new("sweep"), &a)
        );
    }
}
