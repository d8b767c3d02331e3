//! The set of datasets the service can answer from, and which one is the default.
//!
//! Shared between request handlers (many readers) and jobs that register new datasets (rare
//! writers). Depends on: the rest of `dataset`.

use std::collections::BTreeMap;
use std::sync::{Arc, RwLock};

use super::Dataset;

/// Preference order for the default dataset: our FE sweep when it is loaded, else the paper's.
const DEFAULT_PREFERENCE: [&str; 2] = ["fe", "paper"];

#[derive(Debug, Default)]
pub struct DatasetRegistry {
    datasets: RwLock<BTreeMap<String, Arc<Dataset>>>,
}

impl DatasetRegistry {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds or replaces a dataset under its id.
    pub fn insert(&self, dataset: Dataset) -> Arc<Dataset> {
        let dataset = Arc::new(dataset);
        self.write()
            .insert(dataset.info.id.clone(), Arc::clone(&dataset));
        dataset
    }

    pub fn get(&self, id: &str) -> Option<Arc<Dataset>> {
        self.read().get(id).cloned()
    }

    pub fn ids(&self) -> Vec<String> {
        self.read().keys().cloned().collect()
    }

    pub fn all(&self) -> Vec<Arc<Dataset>> {
        self.read().values().cloned().collect()
    }

    pub fn is_empty(&self) -> bool {
        self.read().is_empty()
    }

    /// The dataset `/effort` uses when the client names none.
    pub fn default_dataset(&self) -> Option<Arc<Dataset>> {
        let map = self.read();
        DEFAULT_PREFERENCE
            .iter()
            .find_map(|id| map.get(*id))
            .or_else(|| map.values().next())
            .cloned()
    }

    fn read(&self) -> std::sync::RwLockReadGuard<'_, BTreeMap<String, Arc<Dataset>>> {
        // A poisoned lock only means a writer panicked mid-insert of an Arc; the map is intact.
        self.datasets.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> std::sync::RwLockWriteGuard<'_, BTreeMap<String, Arc<Dataset>>> {
        self.datasets.write().unwrap_or_else(|e| e.into_inner())
    }
}
