//! `/effort`'s JSON body, written field by field into a buffer allocated once.
//!
//! Through serde, an effort's JSON cost two thirds of the effort handler's time (every key
//! escaped, every token its own small copy), and axum's `Json` grows its buffer from 128 bytes by
//! doubling — five reallocations and copies for a muscle group's ≈ 2.5 kB. [`effort_response`]
//! writes the same bytes directly: keys and enum names are fixed literals, while numbers and
//! strings still go through serde_json, so they are formatted exactly as before. Tests hold it
//! byte for byte to serde_json's rendering of `EffortResponse`. `POST /effort/batch`'s answer
//! ([`BatchJson`]) is written the same way, each point's answer with these bytes. Depends on:
//! the answer types of `app::effort` and `dataset::query`, the errors beside it
//! (`super::error`), and in its tests `app::startup` (real answers), `app::fe_effort` (the FE
//! answer's note), `dataset::sharing` (the criteria asked) and `muscles`.

use std::sync::LazyLock;

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};

use super::error::{ApiError, Problem};
use crate::app::effort::EffortResponse;
use crate::dataset::query::{Effort, UNITS};

/// About the size of one muscle's answer in JSON (≈ 500 bytes).
const EFFORT_JSON_BYTES: usize = 640;

/// `/effort`'s answer as an `application/json` response: exactly serde_json's rendering of
/// `answer`, written without serde's per-token overhead.
pub fn effort_response(answer: &EffortResponse) -> Response {
    match effort_json(answer) {
        Ok(body) => json_body(body),
        Err(err) => serialization_failed(err),
    }
}

/// A JSON body as an `application/json` response.
pub fn json_response(body: serde_json::Result<Vec<u8>>) -> Response {
    match body {
        Ok(body) => json_body(body),
        Err(err) => serialization_failed(err),
    }
}

