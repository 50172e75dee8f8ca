//! Field snapshots for ParaView: a rectilinear grid (cell edges as points) with the cell-centred
//! velocity (face values averaged), the pressure and the mean face aperture β of each cell.
//!
//! Two formats, picked by the extension, both written here (a few dozen lines each, so no
//! dependency):
//! - `.vtr`: VTK XML `RectilinearGrid`, Float64 arrays inline as base64 binary, little endian,
//!   each array preceded by its byte count (UInt64 header);
//! - `.vtk`: legacy `RECTILINEAR_GRID`, `BINARY`, which the format defines as big endian
//!   ("VTK File Formats", binary data section): the doubles are written with `to_be_bytes`.

use crate::flow::{Setup, State};
use crate::grid::PAD;
use crate::FlowError;
use std::io::Write;
use std::path::Path;

/// The arrays of one snapshot, cells x fastest.
struct Snapshot {
    n: [usize; 3],
    edges: [Vec<f64>; 3],
    velocity: Vec<f64>,
    pressure: Vec<f64>,
    beta: Vec<f64>,
    /// The eddy viscosity at the cells, where the case has one.
    nu_t: Option<Vec<f64>>,
}

fn snapshot(setup: &Setup, state: &State, eddy: Option<&[f64]>) -> Snapshot {
    let g = &setup.grid;
    let s = g.stride;
    let (u, beta) = (&state.u, &setup.mask.beta);
    let mut velocity = Vec::with_capacity(3 * g.cells());
    let mut beta_cells = Vec::with_capacity(g.cells());
    let mut nu_t = eddy.map(|_| Vec::with_capacity(g.cells()));
    for (_, idx) in g.cell_points() {
        if let (Some(out), Some(nt)) = (&mut nu_t, eddy) {
            out.push(nt[idx]);
        }
        let mut b = 0.0;
        for d in 0..3 {
            velocity.push(0.5 * (u[d][idx] + u[d][idx + s[d]]));
            b += (beta[d][idx] + beta[d][idx + s[d]]) / 6.0;
        }
        beta_cells.push(b);
    }
    Snapshot {
        n: g.n,
        edges: [0, 1, 2].map(|d| g.edge[d][PAD..=PAD + g.n[d]].to_vec()),
        velocity,
        // Stored in the Poisson layout (cells x fastest, no ghosts): the snapshot's order.
        pressure: state.p.clone(),
        beta: beta_cells,
        nu_t,
    }
}

/// Write the flow to `path` (the extension picks the format: `.vtr` XML, `.vtk` legacy),
/// atomically (temporary file, then rename). `eddy`: ν_t at the cells (padded), written as
/// `nu_t` where given.
pub(crate) fn write(
    setup: &Setup,
    state: &State,
    eddy: Option<&[f64]>,
    path: &Path,
) -> Result<(), FlowError> {
    let bytes = match path.extension().and_then(|e| e.to_str()) {
        Some("vtr") => xml(&snapshot(setup, state, eddy)),
        Some("vtk") => legacy(&snapshot(setup, state, eddy)),
        _ => {
            return Err(FlowError::Io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "{}: a field snapshot is `.vtr` (VTK XML) or `.vtk` (legacy)",
                    path.display()
                ),
            )))
        }
    };
    casefile::write_atomic(path, &bytes)?;
    Ok(())
}

fn legacy(s: &Snapshot) -> Vec<u8> {
    let cells = s.n[0] * s.n[1] * s.n[2];
    let mut out =
        Vec::with_capacity(8 * (5 * cells + s.edges.iter().map(Vec::len).sum::<usize>()) + 512);
    let be = |out: &mut Vec<u8>, v: &[f64]| {
        for x in v {
            out.extend_from_slice(&x.to_be_bytes());
        }
        out.push(b'\n');
    };
    // Writes into a Vec cannot fail.
    let _ = write!(
        out,
        "# vtk DataFile Version 3.0\nflow\nBINARY\nDATASET RECTILINEAR_GRID\nDIMENSIONS {} {} {}\n",
        s.n[0] + 1,
        s.n[1] + 1,
        s.n[2] + 1
    );
    for (d, axis) in ["X", "Y", "Z"].iter().enumerate() {
        let _ = writeln!(out, "{axis}_COORDINATES {} double", s.edges[d].len());
        be(&mut out, &s.edges[d]);
    }
    let _ = write!(out, "CELL_DATA {cells}\nVECTORS u double\n");
    be(&mut out, &s.velocity);
    let eddy = s.nu_t.iter().map(|v| ("nu_t", v));
    for (name, v) in [("p", &s.pressure), ("beta", &s.beta)]
        .into_iter()
        .chain(eddy)
    {
        let _ = write!(out, "SCALARS {name} double 1\nLOOKUP_TABLE default\n");
        be(&mut out, v);
    }
    out
}

const BASE64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// RFC 4648 base64 with padding.
fn base64(bytes: &[u8], out: &mut String) {
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(BASE64[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
}

/// One inline Float64 array: UInt64 byte count, then the values, little endian, base64.
fn data_array(out: &mut String, name: &str, components: usize, v: &[f64]) {
    let mut raw = Vec::with_capacity(8 + 8 * v.len());
    raw.extend_from_slice(&(8 * v.len() as u64).to_le_bytes());
    for x in v {
        raw.extend_from_slice(&x.to_le_bytes());
    }
    out.push_str(&format!(
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"binary\">\n"
    ));
    base64(&raw, out);
    out.push_str("\n</DataArray>\n");
}

fn xml(s: &Snapshot) -> Vec<u8> {
    let extent = format!("0 {} 0 {} 0 {}", s.n[0], s.n[1], s.n[2]);
    let mut out = String::new();
    out.push_str(&format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"RectilinearGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<RectilinearGrid WholeExtent=\"{extent}\">\n<Piece Extent=\"{extent}\">\n<CellData Vectors=\"u\" Scalars=\"p\">\n"
    ));
    data_array(&mut out, "u", 3, &s.velocity);
    data_array(&mut out, "p", 1, &s.pressure);
    data_array(&mut out, "beta", 1, &s.beta);
    if let Some(v) = &s.nu_t {
        data_array(&mut out, "nu_t", 1, v);
    }
    out.push_str("</CellData>\n<Coordinates>\n");
    for (d, name) in ["x", "y", "z"].iter().enumerate() {
        data_array(&mut out, name, 1, &s.edges[d]);
    }
    out.push_str("</Coordinates>\n</Piece>\n</RectilinearGrid>\n</VTKFile>\n");
    out.into_bytes()
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc4648_examples() {
        // RFC 4648 §10 test vectors.
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut s = String::new();
            super::base64(plain.as_bytes(), &mut s);
            assert_eq!(s, encoded, "{plain}");
        }
    }
}
