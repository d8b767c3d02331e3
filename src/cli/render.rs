//! The offline commands' text: the effort, batch, limits and capacity answers, the paper's
//! Table 3 layout, the sweep table, the Markdown comparison with Table 2 and the solve table —
//! rendering only, from what the application returns.
//!
//! Depends on: the answer types of `app`, `dataset`, `sweep` and `muscles`.

use std::fmt::Write as _;

use serde::Serialize;

use crate::app::batch::{BatchPoint, PointOutcome};
use crate::app::capacity::{CapacityAnswer, CapacityMethod};
use crate::app::compare::Comparison;
use crate::app::effort::EffortResponse;
use crate::app::jobs::SolveResult;
use crate::app::limits::{LimitsAnswer, LimitsMethod};
use crate::dataset::{Dataset, Method, Sharing};
use crate::muscles::{Muscle, MuscleGroup};
use crate::sweep::SweepResult;

/// An effort answer as a table, one muscle a line, and what it was evaluated with.
pub fn effort_table(answer: EffortResponse) -> String {
    let efforts = match answer {
        EffortResponse::One(one) => vec![one],
        EffortResponse::Group(group) => group.results,
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<16} {:>9} {:>21} {:>8} {:>9} {:>8}",
        "muscle", "effort N", "95% band N", "W N", "Fmax N", "of Fmax"
    );
    for e in &efforts {
        let _ = writeln!(
            out,
            "{:<16} {:>9.1} {:>21} {:>8.1} {:>9.1} {:>7.1}%{}",
            e.muscle.id(),
            e.effort_n,
            format!("[{:.1}, {:.1}]", e.ci95_n[0], e.ci95_n[1]),
            e.wrist_equivalent_load_n,
            e.fmax_n,
            100.0 * e.utilization,
            if e.extrapolated {
                "  (extrapolated)"
            } else {
                ""
            },
        );
    }
    if let Some(first) = efforts.first() {
        let _ = write!(
            out,
            "dataset {}, {}, angle {}°, load {} N",
            first.dataset,
            how_shared(first.sharing, first.method, &first.without),
            first.angle_deg,
            first.load_n
        );
    }
    out
}

/// How an answer was obtained, for a table's last line: the FE sharing through a fit, or a
/// sharing computed from the model's geometry at the angle (where the method plays no part).
fn how_shared(sharing: Sharing, method: Method, without: &[Muscle]) -> String {
    let mut text = match sharing {
        Sharing::Fe => format!("sharing fe, method {}", method.name()),
        other => format!(
            "sharing {} (from the model's geometry at the angle; no fit)",
            other.name()
        ),
    };
    if !without.is_empty() {
        let ids: Vec<&str> = without.iter().map(|m| m.id()).collect();
        text.push_str(&format!(", without {}", ids.join(",")));
    }
    text
}

/// A batch's answers as JSON, `{"results": [...]}`: each point's `/effort` answer, or
/// `{"error": {"parameter", "detail", "valid"}}` (the problem's fields that are not HTTP's),
/// led by the point's `id` when it had one.
pub fn batch_json<'a>(
    answers: impl Iterator<Item = (BatchPoint<'a>, PointOutcome)>,
) -> serde_json::Result<String> {
    #[derive(Serialize)]
    struct Entry<'e> {
        #[serde(skip_serializing_if = "Option::is_none")]
        id: Option<&'e str>,
        #[serde(flatten)]
        answer: Answer<'e>,
    }
    #[derive(Serialize)]
    #[serde(untagged)]
    enum Answer<'e> {
        Effort(&'e EffortResponse),
        Error { error: PointError<'e> },
    }
    #[derive(Serialize)]
    struct PointError<'e> {
        #[serde(skip_serializing_if = "Option::is_none")]
        parameter: Option<&'e str>,
        detail: String,
        #[serde(skip_serializing_if = "Option::is_none")]
        valid: Option<&'e [String]>,
    }
    let mut out = b"{\"results\":[".to_vec();
    for (i, (point, outcome)) in answers.enumerate() {
        if i > 0 {
            out.push(b',');
        }
        let answer = match &outcome {
            Ok(effort) => Answer::Effort(effort),
            Err(err) => Answer::Error {
                error: PointError {
                    parameter: err.parameter(),
                    detail: err.to_string(),
                    valid: err.valid(),
                },
            },
        };
        let entry = Entry {
            id: point.id.as_deref(),
            answer,
        };
        serde_json::to_writer(&mut out, &entry)?;
    }
    out.extend_from_slice(b"]}");
    Ok(String::from_utf8(out).unwrap_or_default())
}

