//! `/plots/curves.svg` and `/plots/surface.svg`: well-formed SVG with one curve per muscle and
//! labelled axes; the numbers drawn are the paper's table and the `/effort` answers; a bad
//! parameter gets the problem `/effort` gives for it.

use std::collections::BTreeSet;

use serde_json::Value;

use elbow_effort::app::plots::{curves, surface, CurvesInput, SurfaceInput, CURVE_SAMPLES};
use elbow_effort::app::startup::offline_registry;
use elbow_effort::dataset::{Method, MuscleMask, SegmentsCache, Sharing};
use elbow_effort::muscles::Muscle;

use crate::common;

fn parse(svg: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not well-formed XML ({e}): {svg}"))
}

/// The texts of every `<text>` element.
fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").to_string())
        .collect()
}

/// The stroke colours of the polylines with at least `points` points: the drawn curves.
fn long_polylines(doc: &roxmltree::Document<'_>, points: usize) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .count()
                >= points
        })
        .map(|n| n.attribute("stroke").unwrap_or("").to_string())
        .collect()
}

#[tokio::test]
async fn curves_svg_has_one_curve_per_muscle_and_labelled_axes() {
    let app = common::app();
    let reply = common::get(&app, "/plots/curves.svg?load=150&include_forearm=false").await;
    // The default dataset (`fe`) has all seven muscles.
    assert_eq!(reply.status, 200, "{}", reply.text());
    assert_eq!(reply.content_type, "image/svg+xml");
    let text = reply.text();
    let doc = parse(&text);
    assert!(doc.root_element().has_tag_name("svg"));
    let curves = long_polylines(&doc, CURVE_SAMPLES);
    assert_eq!(curves.len(), Muscle::ALL.len(), "one curve per muscle");
    let colours: BTreeSet<&String> = curves.iter().collect();
    assert_eq!(colours.len(), curves.len(), "each curve its own colour");
    let texts = texts(&doc);
    let has = |needle: &str| texts.iter().any(|t| t.contains(needle));
    assert!(has("Elbow aperture α (deg)"), "angle axis: {texts:?}");
    assert!(has("180° = fully extended"), "the angle convention");
    assert!(has("Required muscle force (N)"), "force axis");
    for m in Muscle::ALL {
        assert!(has(m.display_name()), "legend names {m}");
    }
    let title = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("title"));
    assert!(title.is_some(), "a title for screen readers");
}

#[tokio::test]
async fn a_group_draws_its_members_only_and_an_angle_marks_the_answer() {
    let app = common::app();
    let reply = common::get(
        &app,
        "/plots/curves.svg?dataset=fe&load=235&muscle=flexors&angle=119",
    )
    .await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    let text = reply.text();
    let doc = parse(&text);
    assert_eq!(
        long_polylines(&doc, CURVE_SAMPLES).len(),
        4,
        "the four flexors"
    );
    // Each marked answer is a ring of radius 7 (the sweep's points have radius 3).
    let rings = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle") && n.attribute("r") == Some("7"))
        .count();
    assert_eq!(rings, 4);
}

#[tokio::test]
async fn surface_svg_is_a_labelled_heat_map() {
    let app = common::app();
    let reply = common::get(&app, "/plots/surface.svg?muscle=long_biceps&dataset=paper").await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    assert_eq!(reply.content_type, "image/svg+xml");
    let text = reply.text();
    let doc = parse(&text);
    let cells = doc.descendants().filter(|n| n.has_tag_name("rect")).count();
    assert!(cells >= 60 * 50, "the heat map's cells: {cells}");
    let texts = texts(&doc);
    let has = |needle: &str| texts.iter().any(|t| t.contains(needle));
    assert!(has("Elbow aperture α (deg)"));
    assert!(has("Equivalent wrist load W, forearm included (N)"));
    assert!(has("Force (N)"), "the colour scale's unit");
    assert!(
        has("effort = Fmax = 624.3 N"),
        "the contour's legend: {texts:?}"
    );
}

