//! The RBE2 spiders that tie the segments' meshes to the rods, the load and the joint: built
//! from the segments' interfaces ([`SegmentInterfaces`]) in the order they list, so that the
//! spider nodes always get the same numbers. Also fixes the support.
//!
//! Depends on: the meshed segments' interfaces (`model::elbow`), the joint model
//! (`model::file`), the kinematics (`model::pose`), the model's errors (`model::error`), the
//! muscle ids (`muscles`) and `fem`.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::fem::{self, Rbe2Dofs};
use crate::model::elbow::{SegmentInterfaces, HUMERUS_FRAME_BAND_MM};
use crate::model::error::ModelError;
use crate::model::file::JointModel;
use crate::model::pose::Kinematics;
use crate::muscles::Muscle;

/// The independent nodes of the spiders that tie the segments to the rods, the load and the
/// joint (indices in the segments' own FE models).
#[derive(Debug, Clone)]
pub(super) struct Spiders {
    /// Hinge spider nodes (medial, lateral) in the upper arm (hinge joint only).
    pub(super) upper_hinges: Vec<usize>,
    /// Hinge spider nodes (medial, lateral) in the forearm (hinge joint only).
    pub(super) forearm_hinges: Vec<usize>,
    /// Insertion spider node of every muscle in the forearm (shared by muscles that share
    /// an insertion point).
    pub(super) insertion: BTreeMap<Muscle, usize>,
    /// Wrist spider node in the forearm (where the load goes).
    pub(super) wrist: usize,
    /// The humerus frame node in the upper arm: independent node (with rotations) of a
    /// `123456` spider on a shaft cross-section; the humerus ends of the rods follow it rigidly.
    pub(super) humerus_frame: usize,
}

impl Spiders {
    /// Fixes the support and adds every spider of the segments' interfaces, in their order:
    /// the humerus frame, the forearm attachments, then (hinge joint) each hinge point's upper
    /// and forearm spiders. A node is the dependent of one spider only: each spider takes the
    /// candidates that no earlier spider took.
    pub(super) fn attach(
        upper: &mut fem::Model,
        forearm: &mut fem::Model,
        interfaces: &SegmentInterfaces,
        kin: &Kinematics,
        joint: JointModel,
    ) -> Result<Self, ModelError> {
        let mut upper_used = vec![false; upper.nodes.len()];
        let mut forearm_used = vec![false; forearm.nodes.len()];
        for &node in &interfaces.support_nodes {
            upper.fix(node, fem::DofSet::TRANSLATIONS);
        }
        let humerus_frame =
            add_humerus_frame(upper, &interfaces.humerus_frame_band, kin, &mut upper_used)?;

        let mut insertion = BTreeMap::new();
        let mut wrist = None;
        for (k, area) in interfaces.forearm_attachments.iter().enumerate() {
            let node = add_spider(
                forearm,
                &area.name,
                area.point_f,
                &area.nodes,
                &mut forearm_used,
            )?;
            for &m in &area.muscles {
                insertion.insert(m, node);
            }
            if k == interfaces.wrist {
                wrist = Some(node);
            }
        }
        let wrist = wrist.expect("the wrist is one of the forearm attachments");

        let (mut upper_hinges, mut forearm_hinges) = (Vec::new(), Vec::new());
        if joint == JointModel::Hinge {
            for hinge in &interfaces.hinge_points {
                let world = hinge.world;
                let in_f = world - kin.centre;
                let name = format!("hinge_{}", hinge.name);
                upper_hinges.push(add_spider(
                    upper,
                    &name,
                    [world.x, world.y, world.z],
                    &hinge.humerus_nodes,
                    &mut upper_used,
                )?);
                forearm_hinges.push(add_spider(
                    forearm,
                    &name,
                    [in_f.x, in_f.y, in_f.z],
                    &hinge.forearm_nodes,
                    &mut forearm_used,
                )?);
            }
        }
        Ok(Self {
            upper_hinges,
            forearm_hinges,
            insertion,
            wrist,
            humerus_frame,
        })
    }
}

/// An RBE2 `123` spider at `point` over the not-yet-used `candidates`.
fn add_spider(
    model: &mut fem::Model,
    name: &str,
    point: [f64; 3],
    candidates: &[usize],
    used: &mut Vec<bool>,
) -> Result<usize, ModelError> {
    let dependents: Vec<usize> = candidates.iter().copied().filter(|&n| !used[n]).collect();
    if dependents.is_empty() {
        return Err(ModelError::EmptySpider {
            spider: name.to_string(),
            point,
        });
    }
    for &n in &dependents {
        used[n] = true;
    }
    let node = model.add_node(point);
    used.push(false);
    model.add_rbe2(name, node, dependents, Rbe2Dofs::Translations);
    Ok(node)
}

/// The humerus frame spider: a `123456` RBE2 whose independent node sits at the centroid of the
/// not-yet-used nodes of the humerus shaft band ([`HUMERUS_FRAME_BAND_MM`] above the elbow
/// centre).
fn add_humerus_frame(
    model: &mut fem::Model,
    band: &[usize],
    kin: &Kinematics,
    used: &mut Vec<bool>,
) -> Result<usize, ModelError> {
    let band: Vec<usize> = band.iter().copied().filter(|&n| !used[n]).collect();
    if band.is_empty() {
        let (lo, hi) = HUMERUS_FRAME_BAND_MM;
        return Err(ModelError::EmptySpider {
            spider: "humerus_frame".into(),
            point: [kin.centre.x, kin.centre.y + 0.5 * (lo + hi), kin.centre.z],
        });
    }
    let centroid = band
        .iter()
        .map(|&n| Vector3::from(model.nodes[n]))
        .sum::<Vector3<f64>>()
        / band.len() as f64;
    for &n in &band {
        used[n] = true;
    }
    let node = model.add_node([centroid.x, centroid.y, centroid.z]);
    used.push(false);
    model.add_rbe2("humerus_frame", node, band, Rbe2Dofs::All);
    Ok(node)
}
