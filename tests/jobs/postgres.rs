//! What only the shared PostgreSQL store does: leases that expire and are taken back by any
//! replica, migrations that two replicas may run at once, and a database that cannot be
//! reached answered as unavailable (503 with Retry-After at the edge), not as a fault.

use std::time::{Duration, Instant};

use elbow_effort::jobs::{
    JobError, JobState, JobStore, PostgresJobStore, PostgresOptions, PG_SCHEMA_VERSION,
};

use crate::support::{fresh_database, open_store_with_lease, place, solve, Backend, PATIENCE};

fn server(test: &str) -> Option<String> {
    match Backend::postgres(test)? {
        Backend::Postgres(url) => Some(url),
        Backend::Sqlite => None,
    }
}

fn created(store: &dyn JobStore) -> String {
    match store.submit(&solve(94), 10).unwrap() {
        elbow_effort::jobs::Submission::Created(job) => job.id,
        other => panic!("not created: {other:?}"),
    }
}

#[test]
fn only_an_expired_lease_is_taken_back_and_a_renewed_one_never() {
    let Some(server) = server("only_an_expired_lease_is_taken_back_and_a_renewed_one_never") else {
        return;
    };
    let dir = place(&Backend::Postgres(server));
    let lease = Duration::from_secs(1);
    let store = open_store_with_lease(&dir, lease);
    let (dead, alive) = (created(&*store), created(&*store));
    let claimed_at = Instant::now();
    assert_eq!(store.claim_next("dead/worker-0").unwrap().unwrap().id, dead);
    assert_eq!(
        store.claim_next("alive/worker-0").unwrap().unwrap().id,
        alive
    );

    // Within the lease nothing is orphaned: another replica's sweep leaves both alone.
    let early = store.requeue_running(3).unwrap();
    if claimed_at.elapsed() < lease {
        assert!(early.requeued.is_empty(), "{early:?}");
    }
    // The live worker renews its lease a third of a lease apart; the dead one never does.
    let deadline = Instant::now() + PATIENCE;
    let recovery = loop {
        assert!(!store.heartbeat(&alive, "alive/worker-0").unwrap());
        let recovery = store.requeue_running(3).unwrap();
        if !recovery.requeued.is_empty() {
            break recovery;
        }
        assert!(
            Instant::now() < deadline,
            "the dead worker's lease never expired"
        );
        std::thread::sleep(lease / 3);
    };
    assert!(
        claimed_at.elapsed() >= lease,
        "taken back before its lease ended"
    );
    assert_eq!(recovery.requeued, vec![dead.clone()]);
    assert_eq!(store.get(&alive).unwrap().state, JobState::Running);
    let again = store.get(&dead).unwrap();
    assert_eq!((again.state, again.attempts), (JobState::Queued, 1));
    // Fencing: the dead worker, back from a long pause, cannot touch the job any more.
    assert!(matches!(
        store.heartbeat(&dead, "dead/worker-0"),
        Err(JobError::LeaseLost { .. })
    ));
}

#[test]
fn busy_workers_are_the_claims_of_every_replica_whose_lease_is_live() {
    let Some(server) = server("busy_workers_are_the_claims_of_every_replica_whose_lease_is_live")
    else {
        return;
    };
    let dir = place(&Backend::Postgres(server));
    let lease = Duration::from_secs(1);
    let store = open_store_with_lease(&dir, lease);
    let (dead, alive) = (created(&*store), created(&*store));
    created(&*store);
    assert_eq!(store.stats().unwrap().busy_workers, Some(0));
    // Two replicas' workers, one claim each; the third job waits.
    assert_eq!(store.claim_next("a/worker-0").unwrap().unwrap().id, dead);
    assert_eq!(store.claim_next("b/worker-0").unwrap().unwrap().id, alive);
    let stats = store.stats().unwrap();
    assert_eq!((stats.busy_workers, stats.queued), (Some(2), 1));
    // Replica a stops renewing: once its lease has run out it no longer counts, even before
    // anyone takes the job back (it is still `running`).
    let deadline = Instant::now() + PATIENCE;
    loop {
        assert!(!store.heartbeat(&alive, "b/worker-0").unwrap());
        let stats = store.stats().unwrap();
        if stats.busy_workers == Some(1) {
            assert_eq!(stats.running, 2);
            break;
        }
        assert!(Instant::now() < deadline, "a's lease never expired");
        std::thread::sleep(lease / 3);
    }
}

