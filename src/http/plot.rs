//! SVG drawings of the application's plot data, with `plotters`' SVG backend (no system
//! libraries: without its `ttf` feature text is written as SVG `<text>` and laid out by the
//! viewer). Every plot states its axes with units and the angle convention, and opens with a
//! `<title>` that says in words what it shows, for screen readers and for embedding.
//!
//! Depends on: `app::plots` (the numbers drawn) and `muscles` (names, colours per muscle).

use plotters::prelude::*;

use crate::app::plots::{Curves, Surface};
use crate::muscles::Muscle;

/// The size every plot is drawn at, px; the page scales them to its width.
const WIDTH: u32 = 860;
const HEIGHT: u32 = 520;
const FONT: &str = "sans-serif";
/// The angle axis' title: the convention stated where the numbers are read.
const ANGLE_AXIS: &str = "Elbow aperture α (deg) — 180° = fully extended, 44° = strongly flexed";
/// The tint of the angles where the effort exceeds the shaded limit (a red no muscle uses).
const EXCEEDED: RGBColor = RGBColor(200, 30, 30);

/// A drawing error: plotters writes into a `String`, so only a bug of ours could cause one.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the plot: {0}")]
pub struct PlotError(String);

fn plot_error<E: std::fmt::Debug>(err: E) -> PlotError {
    PlotError(format!("{err:?}"))
}

/// One colour per muscle, the Okabe–Ito palette (told apart with the common colour-vision
/// deficiencies).
fn muscle_colour(muscle: Muscle) -> RGBColor {
    match muscle {
        Muscle::LongBiceps => RGBColor(0, 114, 178),
        Muscle::ShortBiceps => RGBColor(86, 180, 233),
        Muscle::Brachialis => RGBColor(0, 158, 115),
        Muscle::Brachioradialis => RGBColor(230, 159, 0),
        Muscle::LongTriceps => RGBColor(213, 94, 0),
        Muscle::LateralTriceps => RGBColor(204, 121, 167),
        Muscle::MedialTriceps => RGBColor(60, 60, 60),
    }
}

/// Every muscle's fitted curve with its 95% band and the sweep's points; the answer at the
/// marked angle, if any, as a vertical line and a ring on each curve.
pub fn curves_svg(curves: &Curves) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let [lo, hi] = curves.angle_range_deg;
        let top = curves
            .curves
            .iter()
            .flat_map(|c| {
                let samples = c.samples.iter().map(|s| s.band_n[1].max(s.effort_n));
                samples.chain(c.points.iter().map(|p| p.effort_n))
            })
            .fold(1.0_f64, f64::max)
            * 1.08;
        let caption = format!(
            "Muscle effort at {:.1} N at the wrist ({}, dataset {}, method {})",
            curves.load_n,
            if curves.include_forearm {
                "forearm's weight added"
            } else {
                "load includes the forearm"
            },
            curves.dataset,
            curves.method.name()
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, (FONT, 17))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(ANGLE_AXIS)
            .y_desc("Required muscle force (N)")
            .axis_desc_style((FONT, 14))
            .label_style((FONT, 12))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(plot_error)?;
        if let Some(shading) = &curves.shading {
            // One rectangle per interval over the limit, under the curves (and nothing else
            // drawn as a rectangle, so they can be counted); the limit as a line across, when
            // it falls inside the plot.
            chart
                .draw_series(shading.exceeded_deg.iter().map(|&[from, to]| {
                    Rectangle::new(
                        [(from.max(lo), 0.0), (to.min(hi), top)],
                        EXCEEDED.mix(0.14).filled(),
                    )
                }))
                .map_err(plot_error)?;
            if shading.limit_n < top {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(lo, shading.limit_n), (hi, shading.limit_n)],
                        EXCEEDED.stroke_width(2),
                    )))
                    .map_err(plot_error)?
                    .label(format!("limit {:.1} N (tinted: exceeded)", shading.limit_n))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], EXCEEDED.stroke_width(2))
                    });
            }
        }
        for curve in &curves.curves {
            let colour = muscle_colour(curve.muscle);
            let band: Vec<(f64, f64)> = curve
                .samples
                .iter()
                .map(|s| (s.angle_deg, s.band_n[1]))
                .chain(
                    curve
                        .samples
                        .iter()
                        .rev()
                        .map(|s| (s.angle_deg, s.band_n[0])),
                )
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, colour.mix(0.18))))
                .map_err(plot_error)?;
            let line = curve.samples.iter().map(|s| (s.angle_deg, s.effort_n));
            chart
                .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                .map_err(plot_error)?
                .label(format!(
                    "{} (Fmax {:.0} N)",
                    curve.muscle.display_name(),
                    curve.fmax_n
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(
                    curve
                        .points
                        .iter()
                        .map(|p| Circle::new((p.angle_deg, p.effort_n), 3, colour.filled())),
                )
                .map_err(plot_error)?;
        }
        if let Some(answer) = &curves.answer {
            if let Some(first) = answer.first() {
                let angle = first.angle_deg;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(angle, 0.0), (angle, top)],
                        BLACK.mix(0.5).stroke_width(1),
                    )))
                    .map_err(plot_error)?;
            }
            chart
                .draw_series(answer.iter().map(|e| {
                    Circle::new(
                        (e.angle_deg, e.effort_n),
                        7,
                        muscle_colour(e.muscle).stroke_width(3),
                    )
                }))
                .map_err(plot_error)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    Ok(with_title(svg, &curves_title(curves)))
}

