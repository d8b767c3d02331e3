//! The job store and the queue without workers: ordering, atomic claims, idempotency,
//! back-pressure, listing, the file's ownership and schema version.

use std::collections::HashSet;
use std::sync::{Arc, Barrier};
use std::time::Duration;

use serde_json::json;

use elbow_effort::jobs::{
    JobError, JobKind, JobOutput, JobState, JobStore, ListQuery, NewJob, NoHooks, Outcome,
    QueueConfig, QueueStats, SqliteJobStore, SqliteOptions, WorkerPool, DB_FILE, SCHEMA_VERSION,
};

use crate::support::{
    open_queue, open_store, open_store_with_lease, place, pool_config, runner, solve, temp_dir,
    Backend,
};

fn jobs_are_claimed_oldest_first(backend: Backend) {
    let dir = place(&backend);
    let store = open_store(&dir);
    let ids: Vec<String> = (0..3)
        .map(|n| created(store.submit(&solve(n), 10)))
        .collect();

    let claimed: Vec<String> = (0..3)
        .map(|_| store.claim_next("w").unwrap().expect("a job").id)
        .collect();

    assert_eq!(claimed, ids);
    assert!(store.claim_next("w").unwrap().is_none(), "nothing left");
}

fn a_claimed_job_is_not_claimed_twice(backend: Backend) {
    const JOBS: u32 = 60;
    let dir = place(&backend);
    let store = open_store(&dir);
    let submitted: HashSet<String> = (0..JOBS)
        .map(|n| created(store.submit(&solve(n), JOBS as usize)))
        .collect();

    // Two claimers start together and claim until the queue is empty.
    let start = Arc::new(Barrier::new(2));
    let racers: Vec<_> = ["a", "b"]
        .into_iter()
        .map(|name| {
            let store = Arc::clone(&store);
            let start = Arc::clone(&start);
            std::thread::spawn(move || {
                start.wait();
                let mut mine = Vec::new();
                while let Some(job) = store.claim_next(name).unwrap() {
                    assert_eq!(job.state, JobState::Running);
                    assert_eq!(job.worker.as_deref(), Some(name));
                    mine.push(job.id);
                }
                mine
            })
        })
        .collect();
    let claims: Vec<Vec<String>> = racers.into_iter().map(|r| r.join().unwrap()).collect();

    let all: Vec<&String> = claims.iter().flatten().collect();
    let distinct: HashSet<String> = all.iter().map(|s| s.to_string()).collect();
    assert_eq!(all.len(), JOBS as usize, "every job claimed exactly once");
    assert_eq!(distinct, submitted);
    for id in &submitted {
        assert_eq!(store.get(id).unwrap().attempts, 1, "{id}");
    }
}

fn a_worker_that_lost_its_job_can_neither_report_nor_finish_it(backend: Backend) {
    let dir = place(&backend);
    // A zero lease: the claim below has expired by the time recovery looks (PostgreSQL).
    let store = open_store_with_lease(&dir, Duration::ZERO);
    let id = created(store.submit(&solve(94), 10));
    store.claim_next("old").unwrap().expect("claimed");
    // The old worker's lease "expires": recovery puts the job back and a new worker takes it.
    store.requeue_running(3).unwrap();
    store.claim_next("new").unwrap().expect("claimed again");

    let late_progress = store.update_progress(&id, "old", "solving", 0.9);
    let late_heartbeat = store.heartbeat(&id, "old");
    let late_finish = store.finish(&id, "old", Outcome::Failed("stale"));
    let late_release = store.release(&id, "old");

    for refused in [
        late_progress.err(),
        late_heartbeat.err(),
        late_finish.err(),
        late_release.err(),
    ] {
        assert!(
            matches!(&refused, Some(JobError::LeaseLost { worker, .. }) if worker == "old"),
            "{refused:?}"
        );
    }
    let output = JobOutput::new(json!({"ok": true}));
    let done = store
        .finish(&id, "new", Outcome::Succeeded(&output))
        .unwrap();
    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(done.attempts, 2);
    assert!(matches!(
        store.finish(&id, "new", Outcome::Cancelled),
        Err(JobError::LeaseLost {
            state: JobState::Succeeded,
            ..
        })
    ));
}

