//! Model file: the shipped default parses, round-trips exactly, hashes canonically, and every
//! kind of malformed file gives its own clear error.

use elbow_effort::model::file::{JointModel, ModelFile, DEFAULT_MODEL_JSON};
use elbow_effort::model::ModelError;
use serde_json::Value;

fn default_value() -> Value {
    serde_json::from_str(DEFAULT_MODEL_JSON).unwrap()
}

/// Parses a mutated copy of the default file.
fn parse_mutated(edit: impl FnOnce(&mut Value)) -> Result<ModelFile, ModelError> {
    let mut v = default_value();
    edit(&mut v);
    ModelFile::parse(&v.to_string())
}

fn muscle<'a>(v: &'a mut Value, id: &str) -> &'a mut Value {
    v["muscles"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|m| m["id"] == id)
        .unwrap()
}

#[test]
fn default_model_parses_with_the_design_figures() {
    let m = ModelFile::default_model();
    assert_eq!(m.muscles.len(), 7);
    assert_eq!(m.frames.elbow_centre_h, [6.1, -290.4, -12.3]);
    assert_eq!(m.materials.bone.young_mpa, 17200.0);
    assert_eq!(m.materials.cartilage.poisson, 0.49);
    assert_eq!(m.segments.forearm.mass_kg, 2.5);
    assert_eq!(m.segments.upper_arm.mass_kg, 4.3);
    assert_eq!(m.rod.area_mm2, 100.0);
    assert_eq!(m.gravity_mm_s2, [0.0, -9810.0, 0.0]);
    assert_eq!(m.joint.model, JointModel::Hinge);
    assert_eq!(m.mesh.h_mm, 3.5);
    let expected: Vec<f64> = (0..13).map(|i| 44.0 + 10.0 * i as f64).collect();
    assert_eq!(m.sweep.angles_deg, expected);
}

#[test]
fn the_file_on_disk_is_the_compiled_in_default() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/models/default.json");
    let from_disk = ModelFile::load(std::path::Path::new(path)).unwrap();
    assert_eq!(from_disk, ModelFile::default_model());
}

#[test]
fn model_round_trips_through_json_exactly() {
    let m = ModelFile::default_model();
    for text in [m.to_json_pretty(), m.canonical_json()] {
        let back = ModelFile::parse(&text).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.canonical_json(), m.canonical_json());
    }
    // Awkward floats survive too (serde_json's float_roundtrip).
    let mut odd = m.clone();
    odd.frames.elbow_centre_h[0] = 0.1 + 0.2;
    odd.rod.young_mpa = 1_999.999_999_999_999_8;
    assert_eq!(ModelFile::parse(&odd.to_json_pretty()).unwrap(), odd);
}

#[test]
fn hash_ignores_layout_and_follows_content() {
    let m = ModelFile::default_model();
    let h = m.model_hash();
    assert_eq!(h.len(), 64);
    // Same content written compactly, pretty, or with keys in another order: same hash.
    let compact = ModelFile::parse(&m.canonical_json()).unwrap();
    assert_eq!(compact.model_hash(), h);
    let mut reordered = serde_json::Map::new();
    let obj = default_value();
    for (k, v) in obj.as_object().unwrap().iter().rev() {
        reordered.insert(k.clone(), v.clone());
    }
    let text = serde_json::to_string_pretty(&Value::Object(reordered)).unwrap();
    assert_eq!(ModelFile::parse(&text).unwrap().model_hash(), h);
    // Any change of content changes it.
    let mut changed = m.clone();
    changed.mesh.h_mm = 2.5;
    assert_ne!(changed.model_hash(), h);
}

#[test]
fn unknown_muscle_id_is_named() {
    let e = parse_mutated(|v| muscle(v, "brachialis")["id"] = "brachiallis".into()).unwrap_err();
    match &e {
        ModelError::UnknownMuscle { id, known } => {
            assert_eq!(id, "brachiallis");
            assert!(known.contains("brachialis"));
        }
        other => panic!("expected UnknownMuscle, got {other:?}"),
    }
    assert!(e.to_string().contains("brachiallis"));
}

