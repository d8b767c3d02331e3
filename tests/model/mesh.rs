//! The tet10 grid mesher and the meshed elbow: volumes converge, every element is valid,
//! bodies are connected and share nodes where they should, attachments sit on the right bone,
//! masses scale to the segment masses, node-set queries find what the FE needs.

use std::collections::HashSet;

use elbow_effort::fem::element::solid::{corner_volume, point_geometry};
use elbow_effort::fem::quality::scaled_jacobian_distortion;
use elbow_effort::fem::reference::{SolidKind, TET10_EDGES};
use elbow_effort::model::bones::Primitive;
use elbow_effort::model::mesher::{
    connected_components, mean_ratio, mesh_bodies, part_volumes, quality, CartilageLayer, MeshBody,
    Tet10Mesh, Tissue,
};
use elbow_effort::model::nodesets::{nearest_node, part_index};
use elbow_effort::model::pose::flexion_rad;
use elbow_effort::model::{ElbowMeshes, Kinematics, ModelFile, Muscle};
use nalgebra::{Point3, Vector3};

fn mesh_one(p: &Primitive, h: f64) -> Tet10Mesh {
    mesh_bodies(
        &[MeshBody {
            name: "solid",
            shape: p,
            cartilage: None,
        }],
        h,
    )
}

fn total_volume(m: &Tet10Mesh) -> f64 {
    part_volumes(m).iter().sum()
}

#[test]
fn sphere_and_torus_volumes_converge_as_h_shrinks() {
    // Cell-centre classification plus the surface snap: the error of one mesh fluctuates with
    // where the surface cuts the grid, so take the worst over five placements of the centre.
    // With the boundary corners snapped to the surface the error is second order in h/R
    // (a polyhedron inscribed in the surface), which the measured log–log slope checks.
    let exact_sphere = 4.0 / 3.0 * std::f64::consts::PI * 20f64.powi(3);
    let exact_torus = 2.0 * std::f64::consts::PI.powi(2) * 20.0 * 36.0;
    let offsets = [
        [0.0, 0.0, 0.0],
        [0.3, -0.2, 0.1],
        [0.77, 0.41, -0.29],
        [-0.5, 0.13, 0.61],
        [0.21, 0.9, 0.35],
    ];
    let worst = |h: f64| {
        let mut ws: f64 = 0.0;
        let mut wt: f64 = 0.0;
        for o in offsets {
            let sphere = Primitive::Sphere {
                centre: o,
                radius_mm: 20.0,
            };
            let torus = Primitive::Torus {
                centre: o,
                axis: [0.0, 0.6, 0.8],
                major_radius_mm: 20.0,
                minor_radius_mm: 6.0,
            };
            ws = ws.max((total_volume(&mesh_one(&sphere, h)) - exact_sphere).abs() / exact_sphere);
            wt = wt.max((total_volume(&mesh_one(&torus, h)) - exact_torus).abs() / exact_torus);
        }
        (ws, wt)
    };
    let mut errors = Vec::new();
    for h in [4.0, 2.0, 1.0] {
        let (es, et) = worst(h);
        println!("h = {h}: worst relative volume error sphere {es:.2e}, torus {et:.2e}");
        // Bounds ∝ h: 0.3·h/R for the sphere (R = 20), 0.25·h/r for the torus tube (r = 6).
        assert!(es < 0.3 * h / 20.0, "sphere at h = {h}: {es}");
        assert!(et < 0.25 * h / 6.0, "torus at h = {h}: {et}");
        errors.push((es, et));
    }
    let slope = |e0: f64, e2: f64| (e0 / e2).ln() / 4f64.ln();
    let (sphere_rate, torus_rate) = (
        slope(errors[0].0, errors[2].0),
        slope(errors[0].1, errors[2].1),
    );
    println!("measured orders: sphere {sphere_rate:.2}, torus {torus_rate:.2}");
    // Second order expected; 1.5 leaves room for the worst-of-five fluctuation.
    assert!(sphere_rate > 1.5 && torus_rate > 1.5, "{errors:?}");
}

