//! Triangle-mesh bodies: reading STL (binary and ASCII, crate `stl_io`) and OBJ (crate
//! `tobj`), the checks a mesh must pass before it can be a body, and its exact volume,
//! centroid and wetted area.
//!
//! Why these crates: `stl_io` reads both STL flavours as a triangle iterator (so we decide
//! what to allocate) and writes binary STL; `tobj` is the maintained OBJ reader (polygons
//! triangulated, several objects per file). Both are small and pure Rust.
//!
//! Checks (each refused with the file and the triangle, edge or vertex named, nothing
//! repaired): empty or truncated file (a binary header that claims more triangles than the
//! file holds is refused before anything is allocated for them), non-finite coordinates,
//! degenerate triangles (a repeated vertex or zero area), open boundary edges (how many, and
//! where), edges shared by more than two triangles, vertices where two surface sheets touch
//! (the pseudo-normal of such a vertex is undefined), neighbours that traverse their shared
//! edge in the same direction (inconsistent orientation), and shells of negative volume
//! (normals pointing inwards). A mesh may hold several closed shells (a hull and fins exported
//! as separate solids that interpenetrate): the body is their union, as `Shape::Union` is.

use super::bvh::Bvh;
use serde::{Deserialize, Serialize};
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A triangle mesh in metres; triangles counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh file that cannot be a body: the file and what is wrong, with the triangle, edge or
/// vertex.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct MeshError {
    pub file: String,
    pub message: String,
}

impl MeshError {
    fn new(file: &str, message: impl Into<String>) -> Self {
        Self {
            file: file.to_string(),
            message: message.into(),
        }
    }
}

/// Length unit of the coordinates in a mesh file (CAD exports are often in millimetres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    #[default]
    Metre,
    Centimetre,
    Millimetre,
    Inch,
    Foot,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Centimetre => 0.01,
            LengthUnit::Millimetre => 0.001,
            LengthUnit::Inch => 0.0254,
            LengthUnit::Foot => 0.3048,
        }
    }
}

/// What the checks found: sizes, shells and the exact integrals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshStats {
    pub triangles: usize,
    pub vertices: usize,
    pub edges: usize,
    /// Closed shells (connected components).
    pub shells: usize,
    /// Σ of the shells' volumes [m³] (the union's volume when no two shells overlap).
    pub volume_sum: f64,
    /// Centroid of that sum [m].
    pub centroid_sum: [f64; 3],
    /// Whether two shells' bounding boxes overlap (then the union's volume is not the sum).
    pub shells_overlap: bool,
    /// Surface area of all triangles [m²].
    pub area: f64,
    pub bbox: ([f64; 3], [f64; 3]),
    pub shortest_edge: f64,
    pub longest_edge: f64,
}

/// Read a mesh file (`.stl` or `.obj`, by extension), scale it to metres and check it.
pub fn read_mesh(path: &Path, unit: LengthUnit) -> Result<(TriMesh, MeshStats), MeshError> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let mut mesh = match ext.as_str() {
        "stl" => read_stl(path)?,
        "obj" => read_obj(path)?,
        _ => {
            return Err(MeshError::new(
                &name,
                format!("unknown mesh format `.{ext}` (STL or OBJ)"),
            ))
        }
    };
    let s = unit.metres();
    for v in &mut mesh.vertices {
        *v = v.map(|x| x * s);
    }
    let stats = check(&mesh, &name)?;
    Ok((mesh, stats))
}

/// Bytes of a binary STL with n triangles: 80-byte header, u32 count, 50 bytes per triangle.
fn binary_stl_len(n: u64) -> u64 {
    84 + 50 * n
}