#[test]
fn duplicate_muscle_is_rejected() {
    let e = parse_mutated(|v| {
        let m = muscle(v, "brachialis").clone();
        v["muscles"].as_array_mut().unwrap().push(m);
    })
    .unwrap_err();
    assert!(
        matches!(e, ModelError::DuplicateMuscle { ref id } if id == "brachialis"),
        "{e}"
    );
}

#[test]
fn point_in_the_wrong_frame_is_rejected() {
    // The insertion must be the only F point, and last.
    let e = parse_mutated(|v| muscle(v, "long_triceps")["points"][3]["frame"] = "F".into())
        .unwrap_err();
    assert!(
        matches!(e, ModelError::PointFrame { ref muscle, index: 3, .. } if muscle == "long_triceps"),
        "{e}"
    );
    // An S point after an H point.
    let e =
        parse_mutated(|v| muscle(v, "long_biceps")["points"][3]["frame"] = "S".into()).unwrap_err();
    assert!(matches!(e, ModelError::PointFrame { index: 3, .. }), "{e}");
    // A humerus origin given in the scapula frame.
    let e =
        parse_mutated(|v| muscle(v, "brachialis")["points"][0]["frame"] = "S".into()).unwrap_err();
    assert!(matches!(e, ModelError::PointFrame { index: 0, .. }), "{e}");
}

#[test]
fn attachment_on_the_wrong_body_is_rejected() {
    // The biceps insert on the radius (radial tuberosity); claiming the ulna must fail.
    let e =
        parse_mutated(|v| muscle(v, "long_biceps")["insertion_body"] = "ulna".into()).unwrap_err();
    match e {
        ModelError::AttachmentOffBody {
            ref muscle,
            end,
            ref body,
            distance_mm,
            ..
        } => {
            assert_eq!(
                (muscle.as_str(), end, body.as_str()),
                ("long_biceps", "insertion", "ulna")
            );
            assert!(distance_mm > 2.0);
        }
        other => panic!("expected AttachmentOffBody, got {other:?}"),
    }
    // An insertion on a body of the other segment.
    let e = parse_mutated(|v| muscle(v, "brachialis")["insertion_body"] = "humerus".into())
        .unwrap_err();
    assert!(matches!(e, ModelError::Body { .. }), "{e}");
    // A point moved off its bone.
    let e =
        parse_mutated(|v| muscle(v, "brachialis")["points"][1]["at"][0] = 30.0.into()).unwrap_err();
    assert!(matches!(e, ModelError::AttachmentOffBody { .. }), "{e}");
}

#[test]
fn mesh_size_out_of_range_is_rejected() {
    for h in [0.5, 0.0, -3.0, 25.0] {
        let e = parse_mutated(|v| v["mesh"]["h_mm"] = h.into()).unwrap_err();
        assert!(
            matches!(e, ModelError::MeshSizeOutOfRange { h_mm, .. } if h_mm == h),
            "{e}"
        );
    }
    assert!(parse_mutated(|v| v["mesh"]["h_mm"] = 1.0.into()).is_ok());
    assert!(parse_mutated(|v| v["mesh"]["h_mm"] = 20.0.into()).is_ok());
}

#[test]
fn zero_or_non_unit_axes_are_rejected() {
    let e = parse_mutated(|v| v["frames"]["elbow_axis"] = serde_json::json!([0.0, 0.0, 0.0]))
        .unwrap_err();
    assert!(
        matches!(e, ModelError::BadAxis { norm, .. } if norm == 0.0),
        "{e}"
    );
    let e = parse_mutated(|v| v["wrap_cylinder"]["axis"] = serde_json::json!([0.0, 0.2, 1.0]))
        .unwrap_err();
    assert!(
        matches!(e, ModelError::BadAxis { ref field, .. } if field == "wrap_cylinder.axis"),
        "{e}"
    );
}

