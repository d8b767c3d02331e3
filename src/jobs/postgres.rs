//! [`PostgresJobStore`]: the shared [`JobStore`] for several replicas on one PostgreSQL
//! database (`--database-url postgres://…`; `docs/SCALING.md`).
//!
//! - Claims take the oldest queued row with `FOR UPDATE SKIP LOCKED`, so the workers of every
//!   replica claim at once without waiting on each other's row locks, and never share a row.
//! - A claim is a lease (`lease_until`, the database's clock): heartbeats and progress writes
//!   renew it, and any replica's [`JobStore::requeue_running`] takes back only expired leases —
//!   a replica that died — so it may run periodically while other replicas work.
//! - Fencing: every worker write matches `id`, `worker` and `state = 'running'`; a worker whose
//!   lease expired and whose job was taken over gets [`JobError::LeaseLost`] instead of
//!   overwriting its successor.
//! - `NOTIFY elbow_effort_jobs` on submit, finish, cancel and re-queue, delivered on commit;
//!   [`JobStore::subscribe`] keeps one `LISTEN` connection on a thread of its own, so idle
//!   workers and `?wait` requests of every replica wake without busy polling.
//! - Versioned migrations (`schema_migrations`) applied at start-up under an advisory lock, so
//!   two replicas starting together do not race.
//! - Results as `jsonb`, artifacts (`.vtu`, a sweep's JSON) as `bytea`.
//!
//! The blocking `postgres` client runs its own small runtime per connection and must never be
//! called, nor dropped, on an async runtime's thread: the queue's callers are plain threads or
//! `spawn_blocking` already, and the pool drops its idle connections on a thread of its own.
//! Depends on: postgres, serde_json, humantime and the rest of `jobs`.

use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, SystemTime};

use postgres::error::SqlState;
use postgres::fallible_iterator::FallibleIterator;
use postgres::{Client, GenericClient, NoTls, Row};

use super::error::JobError;
use super::record::{
    ArtifactInfo, JobKind, JobPage, JobRecord, JobResult, JobState, ListQuery, NewJob, QueueStats,
    Recovery, RECENT_RUNS,
};
use super::sqlite::request_hash;
use super::store::{JobStore, Outcome, StoreEvent, Submission};

/// Schema migrations; entry `i` is version `i + 1`. Append, never edit.
const MIGRATIONS: &[&str] = &[
    // 1: jobs, their results and their artifacts.
    "CREATE TABLE jobs (
        -- Submission order: claims take the smallest, listings show the largest first.
        seq BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
        id TEXT NOT NULL UNIQUE,
        kind TEXT NOT NULL,
        request JSONB NOT NULL,
        -- SHA-256 of the kind and the canonical request JSON, for idempotent resubmission.
        request_hash TEXT NOT NULL,
        idempotency_key TEXT UNIQUE,
        state TEXT NOT NULL
            CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
        progress DOUBLE PRECISION NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
        stage TEXT,
        created_at TIMESTAMPTZ NOT NULL DEFAULT now(),
        started_at TIMESTAMPTZ,
        finished_at TIMESTAMPTZ,
        run_secs DOUBLE PRECISION,
        error TEXT,
        cancel_requested BOOLEAN NOT NULL DEFAULT false,
        attempts INTEGER NOT NULL DEFAULT 0,
        -- '<process token>/worker-N': the fencing token of every worker write.
        worker TEXT,
        lease_until TIMESTAMPTZ
    );
    CREATE INDEX jobs_queued ON jobs (seq) WHERE state = 'queued';
    CREATE INDEX jobs_leases ON jobs (lease_until) WHERE state = 'running';
    CREATE INDEX jobs_by_state ON jobs (state, seq);
    CREATE TABLE job_results (
        job_id TEXT PRIMARY KEY REFERENCES jobs (id),
        result JSONB NOT NULL
    );
    CREATE TABLE job_artifacts (
        job_id TEXT NOT NULL REFERENCES jobs (id),
        name TEXT NOT NULL,
        content BYTEA NOT NULL,
        PRIMARY KEY (job_id, name)
    );",
];

/// The schema version this build writes.
pub const PG_SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

