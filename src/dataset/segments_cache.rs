//! The cache of condensed segments: for each (model, mesh size, joint, engine) the condensed
//! upper-arm and forearm systems a pose solve needs ([`CondensedSegments`]), keyed by
//! [`sweep::segments_key`] — in memory, bounded, least recently used first out, and persisted
//! under a directory so that a restart, or another process on the same data dir, reads them
//! back (in milliseconds) instead of meshing and factorising again (seconds; docs/PERFORMANCE.md).
//!
//! A miss never blocks the caller: [`SegmentsCache::lookup`] starts the entry on a thread of
//! its own (from the directory if it is there, else computed and then written there) and
//! answers [`Lookup::Building`]; callers that may wait (jobs, the command line, benches) use
//! [`SegmentsCache::wait`]. Only the hinge joint condenses (the cartilage ties change with the
//! pose). Depends on: `sweep` (the key, building the segments) and `model` (the segments and
//! their stored form, the model file, the joint).

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::model::fe::{CondensedSegments, SegmentsData};
use crate::model::file::JointModel;
use crate::model::ModelFile;
use crate::sweep;

/// Entries kept in memory by default: each is a few dozen kB (the default model's: measured by
/// [`CacheStats::bytes`]), so the bound is about how many models a process serves, not memory.
pub const DEFAULT_CAPACITY: usize = 16;

/// Seconds a client is told to wait (`Retry-After`) while an entry builds: the default model's
/// cold build took 3–8 s on 2 cores (docs/PERFORMANCE.md, "method=fe"), so a client asking
/// again after this finds it ready or nearly.
pub const RETRY_AFTER_SECS: u64 = 5;

/// What the cache is asked for: a model at a mesh size and joint, condensed by a solver, with
/// its key.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentsSpec {
    pub file: Arc<ModelFile>,
    pub h_mm: f64,
    pub joint: JointModel,
    /// The solver that condenses them: a dataset made by the iterative one (a mesh whose
    /// factor does not fit) has its segments condensed by it too.
    pub solver: sweep::Solver,
    /// [`sweep::segments_key`] of the four.
    pub key: String,
}

impl SegmentsSpec {
    pub fn new(file: Arc<ModelFile>, h_mm: f64, joint: JointModel, solver: sweep::Solver) -> Self {
        let key = sweep::segments_key(&file, h_mm, joint, solver);
        Self {
            file,
            h_mm,
            joint,
            solver,
            key,
        }
    }
}

/// The state of an entry.
#[derive(Debug, Clone)]
pub enum Lookup {
    Ready(Arc<CondensedSegments>),
    /// Being read or computed; ask again later.
    Building,
    /// The model cannot be condensed, or building it failed (the reason).
    Failed(String),
}

/// Sizes for `/metrics` and `/readyz`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CacheStats {
    pub entries: usize,
    pub capacity: usize,
    /// Heap size of the entries in memory, bytes ([`CondensedSegments::size_bytes`]).
    pub bytes: usize,
    pub building: usize,
    /// Entries computed (meshed and condensed) by this process.
    pub computed: u64,
    /// Entries read back from the directory.
    pub loaded: u64,
}

/// The stored form of an entry: its key beside the numbers, so a file that is not what its
/// name says is never used.
#[derive(Serialize, Deserialize)]
struct StoredEntry {
    key: String,
    segments: SegmentsData,
}

#[derive(Default)]
struct State {
    /// Least recently used first.
    entries: VecDeque<(String, Arc<CondensedSegments>)>,
    building: BTreeSet<String>,
    failed: BTreeMap<String, String>,
    computed: u64,
    loaded: u64,
}

struct Shared {
    dir: Option<PathBuf>,
    capacity: usize,
    state: Mutex<State>,
    changed: Condvar,
}

/// The cache; clones share it.
#[derive(Clone)]
pub struct SegmentsCache {
    shared: Arc<Shared>,
}

impl std::fmt::Debug for SegmentsCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SegmentsCache")
            .field("dir", &self.shared.dir)
            .field("stats", &self.stats())
            .finish()
    }
}

impl SegmentsCache {
    /// A cache of at most `capacity` entries in memory (at least one), persisted under `dir`
    /// (none: memory only).
    pub fn new(dir: Option<PathBuf>, capacity: usize) -> Self {
        Self {
            shared: Arc::new(Shared {
                dir,
                capacity: capacity.max(1),
                state: Mutex::new(State::default()),
                changed: Condvar::new(),
            }),
        }
    }