fn the_same_idempotency_key_and_body_returns_the_same_job(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let body = json!({"angle": 94, "load": 150, "model": {"h": 4.0, "joint": "hinge"}});
    // The same body with its keys in another order is the same request.
    let reordered = json!({"model": {"joint": "hinge", "h": 4.0}, "load": 150, "angle": 94});

    let first = queue
        .submit(NewJob::new(JobKind::new("solve"), body).with_idempotency_key("k-1"))
        .unwrap();
    let again = queue
        .submit(NewJob::new(JobKind::new("solve"), reordered).with_idempotency_key("k-1"))
        .unwrap();

    assert!(first.created);
    assert!(!again.created);
    assert_eq!(again.job.id, first.job.id);
    assert_eq!(queue.stats().unwrap().queued, 1, "no second job");
}

fn the_same_key_with_another_body_is_a_conflict(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let first = queue
        .submit(solve(94).with_idempotency_key("k-2"))
        .unwrap()
        .job;

    let other_body = queue.submit(solve(95).with_idempotency_key("k-2"));
    let other_kind = queue.submit(
        NewJob::new(JobKind::new("sweep"), first.request.clone()).with_idempotency_key("k-2"),
    );

    for refused in [other_body, other_kind] {
        match refused {
            Err(JobError::IdempotencyConflict { key, existing }) => {
                assert_eq!(key, "k-2");
                assert_eq!(existing, first.id);
            }
            other => panic!("expected a conflict, got {other:?}"),
        }
    }
    assert_eq!(queue.stats().unwrap().queued, 1);
}

fn a_full_queue_refuses_with_retry_after(backend: Backend) {
    let dir = place(&backend);
    let config = QueueConfig {
        capacity: 2,
        assumed_run_time: Duration::from_secs(30),
        ..QueueConfig::default()
    };
    let queue = open_queue(&dir, config);
    let first = queue
        .submit(solve(1).with_idempotency_key("first"))
        .unwrap()
        .job;
    queue.submit(solve(2)).unwrap();

    let refused = queue.submit(solve(3));

    // No job has run yet, no pool is started: one assumed run time (30 s) for one worker.
    match refused {
        Err(JobError::QueueFull {
            capacity,
            retry_after_secs,
        }) => {
            assert_eq!(capacity, 2);
            assert_eq!(retry_after_secs, 30);
        }
        other => panic!("expected QueueFull, got {other:?}"),
    }
    assert_eq!(queue.stats().unwrap().queued, 2, "nothing was written");
    // A retry of an accepted request still gets its job, full or not.
    let replay = queue
        .submit(solve(1).with_idempotency_key("first"))
        .unwrap();
    assert_eq!(replay.job.id, first.id);
    // Cancelling a queued job frees its slot.
    queue.cancel(&first.id).unwrap();
    assert!(queue.submit(solve(3)).unwrap().created);
}

fn the_retry_after_estimate_is_the_mean_run_time_shared_by_the_workers(backend: Backend) {
    let dir = place(&backend);
    let config = QueueConfig {
        max_retry_after: Duration::from_secs(100),
        ..QueueConfig::default()
    };
    let queue = open_queue(&dir, config);
    let recent = |secs: f64| QueueStats {
        mean_run_secs: Some(secs),
        ..QueueStats::default()
    };

    assert_eq!(
        queue.retry_after_secs(&recent(90.0)),
        90,
        "no pool: one worker"
    );
    let idle = runner(|_, _| unreachable!("no job is submitted"));
    let pool = WorkerPool::start(&queue, idle, Arc::new(NoHooks), pool_config(2)).unwrap();
    assert_eq!(queue.retry_after_secs(&recent(90.0)), 45, "two workers");
    assert_eq!(queue.retry_after_secs(&recent(0.2)), 1, "at least a second");
    assert_eq!(queue.retry_after_secs(&recent(1e6)), 100, "at most the cap");
    // A shared store counts the busy workers of every replica; one that sees none falls back
    // on this process's own. A store one process owns leaves the count to the queue.
    let cluster = |busy: u64| QueueStats {
        busy_workers: Some(busy),
        ..recent(90.0)
    };
    assert_eq!(
        queue.retry_after_secs(&cluster(3)),
        30,
        "three across replicas"
    );
    assert_eq!(
        queue.retry_after_secs(&cluster(0)),
        45,
        "none busy: our two"
    );
    let shared = matches!(backend, Backend::Postgres(_));
    let busy = queue.stats().unwrap().busy_workers;
    assert_eq!(busy, shared.then_some(0), "no claim yet");
    pool.shutdown(Duration::from_secs(5));
    assert_eq!(queue.workers(), 0);
}