/// The advisory lock key of migrations (any constant; the text's first bytes).
const MIGRATION_LOCK: i64 = 0x656c_626f_775f_6d31;
/// The advisory lock key that serialises submits (capacity check and insert).
const SUBMIT_LOCK: i64 = 0x656c_626f_775f_7331;

/// The channel of every notification; the payload is `<event>:<job id>`.
pub const CHANNEL: &str = "elbow_effort_jobs";

/// The columns [`read_record`] expects, in its order.
const COLUMNS: &str = "id, kind, state, progress, stage, created_at, started_at, finished_at, \
                       error, cancel_requested, attempts, request, idempotency_key, worker";

/// Idle connections kept for reuse; more are opened when more threads ask at once.
const MAX_IDLE: usize = 16;

/// How to open the store.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PostgresOptions {
    /// How long a claim lasts without a heartbeat; a replica that dies loses its jobs to the
    /// others about this long after its last heartbeat.
    pub lease: Duration,
    /// How long opening a connection may take before the operation fails with
    /// [`JobError::StoreUnavailable`] (a database that is down must not hang requests).
    pub connect_timeout: Duration,
    /// Seconds a client is told to wait (Retry-After) while the database is unreachable.
    pub retry_after_secs: u64,
}

impl Default for PostgresOptions {
    fn default() -> Self {
        Self {
            lease: Duration::from_secs(30),
            connect_timeout: Duration::from_secs(3),
            retry_after_secs: 5,
        }
    }
}

/// The shared job store on PostgreSQL.
pub struct PostgresJobStore {
    pool: Pool,
    options: PostgresOptions,
    /// Set when the store is dropped: the listener thread then ends.
    closed: Arc<AtomicBool>,
}

impl std::fmt::Debug for PostgresJobStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PostgresJobStore")
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl PostgresJobStore {
    /// Connects to `url` (`postgres://user@host:port/db`) and applies the migrations this
    /// build knows; refuses a database migrated by a newer build.
    pub fn open(url: &str, options: PostgresOptions) -> Result<Self, JobError> {
        let mut config = postgres::Config::from_str(url).map_err(|e| JobError::Store(e.into()))?;
        config
            .connect_timeout(options.connect_timeout)
            .application_name("elbow-effort")
            // A dead peer is noticed within about a lease, not after the kernel's two hours.
            .keepalives(true)
            .keepalives_idle(Duration::from_secs(10));
        let store = Self {
            pool: Pool {
                config,
                idle: Mutex::new(Vec::new()),
                retry_after_secs: options.retry_after_secs,
            },
            options,
            closed: Arc::new(AtomicBool::new(false)),
        };
        store.pool.with(migrate)?;
        tracing::debug!("postgres job store open");
        Ok(store)
    }

    pub fn options(&self) -> &PostgresOptions {
        &self.options
    }

    /// The lease as an SQL interval parameter (seconds, fractional).
    fn lease_secs(&self) -> f64 {
        self.options.lease.as_secs_f64()
    }
}

impl Drop for PostgresJobStore {
    fn drop(&mut self) {
        self.closed.store(true, Ordering::SeqCst);
    }
}

/// A few reusable connections. Not a bounded pool: the callers are bounded already (worker
/// threads and the runtime's blocking threads), and PostgreSQL's own `max_connections` is the
/// limit that matters.
struct Pool {
    config: postgres::Config,
    idle: Mutex<Vec<Client>>,
    retry_after_secs: u64,
}

impl Pool {
    fn connect(&self) -> Result<Client, JobError> {
        self.config
            .connect(NoTls)
            .map_err(|e| unavailable(e, self.retry_after_secs))
    }

    fn take(&self) -> Option<Client> {
        self.idle
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .pop()
    }

    fn give_back(&self, client: Client) {
        if client.is_closed() {
            return;
        }
        let mut idle = self.idle.lock().unwrap_or_else(PoisonError::into_inner);
        if idle.len() < MAX_IDLE {
            idle.push(client);
        }
    }

