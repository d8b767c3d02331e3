//! The iterative solver (PCG with the two-level p-multigrid preconditioner, issue 15) against
//! the direct Cholesky solve and the Jacobi-PCG baseline, on the whole elbow at one pose
//! (94°, flexors; both load cases of a pose solve, gravity and the unit wrist load, as one
//! System solve). Prints, per mesh size and method: nodes, free unknowns, set-up time
//! (assembly, ordering, factorization or preconditioner), solve time, PCG iterations per load
//! case, the true relative residual and the process's peak resident memory (VmHWM from
//! /proc/self/status).
//!
//! Beside the residual ‖f − K u‖/‖f‖ it prints two figures that say how far f64 lets it fall
//! (computed here, on the reduced system both methods solve): the round-off floor
//! ε‖ |K||u| + |f| ‖/‖f‖ — the size of the error made just in forming f − K u, below which no
//! computed residual can be trusted (Higham, *Accuracy and Stability of Numerical Algorithms*,
//! §7.1) — and the residual of the Jacobi-scaled system D^{-1/2} K D^{-1/2}, whose rows all
//! weigh alike (the raw residual is dominated by the bone's stiff rows). And it prints the
//! residual formed accurately: each row's f − Σ K_ij u_j in compensated arithmetic (Ogita, Rump
//! and Oishi's Dot2, error-free products by FMA and sums by TwoSum; as accurate as if formed in
//! twice the precision), so what is left is the solution's error and not the residual's. Every configuration runs in a child process of its own, one at a time,
//! so each peak is that configuration's alone.
//!
//! ```text
//! cargo bench --bench iterative_solver                         # h = 3.5 2.33 1.75, hinge
//! cargo bench --bench iterative_solver -- --joint ties 3.5     # cartilage-tie joint
//! cargo bench --bench iterative_solver -- --only iterative 1.4 # one method
//! cargo bench --bench iterative_solver -- --degree 2 3.5       # Chebyshev degree (default 3)
//! ```
//!
//! Jacobi runs only where h ≥ 2.33 mm (its iteration count grows like 1/h; at 1.75 mm it would
//! take hours here) and the direct method only where h ≥ 1.7 mm (below, its estimate exceeds
//! this machine's memory: the job limit refuses it).

use std::process::Command;
use std::time::Instant;

use elbow_effort::fem::iterative::csr::FullCsr;
use elbow_effort::fem::solve::load_vector_full;
use elbow_effort::fem::{
    IterativeOptions, LoadCase, Model, Preconditioning, Solution, SolverMethod, SolverOptions,
    System,
};
use elbow_effort::model::fe::{load_direction, ElbowFe};
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};

fn peak_rss_gib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / (1024.0 * 1024.0))
}

fn options(method: &str, degree: usize) -> SolverOptions {
    let iterative = |preconditioner| SolverOptions {
        method: SolverMethod::Iterative(IterativeOptions {
            preconditioner,
            smoother_degree: degree,
            // The issue's bench tolerance; the service's default is 1e-10.
            relative_tolerance: 1e-8,
            max_iterations: 100_000,
            ..IterativeOptions::default()
        }),
        ..SolverOptions::default()
    };
    match method {
        "direct" => SolverOptions::default(),
        "iterative" => iterative(Preconditioning::TwoLevel),
        "jacobi" => iterative(Preconditioning::Jacobi),
        other => panic!("unknown method {other}"),
    }
}

/// a + b = s + e exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let z = s - a;
    (s, (a - (s - z)) + (b - z))
}

/// f_i − Σ_j K_ij u_j of row i, accumulated in compensated arithmetic (Dot2).
fn accurate_residual_row(k: &FullCsr, i: usize, f: f64, u: &[f64]) -> f64 {
    let (mut s, mut c) = (f, 0.0);
    for (j, v) in k.row(i) {
        let p = -v * u[j];
        let e = (-v).mul_add(u[j], -p); // the product's rounding error, exactly
        let (t, q) = two_sum(s, p);
        s = t;
        c += q + e;
    }
    s + c
}

