//! How the `fe` split moves with the model's stiffnesses and its spider size: the FE sweep of
//! the default model (hinge joint, default h, 150 N at the wrist with gravity, both load
//! cases) at α = 44°, 94°, 144°, with the muscle rods' Young's modulus ×0.01, ×0.1, ×1, ×10,
//! the bones' ×0.5, ×1, ×2, and the insertion (spider) radius ×0.5, ×1, ×2 — one factor at a
//! time, the others at their defaults. Prints Markdown: per load case, every muscle's force
//! and the wrist's rotation beyond the rigid pose (docs/MODEL.md, "Sensitivity").
//!
//! Run: `cargo run --release --locked --example sensitivity` (optionally `-- <h_mm>`).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use elbow_effort::model::{ModelFile, MuscleGroup};
use elbow_effort::muscles::Muscle;
use elbow_effort::sweep::{self, Silent, SweepResult, SweepSettings};

const ANGLES_DEG: [f64; 3] = [44.0, 94.0, 144.0];

/// One changed model: its label and the file.
struct Variant {
    label: String,
    file: ModelFile,
}

fn variants(base: &ModelFile, h_mm: f64) -> Vec<Variant> {
    let mut out = vec![Variant {
        label: "default".into(),
        file: base.clone(),
    }];
    for k in [0.01, 0.1, 10.0] {
        let mut file = base.clone();
        file.rod.young_mpa *= k;
        out.push(Variant {
            label: format!("rod E ×{k} ({} MPa)", file.rod.young_mpa),
            file,
        });
    }
    for k in [0.5, 2.0] {
        let mut file = base.clone();
        file.materials.bone.young_mpa *= k;
        out.push(Variant {
            label: format!("bone E ×{k} ({} MPa)", file.materials.bone.young_mpa),
            file,
        });
    }
    for k in [0.5, 2.0] {
        let mut file = base.clone();
        file.rod.insertion_radius_mm *= k;
        // The node-set query takes max(radius, 2h): say what the spiders really got.
        let effective = file.rod.insertion_radius_mm.max(2.0 * h_mm);
        out.push(Variant {
            label: format!(
                "spider radius ×{k} ({} mm, effective {effective} mm)",
                file.rod.insertion_radius_mm
            ),
            file,
        });
    }
    out
}

fn main() {
    let base = ModelFile::default_model();
    let h_mm = match std::env::args().nth(1) {
        Some(h) => h.parse().expect("the optional argument is h in mm"),
        None => base.mesh.h_mm,
    };
    let mut results: Vec<(String, SweepResult)> = Vec::new();
    for v in variants(&base, h_mm) {
        let settings = SweepSettings {
            angles_deg: ANGLES_DEG.to_vec(),
            h_mm,
            ..SweepSettings::of_model(&v.file)
        };
        eprintln!("sweeping: {}", v.label);
        let result = sweep::run(&v.file, &settings, &Silent).expect("the variant sweeps");
        results.push((v.label, result));
    }
    println!(
        "h = {h_mm} mm, {:?} joint, {} N at the wrist with gravity; forces in N, wrist rotation beyond the rigid pose in degrees (positive: the elbow opens).\n",
        results[0].1.settings.joint, results[0].1.settings.load_n
    );
    for group in [MuscleGroup::Flexors, MuscleGroup::Extensors] {
        print!("{}", table(&results, group));
        println!();
    }
}

/// The Markdown table of one load case: a row per variant and angle.
fn table(results: &[(String, SweepResult)], group: MuscleGroup) -> String {
    // The load case's muscles in the sweep's order.
    let muscles: Vec<Muscle> = results[0]
        .1
        .rows
        .iter()
        .filter(|r| r.load_case == group && r.angle_deg == ANGLES_DEG[0])
        .map(|r| r.muscle)
        .collect();
    let mut out = String::new();
    let _ = writeln!(out, "**{group}**\n");
    let header: Vec<String> = muscles.iter().map(|m| m.id().to_string()).collect();
    let _ = writeln!(
        out,
        "| model | α (°) | {} | wrist rotation (°) |",
        header.join(" | ")
    );
    let _ = writeln!(out, "|---|---|{}---|", "---|".repeat(muscles.len()));
    for (label, r) in results {
        for &angle in &ANGLES_DEG {
            let forces: BTreeMap<Muscle, String> = r
                .rows
                .iter()
                .filter(|row| row.load_case == group && row.angle_deg == angle)
                .map(|row| {
                    let slack = if row.slack { " (slack)" } else { "" };
                    (row.muscle, format!("{:.0}{slack}", row.force_n))
                })
                .collect();
            let cells: Vec<String> = muscles
                .iter()
                .map(|m| forces.get(m).cloned().unwrap_or_else(|| "–".into()))
                .collect();
            let rotation = r
                .solves
                .iter()
                .find(|s| s.load_case == group && s.angle_deg == angle)
                .and_then(|s| s.wrist_rotation_deg)
                .map_or("–".into(), |d| format!("{d:.2}"));
            let _ = writeln!(
                out,
                "| {label} | {angle} | {} | {rotation} |",
                cells.join(" | ")
            );
        }
    }
    out
}
