//! A 64-bit FNV-1a hash of every field of the mask (apertures, dual distances, volume
//! fractions, body cells, rigid faces, wall links, wall crossings) for each shipped kind of
//! body, under free slip and no-slip: run on two versions of the mask code, equal hashes say
//! the masks are the same bits (issue 11 item 5: set-up made faster without changing a bit).
//!
//! `cargo run --release -p flow --example mask_hash -- [cells_per_length=24]`

use flow::body::{MeshBody, Placement};
use flow::mask::Mask;
use flow::{GridSpec, Shape};

struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= *x as u64;
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn u(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
}

fn mask_hash(m: &Mask) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for d in 0..3 {
        m.beta[d].iter().for_each(|x| h.f(*x));
        m.inv_dist[d].iter().for_each(|x| h.f(*x));
    }
    m.volume_fraction.iter().for_each(|x| h.f(*x));
    for c in &m.body_cells {
        h.u(c.padded as u64);
        h.u(c.cell as u64);
        c.g.iter().for_each(|x| h.f(*x));
    }
    for d in 0..3 {
        h.u(m.rigid[d].len() as u64);
        for r in &m.rigid[d] {
            h.u(r.padded as u64);
            r.x.iter().for_each(|x| h.f(*x));
        }
    }
    for links in [&m.wall_links, &m.wall_crossings] {
        h.u(links.len() as u64);
        for l in links.iter() {
            h.u(l.comp as u64);
            h.u(l.padded as u64);
            h.u(l.offset as u64);
            h.u(l.dir as u64);
            for x in [
                l.dist,
                l.theta,
                l.area_over_volume,
                l.area,
                l.wall_distance,
                l.normal_cos,
            ] {
                h.f(x);
            }
            l.x_wall.iter().for_each(|x| h.f(*x));
            l.x_face.iter().for_each(|x| h.f(*x));
        }
    }
    h.u(m.cut_cells as u64);
    h.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cpl: f64 = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => 24.0,
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut stl = Shape::Mesh(MeshBody::new(
        "configs/meshes/remus100.stl",
        flow::body::LengthUnit::Metre,
    ));
    stl.prepare(&root)?;
    let mut placed = Shape::Placed(Placement::new(
        Shape::Ellipsoid {
            semi_axes: [0.3, 0.2, 0.1],
        },
        1.0,
        [20.0, 30.0, 40.0],
        [0.0; 3],
    ));
    placed.prepare(&root)?;
    let bodies: Vec<(&str, Shape)> = vec![
        ("sphere", Shape::Sphere { radius: 0.31 }),
        (
            "ellipsoid",
            Shape::Ellipsoid {
                semi_axes: [0.665, 0.0955, 0.0955],
            },
        ),
        ("cube", Shape::Cuboid { size: [0.1; 3] }),
        (
            "cube offset",
            Shape::Translated {
                offset: [0.013, 0.004, -0.002],
                shape: Box::new(Shape::Cuboid {
                    size: [0.1, 0.08, 0.06],
                }),
            },
        ),
        ("suboff", Shape::Suboff(Default::default())),
        ("remus hull", Shape::remus100(false)),
        ("remus with fins", Shape::remus100(true)),
        ("remus stl", stl),
        ("placed ellipsoid 3:2:1", placed),
    ];
    for (name, body) in &bodies {
        let (lo, hi) = body.bounding_box();
        let length = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let h = length / cpl;
        let pivot = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let spec = GridSpec {
            h,
            uniform_half_size: [0, 1, 2].map(|k| 0.5 * (hi[k] - lo[k]) + 3.0 * h),
            far_field: 1.5 * length,
            stretch: 1.1,
            symmetry: [false; 3],
            refine: Vec::new(),
        };
        let grid = flow::grid::Grid::from_spec(&spec, pivot)?;
        for no_slip in [false, true] {
            let t = std::time::Instant::now();
            let m = Mask::new(&grid, body, pivot, no_slip)?;
            println!(
                "{name:24} no_slip={no_slip:5} cells {:8} cut {:6} links {:6} hash {:016x} ({:.2} s)",
                grid.cells(),
                m.cut_cells,
                m.wall_links.len(),
                mask_hash(&m),
                t.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
