//! Nothing submitted is lost: jobs survive a crash (in-process and a real aborted process), a
//! graceful shutdown puts running jobs back in the queue, and results outlive the process.

use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::json;

use elbow_effort::jobs::{
    ArtifactInfo, JobError, JobOutput, JobQueue, JobState, NoHooks, PoolConfig, QueueConfig,
    WorkerPool,
};

use crate::support::{
    open_sqlite_queue, open_sqlite_store, pool_config, runner, solve, temp_dir, Gate, PATIENCE,
};

fn quick_pool(queue: &JobQueue) -> WorkerPool {
    WorkerPool::start(
        queue,
        runner(|job, _| Ok(JobOutput::new(json!({"solved": job.request["angle"]})))),
        Arc::new(NoHooks),
        pool_config(1),
    )
    .unwrap()
}

#[test]
fn running_jobs_are_requeued_when_the_store_is_reopened() {
    let dir = temp_dir();
    let id = {
        let store = open_sqlite_store(dir.path());
        store.submit(&solve(94), 10).unwrap();
        let id = store
            .claim_next("dead/worker-0")
            .unwrap()
            .expect("claimed")
            .id;
        store
            .update_progress(&id, "dead/worker-0", "solving", 0.4)
            .unwrap();
        id
        // The store is dropped here with the job still running: the process "died".
    };

    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());

    assert_eq!(queue.recovery().requeued, vec![id.clone()]);
    let job = queue.get(&id).unwrap();
    assert_eq!(job.state, JobState::Queued);
    assert_eq!(job.attempts, 1);
    assert_eq!((job.progress, job.stage.as_deref()), (0.0, None));
    assert!(job.started_at.is_none() && job.worker.is_none());
    let pool = quick_pool(&queue);
    let done = queue.wait(&id, PATIENCE).unwrap();
    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(done.attempts, 2);
    assert_eq!(queue.result(&id).unwrap().result, json!({"solved": 94}));
    pool.shutdown(PATIENCE);
}

/// Set in the child process of the next test: the data dir it runs in.
const CRASH_DIR: &str = "ELBOW_EFFORT_JOBS_CRASH_DIR";

#[test]
fn a_job_running_when_its_process_aborts_is_run_again() {
    if let Ok(dir) = std::env::var(CRASH_DIR) {
        // Child: start a real worker whose runner aborts the whole process mid-job — no
        // destructor runs, the store is never closed, like `kill -9`.
        let queue = open_sqlite_queue(dir.as_ref(), QueueConfig::default());
        let _pool = WorkerPool::start(
            &queue,
            runner(|_, ctx| {
                ctx.progress("factorizing", 0.6);
                std::process::abort();
            }),
            Arc::new(NoHooks),
            pool_config(1),
        )
        .unwrap();
        let id = queue.submit(solve(94)).unwrap().job.id;
        queue.wait(&id, PATIENCE).unwrap();
        unreachable!("the runner aborts the process");
    }
    let dir = temp_dir();
    // This test's name as the harness lists it: the module path below the crate, then the name.
    let this_test = "a_job_running_when_its_process_aborts_is_run_again";
    let this_test = match module_path!().split_once("::") {
        Some((_, module)) => format!("{module}::{this_test}"),
        None => this_test.to_string(),
    };
    let child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", &this_test, "--test-threads=1"])
        .env(CRASH_DIR, dir.path())
        .output()
        .expect("the child test process runs");
    assert!(!child.status.success(), "the child aborted: {child:?}");

    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());

    assert_eq!(queue.recovery().requeued.len(), 1, "{:?}", queue.recovery());
    let id = queue.recovery().requeued[0].clone();
    let pool = quick_pool(&queue);
    let done = queue.wait(&id, PATIENCE).unwrap();
    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(done.attempts, 2);
    pool.shutdown(PATIENCE);
}

#[test]
fn a_job_that_keeps_killing_its_process_is_given_up() {
    let dir = temp_dir();
    let config = QueueConfig {
        max_attempts: 2,
        ..QueueConfig::default()
    };
    let id = open_sqlite_queue(dir.path(), config.clone())
        .submit(solve(94))
        .unwrap()
        .job
        .id;
    for _ in 0..2 {
        // Each time: a process opens the queue, starts the job, and dies without finishing it.
        let queue = open_sqlite_queue(dir.path(), config.clone());
        queue
            .store()
            .claim_next("doomed")
            .unwrap()
            .expect("claimed");
    }

    let queue = open_sqlite_queue(dir.path(), config);

    assert_eq!(queue.recovery().given_up, vec![id.clone()]);
    let job = queue.get(&id).unwrap();
    assert_eq!(job.state, JobState::Failed);
    let error = job.error.unwrap();
    assert!(error.contains("abandoned after 2 attempts"), "{error}");
}

#[test]
fn a_cancel_requested_before_a_crash_is_honoured_on_restart() {
    let dir = temp_dir();
    let id = {
        let queue = open_sqlite_queue(dir.path(), QueueConfig::default());
        let id = queue.submit(solve(94)).unwrap().job.id;
        queue.store().claim_next("doomed").unwrap();
        assert!(queue.cancel(&id).unwrap().cancel_requested);
        id
    };

    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());

    assert_eq!(queue.recovery().cancelled, vec![id.clone()]);
    assert_eq!(queue.get(&id).unwrap().state, JobState::Cancelled);
}

