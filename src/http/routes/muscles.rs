//! `GET /muscles`: the catalogue of muscles, their aliases, groups and Fmax.

use axum::extract::State;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use crate::http::state::AppState;
use crate::muscles::{Muscle, MuscleGroup};

#[derive(Debug, Serialize, ToSchema)]
pub struct MuscleInfo {
    pub id: Muscle,
    pub name: &'static str,
    pub aliases: Vec<&'static str>,
    pub group: MuscleGroup,
    /// Direction of the wrist load in this group's model: `down` or `up`.
    pub load_direction: &'static str,
    /// Maximum isometric force, N (Holzbaur et al. 2005).
    pub fmax_n: f64,
    /// Datasets that have data for this muscle.
    pub datasets: Vec<String>,
}

#[derive(Debug, Serialize, ToSchema)]
pub struct MuscleList {
    pub muscles: Vec<MuscleInfo>,
    /// Group names `muscle=` also accepts.
    pub groups: Vec<&'static str>,
}

/// List muscles
#[utoipa::path(get, path = "/muscles", tag = "muscles",
    responses((status = 200, description = "The seven elbow muscles", body = MuscleList)))]
pub async fn list_muscles(State(state): State<AppState>) -> Json<MuscleList> {
    let datasets = state.registry.all();
    let muscles = Muscle::ALL
        .into_iter()
        .map(|m| MuscleInfo {
            id: m,
            name: m.display_name(),
            aliases: m.aliases().to_vec(),
            group: m.group(),
            load_direction: m.group().load_direction(),
            fmax_n: m.max_isometric_force_n(),
            datasets: datasets
                .iter()
                .filter(|d| d.has_muscle(m))
                .map(|d| d.id().to_string())
                .collect(),
        })
        .collect();
    Json(MuscleList {
        muscles,
        groups: vec!["flexors", "extensors", "all"],
    })
}
