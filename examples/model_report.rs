//! Prints the geometric facts of the default model that `docs/MODEL.md` quotes: muscle lengths
//! at the sweep angles (beside the paper's Table 2), moment arms, wrap engagement, and mesh
//! counts, timings and quality at h = 4, 3, 2 mm.
//!
//! `cargo run --release --example model_report`

use elbow_effort::model::mesher::quality;
use elbow_effort::model::{ElbowMeshes, ModelFile, Muscle, MuscleSet};

/// The paper's Table 2 lengths (mm) at 44…164°: long biceps, short biceps, lateral, medial and
/// long triceps.
const PAPER: [(f64, [f64; 5]); 13] = [
    (44.0, [373.0, 310.0, 217.0, 211.0, 284.0]),
    (54.0, [375.0, 312.0, 216.0, 209.0, 282.0]),
    (64.0, [383.0, 320.0, 215.0, 208.0, 281.0]),
    (74.0, [391.0, 328.0, 215.0, 208.0, 281.0]),
    (84.0, [399.0, 336.0, 214.0, 207.0, 280.0]),
    (94.0, [407.0, 344.0, 214.0, 207.0, 279.0]),
    (104.0, [415.0, 351.0, 213.0, 207.0, 279.0]),
    (114.0, [422.0, 359.0, 213.0, 206.0, 278.0]),
    (124.0, [429.0, 365.0, 211.0, 204.0, 276.0]),
    (134.0, [435.0, 371.0, 207.0, 201.0, 273.0]),
    (144.0, [439.0, 375.0, 203.0, 197.0, 269.0]),
    (154.0, [442.0, 379.0, 199.0, 192.0, 264.0]),
    (164.0, [445.0, 381.0, 194.0, 188.0, 260.0]),
];

fn main() {
    let model = ModelFile::default_model();
    let set = MuscleSet::new(&model);
    let five = [
        Muscle::LongBiceps,
        Muscle::ShortBiceps,
        Muscle::LateralTriceps,
        Muscle::MedialTriceps,
        Muscle::LongTriceps,
    ];
    println!("model hash {}", model.model_hash());
    onsets(&set);
    println!("\n| α (°) | long biceps | short biceps | lateral triceps | medial triceps | long triceps | brachialis | brachioradialis |");
    println!("|---|---|---|---|---|---|---|---|");
    for (a, paper) in PAPER {
        let mut row = format!("| {a:.0} |");
        for (k, id) in five.iter().enumerate() {
            let l = set.length_at(*id, a).unwrap();
            row += &format!(" {l:.1} ({:+.1}) |", l - paper[k]);
        }
        for id in [Muscle::Brachialis, Muscle::Brachioradialis] {
            row += &format!(" {:.1} |", set.length_at(id, a).unwrap());
        }
        println!("{row}");
    }
    println!("\nmoment arms dL/dα (mm/rad) and wrap arc (°)");
    println!("| α (°) | {} |", Muscle::ALL.map(|m| m.id()).join(" | "));
    for a in [44.0, 64.0, 90.0, 104.0, 124.0, 144.0, 164.0, 180.0] {
        let mut row = format!("| {a:.0} |");
        for id in Muscle::ALL {
            let p = set.path(id, a).unwrap();
            let w = p
                .wrap
                .map(|w| format!(" w{:.0}", w.arc_angle.to_degrees()))
                .unwrap_or_default();
            row += &format!(" {:.2}{w} |", p.moment_arm_mm);
        }
        println!("{row}");
    }
    println!("\n| h (mm) | segment | nodes | tets | corner nodes | cartilage tets | dropped cells | mesh time (s) | min vol (mm³) | max 1−J/J0 | >0.6 | min mean ratio | volume (cm³) | factor |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for h in [4.0, 3.0, 2.0] {
        let t = std::time::Instant::now();
        let e = ElbowMeshes::build(&model, h).unwrap();
        let total = t.elapsed().as_secs_f64();
        for s in [&e.upper_arm, &e.forearm] {
            let q = quality(&s.mesh);
            let cart = s
                .mesh
                .tet_part
                .iter()
                .filter(|&&p| {
                    s.mesh.parts[p].tissue == elbow_effort::model::mesher::Tissue::Cartilage
                })
                .count();
            let vol: f64 = s.mass.part_volume_mm3.iter().sum();
            println!(
                "| {h} | {:?} | {} | {} | {} | {} | {:?} | {:.3} | {:.3} | {:.2e} | {} | {:.3} | {:.1} | {:.2} |",
                s.segment, s.mesh.nodes.len(), s.mesh.tets.len(), s.mesh.corners, cart, s.mesh.dropped_cells,
                s.mesh_seconds, q.min_volume_mm3, q.max_jacobian_distortion, q.above_0_6, q.min_mean_ratio, vol / 1e3, s.mass.factor
            );
        }
        println!("(build incl. surfaces and masses: {total:.3} s)");
        let pairs = e.contact_pairs(&model, 90.0);
        let hinge = e.hinge_points(&model);
        println!(
            "contact pairs at 90°: {}, hinge nodes: medial {}/{}, lateral {}/{}",
            pairs.len(),
            hinge[0].humerus_nodes.len(),
            hinge[0].forearm_nodes.len(),
            hinge[1].humerus_nodes.len(),
            hinge[1].forearm_nodes.len()
        );
        for id in Muscle::ALL {
            print!("{}:{} ", id.id(), e.insertion_nodes(&model, id).len());
        }
        println!(
            "wrist:{} support:{}",
            e.wrist_nodes(&model).len(),
            e.support_nodes(&model).len()
        );
    }
}

/// Wrap onsets: the first aperture (0.1° steps from 44° up) where the wrap state changes.
fn onsets(set: &MuscleSet) {
    for id in [Muscle::Brachialis, Muscle::LateralTriceps] {
        let mut prev = set.path(id, 44.0).unwrap().wrap.is_some();
        let mut a = 44.0;
        while a <= 180.0 {
            let w = set.path(id, a).unwrap().wrap.is_some();
            if w != prev {
                println!(
                    "{}: wrap {} at {a:.1}°",
                    id.id(),
                    if w { "starts" } else { "ends" }
                );
            }
            prev = w;
            a += 0.1;
        }
    }
}