/// A safe-range answer as a table: the group's intervals (if a group), then one line per muscle.
pub fn limits_table(answer: &LimitsAnswer, method: Method) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<16} {:>9}  {:<32} exceeded (deg)",
        "muscle", "limit N", "within (deg)"
    );
    let members = answer.by_muscle.as_deref().unwrap_or_default();
    for a in std::iter::once(answer).chain(members) {
        let limit = a
            .limit_n
            .map_or_else(|| "each".to_string(), |l| format!("{l:.1}"));
        let _ = writeln!(
            out,
            "{:<16} {:>9}  {:<32} {}",
            a.muscle,
            limit,
            intervals(&a.within_deg),
            intervals(&a.exceeded_deg)
        );
    }
    let [lo, hi] = answer.angle_range_deg;
    let ends = match answer.method {
        LimitsMethod::ExactRootBracketing => "ends exact to 1e-9°",
        LimitsMethod::SampledRootBracketing => "sampled every 0.25°, ends bisected to 1e-9°",
    };
    let _ = write!(
        out,
        "dataset {}, {}, load {} N, angles {lo}–{hi}° (aperture; {ends})",
        answer.dataset,
        how_shared(answer.sharing, method, &answer.without),
        answer.load_n
    );
    out
}

fn intervals(list: &[[f64; 2]]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    list.iter()
        .map(|[lo, hi]| format!("{lo:.2}–{hi:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A capacity answer as a table: one line per muscle (the group's members after it), why an
/// answer is 0 or capped, and what limits a group.
pub fn capacity_table(answer: &CapacityAnswer) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<16} {:>9} {:>12} {:>9}",
        "muscle", "limit N", "max load N", "max kg"
    );
    let members = answer.by_muscle.as_deref().unwrap_or_default();
    for a in std::iter::once(answer).chain(members) {
        let limit = a
            .limit_n
            .map_or_else(|| "each".to_string(), |l| format!("{l:.1}"));
        let _ = writeln!(
            out,
            "{:<16} {:>9} {:>12.1} {:>9.2}{}",
            a.muscle,
            limit,
            a.max_load_n,
            a.max_mass_kg,
            if a.feasible { "" } else { "  (infeasible)" }
        );
    }
    if let Some(reason) = &answer.reason {
        let _ = writeln!(out, "{reason}");
    }
    let exact = match answer.method {
        CapacityMethod::ExactAffineInLoad => "exact (effort affine in the load)",
        CapacityMethod::ExactInverseOfSharing => "exact (the sharing inverted in the load)",
        CapacityMethod::ExactPiecewiseAffineFe => {
            "exact (the FE force affine in the load per tension-only set)"
        }
    };
    let _ = write!(
        out,
        "dataset {}, {}, angle {}° (flexion {}°), limited by {}; {exact}",
        answer.dataset,
        how_shared(answer.sharing, answer.effort_method, &answer.without),
        answer.angle_deg,
        answer.flexion_deg,
        answer.limiting_muscle.id()
    );
    out
}