    /// Runs `op` on a connection. An idle connection that turns out closed (the database
    /// restarted since it was last used) is replaced and `op` run once more: the server rolled
    /// back whatever the dead connection had begun, so the retry cannot apply anything twice.
    fn with<T>(
        &self,
        mut op: impl FnMut(&mut Client) -> Result<T, JobError>,
    ) -> Result<T, JobError> {
        let (mut client, reused) = match self.take() {
            Some(client) => (client, true),
            None => (self.connect()?, false),
        };
        let mut outcome = op(&mut client);
        if reused && client.is_closed() && outcome.is_err() {
            client = self.connect()?;
            outcome = op(&mut client);
        }
        let outcome = outcome.map_err(|err| match err {
            JobError::Store(source) if client.is_closed() => JobError::StoreUnavailable {
                retry_after_secs: self.retry_after_secs,
                source,
            },
            other => other,
        });
        self.give_back(client);
        outcome
    }
}

impl Drop for Pool {
    /// The blocking client shuts its runtime down when dropped, which panics on an async
    /// runtime's thread — where the last handle of the queue may well be dropped. A thread of
    /// our own does it.
    fn drop(&mut self) {
        let idle = std::mem::take(&mut *self.idle.lock().unwrap_or_else(PoisonError::into_inner));
        if idle.is_empty() {
            return;
        }
        let _ = std::thread::spawn(move || drop(idle)).join();
    }
}

/// The error for a connection that cannot be made or was lost: 503 with Retry-After.
fn unavailable(err: postgres::Error, retry_after_secs: u64) -> JobError {
    JobError::StoreUnavailable {
        retry_after_secs,
        source: Box::new(err),
    }
}

/// A server error means the database is reachable; everything else is a lost connection.
impl From<postgres::Error> for JobError {
    fn from(err: postgres::Error) -> Self {
        let lost = err.is_closed()
            || match err.code() {
                None => err.as_db_error().is_none(),
                Some(code) => {
                    code.code().starts_with("08")
                        || *code == SqlState::ADMIN_SHUTDOWN
                        || *code == SqlState::CRASH_SHUTDOWN
                        || *code == SqlState::CANNOT_CONNECT_NOW
                }
            };
        if lost {
            JobError::StoreUnavailable {
                retry_after_secs: PostgresOptions::default().retry_after_secs,
                source: Box::new(err),
            }
        } else {
            JobError::Store(Box::new(err))
        }
    }
}

fn migrate(client: &mut Client) -> Result<(), JobError> {
    let mut tx = client.transaction()?;
    // Transaction-scoped: released on commit or rollback, even if this process dies.
    tx.execute("SELECT pg_advisory_xact_lock($1)", &[&MIGRATION_LOCK])?;
    tx.batch_execute(
        "CREATE TABLE IF NOT EXISTS schema_migrations (
            version BIGINT PRIMARY KEY,
            applied_at TIMESTAMPTZ NOT NULL DEFAULT now()
        )",
    )?;
    let found: i64 = tx
        .query_one(
            "SELECT COALESCE(MAX(version), 0) FROM schema_migrations",
            &[],
        )?
        .get(0);
    if found > PG_SCHEMA_VERSION {
        return Err(JobError::DatabaseSchemaTooNew {
            found,
            supported: PG_SCHEMA_VERSION,
        });
    }
    for (index, sql) in MIGRATIONS.iter().enumerate().skip(found as usize) {
        let version = index as i64 + 1;
        tx.batch_execute(sql)?;
        tx.execute(
            "INSERT INTO schema_migrations (version) VALUES ($1)",
            &[&version],
        )?;
        tracing::info!(version, "postgres job store schema migrated");
    }
    tx.commit()?;
    Ok(())
}

fn timestamp(time: Option<SystemTime>) -> Option<String> {
    time.map(|t| humantime::format_rfc3339_millis(t).to_string())
}