fn listing_filters_by_state_and_paginates(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let store = queue.store();
    let ids: Vec<String> = (0..5)
        .map(|n| queue.submit(solve(n)).unwrap().job.id)
        .collect();
    // j0, j1 running; j2 cancelled; j3, j4 queued; j5 a queued sweep.
    store.claim_next("w").unwrap();
    store.claim_next("w").unwrap();
    queue.cancel(&ids[2]).unwrap();
    let sweep = queue
        .submit(NewJob::new(
            JobKind::new("sweep"),
            json!({"angles": [44, 94]}),
        ))
        .unwrap()
        .job
        .id;

    let list = |state, kind, limit, cursor: Option<String>| {
        queue
            .list(&ListQuery {
                state,
                kind,
                limit,
                cursor,
            })
            .unwrap()
    };
    let ids_of = |page: &elbow_effort::jobs::JobPage| -> Vec<String> {
        page.jobs.iter().map(|j| j.id.clone()).collect()
    };

    let queued = list(
        Some(JobState::Queued),
        Some(JobKind::new("solve")),
        50,
        None,
    );
    assert_eq!(ids_of(&queued), [ids[4].clone(), ids[3].clone()]);
    assert_eq!(queued.next_cursor, None);
    let running = list(Some(JobState::Running), None, 50, None);
    assert_eq!(ids_of(&running), [ids[1].clone(), ids[0].clone()]);
    let cancelled = list(Some(JobState::Cancelled), None, 50, None);
    assert_eq!(ids_of(&cancelled), [ids[2].clone()]);
    let sweeps = list(None, Some(JobKind::new("sweep")), 50, None);
    assert_eq!(ids_of(&sweeps), std::slice::from_ref(&sweep));

    // All six, newest first, two per page.
    let mut pages = Vec::new();
    let mut cursor = None;
    loop {
        let page = list(None, None, 2, cursor);
        assert!(page.jobs.len() <= 2);
        pages.push(ids_of(&page));
        cursor = page.next_cursor;
        if cursor.is_none() {
            break;
        }
    }
    let expected = vec![
        vec![sweep, ids[4].clone()],
        vec![ids[3].clone(), ids[2].clone()],
        vec![ids[1].clone(), ids[0].clone()],
    ];
    assert_eq!(pages, expected);

    // What the API documents as a cursor (`^[1-9][0-9]{0,17}$`) and nothing else.
    for text in [
        "not-a-cursor",
        "",
        "0",
        "-3",
        "+3",
        "03",
        "1e3",
        "1234567890123456789",
    ] {
        let bad = queue.list(&ListQuery {
            cursor: Some(text.into()),
            ..ListQuery::default()
        });
        assert!(
            matches!(bad, Err(JobError::InvalidCursor(_))),
            "{text:?}: {bad:?}"
        );
    }
    let last_page = queue
        .list(&ListQuery {
            cursor: Some("999999999999999999".into()),
            ..ListQuery::default()
        })
        .expect("an 18-digit cursor is well formed");
    assert_eq!(last_page.jobs.len(), 5 + 1, "every job is older than it");
}

fn an_unknown_job_is_not_found(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let missing = "00000000-0000-4000-8000-000000000000";
    assert!(matches!(queue.get(missing), Err(JobError::NotFound { id }) if id == missing));
    assert!(matches!(
        queue.cancel(missing),
        Err(JobError::NotFound { .. })
    ));
    assert!(matches!(
        queue.result(missing),
        Err(JobError::NotFound { .. })
    ));
}