#[test]
fn grid_aligned_box_is_meshed_exactly() {
    // The cube [0, 24]³ at h = 4 has its faces on cell faces: exactly 6³ cubes are inside.
    struct Cube;
    impl elbow_effort::model::mesher::Implicit for Cube {
        fn sdf(&self, p: Point3<f64>) -> f64 {
            let q = p.coords.map(|x| (x - 12.0).abs() - 12.0);
            q.max()
        }
        fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
            (Point3::origin(), Point3::new(24.0, 24.0, 24.0))
        }
    }
    let m = mesh_bodies(
        &[MeshBody {
            name: "cube",
            shape: &Cube,
            cartilage: None,
        }],
        4.0,
    );
    assert_eq!(m.tets.len(), 6 * 216);
    assert!((total_volume(&m) - 24f64.powi(3)).abs() < 1e-9);
    assert_eq!(m.corners, 7 * 7 * 7);
    // Tet10 node count of a structured n³ Kuhn grid: vertices + edges (3 axis, 3 face
    // diagonals, 1 body diagonal per cube, shared).
    let edges = 3 * 6 * 7 * 7 + 3 * 6 * 6 * 7 + 6 * 6 * 6;
    assert_eq!(m.nodes.len(), 343 + edges);
}

fn elbow(h: f64) -> (ModelFile, ElbowMeshes) {
    let m = ModelFile::default_model();
    let e = ElbowMeshes::build(&m, h).unwrap();
    (m, e)
}

fn check_valid(mesh: &Tet10Mesh) {
    // Positive volume, midside nodes at edge midpoints, every node used, no duplicates.
    let mut used = vec![false; mesh.nodes.len()];
    for t in &mesh.tets {
        let x = t.map(|i| mesh.nodes[i]);
        assert!(corner_volume(&x[..4]) > 0.0);
        for (e, [a, b]) in TET10_EDGES.iter().enumerate() {
            let mid = [0, 1, 2].map(|d| 0.5 * (x[*a][d] + x[*b][d]));
            assert_eq!(x[4 + e], mid);
        }
        for &i in t {
            used[i] = true;
        }
        let distinct: HashSet<usize> = t.iter().copied().collect();
        assert_eq!(distinct.len(), 10);
    }
    assert!(used.iter().all(|&u| u), "every node belongs to an element");
    let keys: HashSet<[u64; 3]> = mesh.nodes.iter().map(|p| p.map(f64::to_bits)).collect();
    assert_eq!(keys.len(), mesh.nodes.len(), "no duplicate nodes");
}

#[test]
fn elbow_meshes_are_valid_connected_and_share_nodes_where_bodies_touch() {
    let (_, e) = elbow(3.0);
    for seg in [&e.upper_arm, &e.forearm] {
        check_valid(&seg.mesh);
        assert_eq!(seg.components(), 1);
        let q = quality(&seg.mesh);
        assert_eq!(q.above_0_6, 0);
        // Straight-sided tet10s: curvature adds nothing to the Jacobian criterion.
        for t in &seg.mesh.tets {
            let x = t.map(|i| seg.mesh.nodes[i]);
            let q10 = scaled_jacobian_distortion(SolidKind::Tet10, &x);
            let q4 = scaled_jacobian_distortion(SolidKind::Tet4, &x[..4]);
            assert!((q10 - q4).abs() < 1e-12, "{q10} vs {q4}");
        }
        // Kuhn tets score 0.76; snapped boundary tets are flatter but stay valid elements.
        assert!(q.min_mean_ratio > 0.05, "{}", q.min_mean_ratio);
        // Each body on its own is one connected piece too.
        let mesh = &seg.mesh;
        let bodies: HashSet<&str> = mesh.parts.iter().map(|p| p.body.as_str()).collect();
        for b in bodies {
            let keep = |t: usize| mesh.parts[mesh.tet_part[t]].body == b;
            assert_eq!(connected_components(mesh, Some(&keep)), 1, "{b}");
        }
    }
    // Cartilage shares nodes with its bone; the ulna shares nodes with the radius at both
    // radio-ulnar joints.
    let nodes_of = |mesh: &Tet10Mesh, body: &str, tissue: Option<Tissue>| -> HashSet<usize> {
        mesh.tets
            .iter()
            .zip(&mesh.tet_part)
            .filter(|(_, &p)| {
                mesh.parts[p].body == body && tissue.is_none_or(|t| mesh.parts[p].tissue == t)
            })
            .flat_map(|(t, _)| t.iter().copied())
            .collect()
    };
    for (seg, body) in [
        (&e.upper_arm, "humerus"),
        (&e.forearm, "ulna"),
        (&e.forearm, "radius"),
    ] {
        let bone = nodes_of(&seg.mesh, body, Some(Tissue::Bone));
        let cart = nodes_of(&seg.mesh, body, Some(Tissue::Cartilage));
        assert!(!cart.is_empty(), "{body} has cartilage");
        assert!(
            bone.intersection(&cart).count() > 20,
            "{body}: bone–cartilage shared nodes"
        );
    }
    let f = &e.forearm.mesh;
    let shared: Vec<usize> = nodes_of(f, "ulna", None)
        .intersection(&nodes_of(f, "radius", None))
        .copied()
        .collect();
    assert!(
        shared.iter().any(|&n| f.nodes[n][1] > -60.0),
        "proximal radio-ulnar joint"
    );
    assert!(
        shared.iter().any(|&n| f.nodes[n][1] < -200.0),
        "distal radio-ulnar joint"
    );
}

