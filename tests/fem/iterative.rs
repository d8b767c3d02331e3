//! The iterative method (`fem::iterative`): PCG with the two-level p-multigrid preconditioner
//! against the direct Cholesky solve of the same reduced system, and its iteration counts
//! against h (the property that makes it scale), beside the Jacobi baseline and the smoother
//! without its coarse correction.
//!
//! ```text
//!   z = 0 clamped                                  z = L: a 123456 RBE2 spider on the end face,
//!   |==============================================|●  force (30, −20, 100) N, moment 500 N·mm
//!   20 × 20 × 80 mm, E = 17 200 MPa, ν = 0.3, gravity; k × k × 4k cells, six tet10 per cell
//! ```
//!
//! Iteration-count bounds: a two-level method with an h-independent smoother and an exact
//! coarse solve converges at a rate bounded independently of h (Hackbusch, *Multi-Grid Methods
//! and Applications*, §7), so the finest mesh may take at most 1.5× the coarsest's iterations;
//! Jacobi-PCG's count grows like √κ ∝ 1/h (κ ∝ h⁻²), so tripling the cells per side roughly
//! triples it, far beyond 1.5×; the smoother alone is a fixed polynomial of D⁻¹K, which
//! shrinks κ by a constant factor only, so it grows like 1/h too.

use elbow_effort::fem::iterative::csr::{FullCsr, MAX_BLOCK};
use elbow_effort::fem::{
    generate, DofSet, FemError, IterationProgress, IterativeOptions, LoadCase, Material, Model,
    Preconditioning, Rbe2Dofs, SolidBlock, SolidKind, SolverMethod, SolverOptions, System,
};
use std::sync::Mutex;

const LENGTH: f64 = 80.0;

/// The bar with k × k × 4k cells, its load case.
fn bar(k: usize) -> (Model, LoadCase) {
    let g = generate::box_mesh(SolidKind::Tet10, [20.0, 20.0, LENGTH], [k, k, 4 * k]);
    let mut m = Model::new(g.nodes);
    let b = m.add_solid(SolidBlock {
        name: "bar".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.3, 1790.0),
        connectivity: g.connectivity,
    });
    let nodes = m.block_nodes(b);
    for &n in &nodes {
        if m.nodes[n][2] == 0.0 {
            m.fix(n, DofSet::TRANSLATIONS);
        }
    }
    let tip: Vec<usize> = nodes
        .iter()
        .copied()
        .filter(|&n| m.nodes[n][2] == LENGTH)
        .collect();
    let hub = m.add_node([10.0, 10.0, LENGTH + 5.0]);
    m.add_rbe2("tip", hub, tip, Rbe2Dofs::All);
    let load = LoadCase::named("tip")
        .with_force(hub, [30.0, -20.0, 100.0])
        .with_moment(hub, [0.0, 0.0, 500.0])
        .with_gravity([0.0, -9810.0, 0.0]);
    (m, load)
}

fn iterative(preconditioner: Preconditioning, relative_tolerance: f64) -> SolverOptions {
    SolverOptions {
        method: SolverMethod::Iterative(IterativeOptions {
            preconditioner,
            relative_tolerance,
            ..IterativeOptions::default()
        }),
        ..SolverOptions::default()
    }
}

