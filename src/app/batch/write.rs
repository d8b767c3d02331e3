//! A batch's answers as CSV: one row per point × muscle (a group's point has a row per member),
//! in the points' order, with the point's index and id so rows can be joined back to frames;
//! a point without an answer has one row with its `error` and the muscle as given. Numbers are
//! written in Rust's shortest round-trip form, so reading them back gives the same f64.
//!
//! Depends on: `app::effort` (the answer), `app::error`, `dataset` (the answer's fields) and the
//! batch's types (`super::point`).

use std::fmt::Write as _;

use super::point::{BatchPoint, PointOutcome};
use crate::app::effort::EffortResponse;
use crate::app::error::AppError;
use crate::dataset::query::Effort;

/// The header row of the CSV answer.
pub const CSV_HEADER: &str = "point,id,muscle,group,angle_deg,flexion_deg,load_n,\
wrist_equivalent_load_n,elbow_moment_nm,effort_n,ci95_low_n,ci95_high_n,pi95_low_n,pi95_high_n,fmax_n,utilization,method,sharing,\
activation,extrapolated,slack,dataset,error";

/// Bytes of one CSV row, about (to size the buffer once).
pub const CSV_ROW_BYTES: usize = 300;

/// The header row, with its line end.
pub fn write_csv_header(out: &mut String) {
    out.push_str(CSV_HEADER);
    out.push('\n');
}

/// The rows of point number `index` (0-based, in the request's order).
pub fn write_csv_rows(
    out: &mut String,
    index: usize,
    point: &BatchPoint<'_>,
    outcome: &PointOutcome,
) {
    let id = point.id.as_deref().unwrap_or("");
    match outcome {
        Ok(EffortResponse::One(effort)) => effort_row(out, index, id, effort),
        Ok(EffortResponse::Group(group)) => {
            for effort in &group.results {
                effort_row(out, index, id, effort);
            }
        }
        Err(problem) => error_row(
            out,
            index,
            id,
            point.muscle.as_deref().unwrap_or(""),
            problem,
        ),
    }
}

fn effort_row(out: &mut String, index: usize, id: &str, e: &Effort) {
    let _ = write!(out, "{index},");
    cell(out, id);
    let _ = write!(
        out,
        ",{},{},{},{},{},{},",
        e.muscle.id(),
        e.group.id(),
        e.angle_deg,
        e.flexion_deg,
        e.load_n,
        e.wrist_equivalent_load_n,
    );
    // Empty where the dataset has no geometry for the moment (`paper`), as `null` in JSON.
    if let Some(moment) = e.elbow_moment_nm {
        let _ = write!(out, "{moment}");
    }
    let _ = write!(out, ",{},{},{},", e.effort_n, e.ci95_n[0], e.ci95_n[1]);
    if let Some([lo, hi]) = e.pi95_n {
        let _ = write!(out, "{lo},{hi}");
    } else {
        out.push(',');
    }
    let _ = write!(
        out,
        ",{},{},{},{},",
        e.fmax_n,
        e.utilization,
        e.method.name(),
        e.sharing.name(),
    );
    // Empty outside static optimisation, as `null` in JSON.
    if let Some(activation) = e.activation {
        let _ = write!(out, "{activation}");
    }
    let _ = write!(out, ",{},{},", e.extrapolated, e.slack);
    cell(out, &e.dataset);
    out.push_str(",\n");
}

fn error_row(out: &mut String, index: usize, id: &str, muscle: &str, problem: &AppError) {
    let _ = write!(out, "{index},");
    cell(out, id);
    out.push(',');
    cell(out, muscle);
    out.push_str(",,,,,,,,,,,,,,,,,,,,");
    cell(out, &problem.to_string());
    out.push('\n');
}

/// A text cell, quoted (RFC 4180) when it holds a separator, a quote or a line end.
fn cell(out: &mut String, text: &str) {
    if !text.contains([',', '"', '\n', '\r']) {
        out.push_str(text);
        return;
    }
    out.push('"');
    out.push_str(&text.replace('"', "\"\""));
    out.push('"');
}