#[test]
fn negative_mass_and_other_non_physical_values_are_rejected() {
    let e = parse_mutated(|v| v["segments"]["forearm"]["mass_kg"] = (-2.5).into()).unwrap_err();
    assert!(
        matches!(e, ModelError::NotPositive { ref field, value } if field == "segments.forearm.mass_kg" && value == -2.5),
        "{e}"
    );
    let e = parse_mutated(|v| v["materials"]["cartilage"]["poisson"] = 0.5.into()).unwrap_err();
    assert!(matches!(e, ModelError::OutOfRange { .. }), "{e}");
    let e = parse_mutated(|v| v["rod"]["area_mm2"] = 0.0.into()).unwrap_err();
    assert!(matches!(e, ModelError::NotPositive { .. }), "{e}");
    let e =
        parse_mutated(|v| v["sweep"]["angles_deg"] = serde_json::json!([44.0, 44.0])).unwrap_err();
    assert!(matches!(e, ModelError::OutOfRange { .. }), "{e}");
    let e = parse_mutated(|v| v["sweep"]["angles_deg"] = serde_json::json!([190.0])).unwrap_err();
    assert!(matches!(e, ModelError::OutOfRange { .. }), "{e}");
    let e = parse_mutated(|v| v["bodies"][0]["shape"]["add"][0]["radius_mm"] = (-1.0).into())
        .unwrap_err();
    assert!(matches!(e, ModelError::NotPositive { .. }), "{e}");
}

#[test]
fn malformed_json_and_unknown_fields_are_parse_errors_with_a_position() {
    let e = ModelFile::parse("{ \"format_version\": 1, ").unwrap_err();
    assert!(matches!(e, ModelError::Parse(_)));
    assert!(e.to_string().contains("line"), "{e}");
    let e = parse_mutated(|v| v["rod"]["aera_mm2"] = 100.0.into()).unwrap_err();
    assert!(e.to_string().contains("aera_mm2"), "{e}");
    let e = parse_mutated(|v| v["joint"]["model"] = "ball".into()).unwrap_err();
    assert!(matches!(e, ModelError::Parse(_)), "{e}");
    let e = parse_mutated(|v| v["format_version"] = 2.into()).unwrap_err();
    assert!(
        matches!(e, ModelError::UnsupportedVersion { found: 2, .. }),
        "{e}"
    );
    let e = parse_mutated(|v| {
        v["bodies"].as_array_mut().unwrap().remove(2);
    })
    .unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
}

#[test]
fn a_missing_file_is_an_io_error_naming_the_path() {
    let e = ModelFile::load(std::path::Path::new("/nonexistent/model.json")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/model.json"), "{e}");
}

#[test]
fn scaling_both_segments_scales_every_length_and_moment_arm() {
    use elbow_effort::model::MuscleSet;
    let base = ModelFile::default_model();
    let s = 1.2;
    let scaled = base.with_scaled_segments(s, s);
    scaled.validate().expect("a scaled model stays valid");
    assert!((scaled.forearm_length_mm() - s * base.forearm_length_mm()).abs() < 1e-9);
    let (a, b) = (MuscleSet::new(&base), MuscleSet::new(&scaled));
    for angle in [54.0, 104.0, 154.0] {
        for (pa, pb) in a.paths(angle).iter().zip(b.paths(angle)) {
            // Geometric similarity about the elbow centre: lengths and arms scale by s exactly.
            assert!(
                (pb.length_mm - s * pa.length_mm).abs() < 1e-9 * pa.length_mm,
                "{:?}",
                pa.id
            );
            assert!(
                (pb.moment_arm_mm - s * pa.moment_arm_mm).abs()
                    < 1e-9 * pa.moment_arm_mm.abs().max(1.0)
            );
        }
    }
    assert_eq!(base.with_scaled_segments(1.0, 1.0), base);
}

#[test]
fn every_segment_scale_the_api_allows_gives_a_valid_model() {
    // The extremes of SCALE_RANGE, alone and mixed: an attachment's distance from its surface
    // grows with its body, and must not then read as "on the wrong body".
    let base = ModelFile::default_model();
    let (lo, hi) = elbow_effort::app::jobs::SCALE_RANGE;
    for (upper, forearm) in [(lo, lo), (hi, hi), (lo, hi), (hi, lo), (1.0, hi), (hi, 1.0)] {
        base.with_scaled_segments(upper, forearm)
            .validate()
            .unwrap_or_else(|e| panic!("upper × {upper}, forearm × {forearm}: {e}"));
    }
}
