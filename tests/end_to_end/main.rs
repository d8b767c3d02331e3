//! The `elbow-effort` binary as a user runs it: the offline subcommands, the service over real
//! sockets, and background jobs through a real server process (a crash and SIGTERM
//! included). One test binary; each test starts its own processes on its own data dir and a
//! free port. The page is driven in a real headless browser ([`browser`]).

mod browser;
mod cli;
#[path = "../common/mod.rs"]
mod common;
mod edge;
mod fe_cache;
mod jobs;
mod replicas;
mod service;