/// Table 2's forces were solved at W = 150 N with the forearm included: at `load=150` with
/// `include_forearm=false`, the plotted sweep points are exactly the table (the fixture read
/// here as JSON, independently of the dataset code).
#[test]
fn curves_points_at_150_n_are_the_papers_table_2() {
    let table: Value =
        serde_json::from_str(include_str!("../../fixtures/paper_table2.json")).unwrap();
    let registry = offline_registry().unwrap();
    let data = curves(
        &registry,
        &SegmentsCache::new(None, 1),
        &CurvesInput {
            muscle: None,
            angle_deg: None,
            flexion_deg: None,
            load_n: Some(150.0),
            mass_kg: None,
            dataset: Some("paper"),
            method: Method::Curve,
            include_forearm: false,
            extrapolate: false,
            shade_max_effort_n: None,
            sharing: Sharing::Fe,
            without: MuscleMask::EMPTY,
        },
    )
    .unwrap();
    let angles: Vec<f64> = table["angles_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap())
        .collect();
    let muscles = table["muscles"].as_object().unwrap();
    assert_eq!(
        data.curves.len(),
        muscles.len(),
        "one curve per muscle of the table"
    );
    for curve in &data.curves {
        let forces = &table["muscles"][curve.muscle.id()]["force_n"];
        for (i, &angle) in angles.iter().enumerate() {
            let point = curve
                .points
                .iter()
                .find(|p| p.angle_deg == angle)
                .unwrap_or_else(|| panic!("{} has a point at {angle}", curve.muscle));
            let want = forces[i].as_f64().unwrap().max(0.0);
            // F_u = F/150 then 150·F_u: exact but for rounding, 1e-9 N.
            assert!(
                (point.effort_n - want).abs() < 1e-9,
                "{} at {angle}: {} vs {want}",
                curve.muscle,
                point.effort_n
            );
        }
    }
}

/// Every plotted curve sample is the `/effort` answer at that angle (the same code path; this
/// holds the plot to it, to 1e-9 N).
#[tokio::test]
async fn curve_samples_are_the_effort_answers() {
    let app = common::app();
    let registry = offline_registry().unwrap();
    let data = curves(
        &registry,
        &SegmentsCache::new(None, 1),
        &CurvesInput {
            muscle: Some("extensors"),
            angle_deg: Some(100.0),
            flexion_deg: None,
            load_n: Some(80.0),
            mass_kg: None,
            dataset: None,
            method: Method::Surface,
            include_forearm: true,
            extrapolate: false,
            shade_max_effort_n: None,
            sharing: Sharing::Fe,
            without: MuscleMask::EMPTY,
        },
    )
    .unwrap();
    assert_eq!(data.angle_range_deg, [44.0, 164.0]);
    for curve in &data.curves {
        for sample in curve.samples.iter().step_by(17) {
            let uri = format!(
                "/effort?muscle={}&angle={}&load=80&method=surface",
                curve.muscle.id(),
                sample.angle_deg
            );
            let answer = common::get(&app, &uri).await.json();
            let effort = answer["effort_n"].as_f64().unwrap();
            assert!((sample.effort_n - effort).abs() < 1e-9, "{uri}");
            assert!((sample.band_n[1] - answer["ci95_n"][1].as_f64().unwrap()).abs() < 1e-9);
        }
    }
    let marked = data.answer.expect("an angle marks the answer");
    assert_eq!(marked.len(), 3);
    for e in &marked {
        let uri = format!(
            "/effort?muscle={}&angle=100&load=80&method=surface",
            e.muscle.id()
        );
        let answer = common::get(&app, &uri).await.json();
        assert!((e.effort_n - answer["effort_n"].as_f64().unwrap()).abs() < 1e-9);
    }
}

/// At every point of the Fmax contour the surface (asked through `/effort`'s evaluation with
/// `method=surface` and W as the load) equals Fmax: the balance the contour is drawn for, to
/// 1e-6 N.
#[test]
fn the_fmax_contour_is_where_the_surface_reaches_fmax() {
    let registry = offline_registry().unwrap();
    let dataset = registry.get("paper").unwrap();
    for muscle in [Muscle::LongBiceps, Muscle::ShortBiceps, Muscle::LongTriceps] {
        let data = surface(
            &registry,
            &SurfaceInput {
                muscle: muscle.id(),
                dataset: Some("paper"),
            },
        )
        .unwrap();
        let on_contour: Vec<(f64, f64)> = data
            .fmax_contour
            .iter()
            .filter_map(|&(a, w)| w.map(|w| (a, w)))
            .collect();
        assert!(
            !on_contour.is_empty(),
            "{muscle} reaches Fmax somewhere below 1000 N"
        );
        for (angle, w) in on_contour {
            let query = elbow_effort::dataset::EffortQuery {
                angle_deg: angle,
                load_n: w,
                method: Method::Surface,
                include_forearm: false,
                extrapolate: false,
                sharing: Sharing::Fe,
                without: MuscleMask::EMPTY,
            };
            let effort = dataset.effort(muscle, &query).unwrap().effort_n;
            assert!(
                (effort - muscle.max_isometric_force_n()).abs() < 1e-6,
                "{muscle} at {angle}°, W = {w}: {effort}"
            );
        }
    }
}

/// The same bad input gets the same problem (status and body) from a plot as from `/effort`.
#[tokio::test]
async fn bad_parameters_get_the_problems_of_effort() {
    let app = common::app();
    for query in [
        "load=-1",
        "load=abc",
        "load=1&mass_kg=1",
        "mass_kg=2000",
        "include_forearm=maybe&load=1",
        "method=exact&load=1",
        "dataset=nope&load=1",
        "dataset=&load=1",
        "muscle=biceps&load=1",
        "muscle=flexors&angle=20&load=100&dataset=paper",
        "angle=200&load=1",
        "angel=90&load=1",
    ] {
        let plot = common::get(&app, &format!("/plots/curves.svg?{query}")).await;
        let mut effort_query = query.to_string();
        if !query.contains("muscle=") {
            effort_query.push_str("&muscle=all");
        }
        if !query.contains("angle=") {
            effort_query.push_str("&angle=90");
        }
        let effort = common::get(&app, &format!("/effort?{effort_query}")).await;
        assert!(effort.status.is_client_error(), "{effort_query}");
        assert_eq!(plot.status, effort.status, "{query}");
        assert_eq!(plot.content_type, "application/problem+json", "{query}");
        let mut expected = effort.json();
        if query.starts_with("angel=") {
            // An unknown parameter is refused naming the plot's own: `/effort`'s and the
            // limit it shades.
            expected["valid"]
                .as_array_mut()
                .unwrap()
                .push("shade_max_effort".into());
        }
        assert_eq!(plot.json(), expected, "{query}");
    }
    for (query, effort_query) in [
        ("muscle=biceps", "muscle=biceps&angle=90&load=1"),
        ("muscle=", "muscle=&angle=90&load=1"),
        (
            "muscle=BRD&dataset=nope",
            "muscle=BRD&dataset=nope&angle=90&load=1",
        ),
        ("dataset=paper", "dataset=paper&angle=90&load=1"),
    ] {
        let plot = common::get(&app, &format!("/plots/surface.svg?{query}")).await;
        let effort = common::get(&app, &format!("/effort?{effort_query}")).await;
        assert!(effort.status.is_client_error(), "{effort_query}");
        assert_eq!(plot.status, effort.status, "{query}");
        assert_eq!(plot.json(), effort.json(), "{query}");
    }
    // A group is not one muscle's surface: 400, naming its members.
    let group = common::get(&app, "/plots/surface.svg?muscle=flexors").await;
    assert_eq!(group.status, 400);
    let problem = group.json();
    assert_eq!(problem["parameter"], "muscle");
    assert_eq!(problem["valid"].as_array().unwrap().len(), 4);
}

/// The number of `<rect>` elements: the tint adds one per interval over the limit and the plot
/// draws no other rectangle for it (its legend entry is a line).
fn rects(doc: &roxmltree::Document<'_>) -> usize {
    doc.descendants().filter(|n| n.has_tag_name("rect")).count()
}

#[tokio::test]
async fn shading_tints_exactly_the_intervals_limits_finds_over_the_limit() {
    let app = common::app();
    let mut counts = Vec::new();
    for (question, limit) in [
        ("muscle=lateral_triceps&load=150&dataset=paper", "200"),
        ("muscle=flexors&load=235&dataset=fe&method=surface", "300"),
        (
            "muscle=all&load=100&dataset=paper&include_forearm=false",
            "250",
        ),
        (
            "muscle=short_biceps&load=150&dataset=fe&method=surface",
            "100",
        ),
        // Never reached: no tint.
        ("muscle=extensors&load=10&dataset=paper", "5000"),
        // Always exceeded: one tint over the whole range.
        ("muscle=long_biceps&load=500&dataset=paper", "1"),
    ] {
        let plain = common::get(&app, &format!("/plots/curves.svg?{question}")).await;
        let shaded = common::get(
            &app,
            &format!("/plots/curves.svg?{question}&shade_max_effort={limit}"),
        )
        .await;
        assert_eq!(shaded.status, 200, "{question}: {}", shaded.text());
        let limits = common::get(&app, &format!("/limits?{question}&max_effort={limit}")).await;
        assert_eq!(limits.status, 200, "{question}: {}", limits.text());
        let exceeded = limits.json()["exceeded_deg"].as_array().unwrap().len();
        counts.push(exceeded);
        let (plain, shaded) = (plain.text(), shaded.text());
        let (plain_doc, shaded_doc) = (parse(&plain), parse(&shaded));
        assert!(shaded_doc.root_element().has_tag_name("svg"));
        assert_eq!(
            rects(&shaded_doc) - rects(&plain_doc),
            exceeded,
            "{question} at {limit} N"
        );
        // The curves themselves are the same.
        assert_eq!(
            long_polylines(&shaded_doc, CURVE_SAMPLES),
            long_polylines(&plain_doc, CURVE_SAMPLES)
        );
    }
    // The questions cover no tint, one, and more than one.
    assert!(counts.contains(&0) && counts.contains(&1), "{counts:?}");
    assert!(counts.iter().any(|&n| n >= 2), "{counts:?}");
}

#[tokio::test]
async fn a_bad_shading_limit_is_refused_like_a_bad_max_effort() {
    let app = common::app();
    for limit in ["0", "-5", "1e9"] {
        let plot = common::get(
            &app,
            &format!("/plots/curves.svg?load=150&dataset=paper&shade_max_effort={limit}"),
        )
        .await;
        let limits = common::get(
            &app,
            &format!("/limits?muscle=all&load=150&dataset=paper&max_effort={limit}"),
        )
        .await;
        assert_eq!(plot.status, limits.status, "{limit}");
        assert_eq!(plot.status, 422, "{limit}");
        assert!(plot.text().contains("shade_max_effort"), "{}", plot.text());
    }
    let malformed = common::get(&app, "/plots/curves.svg?load=150&shade_max_effort=lots").await;
    assert_eq!(malformed.status, 400);
}