#[test]
fn surface_is_closed_and_outward_oriented() {
    // Divergence theorem: (1/3) ∮ x·n dA = V for a closed, outward-oriented surface.
    let (_, e) = elbow(4.0);
    for seg in [&e.upper_arm, &e.forearm] {
        let mesh = &seg.mesh;
        let mut flux = 0.0;
        for f in &seg.surface {
            let [a, b, c] = f.corners.map(|i| Vector3::from(mesh.nodes[i]));
            let n_area = 0.5 * (b - a).cross(&(c - a));
            flux += ((a + b + c) / 3.0).dot(&n_area) / 3.0;
        }
        let v = total_volume(mesh);
        assert!((flux - v).abs() < 1e-9 * v, "{flux} vs {v}");
    }
}

#[test]
fn attachments_and_wrist_lie_within_one_element_of_their_body_surface() {
    for h in [4.0, 3.0] {
        let (m, e) = elbow(h);
        let diag = h * 3f64.sqrt();
        for spec in &m.muscles {
            let id = Muscle::from_id(&spec.id).unwrap();
            let ins = Point3::from(spec.points.last().unwrap().at);
            let surf = e.forearm.body_surface_nodes(&spec.insertion_body);
            let (_, d) = nearest_node(&e.forearm.mesh.nodes, &surf, ins).unwrap();
            assert!(d <= diag, "{} insertion {d} mm off at h = {h}", spec.id);
            let spider = e.insertion_nodes(&m, id);
            assert!(spider.len() >= 10, "{}: {} nodes", spec.id, spider.len());
            assert!(spider.iter().all(|n| surf.contains(n)));
            if spec.origin_body == "humerus" {
                let o = Point3::from(spec.points[0].at);
                let hs = e.upper_arm.body_surface_nodes("humerus");
                let (_, d) = nearest_node(&e.upper_arm.mesh.nodes, &hs, o).unwrap();
                assert!(d <= diag, "{} origin {d} mm off at h = {h}", spec.id);
            }
        }
        let rs = e.forearm.body_surface_nodes("radius");
        let (_, d) = nearest_node(&e.forearm.mesh.nodes, &rs, Point3::from(m.wrist_f)).unwrap();
        assert!(d <= diag, "wrist {d} mm off");
        assert!(e.wrist_nodes(&m).len() >= 10);
    }
}