/// Read STL. Binary when the file's length is exactly what its header's triangle count
/// implies (many CAD tools write "solid" at the start of a binary header, so the first word
/// does not decide), ASCII when it starts with "solid", else refused as truncated.
pub fn read_stl(path: &Path) -> Result<TriMesh, MeshError> {
    let name = path.display().to_string();
    let err = |m: String| MeshError::new(&name, m);
    let mut file = std::fs::File::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let len = file
        .metadata()
        .map_err(|e| err(format!("cannot read: {e}")))?
        .len();
    if len == 0 {
        return Err(err("empty file (0 bytes)".into()));
    }
    let mut head = [0u8; 84];
    let got = read_up_to(&mut file, &mut head).map_err(|e| err(format!("cannot read: {e}")))?;
    let claimed = (got == 84).then(|| u32::from_le_bytes([head[80], head[81], head[82], head[83]]));
    let is_binary = claimed.is_some_and(|n| binary_stl_len(n as u64) == len);
    let starts_solid = {
        let text = String::from_utf8_lossy(&head[..got]);
        text.trim_start().starts_with("solid")
    };
    file.rewind()
        .map_err(|e| err(format!("cannot read: {e}")))?;
    let mut reader = std::io::BufReader::new(file);
    let triangles: Box<dyn Iterator<Item = std::io::Result<[[f32; 3]; 3]>> + '_> = if is_binary {
        // Length checked against the header above, so the count can be trusted now.
        Box::new(BinaryTriangles {
            reader: &mut reader,
            left: claimed.unwrap_or(0),
            skipped_header: false,
        })
    } else if starts_solid {
        // stl_io's probe wants "solid " (with the space) on the first line.
        Box::new(
            stl_io::create_stl_reader(&mut reader)
                .map_err(|e| err(format!("ASCII STL: {e}")))?
                .map(|t| t.map(|t| t.vertices.map(|v| [v[0], v[1], v[2]]))),
        )
    } else {
        return Err(err(match claimed {
            None => format!(
                "truncated: {len} bytes, and a binary STL needs at least 84 (header and triangle count)"
            ),
            Some(n) if binary_stl_len(n as u64) > len => format!(
                "truncated binary STL: the header claims {n} triangles ({} bytes) but the file holds {len} bytes ({} whole triangles)",
                binary_stl_len(n as u64),
                (len - 84) / 50
            ),
            Some(n) => format!(
                "binary STL of {len} bytes has {} bytes after the {n} triangles its header claims",
                len - binary_stl_len(n as u64)
            ),
        }));
    };
    let mut mesh = TriMesh::default();
    let mut index = std::collections::HashMap::<[u32; 3], u32>::new();
    for (k, t) in triangles.enumerate() {
        let t = t.map_err(|e| err(format!("triangle {k} (0-based): {e}")))?;
        let mut tri = [0u32; 3];
        for (c, &xyz) in t.iter().enumerate() {
            if xyz.iter().any(|x| !x.is_finite()) {
                return Err(err(format!(
                    "triangle {k} (0-based), vertex {c}: non-finite coordinate {xyz:?}"
                )));
            }
            // Vertices are shared where their coordinates are bit-identical (STL has no
            // indices; CAD exports write shared corners identically). −0 and +0 are one point.
            let key = xyz.map(|x| if x == 0.0 { 0 } else { x.to_bits() });
            let next = mesh.vertices.len() as u32;
            let id = *index.entry(key).or_insert(next);
            if id == next {
                mesh.vertices.push(xyz.map(f64::from));
            }
            tri[c] = id;
        }
        mesh.triangles.push(tri);
    }
    if mesh.triangles.is_empty() {
        return Err(err("no triangles".into()));
    }
    Ok(mesh)
}

/// The triangles of a binary STL whose length matched its header: 50 bytes each, little-endian
/// f32 normal (ignored: the vertex order defines the orientation), three vertices, attribute.
struct BinaryTriangles<'a, R: Read> {
    reader: &'a mut R,
    left: u32,
    skipped_header: bool,
}

