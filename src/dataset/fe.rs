//! Datasets made by the FE engine: the `fe` dataset of the default model that the service
//! starts from, and datasets of job-made sweeps.
//!
//! The `fe` sweep is shipped in `fixtures/fe_sweep.json` (embedded in the binary) together with
//! the cache key of the model and settings it came from. At start-up the service uses it when
//! the key matches the current default model, engine and settings; otherwise it looks for a
//! cached sweep under the data dir, and only then recomputes (and caches) it. Depends on:
//! `sweep`, `model` (for the default model file), `muscles` and the rest of `dataset`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{
    BalanceRow, Dataset, DatasetError, DatasetKind, DatasetSpec, Geometry, LoadModel, MuscleFit,
    MuscleSeries, StressTissue, TissueStress,
};
use crate::model::mesher::Tissue;
use crate::model::ModelFile;
use crate::muscles::Muscle;
use crate::sweep::{self, Progress, SweepResult, SweepSettings};

/// The shipped sweep of the default model.
pub const FE_FIXTURE_JSON: &str = include_str!("../../fixtures/fe_sweep.json");

/// Degree of the FE datasets' Eq. 4 curves (the paper's Table 3 uses 6 for the triceps).
pub const FE_CURVE_DEGREE: usize = 6;

/// The fixture's layout: the sweep, and the fits made from it (for readers of the file; the
/// service refits on load, which a test holds equal to these).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FeFixture {
    pub sweep: SweepResult,
    pub fits: BTreeMap<Muscle, MuscleFit>,
}

/// Curve degree for `n` angles: 6 when there are enough points for a residual, else the
/// highest that leaves two degrees of freedom.
pub fn curve_degree(n_angles: usize) -> usize {
    FE_CURVE_DEGREE.min(n_angles.saturating_sub(2))
}

/// A dataset from a sweep: per muscle the table forces, their gravity and per-newton parts,
/// lengths and moment arms; the statics of every solve as its balance rows.
/// `model` is the model file the sweep ran, when known: its geometry (checked against the
/// sweep's model hash) gives every answer its elbow moment.
pub fn dataset_from_sweep(
    id: &str,
    title: &str,
    kind: DatasetKind,
    sweep: &SweepResult,
    model: Option<&ModelFile>,
) -> Result<Dataset, DatasetError> {
    let angles = sweep.settings.angles_deg.clone();
    let mut by_muscle: BTreeMap<Muscle, Vec<&sweep::SweepRow>> = BTreeMap::new();
    for row in &sweep.rows {
        by_muscle.entry(row.muscle).or_default().push(row);
    }
    let degree = curve_degree(angles.len());
    let series = by_muscle
        .into_iter()
        .map(|(muscle, mut rows)| {
            rows.sort_by(|a, b| a.angle_deg.total_cmp(&b.angle_deg));
            MuscleSeries {
                muscle,
                force_n: rows.iter().map(|r| r.force_n).collect(),
                gravity_n: rows.iter().map(|r| r.gravity_n).collect(),
                per_newton: rows.iter().map(|r| r.per_newton).collect(),
                length_mm: rows.iter().map(|r| r.length_mm).collect(),
                moment_arm_mm: Some(rows.iter().map(|r| r.moment_arm_mm).collect()),
                curve_degree: degree,
            }
        })
        .collect();
    let balance = sweep
        .solves
        .iter()
        .map(|s| BalanceRow {
            angle_deg: s.angle_deg,
            load_case: s.load_case,
            external_moment_nmm: s.external_moment_nmm,
            muscle_moment_nmm: s.muscle_moment_nmm,
            joint_moment_nmm: s.joint_moment_nmm,
            joint_reaction_n: Some(s.joint_reaction_n),
            wrist_displacement_mm: Some(s.wrist_displacement_mm),
            wrist_rotation_deg: s.wrist_rotation_deg,
            max_von_mises_mpa: Some(s.max_von_mises_mpa.clone()),
            stresses: (!s.stresses.is_empty())
                .then(|| s.stresses.iter().map(tissue_stress).collect()),
        })
        .collect();
    let s = &sweep.settings;
    Dataset::build(DatasetSpec {
        id: id.to_string(),
        title: title.to_string(),
        kind,
        source: format!(
            "FE sweep of model '{}' (model hash {}), h = {} mm, {:?} joint, {} N at the wrist with gravity; cache key {}",
            sweep.model_name, sweep.model_hash, s.h_mm, s.joint, s.load_n, sweep.key
        ),
        load_model: LoadModel {
            forearm_mass_kg: sweep.forearm_mass_kg,
            forearm_com_ratio: sweep.forearm_com_ratio,
            reference_load_n: s.load_n,
        },
        angles_deg: angles,
        series,
        balance: Some(balance),
        model_hash: Some(sweep.model_hash.clone()),
    })
    .map(|dataset| dataset.with_geometry(model.and_then(|file| Geometry::of_sweep(file, sweep))))
}