fn read_record(row: &Row) -> Result<JobRecord, JobError> {
    let corrupt = |what: &str, e: &dyn std::fmt::Display| JobError::Corrupt(format!("{what}: {e}"));
    let kind: String = row.try_get(1)?;
    let state: String = row.try_get(2)?;
    let attempts: i32 = row.try_get(10)?;
    Ok(JobRecord {
        id: row.try_get(0)?,
        kind: JobKind::parse(&kind).map_err(|e| corrupt("job kind", &e))?,
        state: state.parse().map_err(|e| corrupt("job state", &e))?,
        progress: row.try_get(3)?,
        stage: row.try_get(4)?,
        created_at: timestamp(Some(row.try_get(5)?)).unwrap_or_default(),
        started_at: timestamp(row.try_get(6)?),
        finished_at: timestamp(row.try_get(7)?),
        error: row.try_get(8)?,
        cancel_requested: row.try_get(9)?,
        attempts: u32::try_from(attempts).unwrap_or(0),
        request: row.try_get(11)?,
        idempotency_key: row.try_get(12)?,
        worker: row.try_get(13)?,
    })
}

fn fetch(client: &mut impl GenericClient, id: &str) -> Result<JobRecord, JobError> {
    let row = client.query_opt(&format!("SELECT {COLUMNS} FROM jobs WHERE id = $1"), &[&id])?;
    match row {
        Some(row) => read_record(&row),
        None => Err(JobError::NotFound { id: id.to_string() }),
    }
}

/// The job locked for update, if `worker` holds it (it is running under that name).
fn held(client: &mut impl GenericClient, id: &str, worker: &str) -> Result<JobRecord, JobError> {
    let row = client.query_opt(
        &format!("SELECT {COLUMNS} FROM jobs WHERE id = $1 FOR UPDATE"),
        &[&id],
    )?;
    let job = match row {
        Some(row) => read_record(&row)?,
        None => return Err(JobError::NotFound { id: id.to_string() }),
    };
    if job.state == JobState::Running && job.worker.as_deref() == Some(worker) {
        Ok(job)
    } else {
        Err(JobError::LeaseLost {
            id: job.id,
            worker: worker.to_string(),
            state: job.state,
        })
    }
}

/// The error for a worker's update that matched no row: unknown id, or not held by it.
fn not_held(client: &mut impl GenericClient, id: &str, worker: &str) -> JobError {
    match held(client, id, worker) {
        Ok(job) => JobError::LeaseLost {
            id: job.id,
            worker: worker.to_string(),
            state: job.state,
        },
        Err(err) => err,
    }
}

/// Queues a notification, delivered to every listener when the transaction commits.
fn notify(client: &mut impl GenericClient, event: &str, id: &str) -> Result<(), JobError> {
    let payload = format!("{event}:{id}");
    client.execute("SELECT pg_notify($1, $2)", &[&CHANNEL, &payload])?;
    Ok(())
}

fn count(n: i64) -> u64 {
    u64::try_from(n).unwrap_or(0)
}

