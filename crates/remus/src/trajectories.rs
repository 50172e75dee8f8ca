//! `remus trajectories`: the thesis's cases 1 and 2 (§4.2.3) and Prestero's pitch-up and
//! pitch-down field runs (§8.4), each flown with Prestero's added mass (configs/remus100.ron)
//! and with the computed one (configs/remus100-cfd.ron), via the sim6dof library; depth,
//! pitch and yaw of both on the same axes (thesis Figs. 4.2.4, 4.2.5).

use std::path::{Path, PathBuf};

/// The scenarios flown: (file stem, title).
pub const SCENARIOS: [(&str, &str); 4] = [
    (
        "remus100-case1",
        "thesis case 1: elevator −4° 0–2 s, +4° 2–4 s",
    ),
    (
        "remus100-case2",
        "thesis case 2: elevator −4° 0–2 s, −8° 2–4 s",
    ),
    (
        "remus100-pitchup",
        "Prestero pitch-up: neutral 2 s, −4° 2 s",
    ),
    (
        "remus100-pitchdown",
        "Prestero pitch-down: neutral 2 s, +8° 2 s",
    ),
];

/// One scenario flown with both vehicles.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    pub scenario: String,
    /// (t, depth [m], pitch [deg], yaw [deg]) per output sample.
    pub prestero: Vec<[f64; 4]>,
    pub computed: Vec<[f64; 4]>,
}

impl Comparison {
    /// Depth and pitch at the end (t = 4 s): (Prestero's M_A, computed M_A).
    pub fn final_depth_pitch(&self) -> ([f64; 2], [f64; 2]) {
        let last = |v: &[[f64; 4]]| v.last().map_or([f64::NAN; 2], |s| [s[1], s[2]]);
        (last(&self.prestero), last(&self.computed))
    }
}

fn track(flight: &sim6dof::Flight) -> Vec<[f64; 4]> {
    flight
        .samples
        .iter()
        .map(|s| {
            [
                s.t,
                s.pos_ned_m.z,
                s.euler_rad.y.to_degrees(),
                s.euler_rad.z.to_degrees(),
            ]
        })
        .collect()
}

/// Fly one scenario with Prestero's vehicle and with `cfd_vehicle` (a vehicle file whose
/// added mass comes from the computed file; `override_am`, when given, replaces the entries
/// it holds, e.g. a fresh out/remus/added-mass.ron).
pub fn compare(
    configs: &Path,
    stem: &str,
    cfd_vehicle: &Path,
    override_am: Option<(&amfile::AddedMassFile, &str)>,
) -> anyhow::Result<Comparison> {
    let sc_path = configs.join(format!("{stem}.ron"));
    let (scenario, prestero) =
        sim6dof::load_scenario(&sc_path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut cfd = sim6dof::load_vehicle(cfd_vehicle).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some((am, source)) = override_am {
        cfd.set_added_mass(am, None, source)
            .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    }
    let text = std::fs::read_to_string(&sc_path)?;
    let (scenario_cfd, cfd) =
        sim6dof::parse_scenario(&text, &sc_path, cfd).map_err(|e| anyhow::anyhow!("{e}"))?;
    let fly = |v: &sim6dof::Vehicle, s: &sim6dof::Scenario| -> anyhow::Result<Vec<[f64; 4]>> {
        let f = sim6dof::fly(v, s, &mut sim6dof::Quiet).map_err(|e| anyhow::anyhow!("{e}"))?;
        if let Some(e) = &f.failure {
            anyhow::bail!("{stem} with {}: {e}", v.name);
        }
        Ok(track(&f))
    };
    Ok(Comparison {
        scenario: stem.to_string(),
        prestero: fly(&prestero, &scenario)?,
        computed: fly(&cfd, &scenario_cfd)?,
    })
}

/// Depth, pitch and yaw of both runs on shared axes: `<stem>.png` / `.svg`.
pub fn plot(c: &Comparison, title: &str, stem: &Path) -> anyhow::Result<()> {
    let series = |v: &[[f64; 4]], k: usize| v.iter().map(|s| (s[0], s[k])).collect::<Vec<_>>();
    let panel = |k: usize, name: &str, unit: &str| {
        let mut ch = plot::Chart::new(
            format!("{title}: {name}"),
            "t [s]",
            format!("{name} [{unit}]"),
        )
        .with(plot::Series::line("Prestero M_A", series(&c.prestero, k)))
        .with(plot::Series::line(
            "computed M_A (remus added-mass)",
            series(&c.computed, k),
        ));
        ch.invert_y = k == 1;
        ch
    };
    let charts = [
        panel(1, "depth", "m"),
        panel(2, "pitch", "deg"),
        panel(3, "yaw", "deg"),
    ];
    plot::save_panels(stem, &charts, 3, (560, 420)).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    Ok(())
}

/// Fly all four scenarios, plot into `img_dir/remus-<scenario>.png`, return the comparisons.
pub fn run_all(
    configs: &Path,
    cfd_vehicle: &Path,
    override_am: Option<(&amfile::AddedMassFile, &str)>,
    img_dir: &Path,
) -> anyhow::Result<Vec<Comparison>> {
    let mut out = Vec::new();
    for (stem, title) in SCENARIOS {
        let c = compare(configs, stem, cfd_vehicle, override_am)?;
        let img: PathBuf = img_dir.join(format!("remus-{}", stem.trim_start_matches("remus100-")));
        plot(&c, title, &img)?;
        out.push(c);
    }
    Ok(out)
}