/// The bytes of [`effort_response`].
pub fn effort_json(answer: &EffortResponse) -> serde_json::Result<Vec<u8>> {
    match answer {
        EffortResponse::One(effort) => {
            let mut out = Vec::with_capacity(EFFORT_JSON_BYTES);
            write_effort(&mut out, effort)?;
            Ok(out)
        }
        EffortResponse::Group(group) => {
            let mut out = Vec::with_capacity(16 + group.results.len() * EFFORT_JSON_BYTES);
            out.extend_from_slice(br#"{"results":["#);
            for (i, effort) in group.results.iter().enumerate() {
                if i > 0 {
                    out.push(b',');
                }
                write_effort(&mut out, effort)?;
            }
            out.extend_from_slice(b"]}");
            Ok(out)
        }
    }
}

/// The field order and names are `Effort`'s (its derived `Serialize`); muscle, group, method and
/// sharing names are their snake_case ids, which need no escaping.
fn write_effort(out: &mut Vec<u8>, e: &Effort) -> serde_json::Result<()> {
    out.push(b'{');
    write_effort_fields(out, e)?;
    out.push(b'}');
    Ok(())
}

/// The members of an effort's object, without its braces (a batch answer puts its point's id
/// before them).
fn write_effort_fields(out: &mut Vec<u8>, e: &Effort) -> serde_json::Result<()> {
    out.extend_from_slice(br#""dataset":"#);
    serde_json::to_writer(&mut *out, &e.dataset)?;
    out.extend_from_slice(br#","muscle":""#);
    out.extend_from_slice(e.muscle.id().as_bytes());
    out.extend_from_slice(br#"","group":""#);
    out.extend_from_slice(e.group.id().as_bytes());
    out.extend_from_slice(br#"","angle_deg":"#);
    number(out, e.angle_deg)?;
    out.extend_from_slice(br#","flexion_deg":"#);
    number(out, e.flexion_deg)?;
    out.extend_from_slice(br#","load_n":"#);
    number(out, e.load_n)?;
    out.extend_from_slice(br#","wrist_equivalent_load_n":"#);
    number(out, e.wrist_equivalent_load_n)?;
    out.extend_from_slice(br#","elbow_moment_nm":"#);
    match e.elbow_moment_nm {
        Some(moment) => number(out, moment)?,
        None => out.extend_from_slice(b"null"),
    }
    out.extend_from_slice(br#","effort_n":"#);
    number(out, e.effort_n)?;
    out.extend_from_slice(br#","ci95_n":"#);
    pair(out, e.ci95_n)?;
    out.extend_from_slice(br#","pi95_n":"#);
    match e.pi95_n {
        Some(band) => pair(out, band)?,
        None => out.extend_from_slice(b"null"),
    }
    out.extend_from_slice(br#","fmax_n":"#);
    number(out, e.fmax_n)?;
    out.extend_from_slice(br#","utilization":"#);
    number(out, e.utilization)?;
    out.extend_from_slice(br#","method":""#);
    out.extend_from_slice(e.method.name().as_bytes());
    out.extend_from_slice(br#"","sharing":""#);
    out.extend_from_slice(e.sharing.name().as_bytes());
    out.extend_from_slice(br#"","activation":"#);
    match e.activation {
        Some(activation) => number(out, activation)?,
        None => out.extend_from_slice(b"null"),
    }
    out.extend_from_slice(br#","without":["#);
    for (i, m) in e.without.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.push(b'"');
        out.extend_from_slice(m.id().as_bytes());
        out.push(b'"');
    }
    out.extend_from_slice(br#"],"extrapolated":"#);
    boolean(out, e.extrapolated);
    out.extend_from_slice(br#","slack":"#);
    boolean(out, e.slack);
    out.extend_from_slice(br#","units":"#);
    if e.units == UNITS {
        // The same three strings in every answer: rendered once.
        static UNITS_JSON: LazyLock<Vec<u8>> =
            LazyLock::new(|| serde_json::to_vec(&UNITS).unwrap_or_default());
        out.extend_from_slice(&UNITS_JSON);
    } else {
        serde_json::to_writer(&mut *out, &e.units)?;
    }
    if let Some(error) = e.fit_error_n {
        out.extend_from_slice(br#","fit_error_n":"#);
        number(out, error)?;
    }
    if let Some(note) = e.note {
        out.extend_from_slice(br#","note":"#);
        serde_json::to_writer(&mut *out, note)?;
    }
    Ok(())
}

/// About the size of one point's answer in a batch (one muscle, with an id).
const BATCH_POINT_JSON_BYTES: usize = 560;

/// `POST /effort/batch`'s JSON answer, `{"results": [...]}`, written one point at a time: for
/// each point in order, `/effort`'s answer for it (one muscle's object, or `{"results": [...]}`
/// for a group) or `{"error": <problem>}`, each led by `"id"` when the point had one.
pub struct BatchJson {
    out: Vec<u8>,
    first: bool,
}

impl BatchJson {
    /// A buffer sized once for `points` answers.
    pub fn with_points(points: usize) -> Self {
        Self::with_bytes(16 + points * BATCH_POINT_JSON_BYTES)
    }

    /// A buffer for an answer taken in chunks of `chunk_bytes` ([`Self::take_chunk`]).
    pub fn for_chunks(chunk_bytes: usize) -> Self {
        Self::with_bytes(chunk_bytes + 4 * BATCH_POINT_JSON_BYTES)
    }

    fn with_bytes(capacity: usize) -> Self {
        let mut out = Vec::with_capacity(capacity);
        out.extend_from_slice(br#"{"results":["#);
        Self { out, first: true }
    }

    /// The next point's answer.
    pub fn push(
        &mut self,
        id: Option<&str>,
        answer: Result<&EffortResponse, &Problem>,
    ) -> serde_json::Result<()> {
        let out = &mut self.out;
        if !std::mem::take(&mut self.first) {
            out.push(b',');
        }
        out.push(b'{');
        if let Some(id) = id {
            out.extend_from_slice(br#""id":"#);
            serde_json::to_writer(&mut *out, id)?;
            out.push(b',');
        }
        match answer {
            Ok(EffortResponse::One(effort)) => write_effort_fields(out, effort)?,
            Ok(EffortResponse::Group(group)) => {
                out.extend_from_slice(br#""results":["#);
                for (i, effort) in group.results.iter().enumerate() {
                    if i > 0 {
                        out.push(b',');
                    }
                    write_effort(out, effort)?;
                }
                out.push(b']');
            }
            Err(problem) => {
                out.extend_from_slice(br#""error":"#);
                serde_json::to_writer(&mut *out, problem)?;
            }
        }
        out.push(b'}');
        Ok(())
    }

    /// What is written so far once it reaches `chunk_bytes` (the route streams the answer in
    /// such chunks), the buffer then starting again at that size; `None` before.
    pub fn take_chunk(&mut self, chunk_bytes: usize) -> Option<Vec<u8>> {
        if self.out.len() < chunk_bytes {
            return None;
        }
        // Room for the point that passes `chunk_bytes` and the closing brackets.
        let next = Vec::with_capacity(chunk_bytes + 4 * BATCH_POINT_JSON_BYTES);
        Some(std::mem::replace(&mut self.out, next))
    }

    /// The whole body, or what is left of it after the last chunk taken.
    pub fn finish(mut self) -> Vec<u8> {
        self.out.extend_from_slice(b"]}");
        self.out
    }
}

/// serde_json's own number rendering (shortest round-trip; `null` for NaN and infinities).
fn number(out: &mut Vec<u8>, value: f64) -> serde_json::Result<()> {
    serde_json::to_writer(&mut *out, &value)
}

fn pair(out: &mut Vec<u8>, [a, b]: [f64; 2]) -> serde_json::Result<()> {
    out.push(b'[');
    number(out, a)?;
    out.push(b',');
    number(out, b)?;
    out.push(b']');
    Ok(())
}

fn boolean(out: &mut Vec<u8>, value: bool) {
    out.extend_from_slice(if value { b"true" } else { b"false" });
}

fn json_body(body: Vec<u8>) -> Response {
    // What axum's `Json` sets, so clients see no difference.
    let content_type = HeaderValue::from_static("application/json");
    ([(header::CONTENT_TYPE, content_type)], body).into_response()
}

/// The answer could not be written (a bug: every field serialises).
#[derive(Debug, thiserror::Error)]
#[error("cannot serialize the response: {0}")]
struct SerializationFailed(#[source] serde_json::Error);

fn serialization_failed(err: serde_json::Error) -> Response {
    ApiError::internal(SerializationFailed(err)).into_response()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::effort::{evaluate, EffortGroup, EffortInput};
    use crate::dataset::query::Units;
    use crate::dataset::{Method, MuscleMask, Sharing};
    use crate::muscles::Muscle;

    fn effort(muscle: Muscle) -> Effort {
        Effort {
            dataset: "paper".into(),
            muscle,
            group: muscle.group(),
            angle_deg: 119.0,
            flexion_deg: 61.0,
            load_n: 235.0,
            wrist_equivalent_load_n: 245.54575,
            elbow_moment_nm: None,
            effort_n: 478.8515840873693,
            ci95_n: [455.9084060296399, 501.79476214509873],
            pi95_n: Some([433.4823189591338, 524.2208492156049]),
            fmax_n: 624.3,
            utilization: 0.7670215987303689,
            method: Method::Curve,
            sharing: Sharing::Fe,
            activation: None,
            without: Vec::new(),
            extrapolated: false,
            slack: false,
            units: UNITS,
            fit_error_n: None,
            note: None,
        }
    }

    fn assert_same_as_serde(answer: &EffortResponse) {
        let ours = effort_json(answer).unwrap();
        let serde = serde_json::to_vec(answer).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&ours),
            String::from_utf8_lossy(&serde)
        );
    }

    #[test]
    fn every_muscle_and_both_shapes_match_serde_json_byte_for_byte() {
        for muscle in Muscle::ALL {
            assert_same_as_serde(&EffortResponse::One(effort(muscle)));
        }
        let results = Muscle::ALL.into_iter().map(effort).collect();
        assert_same_as_serde(&EffortResponse::Group(EffortGroup { results }));
        assert_same_as_serde(&EffortResponse::Group(EffortGroup {
            results: Vec::new(),
        }));
        // A method=fe answer's two extra members.
        let fe = Effort {
            method: Method::Fe,
            fit_error_n: Some(-1.25e-3),
            note: Some(crate::app::fe_effort::FE_NOTE),
            ..effort(Muscle::Brachialis)
        };
        assert_same_as_serde(&EffortResponse::One(fe));
    }

    /// Real answers over a grid of queries: both methods, slack, extrapolated, groups.
    #[test]
    fn real_answers_match_serde_json_byte_for_byte() {
        let registry = crate::app::startup::offline_registry().unwrap();
        let mut compared = 0;
        for muscle in ["long_biceps", "TRImed", "flexors", "extensors", "all"] {
            for angle_deg in [44.0, 90.5, 164.0, 20.0] {
                for (load_n, mass_kg) in [
                    (Some(0.0), None),
                    (Some(5.0), None),
                    (Some(235.0), None),
                    (None, Some(800.0)),
                ] {
                    for (method, include_forearm, extrapolate, sharing, without) in [
                        (Method::Curve, true, false, Sharing::Fe, ""),
                        (Method::Surface, true, false, Sharing::Fe, ""),
                        (Method::Curve, false, true, Sharing::Fe, ""),
                        (Method::Curve, true, false, Sharing::Rigid, ""),
                        (Method::Curve, true, true, Sharing::StaticOptimization, ""),
                        (
                            Method::Curve,
                            true,
                            false,
                            Sharing::StaticOptimization,
                            "brachioradialis,TRIlong",
                        ),
                    ] {
                        let input = EffortInput {
                            muscle,
                            angle_deg: Some(angle_deg),
                            flexion_deg: None,
                            load_n,
                            mass_kg,
                            dataset: None,
                            method,
                            include_forearm,
                            extrapolate,
                            sharing,
                            without: MuscleMask::parse(without).unwrap(),
                        };
                        let Ok(request) = input.validate() else {
                            continue;
                        };
                        if let Ok(answer) = evaluate(&registry, &request) {
                            assert_same_as_serde(&answer);
                            compared += 1;
                        }
                    }
                }
            }
        }
        assert!(compared > 200, "only {compared} answers compared");
    }

    #[test]
    fn odd_values_match_serde_json_byte_for_byte() {
        let odd_numbers = [
            0.0,
            -0.0,
            1.0,
            1e-320,
            5e-324,
            1e300,
            -1.5e-7,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123456789012345680.0,
        ];
        for (i, &x) in odd_numbers.iter().enumerate() {
            let mut e = effort(Muscle::ALL[i % 7]);
            e.angle_deg = x;
            e.flexion_deg = 180.0 - x;
            e.elbow_moment_nm = if i % 2 == 0 { Some(x / 3.0) } else { None };
            e.load_n = -x;
            e.effort_n = x * 3.0;
            e.ci95_n = [x, 1.0 / x];
            e.pi95_n = if i % 2 == 0 { None } else { Some([x, x]) };
            e.utilization = x / 7.0;
            e.method = if i % 3 == 0 {
                Method::Surface
            } else {
                Method::Curve
            };
            e.extrapolated = i % 2 == 1;
            e.slack = i % 4 == 1;
            e.sharing = [Sharing::Fe, Sharing::Rigid, Sharing::StaticOptimization][i % 3];
            e.activation = (i % 3 == 2).then_some(x / 11.0);
            e.without = Muscle::ALL[..i % 4].to_vec();
            e.dataset = ["paper", "a\"b\\c\nd\u{7}", "ünï 😀", ""][i % 4].into();
            if i % 5 == 0 {
                e.units = Units {
                    angle: "°\"",
                    force: "",
                    load: "\t",
                };
            }
            assert_same_as_serde(&EffortResponse::One(e));
        }
    }
}
