//! Element-level cases: patch tests (a linear field reproduced exactly on an irregular mesh —
//! prescribed on the boundary, or the response to the tractions of a uniform stress, checked
//! against an independent D(E, ν)) and the rigid-body null space of one distorted element's
//! stiffness, for Tet4 and Tet10.
//!
//! Depends on: [`crate::fem`], [`crate::verification::analytical`] and the report and support
//! files of this module (`super::report`, `super::support`).

use crate::fem::element::{face, solid};
use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{Dof, DofSet, LoadCase, Point};
use crate::fem::recover;
use crate::fem::reference::{SolidKind, TET10_EDGES};
use crate::fem::solve::System;
use crate::fem::Material;
use crate::verification::analytical;
use crate::verification::report::Case;
use crate::verification::support::{model_of, opts, steel};

/// Patch test: on an irregular mesh of a box, prescribe the linear field u = a + B x on the
/// boundary; every interior node must reproduce it and every Gauss-point strain and stress must
/// equal ε(B) and D·ε(B). `computed` = worst relative error (displacements over max|u|, strains
/// over max|ε|, stresses over max|σ|).
fn patch(kind: SolidKind, name: &str) -> Case {
    let what = format!(
        "{kind:?} patch: irregular box, linear u prescribed on the boundary; worst interior error"
    );
    let mesh = generate::perturbed_box(kind, [2.0, 1.5, 1.0], [3, 3, 3], 0.25);
    let mat = steel();
    let mut m = model_of(mesh, "patch", mat);
    let a = [1e-3, -2e-3, 0.5e-3];
    let b = [
        [1e-3, 2e-4, -3e-4],
        [-1e-4, -5e-4, 4e-4],
        [3e-4, 1e-4, 2e-3],
    ];
    let exact = |p: Point| -> Point {
        let mut u = a;
        for i in 0..3 {
            for j in 0..3 {
                u[i] += b[i][j] * p[j];
            }
        }
        u
    };
    let surface = m.surface_nodes(0);
    let mut lc = LoadCase::named("patch");
    for &n in &surface {
        m.fix(n, DofSet::TRANSLATIONS);
        let u = exact(m.nodes[n]);
        for (c, d) in [Dof::Ux, Dof::Uy, Dof::Uz].into_iter().enumerate() {
            lc.prescribed.push((n, d, u[c]));
        }
    }
    let res = System::new(&m, opts()).and_then(|mut s| s.solve(&m, &[lc]));
    let sol = match res {
        Ok(mut v) => v.remove(0),
        Err(e) => return Case::failed(name, &what, 0.0, 1e-10, e),
    };
    let mut umax: f64 = 0.0;
    let mut uerr: f64 = 0.0;
    for n in 0..m.nodes.len() {
        let ue = exact(m.nodes[n]);
        let uh = sol.displacement(n);
        for c in 0..3 {
            umax = umax.max(ue[c].abs());
            uerr = uerr.max((uh[c] - ue[c]).abs());
        }
    }
    let eps = [
        b[0][0],
        b[1][1],
        b[2][2],
        b[0][1] + b[1][0],
        b[1][2] + b[2][1],
        b[0][2] + b[2][0],
    ];
    let se = mat.stress(&eps);
    let smax = se.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let st = recover::stresses(&m, &sol);
    let emax = eps.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut serr: f64 = 0.0;
    for (el, el_eps) in st.gauss[0].iter().zip(&st.gauss_strain[0]) {
        for (s, e) in el.iter().zip(el_eps) {
            for c in 0..6 {
                serr = serr.max((s[c] - se[c]).abs() / smax);
                serr = serr.max((e[c] - eps[c]).abs() / emax);
            }
        }
    }
    let interior = m.nodes.len() - surface.len();
    let what = format!("{what} ({interior} interior nodes)");
    Case::new(name, &what, (uerr / umax).max(serr), 0.0, 1e-10)
}

/// Tet4 patch test.
pub fn patch_tet4() -> Case {
    patch(SolidKind::Tet4, "patch_tet4")
}

/// Tet10 patch test.
pub fn patch_tet10() -> Case {
    patch(SolidKind::Tet10, "patch_tet10")
}