#[test]
fn a_job_whose_lease_keeps_expiring_is_given_up_after_max_attempts() {
    let Some(server) = server("a_job_whose_lease_keeps_expiring_is_given_up_after_max_attempts")
    else {
        return;
    };
    let dir = place(&Backend::Postgres(server));
    let store = open_store_with_lease(&dir, Duration::ZERO);
    let id = created(&*store);
    store.claim_next("crash-1").unwrap().unwrap();
    assert_eq!(store.requeue_running(2).unwrap().requeued, vec![id.clone()]);
    store.claim_next("crash-2").unwrap().unwrap();
    // The second start was counted: 2 attempts of at most 2, so the sweep fails it instead of
    // queueing it a third time.
    let recovery = store.requeue_running(2).unwrap();
    assert_eq!(recovery.given_up, vec![id.clone()]);
    let failed = store.get(&id).unwrap();
    assert_eq!(failed.state, JobState::Failed);
    assert!(failed.error.unwrap().contains("abandoned after 2 attempts"));
}

#[test]
fn replicas_starting_together_migrate_the_schema_once() {
    let Some(server) = server("replicas_starting_together_migrate_the_schema_once") else {
        return;
    };
    let url = fresh_database(&server);
    let starters: Vec<_> = (0..4)
        .map(|_| {
            let url = url.clone();
            std::thread::spawn(move || PostgresJobStore::open(&url, PostgresOptions::default()))
        })
        .collect();
    for starter in starters {
        starter
            .join()
            .unwrap()
            .expect("every replica opens the store");
    }
    let mut client = postgres::Client::connect(&url, postgres::NoTls).unwrap();
    let versions: Vec<i64> = client
        .query(
            "SELECT version FROM schema_migrations ORDER BY version",
            &[],
        )
        .unwrap()
        .iter()
        .map(|r| r.get(0))
        .collect();
    assert_eq!(versions, (1..=PG_SCHEMA_VERSION).collect::<Vec<_>>());
}

#[test]
fn a_database_migrated_by_a_newer_build_is_refused() {
    let Some(server) = server("a_database_migrated_by_a_newer_build_is_refused") else {
        return;
    };
    let url = fresh_database(&server);
    drop(PostgresJobStore::open(&url, PostgresOptions::default()).unwrap());
    let mut client = postgres::Client::connect(&url, postgres::NoTls).unwrap();
    client
        .execute(
            "INSERT INTO schema_migrations (version) VALUES ($1)",
            &[&(PG_SCHEMA_VERSION + 1)],
        )
        .unwrap();
    let refused = PostgresJobStore::open(&url, PostgresOptions::default());
    assert!(
        matches!(refused, Err(JobError::DatabaseSchemaTooNew { found, supported })
            if found == PG_SCHEMA_VERSION + 1 && supported == PG_SCHEMA_VERSION),
        "{refused:?}"
    );
}

#[test]
fn an_unreachable_database_is_unavailable_with_a_retry_after() {
    // No server needed: a port nothing listens on (bound, then released).
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("postgres://nobody@127.0.0.1:{port}/none");
    let refused = PostgresJobStore::open(&url, PostgresOptions::default());
    match refused {
        Err(err @ JobError::StoreUnavailable { .. }) => {
            assert_eq!(
                err.retry_after_secs(),
                Some(PostgresOptions::default().retry_after_secs)
            );
            assert!(!err.is_client_error());
        }
        other => panic!("expected StoreUnavailable, got {other:?}"),
    }
}