impl JobStore for PostgresJobStore {
    fn submit(&self, job: &NewJob, capacity: usize) -> Result<Submission, JobError> {
        let hash = request_hash(&job.kind, &job.request);
        self.pool.with(|client| {
            let mut tx = client.transaction()?;
            // Submits are rare next to the work they ask for: serialising them across replicas
            // makes the capacity count, the idempotency lookup and the insert one atomic step.
            tx.execute("SELECT pg_advisory_xact_lock($1)", &[&SUBMIT_LOCK])?;
            if let Some(key) = &job.idempotency_key {
                let earlier = tx.query_opt(
                    &format!("SELECT {COLUMNS}, request_hash FROM jobs WHERE idempotency_key = $1"),
                    &[key],
                )?;
                if let Some(row) = earlier {
                    let earlier_hash: String = row.try_get(14)?;
                    let earlier = read_record(&row)?;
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
            let queued: i64 = tx
                .query_one("SELECT COUNT(*) FROM jobs WHERE state = 'queued'", &[])?
                .get(0);
            let queued = count(queued);
            if queued >= capacity as u64 {
                return Ok(Submission::QueueFull { queued });
            }
            let id = uuid::Uuid::new_v4().to_string();
            let row = tx.query_one(
                &format!(
                    "INSERT INTO jobs (id, kind, request, request_hash, idempotency_key, state)
                     VALUES ($1, $2, $3, $4, $5, 'queued') RETURNING {COLUMNS}"
                ),
                &[
                    &id,
                    &job.kind.as_str(),
                    &job.request,
                    &hash,
                    &job.idempotency_key,
                ],
            )?;
            let created = read_record(&row)?;
            notify(&mut tx, "queued", &id)?;
            tx.commit()?;
            Ok(Submission::Created(created))
        })
    }

    fn get(&self, id: &str) -> Result<JobRecord, JobError> {
        self.pool.with(|client| fetch(client, id))
    }

    fn list(&self, query: &ListQuery) -> Result<JobPage, JobError> {
        let before: Option<i64> = match &query.cursor {
            None => None,
            Some(text) => match super::sqlite::cursor_seq(text) {
                Some(seq) => Some(seq),
                None => return Err(JobError::InvalidCursor(text.clone())),
            },
        };
        let limit = query.effective_limit();
        let state = query.state.map(JobState::as_str);
        let kind = query.kind.as_ref().map(JobKind::as_str);
        self.pool.with(|client| {
            // One more than asked tells whether an older page exists.
            let rows = client.query(
                &format!(
                    "SELECT {COLUMNS}, seq FROM jobs
                     WHERE ($1::TEXT IS NULL OR state = $1) AND ($2::TEXT IS NULL OR kind = $2)
                       AND ($3::BIGINT IS NULL OR seq < $3)
                     ORDER BY seq DESC LIMIT $4"
                ),
                &[&state, &kind, &before, &((limit + 1) as i64)],
            )?;
            let mut jobs = Vec::with_capacity(limit);
            let mut next_cursor = None;
            for row in rows.iter().take(limit) {
                jobs.push(read_record(row)?);
            }
            if rows.len() > limit {
                let last: i64 = rows[limit - 1].try_get(14)?;
                next_cursor = Some(last.to_string());
            }
            Ok(JobPage { jobs, next_cursor })
        })
    }

    fn claim_next(&self, worker: &str) -> Result<Option<JobRecord>, JobError> {
        let lease = self.lease_secs();
        self.pool.with(|client| {
            // SKIP LOCKED: a row another replica is claiming right now is passed over, not
            // waited for, and never handed out twice.
            let row = client.query_opt(
                &format!(
                    "UPDATE jobs SET state = 'running', started_at = now(), finished_at = NULL,
                         worker = $1, attempts = attempts + 1, progress = 0, stage = NULL,
                         error = NULL, lease_until = now() + make_interval(secs => $2)
                     WHERE seq = (SELECT seq FROM jobs WHERE state = 'queued'
                                  ORDER BY seq FOR UPDATE SKIP LOCKED LIMIT 1)
                     RETURNING {COLUMNS}"
                ),
                &[&worker, &lease],
            )?;
            row.as_ref().map(read_record).transpose()
        })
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
        let lease = self.lease_secs();
        self.pool.with(|client| {
            let changed = client.execute(
                "UPDATE jobs SET progress = $1, stage = $2,
                     lease_until = now() + make_interval(secs => $3)
                 WHERE id = $4 AND worker = $5 AND state = 'running'",
                &[&fraction, &stage, &lease, &id, &worker],
            )?;
            if changed == 0 {
                return Err(not_held(client, id, worker));
            }
            Ok(())
        })
    }

    fn heartbeat(&self, id: &str, worker: &str) -> Result<bool, JobError> {
        let lease = self.lease_secs();
        self.pool.with(|client| {
            let row = client.query_opt(
                "UPDATE jobs SET lease_until = now() + make_interval(secs => $1)
                 WHERE id = $2 AND worker = $3 AND state = 'running'
                 RETURNING cancel_requested",
                &[&lease, &id, &worker],
            )?;
            match row {
                Some(row) => Ok(row.try_get(0)?),
                None => Err(not_held(client, id, worker)),
            }
        })
    }

    fn request_cancel(&self, id: &str) -> Result<JobRecord, JobError> {
        self.pool.with(|client| {
            let mut tx = client.transaction()?;
            let cancelled = tx.execute(
                "UPDATE jobs SET state = 'cancelled', cancel_requested = true, finished_at = now()
                 WHERE id = $1 AND state = 'queued'",
                &[&id],
            )?;
            let flagged = tx.execute(
                "UPDATE jobs SET cancel_requested = true WHERE id = $1 AND state = 'running'",
                &[&id],
            )?;
            let job = fetch(&mut tx, id)?;
            if cancelled > 0 {
                notify(&mut tx, "finished", id)?;
            } else if flagged > 0 {
                // The replica running it stops at its next checkpoint instead of waiting for
                // its next heartbeat.
                notify(&mut tx, "cancel", id)?;
            }
            tx.commit()?;
            Ok(job)
        })
    }

    fn finish(&self, id: &str, worker: &str, outcome: Outcome<'_>) -> Result<JobRecord, JobError> {
        self.pool.with(|client| {
            let mut tx = client.transaction()?;
            held(&mut tx, id, worker)?;
            let run_secs = "EXTRACT(EPOCH FROM (now() - started_at))::DOUBLE PRECISION";
            match outcome {
                Outcome::Succeeded(output) => {
                    tx.execute(
                        &format!(
                            "UPDATE jobs SET state = 'succeeded', progress = 1, finished_at = now(),
                                 run_secs = {run_secs}, worker = NULL, lease_until = NULL
                             WHERE id = $1"
                        ),
                        &[&id],
                    )?;
                    tx.execute(
                        "INSERT INTO job_results (job_id, result) VALUES ($1, $2)
                         ON CONFLICT (job_id) DO UPDATE SET result = EXCLUDED.result",
                        &[&id, &output.result],
                    )?;
                    tx.execute("DELETE FROM job_artifacts WHERE job_id = $1", &[&id])?;
                    for (name, bytes) in &output.artifacts {
                        tx.execute(
                            "INSERT INTO job_artifacts (job_id, name, content) VALUES ($1, $2, $3)
                             ON CONFLICT (job_id, name) DO UPDATE SET content = EXCLUDED.content",
                            &[&id, name, bytes],
                        )?;
                    }
                }
                Outcome::Failed(error) => {
                    tx.execute(
                        &format!(
                            "UPDATE jobs SET state = 'failed', error = $1, finished_at = now(),
                                 run_secs = {run_secs}, worker = NULL, lease_until = NULL
                             WHERE id = $2"
                        ),
                        &[&error, &id],
                    )?;
                }
                Outcome::Cancelled => {
                    tx.execute(
                        &format!(
                            "UPDATE jobs SET state = 'cancelled', finished_at = now(),
                                 run_secs = {run_secs}, worker = NULL, lease_until = NULL
                             WHERE id = $1"
                        ),
                        &[&id],
                    )?;
                }
            }
            let job = fetch(&mut tx, id)?;
            notify(&mut tx, "finished", id)?;
            tx.commit()?;
            Ok(job)
        })
    }

    fn release(&self, id: &str, worker: &str) -> Result<JobRecord, JobError> {
        self.pool.with(|client| {
            let mut tx = client.transaction()?;
            let job = held(&mut tx, id, worker)?;
            if job.cancel_requested {
                tx.execute(
                    "UPDATE jobs SET state = 'cancelled', finished_at = now(), worker = NULL,
                         lease_until = NULL
                     WHERE id = $1",
                    &[&id],
                )?;
                notify(&mut tx, "finished", id)?;
            } else {
                // Handed back cleanly: the attempt does not count towards the crash limit.
                tx.execute(
                    "UPDATE jobs SET state = 'queued', attempts = GREATEST(attempts - 1, 0),
                         started_at = NULL, lease_until = NULL, worker = NULL,
                         progress = 0, stage = NULL
                     WHERE id = $1",
                    &[&id],
                )?;
                notify(&mut tx, "queued", id)?;
            }
            let job = fetch(&mut tx, id)?;
            tx.commit()?;
            Ok(job)
        })
    }

    fn requeue_running(&self, max_attempts: u32) -> Result<Recovery, JobError> {
        let max_attempts = i32::try_from(max_attempts.max(1)).unwrap_or(i32::MAX);
        self.pool.with(|client| {
            let mut tx = client.transaction()?;
            // Only expired leases: a job whose worker still renews its lease is alive on some
            // replica. SKIP LOCKED: two replicas sweeping at once split the rows between them.
            let expired = tx.query(
                "SELECT id, attempts, cancel_requested FROM jobs
                 WHERE state = 'running' AND lease_until < now()
                 ORDER BY seq FOR UPDATE SKIP LOCKED",
                &[],
            )?;
            let mut recovery = Recovery::default();
            for row in &expired {
                let id: String = row.try_get(0)?;
                let attempts: i32 = row.try_get(1)?;
                let cancel_requested: bool = row.try_get(2)?;
                if cancel_requested {
                    tx.execute(
                        "UPDATE jobs SET state = 'cancelled', finished_at = now(), worker = NULL,
                             lease_until = NULL
                         WHERE id = $1",
                        &[&id],
                    )?;
                    notify(&mut tx, "finished", &id)?;
                    recovery.cancelled.push(id);
                } else if attempts >= max_attempts {
                    let error = format!(
                        "abandoned after {attempts} attempts: the process running it stopped \
                         each time (limit {max_attempts})"
                    );
                    tx.execute(
                        "UPDATE jobs SET state = 'failed', error = $1, finished_at = now(),
                             worker = NULL, lease_until = NULL
                         WHERE id = $2",
                        &[&error, &id],
                    )?;
                    notify(&mut tx, "finished", &id)?;
                    recovery.given_up.push(id);
                } else {
                    tx.execute(
                        "UPDATE jobs SET state = 'queued', started_at = NULL, lease_until = NULL,
                             worker = NULL, progress = 0, stage = NULL
                         WHERE id = $1",
                        &[&id],
                    )?;
                    notify(&mut tx, "queued", &id)?;
                    recovery.requeued.push(id);
                }
            }
            tx.commit()?;
            Ok(recovery)
        })
    }

    fn result(&self, id: &str) -> Result<JobResult, JobError> {
        self.pool.with(|client| {
            let job = fetch(client, id)?;
            if job.state != JobState::Succeeded {
                return Err(JobError::InvalidState {
                    id: id.to_string(),
                    state: job.state,
                    expected: "succeeded",
                });
            }
            let result: serde_json::Value = client
                .query_opt("SELECT result FROM job_results WHERE job_id = $1", &[&id])?
                .ok_or_else(|| JobError::Corrupt(format!("succeeded job '{id}' has no result")))?
                .try_get(0)?;
            let artifacts = client
                .query(
                    "SELECT name, octet_length(content)::BIGINT FROM job_artifacts
                     WHERE job_id = $1 ORDER BY name",
                    &[&id],
                )?
                .iter()
                .map(|r| {
                    Ok(ArtifactInfo {
                        name: r.try_get(0)?,
                        size_bytes: count(r.try_get(1)?),
                    })
                })
                .collect::<Result<_, JobError>>()?;
            Ok(JobResult { result, artifacts })
        })
    }

    fn artifact(&self, id: &str, name: &str) -> Result<Vec<u8>, JobError> {
        self.pool.with(|client| {
            fetch(client, id)?;
            let row = client.query_opt(
                "SELECT content FROM job_artifacts WHERE job_id = $1 AND name = $2",
                &[&id, &name],
            )?;
            match row {
                Some(row) => Ok(row.try_get(0)?),
                None => {
                    let available = client
                        .query(
                            "SELECT name FROM job_artifacts WHERE job_id = $1 ORDER BY name",
                            &[&id],
                        )?
                        .iter()
                        .map(|r| r.try_get(0))
                        .collect::<Result<_, _>>()?;
                    Err(JobError::ArtifactNotFound {
                        id: id.to_string(),
                        name: name.to_string(),
                        available,
                    })
                }
            }
        })
    }

    fn stats(&self) -> Result<QueueStats, JobError> {
        self.pool.with(|client| {
            let mut stats = QueueStats::default();
            for row in client.query("SELECT state, COUNT(*) FROM jobs GROUP BY state", &[])? {
                let state: String = row.try_get(0)?;
                let n = count(row.try_get(1)?);
                match state.parse::<JobState>() {
                    Ok(JobState::Queued) => stats.queued = n,
                    Ok(JobState::Running) => stats.running = n,
                    Ok(JobState::Succeeded) => stats.succeeded = n,
                    Ok(JobState::Failed) => stats.failed = n,
                    Ok(JobState::Cancelled) => stats.cancelled = n,
                    Err(e) => return Err(JobError::Corrupt(format!("job state: {e}"))),
                }
            }
            stats.mean_run_secs = client
                .query_one(
                    "SELECT AVG(run_secs) FROM (SELECT run_secs FROM jobs
                     WHERE state = 'succeeded' AND run_secs IS NOT NULL
                     ORDER BY finished_at DESC LIMIT $1) AS recent",
                    &[&(RECENT_RUNS as i64)],
                )?
                .try_get(0)?;
            let busy: i64 = client
                .query_one(
                    "SELECT COUNT(DISTINCT worker) FROM jobs
                     WHERE state = 'running' AND lease_until > now()",
                    &[],
                )?
                .try_get(0)?;
            stats.busy_workers = Some(count(busy));
            Ok(stats)
        })
    }

    fn lease(&self) -> Option<Duration> {
        Some(self.options.lease)
    }

    fn subscribe(&self, sink: Box<dyn Fn(StoreEvent) + Send + Sync>) -> Result<bool, JobError> {
        let config = self.pool.config.clone();
        let closed = Arc::clone(&self.closed);
        std::thread::Builder::new()
            .name("job-store-listen".into())
            .spawn(move || listen(config, closed, sink))
            .map_err(JobError::Spawn)?;
        Ok(true)
    }
}

/// The listener thread: one `LISTEN` connection, reconnected while the store lives. Every
/// (re)connection is announced as [`StoreEvent::Resync`], because notifications sent while it
/// was down are lost.
fn listen(
    config: postgres::Config,
    closed: Arc<AtomicBool>,
    sink: Box<dyn Fn(StoreEvent) + Send + Sync>,
) {
    // How often the thread looks at `closed` while no notification arrives.
    const TICK: Duration = Duration::from_millis(500);
    let mut down_since: Option<std::time::Instant> = None;
    while !closed.load(Ordering::SeqCst) {
        let mut client = match config.connect(NoTls) {
            Ok(client) => client,
            Err(err) => {
                if down_since.is_none() {
                    tracing::warn!(error = %err, "job store listener cannot connect; retrying");
                    down_since = Some(std::time::Instant::now());
                }
                std::thread::sleep(TICK);
                continue;
            }
        };
        if let Err(err) = client.batch_execute(&format!("LISTEN {CHANNEL}")) {
            tracing::warn!(error = %err, "job store listener cannot LISTEN; retrying");
            std::thread::sleep(TICK);
            continue;
        }
        if let Some(since) = down_since.take() {
            tracing::info!(
                down_secs = since.elapsed().as_secs_f64(),
                "job store listener reconnected"
            );
        }
        sink(StoreEvent::Resync);
        while !closed.load(Ordering::SeqCst) {
            let mut notifications = client.notifications();
            let mut batch = notifications.timeout_iter(TICK);
            match batch.next() {
                Ok(Some(note)) => sink(parse_event(note.payload())),
                Ok(None) => {}
                Err(err) => {
                    tracing::warn!(error = %err, "job store listener lost its connection");
                    down_since = Some(std::time::Instant::now());
                    break;
                }
            }
        }
    }
}

/// `<event>:<job id>` as [`notify`] writes it; anything else asks for a resync.
fn parse_event(payload: &str) -> StoreEvent {
    match payload.split_once(':') {
        Some(("queued", _)) => StoreEvent::Queued,
        Some(("finished", id)) => StoreEvent::Finished(id.to_string()),
        Some(("cancel", id)) => StoreEvent::CancelRequested(id.to_string()),
        _ => StoreEvent::Resync,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notification_payloads_name_the_event_and_the_job() {
        assert_eq!(parse_event("queued:abc"), StoreEvent::Queued);
        assert_eq!(
            parse_event("finished:abc"),
            StoreEvent::Finished("abc".into())
        );
        assert_eq!(
            parse_event("cancel:abc"),
            StoreEvent::CancelRequested("abc".into())
        );
        assert_eq!(parse_event("garbage"), StoreEvent::Resync);
    }
}
