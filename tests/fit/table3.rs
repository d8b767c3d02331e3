//! Reference: the paper's Table 3 (MATLAB curve-fitting tool, 95% bounds).
//! Goal: fitting the paper's Table 2 (fixtures/paper_table2.json) in our centred, scaled QR basis
//! reproduces every printed coefficient and bound to its printed 4 significant figures.
//! Biceps rows are degree-5 fits, triceps rows degree 6.

use elbow_effort::dataset::paper::paper_dataset;
use elbow_effort::fit::PolynomialCurve;
use elbow_effort::muscles::Muscle;

/// One row of Table 3: a_i and its 95% bounds (lo, hi), as printed.
struct Table3Row {
    muscle: Muscle,
    coefficients: &'static [(f64, f64, f64)],
    r2: f64,
}

/// Transcribed from the paper (Table 3). The garbled "9.18e × 10^-7" is read as 9.18e-7.
const TABLE3: [Table3Row; 5] = [
    Table3Row {
        muscle: Muscle::LongBiceps,
        coefficients: &[
            (-2323.0, -3730.0, -916.1),
            (136.6, 55.39, 217.8),
            (-2.7, -4.477, -0.9232),
            (0.02579, 0.007278, 0.04431),
            (-0.0001193, -0.0002116, -2.692e-5),
            (2.116e-7, 3.433e-8, 3.889e-7),
        ],
        r2: 0.993,
    },
    Table3Row {
        muscle: Muscle::ShortBiceps,
        coefficients: &[
            (-409.0, -1729.0, 911.5),
            (24.12, -52.09, 100.3),
            (-0.4361, -2.104, 1.232),
            (0.004284, -0.01309, 0.02166),
            (-2.182e-5, -0.0001085, 6.486e-5),
            (4.28e-8, -1.236e-7, 2.092e-7),
        ],
        r2: 0.982,
    },
    Table3Row {
        muscle: Muscle::LongTriceps,
        coefficients: &[
            (-1550.0, -3477.0, 377.3),
            (110.4, -23.88, 244.7),
            (-2.702, -6.433, 1.028),
            (0.03508, -0.01795, 0.0881),
            (-0.0002503, -0.0006584, 0.0001577),
            (9.18e-7, -7e-7, 2.536e-6),
            (-1.354e-9, -3.945e-9, 1.236e-9),
        ],
        r2: 0.999,
    },
    Table3Row {
        muscle: Muscle::MedialTriceps,
        coefficients: &[
            (-6448.0, -1.38e4, 908.4),
            (442.0, -70.71, 954.7),
            (-11.9, -26.14, 2.344),
            (0.1638, -0.0386, 0.3662),
            (-0.001217, -0.002775, 0.0003408),
            (4.643e-6, -1.534e-6, 1.082e-5),
            (-7.144e-9, -1.703e-8, 2.743e-9),
        ],
        r2: 0.936,
    },
    Table3Row {
        muscle: Muscle::LateralTriceps,
        coefficients: &[
            (4661.0, -3110.0, 1.243e4),
            (-311.3, -852.8, 230.3),
            (8.397, -6.645, 23.44),
            (-0.1143, -0.3281, 0.09946),
            (0.0008424, -0.0008029, 0.002488),
            (-3.214e-6, -9.738e-6, 3.309e-6),
            (4.975e-9, -5.468e-9, 1.542e-8),
        ],
        r2: 0.972,
    },
];

/// True when `computed` rounds to `printed` at 4 significant figures: MATLAB prints 4 and drops
/// trailing zeros, so "-2.7" stands for -2.700 and is checked to ±0.0005.
fn agrees_to_4_significant(computed: f64, printed: f64) -> bool {
    let exponent = printed.abs().log10().floor();
    let half_unit = 0.5 * 10f64.powf(exponent - 3.0);
    // A hair of slack for values that sit exactly on a rounding boundary.
    (computed - printed).abs() <= half_unit * (1.0 + 1e-9)
}

