//! The seven elbow muscles: ids, aliases, groups and maximum isometric forces.
//!
//! The shared vocabulary of every layer (model files, datasets, the API). Depends on: nothing
//! in the crate. Ids, aliases and groups are those of docs/CONVENTIONS.md; Fmax is Holzbaur et al. 2005
//! (the OpenSim arm26 model's `max_isometric_force`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// One elbow muscle (a musculotendon unit modelled as one ROD element).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Muscle {
    LongBiceps,
    ShortBiceps,
    Brachialis,
    Brachioradialis,
    LongTriceps,
    LateralTriceps,
    MedialTriceps,
}

/// Which of the paper's two FE models a muscle belongs to: flexors carry a downward wrist load,
/// extensors an upward one.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum MuscleGroup {
    Flexors,
    Extensors,
}

impl MuscleGroup {
    pub const ALL: [MuscleGroup; 2] = [MuscleGroup::Flexors, MuscleGroup::Extensors];

    pub fn id(self) -> &'static str {
        match self {
            MuscleGroup::Flexors => "flexors",
            MuscleGroup::Extensors => "extensors",
        }
    }

    pub fn muscles(self) -> impl Iterator<Item = Muscle> {
        Muscle::ALL.into_iter().filter(move |m| m.group() == self)
    }

    /// Direction of the external wrist load in this group's model.
    pub fn load_direction(self) -> &'static str {
        match self {
            MuscleGroup::Flexors => "down",
            MuscleGroup::Extensors => "up",
        }
    }
}

impl fmt::Display for MuscleGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

impl Muscle {
    pub const ALL: [Muscle; 7] = [
        Muscle::LongBiceps,
        Muscle::ShortBiceps,
        Muscle::Brachialis,
        Muscle::Brachioradialis,
        Muscle::LongTriceps,
        Muscle::LateralTriceps,
        Muscle::MedialTriceps,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Muscle::LongBiceps => "long_biceps",
            Muscle::ShortBiceps => "short_biceps",
            Muscle::Brachialis => "brachialis",
            Muscle::Brachioradialis => "brachioradialis",
            Muscle::LongTriceps => "long_triceps",
            Muscle::LateralTriceps => "lateral_triceps",
            Muscle::MedialTriceps => "medial_triceps",
        }
    }

    /// Other names accepted for the muscle (OpenSim's and the paper's), as docs/CONVENTIONS.md lists them.
    pub fn aliases(self) -> &'static [&'static str] {
        match self {
            Muscle::LongBiceps => &["BIClong", "biceps_long"],
            Muscle::ShortBiceps => &["BICshort"],
            Muscle::Brachialis => &["BRA"],
            Muscle::Brachioradialis => &["BRD", "long_supinator"],
            Muscle::LongTriceps => &["TRIlong"],
            Muscle::LateralTriceps => &["TRIlat", "side_triceps"],
            Muscle::MedialTriceps => &["TRImed", "medium_triceps", "middle_triceps"],
        }
    }

    /// Human name as the paper's tables print it.
    pub fn display_name(self) -> &'static str {
        match self {
            Muscle::LongBiceps => "Long biceps",
            Muscle::ShortBiceps => "Short biceps",
            Muscle::Brachialis => "Brachialis",
            Muscle::Brachioradialis => "Brachioradialis",
            Muscle::LongTriceps => "Long triceps",
            Muscle::LateralTriceps => "Lateral triceps",
            Muscle::MedialTriceps => "Medial triceps",
        }
    }

    pub fn group(self) -> MuscleGroup {
        match self {
            Muscle::LongBiceps
            | Muscle::ShortBiceps
            | Muscle::Brachialis
            | Muscle::Brachioradialis => MuscleGroup::Flexors,
            Muscle::LongTriceps | Muscle::LateralTriceps | Muscle::MedialTriceps => {
                MuscleGroup::Extensors
            }
        }
    }

    /// Maximum isometric force in N (Holzbaur et al. 2005, as docs/CONVENTIONS.md lists them).
    pub fn max_isometric_force_n(self) -> f64 {
        match self {
            Muscle::LongBiceps => 624.3,
            Muscle::ShortBiceps => 435.6,
            Muscle::Brachialis => 987.3,
            Muscle::Brachioradialis => 261.3,
            Muscle::LongTriceps => 798.5,
            Muscle::LateralTriceps => 624.3,
            Muscle::MedialTriceps => 624.3,
        }
    }

    /// Looks a muscle up by its snake_case id only (model files use ids; aliases are the API's).
    pub fn from_id(id: &str) -> Option<Muscle> {
        Muscle::ALL.into_iter().find(|m| m.id() == id)
    }

    /// Looks a muscle up by id or alias, ignoring ASCII case.
    pub fn from_name(name: &str) -> Option<Muscle> {
        Muscle::ALL.into_iter().find(|m| {
            m.id().eq_ignore_ascii_case(name)
                || m.aliases().iter().any(|a| a.eq_ignore_ascii_case(name))
        })
    }
}