/// A solve's peak stresses of one body's tissue, as the dataset's balance rows carry them.
fn tissue_stress(s: &crate::model::fe::TissueStress) -> TissueStress {
    TissueStress {
        body: s.body.clone(),
        tissue: match s.tissue {
            Tissue::Bone => StressTissue::Bone,
            Tissue::Cartilage => StressTissue::Cartilage,
        },
        max_von_mises_mpa: s.max_von_mises_mpa,
        max_von_mises_away_from_spiders_mpa: s.max_von_mises_away_from_spiders_mpa,
    }
}

/// The `fe` dataset from a sweep of the default model.
pub fn fe_dataset(sweep: &SweepResult) -> Result<Dataset, DatasetError> {
    dataset_from_sweep(
        "fe",
        "FE sweep of the default elbow model",
        DatasetKind::Fe,
        sweep,
        Some(&ModelFile::default_model()),
    )
}

/// The fixture file's text for a sweep (what `elbow-effort sweep --out` writes).
pub fn fixture_json(sweep: &SweepResult) -> Result<String, DatasetError> {
    let fits = dataset_from_sweep("fe", "fixture", DatasetKind::Fe, sweep, None)?.fits;
    let fixture = FeFixture {
        sweep: sweep.clone(),
        fits,
    };
    serde_json::to_string_pretty(&fixture).map_err(|source| DatasetError::Parse {
        what: "fe fixture".into(),
        source,
    })
}

/// Where the `fe` sweep came from at start-up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FeOrigin {
    /// The shipped fixture matched.
    Fixture,
    /// A sweep cached under the data dir matched.
    Cache(PathBuf),
    /// Nothing matched: computed now (and cached there).
    Computed(PathBuf),
}

/// Why the start-up `fe` dataset could not be had.
#[derive(Debug, thiserror::Error)]
pub enum FeStartupError {
    #[error(transparent)]
    Sweep(#[from] sweep::SweepError),
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("cannot write the sweep cache {path}: {source}")]
    Cache {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// The cache file of a sweep key under a data dir.
pub fn cache_path(data_dir: &Path, key: &str) -> PathBuf {
    data_dir.join("cache").join(format!("fe-sweep-{key}.json"))
}

/// A fixture text's sweep if it parses and carries `key`.
pub fn matching_sweep(text: &str, key: &str) -> Option<SweepResult> {
    let fixture: FeFixture = serde_json::from_str(text).ok()?;
    (fixture.sweep.key == key).then_some(fixture.sweep)
}

/// The default model's sweep: from the fixture, the data-dir cache, or computed now.
pub fn startup_sweep(
    data_dir: &Path,
    progress: &dyn Progress,
) -> Result<(SweepResult, FeOrigin), FeStartupError> {
    let file = ModelFile::default_model();
    let settings = SweepSettings::of_model(&file);
    sweep_from_fixture_cache_or_engine(&file, &settings, FE_FIXTURE_JSON, data_dir, progress)
}

/// A sweep of `file` with `settings`: from `fixture` when its key matches, else from the
/// data-dir cache, else computed and cached.
pub fn sweep_from_fixture_cache_or_engine(
    file: &ModelFile,
    settings: &SweepSettings,
    fixture: &str,
    data_dir: &Path,
    progress: &dyn Progress,
) -> Result<(SweepResult, FeOrigin), FeStartupError> {
    let key = settings.cache_key(file);
    if let Some(sweep) = matching_sweep(fixture, &key) {
        return Ok((sweep, FeOrigin::Fixture));
    }
    let path = cache_path(data_dir, &key);
    if let Some(sweep) = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| matching_sweep(&text, &key))
    {
        return Ok((sweep, FeOrigin::Cache(path)));
    }
    let sweep = sweep::run(file, settings, progress)?;
    write_atomically(&path, &fixture_json(&sweep)?).map_err(|source| FeStartupError::Cache {
        path: path.display().to_string(),
        source,
    })?;
    Ok((sweep, FeOrigin::Computed(path)))
}

/// Writes `text` to `path` through a temporary file and a rename, so a crash never leaves a
/// half-written cache.
pub fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}
