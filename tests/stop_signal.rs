//! A SIGTERM sent to the process reaches the service's stop-signal waiter
//! (`http::signals::StopSignals`) while METIS orders matrices on two other threads, and nothing
//! else happens to the process.
//!
//! The crash behind it: `METIS_NodeND` installs a process-wide SIGTERM handler that long-jumps
//! with a per-thread buffer, so a SIGTERM delivered to a thread outside METIS crashed the
//! service with SIGSEGV (seen at the end of a schemathesis run, and in 2 of 7 SIGTERMs during a
//! default `/solve`). This fails — the process dies by the signal or by SIGSEGV, or the waiter
//! never hears it — if the stop signals are not blocked in every thread before METIS runs. It
//! cannot tell how long a window a handler-based waiter would have had: it checks the mechanism
//! the service uses, not every timing. Its own binary without the test harness, because it
//! signals its own process.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use elbow_effort::fem::assembly::Pattern;
use elbow_effort::fem::ordering::nested_dissection;
use elbow_effort::http::signals::StopSignals;
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;

/// Upper-triangular pattern of a 7-point stencil on an `n`³ grid: a graph METIS needs a while
/// to dissect (about a tenth of a second at n = 40).
fn grid_pattern(n: usize) -> Pattern {
    let index = |x: usize, y: usize, z: usize| x + n * (y + n * z);
    let mut col_ptr = vec![0];
    let mut row_idx = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let mut rows = vec![index(x, y, z)];
                if x > 0 {
                    rows.push(index(x - 1, y, z));
                }
                if y > 0 {
                    rows.push(index(x, y - 1, z));
                }
                if z > 0 {
                    rows.push(index(x, y, z - 1));
                }
                rows.sort_unstable();
                row_idx.extend(rows);
                col_ptr.push(row_idx.len());
            }
        }
    }
    Pattern {
        n: n * n * n,
        col_ptr,
        row_idx,
    }
}

fn main() {
    // As `http::serve::serve` does: before any other thread starts.
    let signals = StopSignals::take_over().expect("the stop signals are taken over");
    let pattern = Arc::new(grid_pattern(40));
    let stop = Arc::new(AtomicBool::new(false));
    let orderings = Arc::new(AtomicUsize::new(0));
    let workers: Vec<_> = (0..2)
        .map(|_| {
            let (pattern, stop, orderings) = (pattern.clone(), stop.clone(), orderings.clone());
            std::thread::spawn(move || {
                let groups: Vec<usize> = (0..pattern.n).collect();
                while !stop.load(Ordering::SeqCst) {
                    let order = nested_dissection(&pattern, &groups, pattern.n)
                        .expect("METIS orders the grid");
                    assert_eq!(order.len(), pattern.n);
                    orderings.fetch_add(1, Ordering::SeqCst);
                }
            })
        })
        .collect();
    // Both workers well inside METIS before the signal: wait for the first orderings to end.
    while orderings.load(Ordering::SeqCst) < 2 {
        std::thread::sleep(Duration::from_millis(5));
    }
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_time()
        .build()
        .unwrap();
    kill(Pid::this(), Signal::SIGTERM).expect("the process signals itself");
    let heard = runtime
        .block_on(async { tokio::time::timeout(Duration::from_secs(20), signals.received()).await })
        .expect("the waiter hears the SIGTERM within 20 s");
    assert_eq!(heard, "SIGTERM");
    stop.store(true, Ordering::SeqCst);
    for worker in workers {
        worker.join().expect("the METIS threads end normally");
    }
    println!(
        "stop_signal: SIGTERM heard by the waiter during {} METIS orderings on two threads",
        orderings.load(Ordering::SeqCst)
    );
}
