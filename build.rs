//! Build script: the engine's source hash, `ELBOW_EFFORT_ENGINE_SOURCE_HASH`, part of the cache
//! key of FE sweeps (`sweep::SweepSettings::cache_key`).
//!
//! It hashes (SHA-256) the files whose code decides what a sweep computes for a given model
//! file and settings — `src/fem/` (the FE engine), `src/model/` (meshing, posing, the elbow's FE
//! model, tension only), `src/sweep.rs` (the sweep and its result's layout) and
//! `src/muscles.rs` (the muscle ids and groups the rows are keyed by) — each as its path and its
//! text with line endings normalised to `\n` (a checkout with CRLF endings gets the same hash,
//! so a fresh clone still matches the shipped fixture). Not hashed: the model file (the key
//! hashes it separately), the dependencies' versions (the fixture test compares a fresh run at
//! 1e-9, which catches any dependency change that matters), and everything above the sweep.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

/// The engine's sources, relative to the crate root: directories are taken whole.
const ENGINE_SOURCES: &[&str] = &["src/fem", "src/model", "src/sweep.rs", "src/muscles.rs"];

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let mut files = Vec::new();
    for source in ENGINE_SOURCES {
        // A directory here makes cargo re-run the script when any file under it changes.
        println!("cargo:rerun-if-changed={source}");
        collect_rs(&root.join(source), &mut files);
    }
    files.sort();
    let mut hasher = Sha256::new();
    for file in &files {
        let relative = file.strip_prefix(&root).expect("under the root");
        let text = std::fs::read_to_string(file)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        hasher.update(relative.to_string_lossy().replace('\\', "/").as_bytes());
        hasher.update([0]);
        hasher.update(text.replace("\r\n", "\n").as_bytes());
        hasher.update([0]);
    }
    let hash: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    println!("cargo:rustc-env=ELBOW_EFFORT_ENGINE_SOURCE_HASH={hash}");
}

/// Every `.rs` file at or under `path`.
fn collect_rs(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        let entries = std::fs::read_dir(path)
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", path.display()));
        for entry in entries {
            collect_rs(&entry.expect("directory entry").path(), out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}
