//! What every handler shares: the dataset registry, readiness, and the rendered OpenAPI text.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::dataset::{Dataset, DatasetRegistry};

use super::error::ApiError;

#[derive(Clone)]
pub struct AppState {
    pub registry: Arc<DatasetRegistry>,
    /// Set once the start-up datasets are loaded; `/readyz` reports it.
    pub ready: Arc<AtomicBool>,
    /// Filled by [`super::router`] from the same route table that serves the requests.
    pub(crate) openapi_yaml: Arc<str>,
}

impl AppState {
    pub fn new(registry: Arc<DatasetRegistry>) -> Self {
        Self {
            registry,
            ready: Arc::new(AtomicBool::new(false)),
            openapi_yaml: Arc::from(""),
        }
    }

    pub fn mark_ready(&self) {
        self.ready.store(true, Ordering::Release);
    }

    pub fn is_ready(&self) -> bool {
        self.ready.load(Ordering::Acquire)
    }

    /// The named dataset, or the default one; a 404 lists the ids that exist.
    pub fn dataset(&self, id: Option<&str>) -> Result<Arc<Dataset>, ApiError> {
        match id {
            Some(id) => self.registry.get(id).ok_or_else(|| {
                ApiError::not_found(
                    "dataset",
                    format!("unknown dataset '{id}'"),
                    self.registry.ids(),
                )
            }),
            None => self.registry.default_dataset().ok_or_else(|| {
                ApiError::NotReady("no dataset is loaded yet; retry shortly".into())
            }),
        }
    }
}