/// Renders every muscle's curve as the paper's Table 3 does.
pub fn table3_layout(dataset: &Dataset) -> String {
    let max_degree = dataset
        .fits
        .values()
        .map(|f| f.curve.degree)
        .max()
        .unwrap_or(0);
    let width = 25;
    let mut out = String::new();
    let _ = write!(out, "{:<16}", "Muscle");
    for i in 0..=max_degree {
        let _ = write!(out, "{:>width$}", format!("a{i}"));
    }
    let _ = writeln!(out, "{:>9}{:>7}{:>8}", "SSE", "R2", "RMSE");
    for (muscle, fit) in &dataset.fits {
        let c = &fit.curve;
        let _ = write!(out, "{:<16}", muscle.display_name());
        for i in 0..=max_degree {
            let cell = c.coefficients.get(i).map(|&a| sig4(a)).unwrap_or_default();
            let _ = write!(out, "{cell:>width$}");
        }
        let s = c.statistics;
        let _ = writeln!(out, "{:>9}{:>7.3}{:>8}", sig4(s.sse), s.r2, sig4(s.rmse));
        let _ = write!(out, "{:<16}", "");
        for i in 0..=max_degree {
            let cell = c
                .ci95
                .get(i)
                .map(|[lo, hi]| format!("({}, {})", sig4(*lo), sig4(*hi)))
                .unwrap_or_default();
            let _ = write!(out, "{cell:>width$}");
        }
        out.push('\n');
    }
    let _ = write!(
        out,
        "Curves of α in degrees at W = {} N; 95% bounds beneath each coefficient (Student t, n − p dof).",
        dataset.info.load_model.reference_load_n
    );
    out
}

/// A number to 4 significant figures the way MATLAB's short-g format prints it.
pub fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let exponent = v.abs().log10().floor() as i32;
    if (-4..=3).contains(&exponent) {
        let decimals = (3 - exponent).max(0) as usize;
        let text = format!("{v:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        let mantissa = v / 10f64.powi(exponent);
        let m = format!("{mantissa:.3}");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{exponent:+03}")
    }
}