/// A runner that reaches no checkpoint before the shutdown deadline (a long factorisation) is
/// still handed back at the deadline, in its worker's name: queued again with its attempt not
/// counted, never left `running` for the next start to count as a crash.
#[test]
fn shutdown_hands_back_a_job_that_reaches_no_checkpoint_in_time() {
    let dir = temp_dir();
    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());
    let gate = Gate::new();
    let g = Arc::clone(&gate);
    let pool = WorkerPool::start(
        &queue,
        runner(move |job, ctx| {
            g.arrive(job.id.clone());
            // Deaf to the stop for longer than the deadline below.
            std::thread::sleep(Duration::from_secs(2));
            match ctx.checkpoint() {
                Err(stop) => Err(stop.into()),
                Ok(()) => unreachable!("the pool was shut down meanwhile"),
            }
        }),
        Arc::new(NoHooks),
        PoolConfig {
            heartbeat_interval: Duration::from_secs(3600),
            ..pool_config(1)
        },
    )
    .unwrap();
    let running = queue.submit(solve(1)).unwrap().job.id;
    assert_eq!(gate.arrival(), running);

    let report = pool.shutdown(Duration::from_millis(200));

    assert_eq!(report.requeued, vec![running.clone()]);
    assert!(report.still_running.is_empty());
    let job = queue.get(&running).unwrap();
    assert_eq!(job.state, JobState::Queued, "handed back, not left running");
    assert_eq!(job.attempts, 0, "a shutdown is not an attempt");
}

#[test]
fn shutdown_requeues_running_jobs() {
    let dir = temp_dir();
    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());
    let gate = Gate::new();
    let g = Arc::clone(&gate);
    let pool = WorkerPool::start(
        &queue,
        runner(move |job, ctx| {
            ctx.progress("solving", 0.3);
            g.arrive(job.id.clone());
            // Simulated FE work that reaches a checkpoint every millisecond.
            let began = Instant::now();
            while began.elapsed() < PATIENCE {
                if let Err(stop) = ctx.checkpoint() {
                    g.arrive(format!("{stop:?}"));
                    return Err(stop.into());
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            unreachable!("the shutdown never reached the checkpoint")
        }),
        Arc::new(NoHooks),
        PoolConfig {
            heartbeat_interval: Duration::from_secs(3600),
            ..pool_config(1)
        },
    )
    .unwrap();
    let running = queue.submit(solve(1)).unwrap().job.id;
    assert_eq!(gate.arrival(), running);
    let waiting = queue.submit(solve(2)).unwrap().job.id;

    let report = pool.shutdown(PATIENCE);

    assert_eq!(report.requeued, vec![running.clone()]);
    assert!(report.still_running.is_empty());
    assert_eq!(gate.arrival(), "ShuttingDown");
    let job = queue.get(&running).unwrap();
    assert_eq!(job.state, JobState::Queued, "not lost, not failed");
    assert_eq!(job.attempts, 0, "a clean hand-back is not an attempt");
    assert_eq!((job.progress, job.stage.as_deref()), (0.0, None));
    assert_eq!(queue.get(&waiting).unwrap().state, JobState::Queued);
    // The next pool (the next process) runs both, oldest first.
    let pool = quick_pool(&queue);
    for id in [&running, &waiting] {
        assert_eq!(queue.wait(id, PATIENCE).unwrap().state, JobState::Succeeded);
    }
    pool.shutdown(PATIENCE);
}

#[test]
fn results_and_artifacts_survive_reopening() {
    let dir = temp_dir();
    // Not valid UTF-8, so a text round trip would show.
    let vtu: Vec<u8> = (0..=255u8).cycle().take(10_000).collect();
    let result = json!({"rows": [{"angle_deg": 94.0, "muscle": "long_biceps", "force_n": 333.0}]});
    let id = {
        let queue = open_sqlite_queue(dir.path(), QueueConfig::default());
        let (bytes, body) = (vtu.clone(), result.clone());
        let pool = WorkerPool::start(
            &queue,
            runner(move |_, _| {
                Ok(JobOutput::new(body.clone())
                    .with_artifact("result.vtu", bytes.clone())
                    .with_artifact("mesh.json", b"{}".to_vec()))
            }),
            Arc::new(NoHooks),
            pool_config(1),
        )
        .unwrap();
        let id = queue.submit(solve(94)).unwrap().job.id;
        assert_eq!(
            queue.wait(&id, PATIENCE).unwrap().state,
            JobState::Succeeded
        );
        pool.shutdown(PATIENCE);
        id
    };

    let queue = open_sqlite_queue(dir.path(), QueueConfig::default());

    assert_eq!(queue.recovery(), &Default::default());
    assert_eq!(queue.get(&id).unwrap().state, JobState::Succeeded);
    let stored = queue.result(&id).unwrap();
    assert_eq!(stored.result, result);
    assert_eq!(
        stored.artifacts,
        [
            ArtifactInfo {
                name: "mesh.json".into(),
                size_bytes: 2
            },
            ArtifactInfo {
                name: "result.vtu".into(),
                size_bytes: 10_000
            },
        ]
    );
    assert_eq!(queue.artifact(&id, "result.vtu").unwrap(), vtu);
    match queue.artifact(&id, "stress.vtu") {
        Err(JobError::ArtifactNotFound { available, .. }) => {
            assert_eq!(available, ["mesh.json", "result.vtu"])
        }
        other => panic!("expected ArtifactNotFound, got {other:?}"),
    }
    let stats = queue.stats().unwrap();
    assert_eq!((stats.succeeded, stats.queued, stats.running), (1, 0, 0));
    assert!(stats.mean_run_secs.is_some());
}