impl<R: Read> Iterator for BinaryTriangles<'_, R> {
    type Item = std::io::Result<[[f32; 3]; 3]>;
    fn next(&mut self) -> Option<Self::Item> {
        if !self.skipped_header {
            self.skipped_header = true;
            let mut head = [0u8; 84];
            if let Err(e) = self.reader.read_exact(&mut head) {
                return Some(Err(e));
            }
        }
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let mut b = [0u8; 50];
        if let Err(e) = self.reader.read_exact(&mut b) {
            return Some(Err(e));
        }
        let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        Some(Ok(
            [0, 1, 2].map(|v| [0, 1, 2].map(|c| f(12 + 12 * v + 4 * c)))
        ))
    }
}

fn read_up_to(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        let n = r.read(&mut buf[got..])?;
        if n == 0 {
            break;
        }
        got += n;
    }
    Ok(got)
}

/// Read OBJ (all objects of the file; polygons are triangulated as fans by `tobj`).
pub fn read_obj(path: &Path) -> Result<TriMesh, MeshError> {
    let name = path.display().to_string();
    let err = |m: String| MeshError::new(&name, m);
    let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot open: {e}")))?;
    if meta.len() == 0 {
        return Err(err("empty file (0 bytes)".into()));
    }
    let file = std::fs::File::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let mut reader = std::io::BufReader::new(file);
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    // Materials are not needed; a missing .mtl must not stop the geometry.
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    })
    .map_err(|e| err(format!("OBJ: {e}")))?;
    let mut mesh = TriMesh::default();
    for m in &models {
        let base = mesh.vertices.len() as u32;
        let p = &m.mesh.positions;
        for (c, v) in p.chunks_exact(3).enumerate() {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(err(format!(
                    "object `{}`, vertex {c} (0-based): non-finite coordinate {v:?}",
                    m.name
                )));
            }
            mesh.vertices.push([v[0], v[1], v[2]]);
        }
        for t in m.mesh.indices.chunks_exact(3) {
            mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if mesh.triangles.is_empty() {
        return Err(err("no faces".into()));
    }
    Ok(mesh)
}

/// Write a mesh as binary STL (atomically: a killed write leaves no half file).
pub fn write_stl(path: &Path, mesh: &TriMesh) -> std::io::Result<()> {
    let tris: Vec<stl_io::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| mesh.vertices[i as usize]);
            let n = unit(cross(sub(p[1], p[0]), sub(p[2], p[0])));
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.map(|x| x as f32)),
                vertices: p.map(|v| stl_io::Vertex::new(v.map(|x| x as f32))),
            }
        })
        .collect();
    let mut bytes = Vec::with_capacity(84 + 50 * tris.len());
    stl_io::write_stl(&mut bytes, tris.iter())?;
    casefile::write_atomic(path, &bytes)
}

