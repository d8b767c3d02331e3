//! The paper's dataset: Table 2 transcribed in `fixtures/paper_table2.json` (embedded in the
//! binary), fitted with the degrees of Table 3 (biceps 5, triceps 6).
//!
//! Depends on: the rest of `dataset` and `muscles`.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::{Dataset, DatasetError, DatasetKind, DatasetSpec, LoadModel, MuscleSeries};
use crate::muscles::Muscle;

/// The fixture, embedded so the service runs with nothing beside the binary.
pub const PAPER_TABLE2_JSON: &str = include_str!("../../fixtures/paper_table2.json");

/// The file's layout (see the fixture itself for the source of every number).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PaperFile {
    id: String,
    title: String,
    source: String,
    #[allow(dead_code)]
    transcribed: String,
    reference_load_n: f64,
    #[allow(dead_code)]
    reference_load_includes_forearm: bool,
    forearm_mass_kg: f64,
    #[allow(dead_code)]
    upper_arm_mass_kg: f64,
    forearm_com_ratio: f64,
    angles_deg: Vec<f64>,
    curve_degrees: BTreeMap<String, usize>,
    muscles: BTreeMap<String, PaperColumn>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PaperColumn {
    force_n: Vec<f64>,
    length_mm: Vec<f64>,
}

/// Builds the `paper` dataset from the embedded fixture.
pub fn paper_dataset() -> Result<Dataset, DatasetError> {
    from_json(PAPER_TABLE2_JSON, "fixtures/paper_table2.json")
}

/// Builds a dataset from a file in the paper fixture's layout.
pub fn from_json(text: &str, what: &str) -> Result<Dataset, DatasetError> {
    let file: PaperFile = serde_json::from_str(text).map_err(|source| DatasetError::Parse {
        what: what.to_string(),
        source,
    })?;
    let muscle = |name: &str| {
        Muscle::from_name(name).ok_or_else(|| DatasetError::UnknownMuscle {
            what: what.to_string(),
            name: name.to_string(),
        })
    };
    let load_model = LoadModel {
        forearm_mass_kg: file.forearm_mass_kg,
        forearm_com_ratio: file.forearm_com_ratio,
        reference_load_n: file.reference_load_n,
    };
    let mut series = Vec::new();
    for (name, column) in &file.muscles {
        let m = muscle(name)?;
        let curve_degree = match file.curve_degrees.get(name) {
            Some(&d) => d,
            None => {
                return Err(DatasetError::MissingCurveDegree {
                    what: what.to_string(),
                    name: name.clone(),
                })
            }
        };
        series.push(MuscleSeries::from_reference_forces(
            m,
            column.force_n.clone(),
            column.length_mm.clone(),
            curve_degree,
            &load_model,
        ));
    }
    series.sort_by_key(|s| s.muscle);
    Dataset::build(DatasetSpec {
        id: file.id,
        title: file.title,
        kind: DatasetKind::Paper,
        source: file.source,
        load_model,
        angles_deg: file.angles_deg,
        series,
        balance: None,
        model_hash: None,
    })
}
