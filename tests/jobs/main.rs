//! The job core (`src/jobs`) with runners defined here: the store and the queue, the worker
//! pool, and recovery after a crash or a shutdown. One test binary; `support` holds what its
//! modules share.

mod budget;
mod postgres;
mod recovery;
mod store;
mod support;
mod worker;
