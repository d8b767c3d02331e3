//! The paper's load model (Eq. 5–11): a muscle's force is proportional to the equivalent wrist
//! load W = f_v ± W_s', where W_s' = m_forearm · g · (a/b) is the forearm's weight moved to the
//! wrist so that it has the same moment about the elbow (Eq. 6, 10).
//!
//! Flexors hold a downward load, which adds to the forearm's weight; extensors push against an
//! upward load, which the forearm's weight partly balances. Depends on: `muscles` only.

use serde::{Deserialize, Serialize};

use crate::muscles::MuscleGroup;

/// g in m/s², as the paper's Eq. 10 uses it (9.81).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;

/// Parameters of Eq. 7–11 for one dataset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct LoadModel {
    /// Forearm mass in kg (the paper: 2.5).
    pub forearm_mass_kg: f64,
    /// Forearm centre of mass along the elbow–wrist line, a/b (Dempster: 0.43).
    pub forearm_com_ratio: f64,
    /// The equivalent wrist load W at which the dataset's forces were computed (the paper: 150 N
    /// "including forearm mass").
    pub reference_load_n: f64,
}

impl LoadModel {
    /// W_s' = m · g · a/b (Eq. 10): the forearm's weight as an equivalent wrist force, N.
    pub fn forearm_at_wrist_n(&self) -> f64 {
        self.forearm_mass_kg * STANDARD_GRAVITY_M_S2 * self.forearm_com_ratio
    }

    /// The equivalent wrist load W that the muscles of `group` must balance.
    ///
    /// `include_forearm = false` means `load` already is W (the paper's "150 N including forearm
    /// mass"), so load = 150 reproduces the table's row.
    pub fn wrist_equivalent_n(
        &self,
        load_n: f64,
        group: MuscleGroup,
        include_forearm: bool,
    ) -> f64 {
        if !include_forearm {
            return load_n;
        }
        match group {
            MuscleGroup::Flexors => load_n + self.forearm_at_wrist_n(),
            MuscleGroup::Extensors => load_n - self.forearm_at_wrist_n(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: LoadModel = LoadModel {
        forearm_mass_kg: 2.5,
        forearm_com_ratio: 0.43,
        reference_load_n: 150.0,
    };

    #[test]
    fn forearm_weight_at_wrist_is_ten_and_a_half_newtons() {
        // 2.5 kg · 9.81 m/s² · 0.43 = 10.54575 N (docs/CONVENTIONS.md, Loads).
        assert!((PAPER.forearm_at_wrist_n() - 10.54575).abs() < 1e-12);
    }

    #[test]
    fn forearm_adds_for_flexors_and_subtracts_for_extensors() {
        let ws = PAPER.forearm_at_wrist_n();
        assert_eq!(
            PAPER.wrist_equivalent_n(100.0, MuscleGroup::Flexors, true),
            100.0 + ws
        );
        assert_eq!(
            PAPER.wrist_equivalent_n(100.0, MuscleGroup::Extensors, true),
            100.0 - ws
        );
        assert_eq!(
            PAPER.wrist_equivalent_n(100.0, MuscleGroup::Extensors, false),
            100.0
        );
    }
}