/// Iterations to a relative residual of 1e-8 on the k-bar.
fn iterations(k: usize, preconditioner: Preconditioning) -> usize {
    let (m, load) = bar(k);
    let mut s = System::new(&m, iterative(preconditioner, 1e-8)).expect("system");
    let sol = s.solve(&m, &[load]).expect("solve");
    assert!(
        sol[0].relative_residual <= 1.0001e-8,
        "{}",
        sol[0].relative_residual
    );
    s.stats().iterations[0]
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

#[test]
fn pcg_equals_the_direct_solve_to_1e_9() {
    let (m, load) = bar(2);
    let direct = System::new(&m, SolverOptions::default())
        .unwrap()
        .solve(&m, std::slice::from_ref(&load))
        .unwrap();
    for pre in [Preconditioning::TwoLevel, Preconditioning::Jacobi] {
        let mut s = System::new(&m, iterative(pre, 1e-14)).unwrap();
        let it = s.solve(&m, std::slice::from_ref(&load)).unwrap();
        // The full vector includes the RBE2 dependents and the hub's rotations.
        let d = relative_difference(&it[0].u, &direct[0].u);
        assert!(
            d <= 1e-9,
            "{pre:?}: ‖u_pcg − u_direct‖/‖u_direct‖ = {d:.2e}"
        );
    }
}

#[test]
fn two_level_iterations_are_nearly_independent_of_h_and_jacobi_s_are_not() {
    let two: Vec<usize> = [2, 4, 6]
        .iter()
        .map(|&k| iterations(k, Preconditioning::TwoLevel))
        .collect();
    let jacobi: Vec<usize> = [2, 6]
        .iter()
        .map(|&k| iterations(k, Preconditioning::Jacobi))
        .collect();
    eprintln!("two-level {two:?}, Jacobi {jacobi:?}");
    assert!(
        two[2] as f64 <= 1.5 * two[0] as f64,
        "two-level iterations {two:?} grow with 1/h"
    );
    assert!(
        jacobi[1] as f64 > 1.5 * jacobi[0] as f64,
        "Jacobi iterations {jacobi:?} would pass the same bound"
    );
    assert!(
        two[2] * 5 < jacobi[1],
        "two-level {two:?} vs Jacobi {jacobi:?}"
    );
}

#[test]
fn without_the_coarse_correction_the_iteration_count_grows_with_1_over_h() {
    let smoother: Vec<usize> = [2, 6]
        .iter()
        .map(|&k| iterations(k, Preconditioning::SmootherOnly))
        .collect();
    let two = iterations(6, Preconditioning::TwoLevel);
    eprintln!("smoother only {smoother:?}, two-level at k = 6: {two}");
    assert!(
        smoother[1] as f64 > 1.5 * smoother[0] as f64,
        "smoother-only iterations {smoother:?}"
    );
    assert!(
        2 * two < smoother[1],
        "coarse correction buys little: {two} vs {smoother:?}"
    );
}

#[test]
fn the_monitor_hears_each_block_and_can_cancel_between_iterations() {
    let (m, load) = bar(4);
    let heard: Mutex<Vec<IterationProgress>> = Mutex::default();
    let mut s = System::new(&m, iterative(Preconditioning::Jacobi, 1e-10)).unwrap();
    let monitor = |p: IterationProgress| {
        heard.lock().unwrap().push(p);
        if p.iterations >= 30 {
            Err("cancelled by the test".to_string())
        } else {
            Ok(())
        }
    };
    match s.solve_monitored(&m, std::slice::from_ref(&load), Some(&monitor)) {
        Err(FemError::Interrupted(reason)) => assert_eq!(reason, "cancelled by the test"),
        other => panic!("expected an interruption, got {:?}", other.map(|_| ())),
    }
    let heard = heard.lock().unwrap();
    let counts: Vec<usize> = heard.iter().map(|p| p.iterations).collect();
    // Every `report_every` = 10 iterations, stopped at the first report at or past 30.
    assert_eq!(counts, vec![10, 20, 30]);
    assert!(heard.windows(2).all(|w| w[1].fraction() >= w[0].fraction()));
    assert!(heard.iter().all(|p| (0.0..1.0).contains(&p.fraction())));
    // Without the monitor's veto the same system converges.
    assert!(s.solve(&m, &[load]).is_ok());
}

/// The bar's load case scaled and turned: the c-th of a family of distinct right-hand sides.
fn turned_load(m: &Model, c: usize) -> LoadCase {
    let hub = m.nodes.len() - 1;
    let t = c as f64;
    LoadCase::named(&format!("case {c}"))
        .with_force(hub, [30.0 * t.cos(), -20.0 + t, 100.0 * t.sin()])
        .with_moment(hub, [50.0 * t, 0.0, 500.0 - 40.0 * t])
        .with_gravity([0.0, -9810.0 * (c % 3) as f64, 0.0])
}

#[test]
fn a_block_of_products_equals_each_product_alone_to_the_bit() {
    // What the block kernels must keep: column c of A·X is A·x_c summed in the same order, so
    // side-by-side solves are those of each column alone (a wrong stride, a mixed-up column or
    // an accumulator carried between rows changes bits here).
    let (m, _) = bar(3);
    let s = System::new(&m, SolverOptions::default()).unwrap();
    let (pattern, values) = s.matrix_parts();
    let a = FullCsr::from_upper(pattern, values);
    let n = a.n;
    for k in 1..=MAX_BLOCK {
        let x: Vec<f64> = (0..n * k).map(|i| ((i as f64) * 0.37).sin()).collect();
        let mut y = vec![0.0; n * k];
        a.apply_block(&x, &mut y, k);
        for c in 0..k {
            let xc: Vec<f64> = (0..n).map(|i| x[i * k + c]).collect();
            let mut yc = vec![0.0; n];
            a.apply(&xc, &mut yc);
            assert!(
                (0..n).all(|i| y[i * k + c].to_bits() == yc[i].to_bits()),
                "column {c} of a block of {k}"
            );
        }
    }
}

#[test]
fn ten_load_cases_side_by_side_equal_each_solved_alone() {
    // Ten columns: one full block of eight and a block of two. Each alone is the reference;
    // side by side only the coarse factor's multi-column pass may order its sums differently,
    // so the answers agree to round-off (1e-12 relative), far inside the 1e-10 tolerance.
    let (m, _) = bar(3);
    let loads: Vec<LoadCase> = (0..10).map(|c| turned_load(&m, c)).collect();
    let opts = iterative(Preconditioning::TwoLevel, 1e-10);
    let mut together = System::new(&m, opts).unwrap();
    let block = together.solve(&m, &loads).unwrap();
    let block_iterations = together.stats().iterations;
    for (c, load) in loads.iter().enumerate() {
        let mut alone = System::new(&m, opts).unwrap();
        let one = alone.solve(&m, std::slice::from_ref(load)).unwrap();
        let d = relative_difference(&block[c].u, &one[0].u);
        assert!(d <= 1e-12, "case {c}: side by side differs by {d:.2e}");
        let (b, a) = (block_iterations[c], alone.stats().iterations[0]);
        assert!(
            b.abs_diff(a) <= 1,
            "case {c}: {b} iterations side by side, {a} alone"
        );
        assert!(block[c].relative_residual <= 1.0001e-10);
    }
}

#[test]
fn the_refinement_s_residual_is_formed_without_the_rounding_of_a_plain_product() {
    // Row 0 of A is [2⁵⁴, 1, −2⁵⁴]: with x = (t, t, t) and b = 0 the exact residual is −t,
    // but a plain sum rounds 2⁵⁴·t + t to 2⁵⁴·t (the spacing of doubles there is 4t, so no
    // tie) and gets 0. Compensated summation recovers −t exactly (t = 1, 2: a block of two).
    use elbow_effort::fem::assembly::Pattern;
    let pattern = Pattern {
        n: 3,
        col_ptr: vec![0, 1, 3, 6],
        row_idx: vec![0, 0, 1, 0, 1, 2],
    };
    let big = 2f64.powi(54);
    let values = [big, 1.0, 1.0, -big, 0.0, big];
    let a = FullCsr::from_upper(&pattern, &values);
    let x = [1.0, 2.0, 1.0, 2.0, 1.0, 2.0];
    let b = [0.0; 6];
    let mut plain = [0.0; 6];
    a.apply_block(&x, &mut plain, 2);
    assert_eq!(
        (-plain[0], -plain[1]),
        (0.0, 0.0),
        "the plain product rounds"
    );
    let mut r = [0.0; 6];
    a.residual_block_accurate(&b, &x, &mut r, 2);
    assert_eq!((r[0], r[1]), (-1.0, -2.0));
    // Rows without cancellation agree with the plain product: row 1 is 1·t + 1·t + 0 = 2t.
    assert_eq!((r[2], r[3]), (-2.0, -4.0));
}
