//! VTK XML unstructured grid (`.vtu`, ASCII) output that ParaView opens: points, cells (linear
//! tetra 10, quadratic tetra 24 in the same node order as [`crate::fem::reference`], lines 3 for
//! rods), point data (displacement, von Mises) and cell data (block id, body id, rod id, rod
//! force).
//!
//! Depends on: [`crate::fem::mesh`] and [`crate::fem::reference`] (element kinds). It writes
//! into any `std::io::Write` the caller hands it.

use crate::fem::mesh::{Model, Point};
use crate::fem::reference::SolidKind;
use std::io::{self, Write};

/// Optional result fields to write beside the mesh.
#[derive(Clone, Copy, Debug, Default)]
pub struct VtuFields<'a> {
    /// Nodal displacements (one per node).
    pub displacement: Option<&'a [Point]>,
    /// Nodal von Mises stress (one per node).
    pub von_mises: Option<&'a [f64]>,
    /// Rod axial forces (one per rod).
    pub rod_force: Option<&'a [f64]>,
}

fn array<W: Write, T: std::fmt::Display>(
    w: &mut W,
    ty: &str,
    name: &str,
    comps: usize,
    vals: impl Iterator<Item = T>,
) -> io::Result<()> {
    writeln!(
        w,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    )?;
    let mut k = 0;
    for v in vals {
        write!(w, "{v} ")?;
        k += 1;
        if k % 12 == 0 {
            writeln!(w)?;
        }
    }
    writeln!(w, "\n</DataArray>")
}

/// Write the model (and fields) as a `.vtu` document.
pub fn write_vtu<W: Write>(w: &mut W, model: &Model, fields: VtuFields<'_>) -> io::Result<()> {
    let n_solid: usize = model.solids.iter().map(|b| b.len()).sum();
    let n_cells = n_solid + model.rods.len();
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "<UnstructuredGrid>")?;
    writeln!(
        w,
        "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{n_cells}\">",
        model.nodes.len()
    )?;
    writeln!(w, "<Points>")?;
    array(w, "Float64", "Points", 3, model.nodes.iter().flatten())?;
    writeln!(w, "</Points>")?;
    writeln!(w, "<Cells>")?;
    let conn = model
        .solids
        .iter()
        .flat_map(|b| b.connectivity.iter().copied())
        .chain(model.rods.iter().flat_map(|r| r.nodes));
    array(w, "Int64", "connectivity", 1, conn)?;
    let mut off = 0usize;
    let mut offsets = Vec::with_capacity(n_cells);
    let mut types = Vec::with_capacity(n_cells);
    for b in &model.solids {
        let k = b.kind.nodes_per_element();
        let t = match b.kind {
            SolidKind::Tet4 => 10u8,
            SolidKind::Tet10 => 24u8,
        };
        for _ in 0..b.len() {
            off += k;
            offsets.push(off);
            types.push(t);
        }
    }
    for _ in &model.rods {
        off += 2;
        offsets.push(off);
        types.push(3u8);
    }
    array(w, "Int64", "offsets", 1, offsets.iter())?;
    array(w, "UInt8", "types", 1, types.iter())?;
    writeln!(w, "</Cells>")?;
    writeln!(w, "<PointData>")?;
    if let Some(d) = fields.displacement {
        array(w, "Float64", "displacement", 3, d.iter().flatten())?;
    }
    if let Some(v) = fields.von_mises {
        array(w, "Float64", "von_mises", 1, v.iter())?;
    }
    writeln!(w, "</PointData>")?;
    writeln!(w, "<CellData>")?;
    let block_id = model
        .solids
        .iter()
        .enumerate()
        .flat_map(|(i, b)| std::iter::repeat_n(i as i64, b.len()))
        .chain(std::iter::repeat_n(-1i64, model.rods.len()));
    array(w, "Int32", "block_id", 1, block_id)?;
    let body_id = model
        .solids
        .iter()
        .flat_map(|b| std::iter::repeat_n(b.body as i64, b.len()))
        .chain(std::iter::repeat_n(-1i64, model.rods.len()));
    array(w, "Int32", "body_id", 1, body_id)?;
    let rod_id = std::iter::repeat_n(-1i64, n_solid).chain(0..model.rods.len() as i64);
    array(w, "Int32", "rod_id", 1, rod_id)?;
    if let Some(f) = fields.rod_force {
        let rf = std::iter::repeat_n(0.0f64, n_solid).chain(f.iter().copied());
        array(w, "Float64", "rod_force", 1, rf)?;
    }
    writeln!(w, "</CellData>")?;
    writeln!(w, "</Piece>")?;
    writeln!(w, "</UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")
}