impl fmt::Display for Muscle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// A muscle name that is neither an id nor an alias.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown muscle '{0}'")]
pub struct UnknownMuscle(pub String);

impl FromStr for Muscle {
    type Err = UnknownMuscle;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Muscle::from_name(s).ok_or_else(|| UnknownMuscle(s.to_string()))
    }
}

/// What a `muscle=` parameter may name: one muscle, a group, or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleSelection {
    One(Muscle),
    Group(MuscleGroup),
    All,
}

impl MuscleSelection {
    /// Every name `parse` accepts, ids and groups first (for error messages and docs).
    pub fn accepted_names() -> Vec<&'static str> {
        let mut names: Vec<&'static str> = Muscle::ALL.iter().map(|m| m.id()).collect();
        names.extend(["flexors", "extensors", "all"]);
        names.extend(Muscle::ALL.iter().flat_map(|m| m.aliases().iter().copied()));
        names
    }

    pub fn parse(name: &str) -> Result<Self, UnknownMuscle> {
        let name = name.trim();
        if name.eq_ignore_ascii_case("all") {
            return Ok(Self::All);
        }
        if let Some(group) = MuscleGroup::ALL
            .into_iter()
            .find(|g| g.id().eq_ignore_ascii_case(name))
        {
            return Ok(Self::Group(group));
        }
        name.parse().map(Self::One)
    }

    pub fn is_single(self) -> bool {
        matches!(self, Self::One(_))
    }

    pub fn muscles(self) -> Vec<Muscle> {
        match self {
            Self::One(m) => vec![m],
            Self::Group(g) => g.muscles().collect(),
            Self::All => Muscle::ALL.to_vec(),
        }
    }
}

impl fmt::Display for MuscleSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::One(m) => f.write_str(m.id()),
            Self::Group(g) => f.write_str(g.id()),
            Self::All => f.write_str("all"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_alias_resolves_to_its_muscle() {
        for m in Muscle::ALL {
            assert_eq!(Muscle::from_name(m.id()), Some(m));
            for alias in m.aliases() {
                assert_eq!(Muscle::from_name(alias), Some(m), "{alias}");
            }
        }
    }

    #[test]
    fn groups_partition_the_muscles() {
        let flexors: Vec<_> = MuscleGroup::Flexors.muscles().collect();
        let extensors: Vec<_> = MuscleGroup::Extensors.muscles().collect();
        assert_eq!(flexors.len() + extensors.len(), 7);
        assert!(flexors.contains(&Muscle::Brachioradialis));
        assert!(extensors.contains(&Muscle::MedialTriceps));
        assert_eq!(
            MuscleSelection::parse("FLEXORS").unwrap().muscles(),
            flexors
        );
        assert!(MuscleSelection::parse("biceps").is_err());
    }
}