#[test]
fn table3_coefficients_and_bounds_are_reproduced_for_all_five_muscles() {
    let paper = paper_dataset().expect("the paper fixture builds");
    let mut failures = Vec::new();
    for row in &TABLE3 {
        let curve = &paper.fits[&row.muscle].curve;
        assert_eq!(curve.degree + 1, row.coefficients.len(), "{}", row.muscle);
        for (i, &(a, lo, hi)) in row.coefficients.iter().enumerate() {
            let [clo, chi] = curve.ci95[i];
            for (what, got, want) in [
                ("a", curve.coefficients[i], a),
                ("lo", clo, lo),
                ("hi", chi, hi),
            ] {
                if !agrees_to_4_significant(got, want) {
                    failures.push(format!(
                        "{} {what}{i}: computed {got:.6e}, printed {want:e}",
                        row.muscle
                    ));
                }
            }
        }
        let r2 = curve.statistics.r2;
        if (r2 - row.r2).abs() > 0.0005 {
            failures.push(format!(
                "{} R²: computed {r2:.5}, printed {}",
                row.muscle, row.r2
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "Table 3 mismatches:\n{}",
        failures.join("\n")
    );
}

/// The triceps rows' SSE and RMSE agree with the paper; RMSE = sqrt(SSE/(n − p)).
#[test]
fn triceps_sse_and_rmse_match_table3() {
    let paper = paper_dataset().unwrap();
    for (muscle, sse, rmse) in [
        (Muscle::LongTriceps, 102.3, 4.13),
        (Muscle::MedialTriceps, 1491.0, 15.76),
        (Muscle::LateralTriceps, 1664.0, 16.65),
    ] {
        let s = paper.fits[&muscle].curve.statistics;
        assert!(
            agrees_to_4_significant(s.sse, sse),
            "{muscle} SSE {} vs {sse}",
            s.sse
        );
        assert!(
            (s.rmse - rmse).abs() <= 0.005,
            "{muscle} RMSE {} vs {rmse}",
            s.rmse
        );
        assert!((s.rmse - (s.sse / (13.0 - 7.0)).sqrt()).abs() < 1e-12);
    }
}

/// Table 3's biceps SSE and RMSE (694.5, 10.76; 367.3, 7.82) are those of a degree-6 fit, while
/// its biceps coefficients and bounds are the degree-5 fit's (checked above): the paper mixes the
/// two. This pins that reading, so the README's note about it stays true.
#[test]
fn table3_biceps_sse_is_the_degree_6_fit() {
    let paper = paper_dataset().unwrap();
    let angles = &paper.info.angles_deg;
    for (muscle, sse, rmse) in [
        (Muscle::LongBiceps, 694.5, 10.76),
        (Muscle::ShortBiceps, 367.3, 7.82),
    ] {
        let forces: Vec<f64> = paper
            .rows
            .iter()
            .filter(|r| r.muscle == muscle)
            .map(|r| r.force_n)
            .collect();
        let degree6 = PolynomialCurve::fit(angles, &forces, 6).unwrap();
        assert!(
            agrees_to_4_significant(degree6.statistics.sse, sse),
            "{muscle}: {}",
            degree6.statistics.sse
        );
        assert!((degree6.statistics.rmse - rmse).abs() <= 0.005);
        let degree5 = paper.fits[&muscle].curve.statistics;
        assert!(
            degree5.sse > sse * 1.02,
            "{muscle}: the degree-5 SSE differs from the printed one"
        );
    }
}

/// The printed, rounded monomials are ill-conditioned (docs/CONVENTIONS.md, Fitting): evaluated at 164° they miss
/// the table badly, while our full-precision fit stays within its RMSE of every table value.
#[test]
fn full_precision_fit_tracks_the_table_where_rounded_coefficients_do_not() {
    let paper = paper_dataset().unwrap();
    let row = &TABLE3[2]; // long triceps
    let printed: Vec<f64> = row.coefficients.iter().map(|c| c.0).collect();
    let rounded_at_164 = elbow_effort::fit::curve::evaluate_monomial(&printed, 164.0);
    let curve = &paper.fits[&Muscle::LongTriceps].curve;
    assert!(
        (rounded_at_164 - 58.0).abs() > 50.0,
        "rounded gives {rounded_at_164}"
    );
    for r in paper
        .rows
        .iter()
        .filter(|r| r.muscle == Muscle::LongTriceps)
    {
        let residual = (curve.evaluate(r.angle_deg) - r.force_n).abs();
        assert!(
            residual < 2.0 * curve.statistics.rmse,
            "{}°: residual {residual}",
            r.angle_deg
        );
    }
}