/// (raw relative residual, round-off floor, Jacobi-scaled relative residual, accurately formed
/// relative residual) of one solution, the worst over its load cases.
fn residual_report(
    system: &System,
    model: &Model,
    cases: &[LoadCase],
    sols: &[Solution],
) -> [f64; 4] {
    let (pattern, values) = system.matrix_parts();
    let k = FullCsr::from_upper(pattern, values);
    let red = system.reduction();
    let diag = k.diagonal();
    let mut abs_k = k.clone();
    abs_k.val.iter_mut().for_each(|v| *v = v.abs());
    let mut worst = [0.0f64; 4];
    for (case, sol) in cases.iter().zip(sols) {
        let f = red.restrict(&load_vector_full(model, system.dofs(), case).expect("load"));
        let u: Vec<f64> = red.free_to_full.iter().map(|&d| sol.u[d]).collect();
        let (mut ku, mut aku) = (vec![0.0; k.n], vec![0.0; k.n]);
        k.apply(&u, &mut ku);
        let abs_u: Vec<f64> = u.iter().map(|v| v.abs()).collect();
        abs_k.apply(&abs_u, &mut aku);
        let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
        let f_norm = norm(&mut f.iter().copied());
        let raw = norm(&mut (0..k.n).map(|i| f[i] - ku[i])) / f_norm;
        let floor = f64::EPSILON * norm(&mut (0..k.n).map(|i| aku[i] + f[i].abs())) / f_norm;
        let scaled = norm(&mut (0..k.n).map(|i| (f[i] - ku[i]) / diag[i].sqrt()))
            / norm(&mut (0..k.n).map(|i| f[i] / diag[i].sqrt()));
        let accurate = norm(&mut (0..k.n).map(|i| accurate_residual_row(&k, i, f[i], &u))) / f_norm;
        for (w, v) in worst.iter_mut().zip([raw, floor, scaled, accurate]) {
            *w = w.max(v);
        }
    }
    worst
}

fn child(h: f64, method: &str, joint: JointModel, degree: usize) {
    let file = ModelFile::default_model();
    let t = Instant::now();
    let elbow = ElbowFe::build(&file, h, joint).expect("the model builds");
    let full = elbow.full_model(94.0, MuscleGroup::Flexors);
    let mesh_s = t.elapsed().as_secs_f64();
    let d = load_direction(MuscleGroup::Flexors);
    let cases = [
        LoadCase::named("gravity").with_gravity(file.gravity_mm_s2),
        LoadCase::named("unit_wrist_load").with_force(full.wrist, [d.x, d.y, d.z]),
    ];
    let t = Instant::now();
    let mut system = System::new(&full.model, options(method, degree)).expect("system");
    let setup_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let sols = system.solve(&full.model, &cases).expect("solve");
    let solve_s = t.elapsed().as_secs_f64();
    let st = system.stats();
    // The peak before the residual report, which holds two more copies of the matrix.
    let peak = peak_rss_gib();
    let reported = sols.iter().map(|s| s.relative_residual).fold(0.0, f64::max);
    let [residual, floor, scaled, accurate] = residual_report(&system, &full.model, &cases, &sols);
    let wrist = sols[1].displacement(full.wrist);
    println!(
        "h {h:5.2} mm {method:>9}: {:>8} nodes {:>8} unknowns | mesh {mesh_s:6.1} s, set-up {setup_s:7.1} s, solve {solve_s:7.1} s | iterations {:?} | residual {residual:.1e} (solver's {reported:.1e}, formed accurately {accurate:.1e}, floor {floor:.1e}, scaled {scaled:.1e}) | L nnz {:.1}M | unit wrist u_y {:.6e} mm | peak {:.2} GiB",
        full.model.nodes.len(),
        st.n_free,
        st.iterations,
        st.nnz_l as f64 / 1e6,
        wrist[1],
        peak
    );
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if args.first().map(String::as_str) == Some("child") {
        let joint = match args[3].as_str() {
            "ties" => JointModel::CartilageTies,
            _ => JointModel::Hinge,
        };
        child(
            args[1].parse().expect("h"),
            &args[2],
            joint,
            args[4].parse().expect("degree"),
        );
        return;
    }
    let mut joint = "hinge".to_string();
    let mut only: Option<String> = None;
    let mut degree = IterativeOptions::default().smoother_degree.to_string();
    let mut sizes: Vec<f64> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--joint" => joint = it.next().expect("--joint hinge|ties").clone(),
            "--only" => only = it.next().cloned(),
            "--degree" => degree = it.next().expect("--degree N").clone(),
            h => sizes.push(h.parse().expect("a mesh size in mm")),
        }
    }
    if sizes.is_empty() {
        sizes = vec![3.5, 2.33, 1.75];
    }
    let exe = std::env::current_exe().expect("own path");
    for &h in &sizes {
        for method in ["direct", "iterative", "jacobi"] {
            if only.as_deref().is_some_and(|o| o != method)
                || (method == "jacobi" && h < 2.33)
                || (method == "direct" && h < 1.7)
            {
                continue;
            }
            let status = Command::new(&exe)
                .args(["child", &h.to_string(), method, &joint, &degree])
                .status()
                .expect("child runs");
            if !status.success() {
                println!("h {h:5.2} mm {method:>9}: failed ({status})");
            }
        }
    }
}
