//! Field snapshots read back: the legacy `.vtk` file is big-endian binary as the format
//! prescribes (VTK file formats, "Binary Data": "the byte order is big endian"), and both it
//! and the XML `.vtr` hold the grid's edges, the cell-centred velocity, pressure and aperture
//! exactly. A little-endian legacy file (what ParaView reads as garbage coordinates) fails.

mod common;
use flow::grid::PAD;
use flow::{Simulation, Wall};

fn snapshot_sim() -> Simulation {
    let mut sim = Simulation::new(common::sphere(6.0, 1e-3, Wall::NoSlip)).unwrap();
    let body = flow::FreeBody::single_dof(0, 100.0, 1000.0, -0.01);
    for _ in 0..2 {
        sim.step_free(1e-3, &body).unwrap();
    }
    sim
}

/// Expected arrays: edges per direction, then u (3 per cell), p and β per cell, x fastest.
fn expected(sim: &Simulation) -> ([Vec<f64>; 3], Vec<f64>, Vec<f64>, Vec<f64>) {
    let g = sim.grid();
    let (uf, bf) = (sim.velocity(), &sim.mask().beta);
    let edges = [0, 1, 2].map(|d| g.edge[d][PAD..=PAD + g.n[d]].to_vec());
    let (mut u, mut p, mut beta) = (vec![], vec![], vec![]);
    for k in 0..g.n[2] {
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                let c = g.cell_index(i, j, k);
                let mut b = 0.0;
                for d in 0..3 {
                    u.push(0.5 * (uf[d][c] + uf[d][c + g.stride[d]]));
                    b += (bf[d][c] + bf[d][c + g.stride[d]]) / 6.0;
                }
                // The pressure is stored in the Poisson layout (no ghost cells).
                p.push(sim.pressure()[i + g.n[0] * (j + g.n[1] * k)]);
                beta.push(b);
            }
        }
    }
    (edges, u, p, beta)
}

struct Legacy<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Legacy<'_> {
    fn line(&mut self) -> String {
        let end = self.pos
            + self.bytes[self.pos..]
                .iter()
                .position(|b| *b == b'\n')
                .unwrap();
        let s = String::from_utf8(self.bytes[self.pos..end].to_vec()).unwrap();
        self.pos = end + 1;
        s
    }
    /// A non-empty header line (binary blocks end with a newline).
    fn header(&mut self) -> Vec<String> {
        loop {
            let l = self.line();
            if !l.trim().is_empty() {
                return l.split_whitespace().map(str::to_string).collect();
            }
        }
    }
    fn doubles_be(&mut self, n: usize) -> Vec<f64> {
        let v = (0..n)
            .map(|i| {
                let b: [u8; 8] = self.bytes[self.pos + 8 * i..self.pos + 8 * i + 8]
                    .try_into()
                    .unwrap();
                f64::from_be_bytes(b)
            })
            .collect();
        self.pos += 8 * n;
        v
    }
}

fn same(name: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{name}: length");
    for (i, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(
            a.to_bits() == b.to_bits(),
            "{name}[{i}]: read {a}, wrote {b}"
        );
    }
}