/// Null space of one distorted element's stiffness: exactly 6 zero eigenvalues (the rigid-body
/// modes), and the 6 rigid modes give zero strain energy. `computed` = number of eigenvalues
/// below 1e-10·λ_max, plus the largest relative rigid-mode energy (which must be < 1e-12).
fn rigid_modes(kind: SolidKind, name: &str) -> Case {
    let what = format!(
        "{kind:?} element: eigenvalues < 1e-10·λmax of K_e (rigid modes), energy of the 6 rigid modes"
    );
    let corners: [Point; 4] = [
        [0.1, -0.2, 0.05],
        [1.3, 0.1, -0.1],
        [0.2, 1.1, 0.15],
        [0.3, 0.25, 0.9],
    ];
    let mut x = corners.to_vec();
    if kind == SolidKind::Tet10 {
        for &[a, b] in &TET10_EDGES {
            x.push([
                0.5 * (corners[a][0] + corners[b][0]) + 0.03,
                0.5 * (corners[a][1] + corners[b][1]) - 0.02,
                0.5 * (corners[a][2] + corners[b][2]) + 0.01,
            ]);
        }
    }
    let nd = 3 * x.len();
    let mut k = vec![0.0; nd * nd];
    solid::stiffness(kind, &x, &steel(), &mut k);
    let km = nalgebra::DMatrix::from_row_slice(nd, nd, &k);
    let eig = nalgebra::SymmetricEigen::new(km.clone());
    let lmax = eig.eigenvalues.max();
    let zeros = eig
        .eigenvalues
        .iter()
        .filter(|&&l| l.abs() < 1e-10 * lmax)
        .count();
    let mut worst: f64 = 0.0;
    for mode in 0..6 {
        let v = nalgebra::DVector::from_fn(nd, |i, _| {
            let (a, c) = (i / 3, i % 3);
            let p = x[a];
            if mode < 3 {
                if c == mode {
                    1.0
                } else {
                    0.0
                }
            } else {
                let mut w = [0.0; 3];
                w[mode - 3] = 1.0;
                let r = [
                    w[1] * p[2] - w[2] * p[1],
                    w[2] * p[0] - w[0] * p[2],
                    w[0] * p[1] - w[1] * p[0],
                ];
                r[c]
            }
        });
        let e = (v.transpose() * &km * &v)[(0, 0)].abs() / (lmax * v.norm_squared());
        worst = worst.max(e);
    }
    let computed = zeros as f64 + if worst < 1e-12 { 0.0 } else { 1.0 };
    Case::new(
        name,
        &format!("{what}; worst mode energy {worst:.1e}"),
        computed,
        6.0,
        0.0,
    )
}

/// Tet4 rigid modes.
pub fn rigid_modes_tet4() -> Case {
    rigid_modes(SolidKind::Tet4, "rigid_modes_tet4")
}

/// Tet10 rigid modes.
pub fn rigid_modes_tet10() -> Case {
    rigid_modes(SolidKind::Tet10, "rigid_modes_tet10")
}

/// What the traction-loaded patch test computed: the uniform stress whose tractions loaded the
/// boundary, the material, and per Gauss point (all elements) the FE's strain and the engine's
/// stress from it.
#[derive(Clone, Debug)]
pub struct TractionPatch {
    /// The applied uniform stress (Voigt), MPa.
    pub applied: [f64; 6],
    /// The block's material.
    pub material: Material,
    /// FE strains at every Gauss point (Voigt, engineering shear).
    pub strains: Vec<[f64; 6]>,
    /// The engine's stresses at the same points, MPa.
    pub stresses: Vec<[f64; 6]>,
}