fn a_job_serialises_to_the_api_shape(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let job = queue.submit(solve(94)).unwrap().job;

    let body = serde_json::to_value(&job).unwrap();

    for key in [
        "id",
        "kind",
        "state",
        "progress",
        "stage",
        "created_at",
        "started_at",
        "finished_at",
        "error",
    ] {
        assert!(body.get(key).is_some(), "missing {key} in {body}");
    }
    assert_eq!(body["kind"], "solve");
    assert_eq!(body["state"], "queued");
    assert_eq!(body["progress"], 0.0);
    assert!(body["started_at"].is_null());
    let created = body["created_at"].as_str().unwrap();
    assert!(
        created.ends_with('Z') && created.len() == "2026-01-01T00:00:00.000Z".len(),
        "RFC 3339 UTC with milliseconds: {created}"
    );
    assert!(uuid::Uuid::parse_str(&job.id).is_ok(), "a UUID: {}", job.id);
}

#[test]
fn a_store_in_use_by_another_process_is_refused() {
    let dir = temp_dir();
    let first = SqliteJobStore::open(dir.path()).unwrap();
    assert!(first.path().ends_with(DB_FILE));

    let quick = SqliteOptions {
        busy_timeout: Duration::from_millis(50),
    };
    let second = SqliteJobStore::open_with(dir.path(), quick);

    assert!(
        matches!(second, Err(JobError::StoreInUse { .. })),
        "{second:?}"
    );
    drop(first);
    assert!(
        SqliteJobStore::open_with(dir.path(), quick).is_ok(),
        "free again once closed"
    );
}

#[test]
fn a_store_written_by_a_newer_build_is_refused() {
    let dir = temp_dir();
    drop(SqliteJobStore::open(dir.path()).unwrap());
    let raw = rusqlite::Connection::open(dir.path().join(DB_FILE)).unwrap();
    raw.pragma_update(None, "user_version", SCHEMA_VERSION + 1)
        .unwrap();
    drop(raw);

    let reopened = SqliteJobStore::open(dir.path());

    match reopened {
        Err(JobError::SchemaTooNew {
            found, supported, ..
        }) => {
            assert_eq!(found, SCHEMA_VERSION + 1);
            assert_eq!(supported, SCHEMA_VERSION);
        }
        other => panic!("expected SchemaTooNew, got {other:?}"),
    }
}

#[test]
fn the_store_is_migrated_once_and_reopens_at_its_version() {
    let dir = temp_dir();
    let store = SqliteJobStore::open(dir.path()).unwrap();
    let id = created(store.submit(&solve(1), 10));
    drop(store);

    let store = SqliteJobStore::open(dir.path()).unwrap();

    assert_eq!(store.get(&id).unwrap().state, JobState::Queued);
    drop(store);
    let raw = rusqlite::Connection::open(dir.path().join(DB_FILE)).unwrap();
    let version: i64 = raw
        .pragma_query_value(None, "user_version", |r| r.get(0))
        .unwrap();
    let journal: String = raw
        .pragma_query_value(None, "journal_mode", |r| r.get(0))
        .unwrap();
    assert_eq!(version, SCHEMA_VERSION);
    assert_eq!(journal, "wal");
}

fn created(submission: Result<elbow_effort::jobs::Submission, JobError>) -> String {
    match submission.unwrap() {
        elbow_effort::jobs::Submission::Created(job) => job.id,
        other => panic!("expected a new job, got {other:?}"),
    }
}

crate::on_both_stores!(
    jobs_are_claimed_oldest_first,
    a_claimed_job_is_not_claimed_twice,
    a_worker_that_lost_its_job_can_neither_report_nor_finish_it,
    the_same_idempotency_key_and_body_returns_the_same_job,
    the_same_key_with_another_body_is_a_conflict,
    a_full_queue_refuses_with_retry_after,
    the_retry_after_estimate_is_the_mean_run_time_shared_by_the_workers,
    listing_filters_by_state_and_paginates,
    an_unknown_job_is_not_found,
    a_job_serialises_to_the_api_shape,
);