/// Run every check of the module doc; on success the sizes and exact integrals.
pub fn check(mesh: &TriMesh, file: &str) -> Result<MeshStats, MeshError> {
    let err = |m: String| MeshError::new(file, m);
    let nv = mesh.vertices.len();
    let nt = mesh.triangles.len();
    if nt == 0 {
        return Err(err("no triangles".into()));
    }
    if nt > (u32::MAX / 3) as usize {
        return Err(err(format!(
            "{nt} triangles: more than this reader indexes"
        )));
    }
    for (k, v) in mesh.vertices.iter().enumerate() {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(err(format!("vertex {k}: non-finite coordinate {v:?}")));
        }
    }
    let (mut shortest, mut longest, mut area) = (f64::INFINITY, 0.0f64, 0.0);
    for (k, t) in mesh.triangles.iter().enumerate() {
        if t.iter().any(|&i| i as usize >= nv) {
            return Err(err(format!(
                "triangle {k}: vertex index out of range {t:?} ({nv} vertices)"
            )));
        }
        let p = t.map(|i| mesh.vertices[i as usize]);
        let e = [sub(p[1], p[0]), sub(p[2], p[1]), sub(p[0], p[2])];
        let l2 = e.map(dot_self);
        let twice = norm(cross(e[0], sub(p[2], p[0])));
        let l2max = l2.iter().copied().fold(0.0, f64::max);
        // Zero area, or so thin that its normal is rounding noise (height < 1e-8 of its
        // longest edge).
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || twice <= 1e-8 * l2max {
            return Err(err(format!(
                "triangle {k} (0-based) is degenerate: vertices {:?} at {:?}, area {:.3e} m²",
                t,
                p,
                0.5 * twice
            )));
        }
        for l in l2 {
            shortest = shortest.min(l.sqrt());
            longest = longest.max(l.sqrt());
        }
        area += 0.5 * twice;
    }
    let edges = edge_uses(mesh);
    let at = |a: u32, b: u32| {
        let (p, q) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
        [0, 1, 2].map(|d| 0.5 * (p[d] + q[d]))
    };
    // Open and non-manifold edges, orientation.
    let mut open = Vec::new();
    let mut over = Vec::new();
    let mut same_dir = Vec::new();
    for g in edges.chunk_by(|x, y| x.key == y.key) {
        match g.len() {
            1 => open.push(g[0]),
            2 => {
                if g[0].forward == g[1].forward {
                    same_dir.push((g[0], g[1]));
                }
            }
            _ => over.push(g),
        }
    }
    if !open.is_empty() {
        let e = open[0];
        return Err(err(format!(
            "not watertight: {} open (boundary) edges, e.g. edge ({}, {}) of triangle {} at {:?}",
            open.len(),
            e.key.0,
            e.key.1,
            e.triangle,
            at(e.key.0, e.key.1)
        )));
    }
    if let Some(g) = over.first() {
        return Err(err(format!(
            "non-manifold: {} edges shared by more than two triangles, e.g. edge ({}, {}) at {:?} shared by triangles {:?}",
            over.len(),
            g[0].key.0,
            g[0].key.1,
            at(g[0].key.0, g[0].key.1),
            g.iter().map(|u| u.triangle).collect::<Vec<_>>()
        )));
    }
    if let Some((a, b)) = same_dir.first() {
        return Err(err(format!(
            "inconsistent orientation: {} edges are traversed in the same direction by both their triangles, e.g. triangles {} and {} at edge ({}, {}) at {:?}",
            same_dir.len(),
            a.triangle,
            b.triangle,
            a.key.0,
            a.key.1,
            at(a.key.0, a.key.1)
        )));
    }
    // Vertices where several fans meet (two sheets touching at a point): corners of one
    // vertex joined across every manifold edge must form a single fan.
    let mut corners = UnionFind::new(3 * nt);
    let mut tris = UnionFind::new(nt);
    let corner_of = |t: u32, v: u32| -> usize {
        let tri = mesh.triangles[t as usize];
        3 * t as usize + tri.iter().position(|&x| x == v).unwrap_or(0)
    };
    for g in edges.chunks_exact(2) {
        let (t1, t2) = (g[0].triangle, g[1].triangle);
        tris.union(t1 as usize, t2 as usize);
        for v in [g[0].key.0, g[0].key.1] {
            corners.union(corner_of(t1, v), corner_of(t2, v));
        }
    }
    let mut fan_root = vec![usize::MAX; nv];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for (c, &v) in tri.iter().enumerate() {
            let r = corners.find(3 * t + c);
            let slot = &mut fan_root[v as usize];
            if *slot == usize::MAX {
                *slot = r;
            } else if *slot != r {
                return Err(err(format!(
                    "non-manifold vertex {v} at {:?}: two surface sheets touch there (triangle {t} is not in the fan of the others)",
                    mesh.vertices[v as usize]
                )));
            }
        }
    }
    // Shells and their volumes (divergence theorem about each shell's first vertex).
    let shells = shells(mesh, &mut tris);
    let mut vol_sum = 0.0;
    let mut moment = [0.0; 3];
    let mut boxes = Vec::new();
    for (s, list) in shells.iter().enumerate() {
        let (v, c) = volume_and_centroid(mesh, list);
        if v <= 0.0 {
            return Err(err(format!(
                "inverted orientation: shell {s} (from triangle {}) has negative volume {v:.6e} m³ (normals point inwards)",
                list[0]
            )));
        }
        vol_sum += v;
        for d in 0..3 {
            moment[d] += v * c[d];
        }
        boxes.push(bbox_of(mesh, list));
    }
    let overlap = boxes.iter().enumerate().any(|(i, a)| {
        boxes[..i]
            .iter()
            .any(|b| (0..3).all(|d| a.0[d] < b.1[d] && b.0[d] < a.1[d]))
    });
    let all: Vec<u32> = (0..nt as u32).collect();
    Ok(MeshStats {
        triangles: nt,
        vertices: nv,
        edges: edges.len() / 2,
        shells: shells.len(),
        volume_sum: vol_sum,
        centroid_sum: moment.map(|m| m / vol_sum),
        shells_overlap: overlap,
        area,
        bbox: bbox_of(mesh, &all),
        shortest_edge: shortest,
        longest_edge: longest,
    })
}