#[test]
fn bones_do_not_interpenetrate_over_the_flexion_range() {
    let m = ModelFile::default_model();
    let k = Kinematics::new(&m);
    let hum = m.body_shape("humerus").unwrap();
    let fore = [
        m.body_shape("ulna").unwrap(),
        m.body_shape("radius").unwrap(),
    ];
    // Interior sample points of the forearm bones near the elbow (1.5 mm grid).
    let mut pts = Vec::new();
    for i in -30..=30 {
        for j in -45..=20 {
            for l in -25..=30 {
                let p = Point3::new(i as f64, j as f64, l as f64) * 1.5;
                if fore.iter().any(|s| s.sdf(p) < 0.0) {
                    pts.push(p);
                }
            }
        }
    }
    assert!(pts.len() > 5000);
    // Full extension to the sweep's deepest flexion (aperture 44°, flexion 136°).
    for a in (44..=180).step_by(4).map(f64::from) {
        let worst = pts
            .iter()
            .map(|&p| hum.sdf(k.forearm_to_world(p, flexion_rad(a))))
            .fold(f64::INFINITY, f64::min);
        assert!(
            worst > 0.0,
            "forearm enters the humerus at {a}°: φ = {worst}"
        );
    }
}

#[test]
fn segment_masses_are_scaled_to_the_model() {
    let (m, e) = elbow(3.0);
    for (seg, target) in [
        (&e.upper_arm, m.segments.upper_arm.mass_kg),
        (&e.forearm, m.segments.forearm.mass_kg),
    ] {
        let total: f64 = seg.mass.part_mass_kg().iter().sum();
        assert!(
            (total - target).abs() < 1e-12 * target,
            "{total} vs {target}"
        );
        // One factor for all tissues: bone/cartilage density ratio stays Table 1's.
        for (p, rho) in seg.mesh.parts.iter().zip(&seg.mass.part_density_t_mm3) {
            let table = match p.tissue {
                Tissue::Bone => m.materials.bone.density_kg_m3,
                Tissue::Cartilage => m.materials.cartilage.density_kg_m3,
            };
            assert!((rho / (table * 1e-12) - seg.mass.factor).abs() < 1e-9);
        }
        // Volumes are plausible for an adult arm's bones (cm³).
        let v: f64 = seg.mass.part_volume_mm3.iter().sum::<f64>() / 1e3;
        assert!((60.0..250.0).contains(&v), "{v} cm³");
    }
}