fn curves_title(curves: &Curves) -> String {
    let names: Vec<&str> = curves
        .curves
        .iter()
        .map(|c| c.muscle.display_name())
        .collect();
    let mut title = format!(
        "Required force against the elbow aperture at {:.1} N at the wrist: {}. Lines: fit; \
shaded: 95% band; dots: the sweep's points.",
        curves.load_n,
        names.join(", ")
    );
    if let Some(shading) = &curves.shading {
        let intervals: Vec<String> = shading
            .exceeded_deg
            .iter()
            .map(|[from, to]| format!("{from:.1}–{to:.1}°"))
            .collect();
        if intervals.is_empty() {
            title.push_str(&format!(
                " Every curve stays within {:.1} N over the whole range.",
                shading.limit_n
            ));
        } else {
            title.push_str(&format!(
                " Tinted: where some muscle exceeds {:.1} N ({}).",
                shading.limit_n,
                intervals.join(", ")
            ));
        }
    }
    if let Some(answer) = &curves.answer {
        for e in answer {
            title.push_str(&format!(
                " At {:.1}°, {} needs {:.1} N.",
                e.angle_deg,
                e.muscle.display_name(),
                e.effort_n
            ));
        }
    }
    title
}

/// The surface as a heat map over angle × W, its colour scale, and the Fmax contour.
pub fn surface_svg(surface: &Surface) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let (plot_area, scale_area) = root.split_horizontally(WIDTH - 110);
        let [lo, hi] = surface.angle_range_deg;
        let [wlo, whi] = surface.load_range_n;
        let top = surface
            .effort_n
            .iter()
            .flatten()
            .copied()
            .fold(1.0_f64, f64::max);
        let caption = format!(
            "{}: Eq. 12 surface (dataset {}), Fmax {:.1} N",
            surface.muscle.display_name(),
            surface.dataset,
            surface.fmax_n
        );
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(caption, (FONT, 17))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(lo..hi, wlo..whi)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(ANGLE_AXIS)
            .y_desc("Equivalent wrist load W, forearm included (N)")
            .axis_desc_style((FONT, 14))
            .label_style((FONT, 12))
            .draw()
            .map_err(plot_error)?;
        // Half a cell, and 10% more: neighbours overlap, so no seam of background shows between
        // cells where the viewer rounds their edges differently.
        let half_angle = 0.55 * (hi - lo) / surface.cell_angles_deg.len() as f64;
        let half_load = 0.55 * (whi - wlo) / surface.cell_loads_n.len() as f64;
        let cells = surface
            .cell_loads_n
            .iter()
            .zip(&surface.effort_n)
            .flat_map(|(&w, row)| {
                surface
                    .cell_angles_deg
                    .iter()
                    .zip(row)
                    .map(move |(&a, &effort)| {
                        Rectangle::new(
                            [
                                (a - half_angle, w - half_load),
                                (a + half_angle, w + half_load),
                            ],
                            heat_colour(effort / top).filled(),
                        )
                    })
            });
        chart.draw_series(cells).map_err(plot_error)?;
        let mut first_run = true;
        for run in contour_runs(&surface.fmax_contour) {
            let series = chart
                .draw_series(LineSeries::new(run, WHITE.stroke_width(3)))
                .map_err(plot_error)?;
            if first_run {
                series
                    .label(format!("effort = Fmax = {:.1} N", surface.fmax_n))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3))
                    });
                first_run = false;
            }
        }
        if !first_run {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FONT, 12))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .draw()
                .map_err(plot_error)?;
        }
        draw_colour_scale(&scale_area, top)?;
        root.present().map_err(plot_error)?;
    }
    let title = format!(
        "Heat map of the force {} needs over elbow aperture ({lo:.0}–{hi:.0}°) and equivalent \
wrist load W (0–{whi:.0} N), up to {top:.0} N; the white line is where it reaches its Fmax of \
{fmax:.1} N.",
        surface.muscle.display_name(),
        lo = surface.angle_range_deg[0],
        hi = surface.angle_range_deg[1],
        whi = surface.load_range_n[1],
        top = surface
            .effort_n
            .iter()
            .flatten()
            .copied()
            .fold(0.0_f64, f64::max),
        fmax = surface.fmax_n
    );
    Ok(with_title(svg, &title))
}

