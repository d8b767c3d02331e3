//! The service's stop signals, SIGTERM and SIGINT, taken by one thread of their own with
//! `sigwait` rather than by a signal handler.
//!
//! Why not a handler (tokio's, or any other): while `METIS_NodeND` orders a matrix
//! (`fem::ordering`, vendored C), METIS installs its own SIGTERM handler for the whole process,
//! and that handler long-jumps to a buffer only the ordering thread has. A SIGTERM delivered to
//! any other thread meanwhile crashed the service with SIGSEGV instead of stopping it, and with
//! two job workers ordering at once METIS could leave its handler installed for good. Blocked
//! in every thread from the start, the signals never reach a handler, whoever installed it; the
//! waiting thread takes them from the pending set.
//!
//! Depends on: nothing in the crate (nix for the signal mask, tokio for the hand-over).

use nix::sys::signal::{SigSet, Signal};
use tokio::sync::oneshot;

/// The stop signals, blocked in this thread and every thread it starts afterwards, and the
/// thread that waits for the first of them.
#[derive(Debug)]
pub struct StopSignals {
    received: oneshot::Receiver<Signal>,
}

impl StopSignals {
    /// Blocks SIGTERM and SIGINT in the calling thread and starts the thread that waits for
    /// them. Call it before any other thread starts (the tokio runtime, rayon, the job
    /// workers): threads inherit the mask of the thread that starts them.
    pub fn take_over() -> std::io::Result<Self> {
        let set = stop_set();
        set.thread_block().map_err(std::io::Error::from)?;
        let (sender, received) = oneshot::channel();
        std::thread::Builder::new()
            .name("stop-signals".into())
            .spawn(move || {
                if let Ok(signal) = set.wait() {
                    let _ = sender.send(signal);
                }
            })?;
        Ok(Self { received })
    }

    /// Resolves when the first stop signal arrives, with its name (`SIGTERM`, `SIGINT`).
    pub async fn received(self) -> &'static str {
        match self.received.await {
            Ok(signal) => signal.as_str(),
            // The waiting thread is gone without a signal: nothing will stop the service by
            // signal any more, so wait for ever rather than stop.
            Err(_) => std::future::pending().await,
        }
    }
}

fn stop_set() -> SigSet {
    let mut set = SigSet::empty();
    set.add(Signal::SIGTERM);
    set.add(Signal::SIGINT);
    set
}