/// The traction-loaded patch: the irregular box of the displacement patch test, loaded on all
/// six faces by the tractions t = σ₀·n of one uniform stress σ₀ (normal and shear parts) and
/// held only against rigid motion (3-2-1: the corner at the origin in x, y, z; the corner on
/// the x axis in y, z; the corner on the y axis in z). The exact solution is the uniform strain
/// ε₀ = D⁻¹σ₀, which Tet4 and Tet10 reproduce exactly — so here the material law decides the
/// displacements, unlike the prescribed-displacement patch test.
pub fn traction_patch_run(kind: SolidKind) -> Result<TractionPatch, FemError> {
    let size = [2.0, 1.5, 1.0];
    let mut m = model_of(
        generate::perturbed_box(kind, size, [3, 3, 3], 0.25),
        "patch",
        steel(),
    );
    let applied = [100.0, -40.0, 60.0, 25.0, -15.0, 30.0];
    let s = [
        [applied[0], applied[3], applied[5]],
        [applied[3], applied[1], applied[4]],
        [applied[5], applied[4], applied[2]],
    ];
    let all: Vec<usize> = (0..m.nodes.len()).collect();
    let corner = |m: &crate::fem::mesh::Model, p: Point| m.nearest_node(&all, p).expect("nodes");
    let (o, ox, oy) = (
        corner(&m, [0.0; 3]),
        corner(&m, [size[0], 0.0, 0.0]),
        corner(&m, [0.0, size[1], 0.0]),
    );
    m.fix(o, DofSet::TRANSLATIONS);
    m.fix(ox, DofSet(0b110));
    m.fix(oy, DofSet::single(Dof::Uz));
    let boundary = m.boundary_faces(0);
    let mut lc = LoadCase::named("uniform stress");
    for axis in 0..3 {
        for (side, sign) in [(0.0, -1.0), (size[axis], 1.0)] {
            let faces: Vec<_> = boundary
                .iter()
                .filter(|f| {
                    f.nodes
                        .iter()
                        .all(|&n| (m.nodes[n][axis] - side).abs() < 1e-9)
                })
                .cloned()
                .collect();
            // t_i = σ_ij n_j with the outward normal ±e_axis
            let t = [sign * s[0][axis], sign * s[1][axis], sign * s[2][axis]];
            lc.nodal.extend(face::traction_loads(&m, &faces, &|_| t));
        }
    }
    let sol = System::new(&m, opts())?.solve(&m, &[lc])?.remove(0);
    let field = recover::stresses(&m, &sol);
    Ok(TractionPatch {
        applied,
        material: m.solids[0].material,
        strains: field.gauss_strain[0].iter().flatten().copied().collect(),
        stresses: field.gauss[0].iter().flatten().copied().collect(),
    })
}

/// Traction-loaded patch test: at every Gauss point, D(E, ν)·ε_h with D written out in E and ν
/// ([`analytical::isotropic_elasticity`], not the engine's λ, μ or `stress`) must give back the
/// applied σ₀, and so must the engine's own stress. `computed` = worst |·− σ₀| / max|σ₀|.
fn traction_patch(kind: SolidKind, name: &str) -> Case {
    let what = format!(
        "{kind:?} irregular box, uniform-stress tractions on all faces, 3-2-1 supports: independent D·ε and engine σ vs σ₀"
    );
    let run = match traction_patch_run(kind) {
        Ok(r) => r,
        Err(e) => return Case::failed(name, &what, 0.0, 1e-9, e),
    };
    let d =
        analytical::isotropic_elasticity(run.material.youngs_modulus, run.material.poisson_ratio);
    let scale = run.applied.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst: f64 = 0.0;
    for (eps, engine) in run.strains.iter().zip(&run.stresses) {
        for i in 0..6 {
            let independent: f64 = (0..6).map(|j| d[i][j] * eps[j]).sum();
            worst = worst.max((independent - run.applied[i]).abs() / scale);
            worst = worst.max((engine[i] - run.applied[i]).abs() / scale);
        }
    }
    let what = format!("{what} ({} Gauss points)", run.strains.len());
    Case::new(name, &what, worst, 0.0, 1e-9)
}

/// Tet4 traction-loaded patch test.
pub fn patch_traction_tet4() -> Case {
    traction_patch(SolidKind::Tet4, "patch_traction_tet4")
}

/// Tet10 traction-loaded patch test.
pub fn patch_traction_tet10() -> Case {
    traction_patch(SolidKind::Tet10, "patch_traction_tet10")
}