/// The contiguous stretches of the contour (it leaves the fitted W range at some angles).
fn contour_runs(contour: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for &(angle, load) in contour {
        match load {
            Some(w) => current.push((angle, w)),
            None if !current.is_empty() => runs.push(std::mem::take(&mut current)),
            None => {}
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// The colour scale beside the heat map: 0 N at the bottom, `top` N at the top.
fn draw_colour_scale(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    top: f64,
) -> Result<(), PlotError> {
    let mut scale = ChartBuilder::on(area)
        .margin_top(44)
        .margin_bottom(58)
        .margin_right(8)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(plot_error)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("Force (N)")
        .axis_desc_style((FONT, 13))
        .label_style((FONT, 11))
        .draw()
        .map_err(plot_error)?;
    const STEPS: usize = 64;
    let strip = (0..STEPS).map(|i| {
        let (a, b) = (i as f64 / STEPS as f64, (i + 1) as f64 / STEPS as f64);
        Rectangle::new(
            [(0.0, a * top), (1.0, b * top)],
            heat_colour(0.5 * (a + b)).filled(),
        )
    });
    scale.draw_series(strip).map_err(plot_error)?;
    Ok(())
}

/// A perceptually ordered dark-blue → teal → yellow ramp (after viridis' end and middle
/// colours), `t` in 0–1.
fn heat_colour(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(STOPS.len() - 2);
    let ((t0, c0), (t1, c1)) = (STOPS[k], STOPS[k + 1]);
    let s = (t - t0) / (t1 - t0);
    let mix = |i: usize| (c0[i] + s * (c1[i] - c0[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

/// `svg` with a `<title>` as the first child of its root, and `role="img"`.
fn with_title(svg: String, title: &str) -> String {
    let Some(open_end) = svg
        .find("<svg")
        .and_then(|start| svg[start..].find('>').map(|end| start + end))
    else {
        return svg;
    };
    let (open, rest) = svg.split_at(open_end);
    format!(
        "{open} role=\"img\"><title>{}</title>{}",
        escape_xml(title),
        &rest[1..]
    )
}

/// Text made safe for XML and HTML content and attribute values.
pub fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}