/// The sweep as a table: forces per angle and muscle, then statics and timings.
pub fn sweep_table(r: &SweepResult) -> String {
    let mut out = String::new();
    let muscles: Vec<Muscle> = {
        let mut m: Vec<_> = r.rows.iter().map(|row| row.muscle).collect();
        m.sort();
        m.dedup();
        m
    };
    let _ = write!(out, "{:>6}", "angle");
    for m in &muscles {
        let _ = write!(out, "{:>17}", m.id());
    }
    let _ = writeln!(out, "{:>13}{:>13}", "muscle share", "wrist |u| mm");
    for &angle in &r.settings.angles_deg {
        for group in MuscleGroup::ALL {
            let Some(solve) = r
                .solves
                .iter()
                .find(|s| s.angle_deg == angle && s.load_case == group)
            else {
                continue;
            };
            let _ = write!(out, "{angle:>6}");
            for m in &muscles {
                let cell = r
                    .rows
                    .iter()
                    .find(|row| {
                        row.angle_deg == angle && row.muscle == *m && row.load_case == group
                    })
                    .map(|row| format!("{:.1} N / {:.0} mm", row.force_n, row.length_mm))
                    .unwrap_or_default();
                let _ = write!(out, "{cell:>17}");
            }
            let u = solve.wrist_displacement_mm;
            let _ = writeln!(
                out,
                "{:>12.4}{:>13.2}",
                solve.muscle_moment_nmm / solve.external_moment_nmm,
                (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
            );
        }
    }
    let t = r.timings;
    let _ = write!(
        out,
        "mesh h = {} mm: {} nodes, {} tet10 ({} over the 0.6 Jacobian limit); joint {:?}; \
         meshing {:.2} s, factorizing {:.2} s, solving {:.3} s, recovering {:.2} s, total {:.2} s",
        r.mesh.h_mm,
        r.mesh.nodes,
        r.mesh.tet10_elements,
        r.mesh.elements_over_quality_limit,
        r.settings.joint,
        t.meshing_s,
        t.factorizing_s,
        t.solving_s,
        t.recovering_s,
        t.total_s
    );
    out
}

/// Our sweep beside the paper's Table 2 — force and length with the differences — as a
/// Markdown table.
pub fn comparison_markdown(comparison: &Comparison) -> String {
    let mut out = String::new();
    let _ = write!(out, "| α (°) |");
    for m in &comparison.muscles {
        let _ = write!(
            out,
            " {} force N: ours / paper (Δ) | length mm: ours / paper (Δ) |",
            m.display_name()
        );
    }
    out.push('\n');
    let _ = writeln!(out, "|---|{}", "---|---|".repeat(comparison.muscles.len()));
    for angle in &comparison.angles {
        let _ = write!(out, "| {} |", angle.angle_deg);
        for cell in &angle.muscles {
            match cell {
                Some(v) => {
                    let _ = write!(
                        out,
                        " {:.0} / {:.0} ({:+.0}) | {:.0} / {:.0} ({:+.0}) |",
                        v.ours_force_n,
                        v.paper_force_n,
                        v.ours_force_n - v.paper_force_n,
                        v.ours_length_mm,
                        v.paper_length_mm,
                        v.ours_length_mm - v.paper_length_mm
                    );
                }
                None => out.push_str(" – | – |"),
            }
        }
        out.push('\n');
    }
    let ours = &comparison.sweep;
    let _ = write!(
        out,
        "\nOurs: {} (h = {} mm, {:?} joint, {} N at the wrist with gravity). Paper: Table 2 (150 N \"including forearm mass\").",
        ours.model_name, ours.settings.h_mm, ours.settings.joint, ours.settings.load_n
    );
    out
}

/// A solve's rows, then each configuration's statics, then the mesh and time.
pub fn solve_table(result: &SolveResult) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>6} {:<10} {:<16} {:>10} {:>10} {:>12}",
        "angle", "case", "muscle", "force N", "length mm", "arm mm/rad"
    );
    for r in &result.rows {
        let _ = writeln!(
            out,
            "{:>6} {:<10} {:<16} {:>10.2} {:>10.1} {:>12.2}{}",
            r.angle_deg,
            r.load_case.id(),
            r.muscle.id(),
            r.force_n,
            r.length_mm,
            r.moment_arm_mm,
            if r.slack { "  (slack)" } else { "" }
        );
    }
    for b in &result.balance {
        let _ = writeln!(
            out,
            "{}° {}: external {:.0} N·mm = muscles {:.0} + joint {:.0}; joint reaction {:?} N; wrist rotation beyond the pose {}°",
            b.angle_deg,
            b.load_case.id(),
            b.external_moment_nmm,
            b.muscle_moment_nmm,
            b.joint_moment_nmm,
            b.joint_reaction_n.map(|v| (v * 10.0).round() / 10.0),
            b.wrist_rotation_deg
                .map_or("?".to_string(), |r| format!("{r:.2}")),
        );
        // Each tissue's peak, and in brackets its peak away from the spider patches.
        let stresses: Vec<String> = b
            .stresses
            .iter()
            .map(|s| {
                let away = s
                    .max_von_mises_away_from_spiders_mpa
                    .map_or("none that far".to_string(), sig4);
                let tissue = format!("{:?}", s.tissue).to_lowercase();
                format!("{} {tissue} {} ({away})", s.body, sig4(s.max_von_mises_mpa))
            })
            .collect();
        let _ = writeln!(
            out,
            "    max von Mises, MPa (away from the spiders): {}",
            stresses.join(", ")
        );
    }
    let _ = write!(
        out,
        "mesh {} nodes at h = {} mm; total {:.2} s",
        result.mesh.nodes, result.mesh.h_mm, result.timings.total_s
    );
    out
}

#[cfg(test)]
mod tests {
    use super::sig4;

    #[test]
    fn sig4_prints_like_matlab_short_g() {
        assert_eq!(sig4(-2323.04), "-2323");
        assert_eq!(sig4(136.6012), "136.6");
        assert_eq!(sig4(-2.70001), "-2.7");
        assert_eq!(sig4(0.0257912), "0.02579");
        assert_eq!(sig4(2.1162e-7), "2.116e-07");
        assert_eq!(sig4(-13800.4), "-1.38e+04");
        assert_eq!(sig4(12431.0), "1.243e+04");
        assert_eq!(sig4(-2.692e-5), "-2.692e-05");
        assert_eq!(sig4(-0.0001193), "-0.0001193");
    }
}