    /// The cache directory of a data dir.
    pub fn dir_of(data_dir: &Path) -> PathBuf {
        data_dir.join("cache")
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.shared.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The entry of `spec` if it is in memory (made the most recently used), else whether it is
    /// building or failed; a miss starts building it in the background.
    pub fn lookup(&self, spec: &SegmentsSpec) -> Lookup {
        if spec.joint != JointModel::Hinge {
            return Lookup::Failed(
                "the FE answers need the hinge joint: the cartilage-tie joint's pairs change with the pose, so its segments cannot be condensed once".into(),
            );
        }
        let mut state = self.lock();
        if let Some(i) = state.entries.iter().position(|(k, _)| *k == spec.key) {
            let entry = state.entries.remove(i).expect("present");
            let segments = Arc::clone(&entry.1);
            state.entries.push_back(entry);
            return Lookup::Ready(segments);
        }
        if let Some(why) = state.failed.get(&spec.key) {
            return Lookup::Failed(why.clone());
        }
        if state.building.insert(spec.key.clone()) {
            drop(state);
            self.start_build(spec.clone());
        }
        Lookup::Building
    }

    /// Whether the entry of `spec` is in memory (without touching its place in the order).
    pub fn is_warm(&self, spec: &SegmentsSpec) -> bool {
        self.lock().entries.iter().any(|(k, _)| *k == spec.key)
    }

    /// The entry of `spec`, waiting for it to be read or computed (for callers off the request
    /// path: jobs, the command line, benches).
    pub fn wait(&self, spec: &SegmentsSpec) -> Result<Arc<CondensedSegments>, String> {
        if let Lookup::Failed(why) = self.lookup(spec) {
            return Err(why);
        }
        let mut state = self.lock();
        loop {
            if let Some((_, segments)) = state.entries.iter().find(|(k, _)| *k == spec.key) {
                return Ok(Arc::clone(segments));
            }
            if let Some(why) = state.failed.get(&spec.key) {
                return Err(why.clone());
            }
            if !state.building.contains(&spec.key) {
                // Evicted between the build and this wake-up: ask again.
                drop(state);
                if let Lookup::Failed(why) = self.lookup(spec) {
                    return Err(why);
                }
                state = self.lock();
                continue;
            }
            state = self
                .shared
                .changed
                .wait(state)
                .unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Adds segments made elsewhere (a sweep that condensed the model anyway), and persists
    /// them when the directory lacks them.
    pub fn insert(&self, spec: &SegmentsSpec, segments: CondensedSegments) {
        if spec.joint != JointModel::Hinge {
            return;
        }
        if !self.is_warm(spec) {
            self.persist(&spec.key, &segments);
        }
        let mut state = self.lock();
        state.building.remove(&spec.key);
        state.failed.remove(&spec.key);
        self.put(&mut state, spec.key.clone(), Arc::new(segments));
        self.shared.changed.notify_all();
    }

    /// Sizes, for `/metrics` and `/readyz`.
    pub fn stats(&self) -> CacheStats {
        let state = self.lock();
        CacheStats {
            entries: state.entries.len(),
            capacity: self.shared.capacity,
            bytes: state.entries.iter().map(|(_, s)| s.size_bytes()).sum(),
            building: state.building.len(),
            computed: state.computed,
            loaded: state.loaded,
        }
    }

    fn put(&self, state: &mut State, key: String, segments: Arc<CondensedSegments>) {
        state.entries.retain(|(k, _)| *k != key);
        state.entries.push_back((key, segments));
        while state.entries.len() > self.shared.capacity {
            state.entries.pop_front();
        }
    }

    fn start_build(&self, spec: SegmentsSpec) {
        let (cache, key) = (self.clone(), spec.key.clone());
        let started = std::thread::Builder::new()
            .name("fe-segments".into())
            .spawn(move || cache.build(spec));
        if let Err(e) = started {
            let mut state = self.lock();
            state.building.remove(&key);
            state
                .failed
                .insert(key, format!("cannot start a thread to build it: {e}"));
            self.shared.changed.notify_all();
        }
    }

    /// Reads the entry from the directory, else computes and persists it; then publishes it.
    fn build(&self, spec: SegmentsSpec) {
        let start = Instant::now();
        let (outcome, origin) = match self.read(&spec.key) {
            Some(segments) => (Ok(segments), "read"),
            None => (
                sweep::condensed_segments(&spec.file, spec.h_mm, spec.solver)
                    .map_err(|e| e.to_string()),
                "computed",
            ),
        };
        if let (Ok(segments), "computed") = (&outcome, origin) {
            self.persist(&spec.key, segments);
        }
        let seconds = start.elapsed().as_secs_f64();
        let mut state = self.lock();
        state.building.remove(&spec.key);
        match outcome {
            Ok(segments) => {
                tracing::info!(key = %spec.key, origin, seconds, "condensed segments ready");
                if origin == "read" {
                    state.loaded += 1;
                } else {
                    state.computed += 1;
                }
                self.put(&mut state, spec.key.clone(), Arc::new(segments));
            }
            Err(why) => {
                tracing::error!(key = %spec.key, error = %why, "cannot build condensed segments");
                state.failed.insert(spec.key.clone(), why);
            }
        }
        self.shared.changed.notify_all();
    }

    /// The file of a key under the directory.
    pub fn path_of(&self, key: &str) -> Option<PathBuf> {
        self.shared
            .dir
            .as_ref()
            .map(|dir| dir.join(format!("fe-segments-{key}.json")))
    }

    fn read(&self, key: &str) -> Option<CondensedSegments> {
        let text = std::fs::read_to_string(self.path_of(key)?).ok()?;
        let stored: StoredEntry = serde_json::from_str(&text).ok()?;
        (stored.key == key).then(|| CondensedSegments::from_data(stored.segments))
    }

    /// Writes an entry through a temporary file and a rename; a failure is logged, not fatal
    /// (the entry still serves from memory).
    fn persist(&self, key: &str, segments: &CondensedSegments) {
        let Some(path) = self.path_of(key) else {
            return;
        };
        let stored = StoredEntry {
            key: key.to_string(),
            segments: segments.data().clone(),
        };
        let written = serde_json::to_string(&stored)
            .map_err(std::io::Error::other)
            .and_then(|text| write_atomically(&path, &text));
        if let Err(e) = written {
            tracing::warn!(path = %path.display(), error = %e, "cannot persist condensed segments");
        }
    }
}

/// Writes `text` to `path` through a temporary file of this process and a rename, so neither a
/// crash nor another process writing the same entry leaves a half-written file.
fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension(format!("json.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}