#[test]
fn jacobian_criterion_is_zero_for_straight_elements_and_grows_with_curvature() {
    let mut x = [[0.0; 3]; 10];
    x[1] = [1.0, 0.0, 0.0];
    x[2] = [0.0, 1.0, 0.0];
    x[3] = [0.0, 0.0, 1.0];
    for (e, [a, b]) in TET10_EDGES.iter().enumerate() {
        x[4 + e] = [0, 1, 2].map(|d| 0.5 * (x[*a][d] + x[*b][d]));
    }
    // The reference tet maps onto itself: det J = 1 everywhere.
    assert!((point_geometry(SolidKind::Tet10, &x, [0.2, 0.3, 0.1]).det - 1.0).abs() < 1e-12);
    // Straight-sided, so curvature adds nothing: the tet10 scores what its corner tet scores.
    let straight = scaled_jacobian_distortion(SolidKind::Tet10, &x);
    assert!((straight - scaled_jacobian_distortion(SolidKind::Tet4, &x[..4])).abs() < 1e-12);
    let regular = [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    let mr = mean_ratio(regular);
    assert!((mr.abs() - 1.0).abs() < 1e-12);
    // Pull the midside node of edge (0,1) towards corner 0: det J drops at corner 0.
    let mut bent = x;
    bent[4] = [0.2, 0.0, 0.0];
    let q = scaled_jacobian_distortion(SolidKind::Tet10, &bent);
    assert!(q > 0.5, "{q}");
    bent[4] = [0.1, 0.0, 0.0];
    assert!(
        scaled_jacobian_distortion(SolidKind::Tet10, &bent) > 0.6,
        "beyond the paper's limit"
    );
}

#[test]
fn cartilage_contact_pairs_and_hinge_points_are_found() {
    let (m, e) = elbow(3.0);
    let hum_cart = e.upper_arm.all_cartilage_surface_nodes();
    let fore_cart = e.forearm.all_cartilage_surface_nodes();
    for a in [44.0, 104.0, 164.0] {
        let pairs = e.contact_pairs(&m, a);
        assert!(pairs.len() > 200, "{} pairs at {a}°", pairs.len());
        let posed = e.posed_forearm_nodes(a);
        let mut seen = HashSet::new();
        for p in &pairs {
            assert!(seen.insert(p.forearm_node), "forearm node tied twice");
            assert!(hum_cart.binary_search(&p.humerus_node).is_ok());
            assert!(fore_cart.binary_search(&p.forearm_node).is_ok());
            let d = (Vector3::from(e.upper_arm.mesh.nodes[p.humerus_node])
                - Vector3::from(posed[p.forearm_node]))
            .norm();
            assert!((d - p.distance_mm).abs() < 1e-12 && d <= m.joint.tie_max_distance_mm);
        }
        // Both the ulnar notch and the radial fovea take part.
        let ulna_cart = part_index(&e.forearm.mesh, "ulna", Tissue::Cartilage).unwrap();
        let radius_cart = part_index(&e.forearm.mesh, "radius", Tissue::Cartilage).unwrap();
        let touches = |part: usize| {
            pairs.iter().any(|p| {
                e.forearm
                    .mesh
                    .tets
                    .iter()
                    .zip(&e.forearm.mesh.tet_part)
                    .any(|(t, &q)| q == part && t.contains(&p.forearm_node))
            })
        };
        assert!(touches(ulna_cart) && touches(radius_cart), "at {a}°");
    }
    let k = Kinematics::new(&m);
    let hinges = e.hinge_points(&m);
    for (hp, off) in hinges.iter().zip([
        m.joint.hinge_medial_offset_mm,
        m.joint.hinge_lateral_offset_mm,
    ]) {
        assert!((hp.world - (k.centre + k.axis.into_inner() * off)).norm() < 1e-12);
        assert!(
            hp.humerus_nodes.len() >= 10 && hp.forearm_nodes.len() >= 10,
            "{}: {} / {}",
            hp.name,
            hp.humerus_nodes.len(),
            hp.forearm_nodes.len()
        );
    }
    let support = e.support_nodes(&m);
    assert!(support
        .iter()
        .all(|&n| e.upper_arm.mesh.nodes[n][1] >= m.support.fixed_above_y_mm));
    assert!(support.len() > 100);
}

#[test]
fn meshing_at_3_mm_takes_well_under_a_second() {
    let m = ModelFile::default_model();
    let t = std::time::Instant::now();
    let e = ElbowMeshes::build(&m, 3.0).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "h = 3 mm: {} + {} tets in {s:.3} s",
        e.upper_arm.mesh.tets.len(),
        e.forearm.mesh.tets.len()
    );
    assert!(s < 1.0, "{s} s");
}

#[test]
fn mesh_size_outside_the_range_is_an_error() {
    let m = ModelFile::default_model();
    assert!(ElbowMeshes::build(&m, 0.5).is_err());
    assert!(ElbowMeshes::build(&m, 21.0).is_err());
}

#[test]
fn cartilage_layer_is_at_least_one_element_and_about_its_nominal_thickness() {
    // Mesh a ball with a cartilage cap; the layer is max(nominal, ~h) thick.
    let ball = Primitive::Sphere {
        centre: [0.0; 3],
        radius_mm: 15.0,
    };
    let cap = Primitive::Sphere {
        centre: [0.0, 15.0, 0.0],
        radius_mm: 10.0,
    };
    for (h, nominal) in [(1.0, 3.0), (3.0, 2.0)] {
        let m = mesh_bodies(
            &[MeshBody {
                name: "ball",
                shape: &ball,
                cartilage: Some(CartilageLayer {
                    thickness_mm: nominal,
                    region: &cap,
                }),
            }],
            h,
        );
        let v = part_volumes(&m);
        // The cap region cuts the ball's surface in a spherical patch; its area A is
        // 2πR·height with height = R − (R² + d² − ρ²)/(2d) (d = 15, ρ = 10, R = 15).
        let (r, d, rho) = (15.0, 15.0, 10.0);
        let height = r - (r * r + d * d - rho * rho) / (2.0 * d);
        let area = 2.0 * std::f64::consts::PI * r * height;
        let thickness = v[1] / area;
        println!("h = {h}: cartilage {thickness:.2} mm (nominal {nominal})");
        assert!(
            thickness > 0.6 * nominal.max(h) && thickness < 1.6 * nominal.max(h),
            "{thickness}"
        );
    }
}