/// One use of an undirected edge by a triangle.
#[derive(Clone, Copy, Debug)]
struct EdgeUse {
    key: (u32, u32),
    triangle: u32,
    /// The triangle runs from key.0 to key.1.
    forward: bool,
}

/// Every (edge, triangle) use, sorted by edge (deterministic, no hashing).
fn edge_uses(mesh: &TriMesh) -> Vec<EdgeUse> {
    let mut v = Vec::with_capacity(3 * mesh.triangles.len());
    for (k, t) in mesh.triangles.iter().enumerate() {
        for c in 0..3 {
            let (a, b) = (t[c], t[(c + 1) % 3]);
            v.push(EdgeUse {
                key: (a.min(b), a.max(b)),
                triangle: k as u32,
                forward: a < b,
            });
        }
    }
    v.sort_unstable_by_key(|e| (e.key, e.triangle));
    v
}

/// Triangles of each connected shell, in triangle order.
fn shells(mesh: &TriMesh, tris: &mut UnionFind) -> Vec<Vec<u32>> {
    let mut index = std::collections::BTreeMap::new();
    let mut out: Vec<Vec<u32>> = Vec::new();
    for t in 0..mesh.triangles.len() {
        let r = tris.find(t);
        let s = *index.entry(r).or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[s].push(t as u32);
    }
    out
}

/// Volume and centroid of the closed surface made of `list` (exact for a closed polyhedron).
pub fn volume_and_centroid(mesh: &TriMesh, list: &[u32]) -> (f64, [f64; 3]) {
    let o = mesh.vertices[mesh.triangles[list[0] as usize][0] as usize];
    let (mut v6, mut m) = (0.0, [0.0; 3]);
    for &t in list {
        let p = mesh.triangles[t as usize].map(|i| sub(mesh.vertices[i as usize], o));
        let w = dot(p[0], cross(p[1], p[2]));
        v6 += w;
        for d in 0..3 {
            m[d] += w * (p[0][d] + p[1][d] + p[2][d]);
        }
    }
    let v = v6 / 6.0;
    // Σ w (a + b + c)/4 over 6V: the tetrahedra's centroids weighted by their volumes.
    let c = [0, 1, 2].map(|d| o[d] + m[d] / (4.0 * v6));
    (v, c)
}

fn bbox_of(mesh: &TriMesh, list: &[u32]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &t in list {
        for &i in &mesh.triangles[t as usize] {
            let p = mesh.vertices[i as usize];
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
    }
    (lo, hi)
}

struct UnionFind(Vec<usize>);

impl UnionFind {
    fn new(n: usize) -> Self {
        Self((0..n).collect())
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        // The smaller root wins: the roots, and so the shell order, do not depend on the
        // order of the unions.
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.0[hi] = lo;
        }
    }
}

/// A checked mesh ready for queries: one BVH per shell (the body is their union).
#[derive(Debug)]
pub struct LoadedMesh {
    pub mesh: TriMesh,
    pub stats: MeshStats,
    pub shells: Vec<Bvh>,
    /// FNV-1a hash of the vertices and triangles (identifies the geometry in job records).
    pub content_hash: u64,
}

