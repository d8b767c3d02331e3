//! Peak stresses of a solved pose per body and tissue: the largest von Mises stress of each
//! body's bone and of its cartilage, from nodal averages taken over that body's elements of
//! that tissue only, overall and away from the spider patches.
//!
//! Why per tissue: the segments' bodies and tissues share nodes (one grid per segment), and
//! an average over every element at a node mixes a 17 GPa bone's stress with an 8 MPa
//! cartilage's, or the ulna's with the radius' — a value neither material carries. Why away
//! from the spiders: an RBE2 patch is rigid, so the elements at its edge carry a stress
//! concentration that grows as h shrinks and says more about the patch than about the bone;
//! beyond [`SPIDER_CLEARANCE_H`]·h from every spider node it has died down.
//!
//! Depends on: the segment FE models and the full strategy's assembled pose
//! (`super::segment`, `super::full`, `super::elbow_fe`), the tissues (`model::mesher`) and
//! `fem`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::elbow_fe::ElbowFe;
use super::full::FullPose;
use super::segment::SegmentFe;
use crate::fem;
use crate::model::mesher::Tissue;

/// Elements closer than this many mesh sizes h to any spider node (independent or dependent)
/// count as part of the spider patch for [`TissueStress::max_von_mises_away_from_spiders_mpa`].
pub const SPIDER_CLEARANCE_H: f64 = 2.0;

/// The peak stresses of one body's tissue in one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TissueStress {
    /// Body: `humerus`, `ulna` or `radius`.
    pub body: String,
    pub tissue: Tissue,
    /// Largest nodal von Mises stress, MPa, the nodal values averaged over this body's
    /// elements of this tissue only.
    pub max_von_mises_mpa: f64,
    /// The same over the elements whose nodes all lie farther than 2h
    /// ([`SPIDER_CLEARANCE_H`]) from every spider node; `None` when no element is that far.
    pub max_von_mises_away_from_spiders_mpa: Option<f64>,
}

/// The largest of each body's tissues: one peak per body (bone and cartilage each averaged on
/// their own, then the larger taken).
pub fn body_maxima(stresses: &[TissueStress]) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for s in stresses {
        let entry = out.entry(s.body.clone()).or_insert(0.0_f64);
        *entry = entry.max(s.max_von_mises_mpa);
    }
    out
}

impl SegmentFe {
    /// Per node of the segment's model: farther than [`SPIDER_CLEARANCE_H`]·`h_mm` from every
    /// spider node.
    pub fn away_from_spiders(&self, h_mm: f64) -> Vec<bool> {
        fem::recover::nodes_away_from_rbe2(&self.fem, SPIDER_CLEARANCE_H * h_mm)
    }

    /// The body and tissue of each solid block.
    fn block_parts(&self) -> impl Iterator<Item = (&String, Tissue)> {
        self.block_bodies
            .iter()
            .zip(self.block_tissues.iter().copied())
    }

    /// Peak stresses per body and tissue of a solution of this segment's model; `away` from
    /// [`Self::away_from_spiders`].
    pub fn tissue_stresses(&self, solution: &fem::Solution, away: &[bool]) -> Vec<TissueStress> {
        let field = fem::recover::stresses(&self.fem, solution);
        let parts: Vec<_> = self.block_parts().collect();
        tissue_stresses(&self.fem, &field, &parts, away)
    }
}

impl ElbowFe {
    /// Peak stresses per body and tissue of a pose solved on the full model: the upper arm's
    /// blocks then the forearm's, "away" measured from each segment's own spiders (insertions,
    /// wrist, humerus frame, hinge points; not the cartilage ties of that joint model).
    pub fn full_pose_stresses(&self, pose: &FullPose) -> Vec<TissueStress> {
        let h = self.meshes.h_mm;
        let mut away = self.upper.away_from_spiders(h);
        debug_assert_eq!(away.len(), pose.forearm_offset);
        away.extend(self.forearm.away_from_spiders(h));
        // The rods' humerus-end nodes come last and belong to no solid.
        away.resize(pose.model.nodes.len(), false);
        let field = fem::recover::stresses(&pose.model, &pose.combined);
        let parts: Vec<_> = self
            .upper
            .block_parts()
            .chain(self.forearm.block_parts())
            .collect();
        tissue_stresses(&pose.model, &field, &parts, &away)
    }
}

/// One entry per body and tissue (blocks of the same body and tissue merged by the larger
/// value), in block order.
fn tissue_stresses(
    model: &fem::Model,
    field: &fem::recover::StressField,
    parts: &[(&String, Tissue)],
    away: &[bool],
) -> Vec<TissueStress> {
    let far = fem::recover::block_max_where(model, field, away);
    let mut out: Vec<TissueStress> = Vec::new();
    for ((&(body, tissue), all), far) in parts.iter().zip(&field.block_max).zip(far) {
        let far = far.map(|m| m.max_nodal);
        match out
            .iter_mut()
            .find(|s| &s.body == body && s.tissue == tissue)
        {
            Some(s) => {
                s.max_von_mises_mpa = s.max_von_mises_mpa.max(all.max_nodal);
                s.max_von_mises_away_from_spiders_mpa =
                    match (s.max_von_mises_away_from_spiders_mpa, far) {
                        (Some(a), Some(b)) => Some(a.max(b)),
                        (a, b) => a.or(b),
                    };
            }
            None => out.push(TissueStress {
                body: body.clone(),
                tissue,
                max_von_mises_mpa: all.max_nodal,
                max_von_mises_away_from_spiders_mpa: far,
            }),
        }
    }
    out
}
