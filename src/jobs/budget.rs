//! [`MemoryBudget`]: the memory all the workers of one process may use at once, shared out by
//! the jobs' own estimates ([`super::JobRunner::memory_estimate`]).
//!
//! The pool checks it at the claim: a worker that claims a job whose estimate does not fit
//! beside the running jobs' grants hands the job straight back to the queue (its attempt not
//! counted) and sleeps until a grant is released, so the job's `started_at` is the start of the
//! run that had memory, and on a shared store another replica with room may take it meanwhile.
//! A grant is held until the run's outcome is stored, so the next job starts after the previous
//! one's `finished_at` (docs/DEPLOY.md, "Memory budget"). Depends on: nothing in the crate.

use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// A job that could never start here: it alone needs more than the whole budget.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the job needs about {:.2} GiB, above this server's --job-memory-budget of {:.2} GiB",
    gib(*needed),
    gib(*budget)
)]
pub struct ExceedsBudget {
    pub needed: u64,
    pub budget: u64,
}

fn gib(bytes: u64) -> f64 {
    bytes as f64 / (1u64 << 30) as f64
}

/// The answer to [`MemoryBudget::try_acquire`].
#[derive(Debug)]
pub enum Admission {
    /// The bytes are the job's until the grant is dropped.
    Granted(MemoryGrant),
    /// Not now; `seen` is the release count to pass to [`MemoryBudget::wait_for_release`], so a
    /// release between the refusal and the wait is not missed.
    NoRoom { seen: u64 },
}

/// Bytes granted to running jobs, out of a fixed total. Cheap to clone (shared); two clones
/// are equal.
#[derive(Debug, Clone)]
pub struct MemoryBudget {
    shared: Arc<Shared>,
}

impl PartialEq for MemoryBudget {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.shared, &other.shared)
    }
}

#[derive(Debug)]
struct Shared {
    total: u64,
    state: Mutex<Granted>,
    /// Signalled whenever a grant is released.
    released: Condvar,
}

#[derive(Debug, Default)]
struct Granted {
    bytes: u64,
    /// Grants released so far.
    releases: u64,
}

impl MemoryBudget {
    pub fn new(total_bytes: u64) -> Self {
        Self {
            shared: Arc::new(Shared {
                total: total_bytes,
                state: Mutex::new(Granted::default()),
                released: Condvar::new(),
            }),
        }
    }

    pub fn total_bytes(&self) -> u64 {
        self.shared.total
    }

    /// Bytes held by grants now.
    pub fn granted_bytes(&self) -> u64 {
        self.lock().bytes
    }

    /// Grants `bytes` if they fit beside the grants held; never waits.
    pub fn try_acquire(&self, bytes: u64) -> Result<Admission, ExceedsBudget> {
        let total = self.shared.total;
        if bytes > total {
            return Err(ExceedsBudget {
                needed: bytes,
                budget: total,
            });
        }
        let mut state = self.lock();
        if state.bytes + bytes > total {
            return Ok(Admission::NoRoom {
                seen: state.releases,
            });
        }
        state.bytes += bytes;
        Ok(Admission::Granted(MemoryGrant {
            budget: self.clone(),
            bytes,
        }))
    }

    /// Waits until a grant has been released since `seen` was read, or `timeout` passed, or
    /// `stop()` says so (asked every 100 ms, so a shutdown is not held up by the wait).
    pub fn wait_for_release(&self, seen: u64, timeout: Duration, stop: impl Fn() -> bool) {
        const SLICE: Duration = Duration::from_millis(100);
        let until = Instant::now() + timeout;
        let mut state = self.lock();
        while state.releases == seen && !stop() {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return;
            }
            state = self
                .shared
                .released
                .wait_timeout(state, left.min(SLICE))
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }

    fn lock(&self) -> MutexGuard<'_, Granted> {
        self.shared
            .state
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }
}

/// Memory held by one running job; given back when dropped (also when the run panics).
#[derive(Debug)]
pub struct MemoryGrant {
    budget: MemoryBudget,
    bytes: u64,
}

impl MemoryGrant {
    pub fn bytes(&self) -> u64 {
        self.bytes
    }
}

impl Drop for MemoryGrant {
    fn drop(&mut self) {
        let mut state = self.budget.lock();
        state.bytes = state.bytes.saturating_sub(self.bytes);
        state.releases += 1;
        drop(state);
        self.budget.shared.released.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn granted(admission: Admission) -> MemoryGrant {
        match admission {
            Admission::Granted(grant) => grant,
            Admission::NoRoom { .. } => panic!("expected a grant"),
        }
    }

    #[test]
    fn grants_add_up_to_the_total_and_are_given_back_on_drop() {
        let budget = MemoryBudget::new(10);
        let first = granted(budget.try_acquire(6).unwrap());
        let second = granted(budget.try_acquire(4).unwrap());
        assert_eq!(budget.granted_bytes(), 10);
        assert!(matches!(
            budget.try_acquire(1).unwrap(),
            Admission::NoRoom { seen: 0 }
        ));
        drop(first);
        drop(second);
        assert_eq!(budget.granted_bytes(), 0);
    }

    #[test]
    fn more_than_the_whole_budget_is_refused() {
        let budget = MemoryBudget::new(10);
        assert_eq!(
            budget.try_acquire(11).unwrap_err(),
            ExceedsBudget {
                needed: 11,
                budget: 10
            }
        );
    }

    #[test]
    fn a_release_ends_the_wait_of_whoever_found_no_room() {
        let budget = MemoryBudget::new(10);
        let held = granted(budget.try_acquire(6).unwrap());
        let Admission::NoRoom { seen } = budget.try_acquire(6).unwrap() else {
            panic!("6 + 6 > 10 must not fit");
        };
        let waiter = {
            let budget = budget.clone();
            std::thread::spawn(move || {
                // Far longer than the test takes: only the release can end it in time.
                budget.wait_for_release(seen, Duration::from_secs(60), || false);
                granted(budget.try_acquire(6).unwrap()).bytes()
            })
        };
        drop(held);
        assert_eq!(waiter.join().unwrap(), 6);
        assert_eq!(budget.granted_bytes(), 0);
    }

    #[test]
    fn a_release_before_the_wait_is_not_missed() {
        let budget = MemoryBudget::new(10);
        let held = granted(budget.try_acquire(6).unwrap());
        let Admission::NoRoom { seen } = budget.try_acquire(6).unwrap() else {
            panic!("6 + 6 > 10 must not fit");
        };
        drop(held);
        let start = Instant::now();
        budget.wait_for_release(seen, Duration::from_secs(60), || false);
        // Returns at once (well under the 60 s timeout; 5 s allows for a loaded machine).
        assert!(start.elapsed() < Duration::from_secs(5));
    }
}
