//! FE engine benchmark: a slender bone-like Tet10 cylinder (r = 10 mm, L = 200 mm) clamped at
//! one end with a tip load, at several mesh sizes and with both orderings (METIS nested
//! dissection, AMD). Prints one Markdown table row per case: nodes, DOFs, setup (numbering,
//! constraints, pattern), ordering, symbolic, assembly, numeric factorization, refactorization
//! with the cached symbolic (`System::update`), solve, nnz(K), nnz(L) and peak memory (VmHWM).
//!
//! Each case runs in its own child process so that VmHWM is that case's peak.
//!
//! ```text
//! cargo bench --bench fem_cylinder                 # default cases (≈10k, ≈56k nodes)
//! cargo bench --bench fem_cylinder -- 12x128       # one size: cells across × along
//! cargo bench --bench fem_cylinder -- 12x128:nd    # one size, one ordering (nd | amd)
//! ```

use elbow_effort::fem::generate;
use elbow_effort::fem::mesh::{DofSet, LoadCase, Model, SolidBlock};
use elbow_effort::fem::reference::SolidKind;
use elbow_effort::fem::{Material, OrderingChoice, SolverOptions, System};
use std::time::Instant;

fn vm_hwm_mib() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

fn run_case(across: usize, along: usize, ordering: OrderingChoice) {
    let (r, l) = (10.0, 200.0);
    let t = Instant::now();
    let mesh = generate::cylinder(SolidKind::Tet10, r, l, across, along);
    let mesh_s = t.elapsed().as_secs_f64();
    let mut m = Model::new(mesh.nodes);
    m.add_solid(SolidBlock {
        name: "bone".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.41, 1790.0),
        connectivity: mesh.connectivity,
    });
    let mut tip = Vec::new();
    for i in 0..m.nodes.len() {
        let z = m.nodes[i][2];
        if z.abs() < 1e-9 {
            m.fix(i, DofSet::TRANSLATIONS);
        } else if (z - l).abs() < 1e-9 {
            tip.push(i);
        }
    }
    let mut lc = LoadCase::named("tip").with_gravity([0.0, -9810.0, 0.0]);
    for &i in &tip {
        lc = lc.with_force(i, [0.0, -150.0 / tip.len() as f64, 0.0]);
    }
    let opts = SolverOptions {
        ordering,
        ..SolverOptions::default()
    };
    let mut sys = System::new(&m, opts).expect("system");
    let first = sys.stats();
    // refactorize with new values (stiffer material), reusing pattern and symbolic
    for b in &mut m.solids {
        b.material.youngs_modulus *= 1.1;
    }
    let t = Instant::now();
    sys.update(&m).expect("update");
    let update_s = t.elapsed().as_secs_f64();
    let sol = sys.solve(&m, &[lc]).expect("solve");
    let st = sys.stats();
    let ord = match ordering {
        OrderingChoice::NestedDissection => "METIS ND",
        OrderingChoice::Amd => "AMD",
        OrderingChoice::Identity => "identity",
    };
    println!(
        "| {} | {} | {} | {ord} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1} | {:.1} | {:.0} | {:.1e} |",
        format_args!("{across}×{along}"),
        m.nodes.len(),
        st.n_free,
        mesh_s + first.timings.setup_s,
        first.timings.ordering_s,
        first.timings.symbolic_s,
        first.timings.assembly_s,
        first.timings.numeric_s,
        update_s,
        st.timings.solve_s,
        st.nnz_k as f64 / 1e6,
        st.nnz_l as f64 / 1e6,
        vm_hwm_mib(),
        sol[0].relative_residual,
    );
}

fn parse(spec: &str) -> (usize, usize, Vec<OrderingChoice>) {
    let (size, ord) = spec.split_once(':').unwrap_or((spec, "both"));
    let (a, b) = size.split_once('x').expect("ACROSSxALONG");
    let ords = match ord {
        "nd" => vec![OrderingChoice::NestedDissection],
        "amd" => vec![OrderingChoice::Amd],
        _ => vec![OrderingChoice::NestedDissection, OrderingChoice::Amd],
    };
    (a.parse().expect("across"), b.parse().expect("along"), ords)
}

fn main() {
    if let Ok(spec) = std::env::var("FEM_BENCH_CHILD") {
        let (a, b, ords) = parse(&spec);
        run_case(a, b, ords[0]);
        return;
    }
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let specs = if args.is_empty() {
        vec!["5x40".to_string(), "8x96".to_string()]
    } else {
        args
    };
    println!(
        "| cells | nodes | free DOFs | ordering | setup s | ordering s | symbolic s | assembly s | numeric s | refactor s | solve s | nnz(K) M | nnz(L) M | peak MiB | residual |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let exe = std::env::current_exe().expect("exe");
    for spec in specs {
        let (a, b, ords) = parse(&spec);
        for o in ords {
            let tag = if o == OrderingChoice::Amd {
                "amd"
            } else {
                "nd"
            };
            let status = std::process::Command::new(&exe)
                .env("FEM_BENCH_CHILD", format!("{a}x{b}:{tag}"))
                .status()
                .expect("spawn");
            if !status.success() {
                eprintln!("case {a}x{b}:{tag} failed: {status}");
            }
        }
    }
}