impl LoadedMesh {
    /// Build the query structure of a checked mesh.
    pub fn new(mesh: TriMesh, stats: MeshStats) -> Self {
        let mut tris = UnionFind::new(mesh.triangles.len());
        let edges = edge_uses(&mesh);
        for g in edges.chunks_exact(2) {
            tris.union(g[0].triangle as usize, g[1].triangle as usize);
        }
        let shells = shells(&mesh, &mut tris)
            .iter()
            .map(|list| Bvh::new(&mesh, list))
            .collect();
        let content_hash = hash_mesh(&mesh);
        Self {
            mesh,
            stats,
            shells,
            content_hash,
        }
    }

    /// [`Shape::distance_lower_bound`](super::Shape::distance_lower_bound): the nearest
    /// shell box. A shell's distance is exactly its box distance beyond the exact range and
    /// the distance to one of its triangles (which lie in the box) within it.
    pub fn distance_lower_bound(&self, x: [f64; 3]) -> f64 {
        self.shells
            .iter()
            .map(|s| s.box_distance(x))
            .fold(f64::INFINITY, f64::min)
    }

    /// Signed distance [m], negative inside: the minimum over the shells (exact outside the
    /// body, exact inside a single shell, a lower bound of |d| inside overlaps).
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        let mut best = f64::INFINITY;
        for s in &self.shells {
            if best < f64::INFINITY && s.box_distance(x) >= best {
                continue;
            }
            best = best.min(s.signed_distance(x));
        }
        best
    }
}

/// FNV-1a over the bit patterns of the vertices and triangle indices.
pub fn hash_mesh(mesh: &TriMesh) -> u64 {
    let mut h = Fnv::default();
    for v in &mesh.vertices {
        for x in v {
            h.write(&x.to_bits().to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        for i in t {
            h.write(&i.to_le_bytes());
        }
    }
    h.0
}

/// 64-bit FNV-1a (a content hash that is the same on every build and platform).
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// A mesh body in a case file: `Mesh(file: "hull.stl", units: Millimetre)`. The file is read
/// and checked by [`crate::Shape::prepare`] (a path relative to the case file's folder).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshBody {
    pub file: PathBuf,
    #[serde(default)]
    pub units: LengthUnit,
    #[serde(skip)]
    pub(crate) loaded: Option<Arc<LoadedMesh>>,
}

impl PartialEq for MeshBody {
    fn eq(&self, other: &Self) -> bool {
        self.file == other.file && self.units == other.units
    }
}

impl MeshBody {
    /// A mesh body from a file (not yet read).
    pub fn new(file: impl Into<PathBuf>, units: LengthUnit) -> Self {
        Self {
            file: file.into(),
            units,
            loaded: None,
        }
    }

    /// A body made from a mesh in memory (checked now); `name` stands for the file in
    /// messages and in the case file.
    pub fn from_mesh(mesh: TriMesh, name: &str) -> Result<Self, MeshError> {
        let stats = check(&mesh, name)?;
        Ok(Self {
            file: PathBuf::from(name),
            units: LengthUnit::Metre,
            loaded: Some(Arc::new(LoadedMesh::new(mesh, stats))),
        })
    }

    /// Read and check the file (relative paths from `base`); the path becomes absolute.
    pub fn load(&mut self, base: &Path) -> Result<(), MeshError> {
        let path = if self.file.is_absolute() {
            self.file.clone()
        } else {
            base.join(&self.file)
        };
        let (mesh, stats) = read_mesh(&path, self.units)?;
        self.file = std::fs::canonicalize(&path).unwrap_or(path);
        self.loaded = Some(Arc::new(LoadedMesh::new(mesh, stats)));
        Ok(())
    }

    /// The checked mesh, once loaded.
    pub fn loaded(&self) -> Option<&LoadedMesh> {
        self.loaded.as_deref()
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn dot_self(a: [f64; 3]) -> f64 {
    dot(a, a)
}
fn norm(a: [f64; 3]) -> f64 {
    dot_self(a).sqrt()
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n > 0.0 {
        a.map(|x| x / n)
    } else {
        a
    }
}