#[test]
fn legacy_vtk_is_big_endian_and_reads_back() {
    let sim = snapshot_sim();
    let dir = std::env::temp_dir().join(format!("flow-vtk-legacy-{}", std::process::id()));
    let path = dir.join("snap.vtk");
    sim.write_vtk(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let (edges, u, p, beta) = expected(&sim);
    let g = sim.grid();
    let mut r = Legacy {
        bytes: &bytes,
        pos: 0,
    };
    assert!(r.line().starts_with("# vtk DataFile Version"));
    r.line(); // title
    assert_eq!(r.header(), ["BINARY"]);
    assert_eq!(r.header(), ["DATASET", "RECTILINEAR_GRID"]);
    let dims = r.header();
    assert_eq!(dims[0], "DIMENSIONS");
    for d in 0..3 {
        assert_eq!(dims[1 + d].parse::<usize>().unwrap(), g.n[d] + 1);
    }
    for (d, name) in ["X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"]
        .iter()
        .enumerate()
    {
        let h = r.header();
        assert_eq!(
            h,
            [name.to_string(), (g.n[d] + 1).to_string(), "double".into()]
        );
        same(name, &r.doubles_be(g.n[d] + 1), &edges[d]);
    }
    assert_eq!(r.header(), ["CELL_DATA".to_string(), g.cells().to_string()]);
    assert_eq!(r.header(), ["VECTORS", "u", "double"]);
    same("u", &r.doubles_be(3 * g.cells()), &u);
    for (name, want) in [("p", &p), ("beta", &beta)] {
        assert_eq!(r.header(), ["SCALARS", name, "double", "1"]);
        assert_eq!(r.header(), ["LOOKUP_TABLE", "default"]);
        same(name, &r.doubles_be(g.cells()), want);
    }
    assert!(bytes[r.pos..].iter().all(|b| b.is_ascii_whitespace()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Standard base64 (RFC 4648) decoding, for the XML file's inline binary arrays.
fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => (c - b'A') as u32,
            b'a'..=b'z' => (c - b'a' + 26) as u32,
            b'0'..=b'9' => (c - b'0' + 52) as u32,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let clean: Vec<u8> = s.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
    let mut out = Vec::new();
    for chunk in clean.chunks(4) {
        let pad = chunk.iter().filter(|b| **b == b'=').count();
        let mut n = 0u32;
        for (i, b) in chunk.iter().enumerate() {
            n |= if *b == b'=' { 0 } else { val(*b) } << (18 - 6 * i);
        }
        let three = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&three[..3 - pad]);
    }
    out
}

/// The Float64 array `name` of a `.vtr` written with inline base64 binary data and a UInt64
/// byte-count header.
fn vtr_array(xml: &str, name: &str) -> Vec<f64> {
    let key = format!("Name=\"{name}\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("no array {name}"));
    let tag_start = xml[..at].rfind("<DataArray").unwrap();
    let tag_end = at + xml[at..].find('>').unwrap();
    let tag = &xml[tag_start..tag_end];
    assert!(tag.contains("type=\"Float64\""), "{tag}");
    assert!(tag.contains("format=\"binary\""), "{tag}");
    let end = tag_end + xml[tag_end..].find("</DataArray>").unwrap();
    let raw = base64_decode(&xml[tag_end + 1..end]);
    let len = u64::from_le_bytes(raw[..8].try_into().unwrap()) as usize;
    assert_eq!(len, raw.len() - 8, "{name}: byte count header");
    raw[8..]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn xml_vtr_reads_back() {
    let sim = snapshot_sim();
    let dir = std::env::temp_dir().join(format!("flow-vtk-xml-{}", std::process::id()));
    let path = dir.join("snap.vtr");
    sim.write_vtk(&path).unwrap();
    let xml = std::fs::read_to_string(&path).unwrap();
    let (edges, u, p, beta) = expected(&sim);
    let g = sim.grid();
    assert!(xml.contains("type=\"RectilinearGrid\""));
    assert!(xml.contains("byte_order=\"LittleEndian\""));
    let extent = format!("0 {} 0 {} 0 {}", g.n[0], g.n[1], g.n[2]);
    assert!(
        xml.contains(&format!("WholeExtent=\"{extent}\"")),
        "{extent}"
    );
    for (d, name) in ["x", "y", "z"].iter().enumerate() {
        same(name, &vtr_array(&xml, name), &edges[d]);
    }
    same("u", &vtr_array(&xml, "u"), &u);
    same("p", &vtr_array(&xml, "p"), &p);
    same("beta", &vtr_array(&xml, "beta"), &beta);
    assert!(
        !xml.contains("Name=\"nu_t\""),
        "a laminar case has no eddy viscosity"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A case with an eddy viscosity writes it as `nu_t`, cell by cell in the snapshot's order,
/// in both formats (the legacy one after p and β).
#[test]
fn eddy_viscosity_is_written_where_the_case_has_one() {
    let mut cfg = common::sphere(6.0, 1e-6, Wall::Model(flow::WallLayer::MixingLength));
    cfg.turbulence = flow::Turbulence::SpalartAllmaras;
    let mut sim = Simulation::new(cfg).unwrap();
    sim.set_body_state([0.0; 6], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    for _ in 0..3 {
        sim.step_prescribed(1e-3, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap();
    }
    let g = sim.grid();
    let nt = sim.eddy_viscosity();
    let want: Vec<f64> = g.cell_points().map(|(_, idx)| nt[idx]).collect();
    assert!(
        want.iter().any(|v| *v > 0.0),
        "the run has an eddy viscosity"
    );
    let dir = std::env::temp_dir().join(format!("flow-vtk-nut-{}", std::process::id()));
    let path = dir.join("snap.vtr");
    sim.write_vtk(&path).unwrap();
    let xml = std::fs::read_to_string(&path).unwrap();
    same("nu_t", &vtr_array(&xml, "nu_t"), &want);
    let path = dir.join("snap.vtk");
    sim.write_vtk(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let at = bytes
        .windows(b"SCALARS nu_t double 1\nLOOKUP_TABLE default\n".len())
        .position(|w| w == b"SCALARS nu_t double 1\nLOOKUP_TABLE default\n")
        .expect("legacy nu_t block");
    let mut r = Legacy {
        bytes: &bytes,
        pos: at,
    };
    r.header();
    r.header();
    same("nu_t (legacy)", &r.doubles_be(g.cells()), &want);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_extension_is_refused() {
    let sim = snapshot_sim();
    let path = std::env::temp_dir().join(format!("flow-vtk-{}.txt", std::process::id()));
    assert!(sim.write_vtk(&path).is_err());
    assert!(!path.exists());
}
