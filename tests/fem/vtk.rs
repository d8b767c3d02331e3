//! VTK `.vtu` output, parsed back with a small XML reader and checked array by array.

use elbow_effort::fem::mesh::{DofSet, LoadCase, Rbe2Dofs};
use elbow_effort::fem::recover;
use elbow_effort::fem::vtk::{write_vtu, VtuFields};
use elbow_effort::fem::{generate, Material, Model, RodSection, SolidBlock, SolidKind};
use elbow_effort::fem::{SolverOptions, System};

/// Attribute `name` of the first tag starting with `tag_start`.
fn attr(doc: &str, tag_start: &str, name: &str) -> String {
    let i = doc.find(tag_start).expect("tag");
    let tag = &doc[i..i + doc[i..].find('>').unwrap()];
    let k = tag.find(&format!("{name}=\"")).expect("attribute") + name.len() + 2;
    tag[k..k + tag[k..].find('"').unwrap()].to_string()
}

/// Values of the DataArray named `name`, and its NumberOfComponents.
fn data_array(doc: &str, name: &str) -> (Vec<f64>, usize) {
    let key = format!("Name=\"{name}\"");
    let i = doc.find(&key).unwrap_or_else(|| panic!("no array {name}"));
    let start = doc[..i].rfind("<DataArray").unwrap();
    let open_end = start + doc[start..].find('>').unwrap();
    let comps = attr(&doc[start..], "<DataArray", "NumberOfComponents")
        .parse()
        .unwrap();
    let close = open_end + doc[open_end..].find("</DataArray>").unwrap();
    let vals = doc[open_end + 1..close]
        .split_whitespace()
        .map(|t| t.parse::<f64>().unwrap())
        .collect();
    (vals, comps)
}

#[test]
fn vtu_round_trips_points_cells_and_fields() {
    let g = generate::box_mesh(SolidKind::Tet10, [20.0, 10.0, 10.0], [2, 1, 1]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "b".into(),
        body: 7,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.41, 1790.0),
        connectivity: g.connectivity,
    });
    let n0 = m.nodes.len();
    for i in 0..n0 {
        if m.nodes[i][0].abs() < 1e-9 {
            m.fix(i, DofSet::TRANSLATIONS);
        }
    }
    let end: Vec<usize> = (0..n0)
        .filter(|&i| (m.nodes[i][0] - 20.0).abs() < 1e-9)
        .collect();
    let hub = m.add_node([25.0, 5.0, 5.0]);
    m.add_rbe2("end", hub, end, Rbe2Dofs::Translations);
    let top = m.add_node([25.0, 80.0, 5.0]);
    m.fix(top, DofSet::TRANSLATIONS);
    m.add_rod(
        "muscle",
        [hub, top],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: true,
        },
    );
    let lc = LoadCase::named("F").with_force(hub, [0.0, -50.0, 0.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let st = recover::stresses(&m, &sol);
    let rf: Vec<f64> = recover::rod_forces(&m, &sol)
        .iter()
        .map(|r| r.force)
        .collect();
    let disp: Vec<[f64; 3]> = (0..m.nodes.len()).map(|n| sol.displacement(n)).collect();
    let mut buf = Vec::new();
    write_vtu(
        &mut buf,
        &m,
        VtuFields {
            displacement: Some(&disp),
            von_mises: Some(&st.nodal_von_mises),
            rod_force: Some(&rf),
        },
    )
    .unwrap();
    let doc = String::from_utf8(buf).unwrap();
    assert!(doc.starts_with("<?xml"));
    assert!(doc.trim_end().ends_with("</VTKFile>"));
    let n_el = m.solids[0].len();
    assert_eq!(
        attr(&doc, "<Piece", "NumberOfPoints"),
        m.nodes.len().to_string()
    );
    assert_eq!(
        attr(&doc, "<Piece", "NumberOfCells"),
        (n_el + 1).to_string()
    );
    let (pts, c) = data_array(&doc, "Points");
    assert_eq!(c, 3);
    for (k, p) in m.nodes.iter().enumerate() {
        assert_eq!(&pts[3 * k..3 * k + 3], p);
    }
    let (types, _) = data_array(&doc, "types");
    assert!(types[..n_el].iter().all(|&t| t == 24.0));
    assert_eq!(types[n_el], 3.0);
    let (conn, _) = data_array(&doc, "connectivity");
    assert_eq!(conn.len(), 10 * n_el + 2);
    assert_eq!(&conn[10 * n_el..], &[hub as f64, top as f64]);
    let (off, _) = data_array(&doc, "offsets");
    assert_eq!(off[0], 10.0);
    assert_eq!(*off.last().unwrap(), (10 * n_el + 2) as f64);
    let (d, c) = data_array(&doc, "displacement");
    assert_eq!(c, 3);
    for n in 0..m.nodes.len() {
        for k in 0..3 {
            let want = disp[n][k];
            assert!((d[3 * n + k] - want).abs() <= 1e-12 * want.abs().max(1e-300));
        }
    }
    let (vm, _) = data_array(&doc, "von_mises");
    assert_eq!(vm.len(), m.nodes.len());
    assert!(vm
        .iter()
        .zip(&st.nodal_von_mises)
        .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs()));
    let (bid, _) = data_array(&doc, "block_id");
    assert!(bid[..n_el].iter().all(|&b| b == 0.0) && bid[n_el] == -1.0);
    let (body, _) = data_array(&doc, "body_id");
    assert!(body[..n_el].iter().all(|&b| b == 7.0));
    let (rfa, _) = data_array(&doc, "rod_force");
    assert!(rfa[..n_el].iter().all(|&v| v == 0.0));
    assert!((rfa[n_el] - rf[0]).abs() <= 1e-12 * rf[0].abs());
    // the parsed rod force is EA/L times the elongation read from the parsed displacements
    // (rod along +y from hub to top, L = 75 mm)
    let elong = d[3 * top + 1] - d[3 * hub + 1];
    let from_file = 2000.0 * 100.0 / 75.0 * elong;
    assert!(
        (rfa[n_el] - from_file).abs() <= 1e-9 * from_file.abs(),
        "{} vs {from_file}",
        rfa[n_el]
    );
    assert!(rfa[n_el] > 0.0, "the rod holds the hanging load in tension");
}
