# Task runner for the workspace. `just --list` shows the recipes.

default:
    @just --list

# The README's test command (CI runs it).
test:
    cargo test --workspace --release

# Lints as CI expects them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --release -- -D warnings

# --- sim6dof -------------------------------------------------------------------------

# Fly the built-in REMUS 100 case 1 into out/remus100-case1/.
fly:
    cargo run --release -q -p sim6dof -- fly

# Fly every shipped REMUS 100 scenario into out/.
fly-all:
    for f in case1 case2 pitchup pitchdown rudder straight case1-table case1-dp5 depth-step heading-step mission pitchup-closed-loop pitchdown-closed-loop rudder-closed-loop; do cargo run --release -q -p sim6dof -- fly configs/remus100-$f.ron || exit 1; done

# Closed loop: the waypoint mission (LOS guidance, current) into out/remus100-mission/.
mission:
    cargo run --release -q -p sim6dof -- fly configs/remus100-mission.ron

# Turning circle of REMUS 100 with 10° of rudder into out/turning-circle/.
turning-circle rudder="10":
    cargo run --release -q -p sim6dof -- maneuver turning-circle configs/remus100-actuators.ron --rudder-deg {{rudder}}

# Zigzag 10/10 in yaw and in pitch into out/zigzag-*/.
zigzag:
    cargo run --release -q -p sim6dof -- maneuver zigzag configs/remus100-actuators.ron --angles 10/10 --plane yaw
    cargo run --release -q -p sim6dof -- maneuver zigzag configs/remus100-actuators.ron --angles 10/10 --plane pitch

# 1000-run Monte-Carlo of the mission's first 60 s into out/remus100-mc-mission/.
montecarlo:
    cargo run --release -q -p sim6dof -- montecarlo configs/remus100-mc-mission.ron

# Linearised closed-loop eigenvalues of the shipped autopilot gains.
stability:
    cargo run --release -q -p sim6dof -- stability configs/remus100-depth-step.ron

# Rebuild the coefficient table from the Prestero vehicle (thesis grid, 621 points).
tabulate-remus:
    cargo run --release -q -p sim6dof -- tabulate configs/remus100.ron --out configs/tables/remus100-prestero.csv

# --- addmass -------------------------------------------------------------------------

# One free-oscillation case, e.g. `just oscillate configs/sphere.ron`.
oscillate case:
    cargo run --release -q -p addmass -- oscillate {{case}}

# CI tier: cube, sphere, ellipsoid axial/lateral/pitch, each within 3 %.
validate:
    cargo run --release -q -p validation -- --tier ci

# Full tier: each within 1 %, the sphere within 0.3 % (run time in docs/validation.md).
validate-full:
    cargo run --release -q -p validation -- --tier full

# --- flow solver verification ----------------------------------------------------------

# Heavier verification of the flow solver (issue 3): accelerating bodies at 8–32 cells per
# diameter, Re = 100 sphere, Poisson iteration table; the fast checks are in `cargo test`.
verify:
    cargo run --release -q -p flow --example accelerating -- sphere 8 16 24 32
    cargo run --release -q -p flow --example accelerating -- ellipsoid 8 16 24 32
    cargo run --release -q -p flow --example accelerating -- ellipsoid lateral 8 16 24 32
    cargo run --release -q -p flow --example accelerating -- ellipsoid pitch 8 16
    cargo run --release -q -p flow --example accelerating -- cube 8 16 24 32
    cargo test --release -p flow --test coupling -- --nocapture
    cargo test --release -p flow --lib tgv -- --nocapture
    cargo test --release -p flow poisson_iteration_table -- --ignored --nocapture
    cargo run --release -q -p flow --example sphere_re100 -- 16 30

# Added mass of bodies thinner than a cell (thin oblate ellipsoids vs Lamb; docs/thin-bodies.md).
thin-bodies:
    cargo run --release -q -p flow --example thin_body

# Flat-plate skin friction, Spalart–Allmaras + mixing-length wall model, against ITTC-1957 and
# Schoenherr (docs/numerics.md "Spalart–Allmaras"): Re_L 1e6 and 1e7 at 20 cells per length.
flat-plate-sa:
    cargo run --release -q -p flow --example flat_plate_sa -- 1e6 20 3
    cargo run --release -q -p flow --example flat_plate_sa -- 1e7 20 3
    cargo run --release -q -p flow --example flat_plate_sa -- 1e8 20 3

# --- REMUS 100 (thesis chapter 4) ------------------------------------------------------

# The whole chapter-4 workflow: geometry, six modes, added-mass file, trajectories, report;
# updates the tracked configs/remus100-added-mass.ron, docs/remus.md and docs/img.
remus:
    cargo run --release -q -p remus -- all --update-configs --update-docs

# REMUS viscous modes with the laminar wall model and the inviscid runs they are compared
# with, coarse and production grids (docs/remus.md "Viscous modes with the wall model").
remus-wall-model:
    cargo run --release -q -p remus -- run --level coarse production --physics wall-model
    cargo run --release -q -p remus -- run --level coarse production --physics inviscid

# REMUS pipeline check on the coarse grid only (a few minutes; not the reported numbers).
remus-quick:
    cargo run --release -q -p remus -- --out out/remus-quick added-mass --resolution coarse
    cargo run --release -q -p remus -- --out out/remus-quick trajectories --img out/remus-quick/img

# The full 6×6 added mass of the REMUS hull with fins from the shipped STL (four modes as
# resumable jobs; README "From a mesh to a trajectory").
matrix case="configs/matrix/remus100-stl.ron":
    cargo run --release -q -p addmass -- matrix {{case}}

# --- steady tows (issue 9; docs/towing.md) ----------------------------------------------

# DARPA SUBOFF bare hull straight ahead at Roddy's 6.5 kn (96 cells per length, 470 k cells).
tow-suboff:
    cargo run --release -q -p hydrodb -- tow configs/tow/suboff.ron --out out/tow/suboff

# Stern and nose boxes of 1.5 cm cells, 2.65 M cells (docs/towing.md "Two boxes").
# A drift point on the refined grid (21–35 min on 2 cores), its stretches beside the peer's.
tow-suboff-refined beta="6":
    cargo run --release -q -p hydrodb -- tow configs/tow/suboff-refined.ron --beta {{beta}} --out out/tow/suboff-refined-b{{beta}}
    cargo run --release -q -p hydrodb -- sections out/tow/suboff-refined-b{{beta}} validation/openfoam/suboff/results/sections_beta6.csv --labels "hydrodb refined,OpenFOAM (6°)" --stretches=-2.0,-1.6,-1.1,1.0

# The drift curve of the bare hull against Roddy's static derivatives (940 k cells per point).
drift-suboff betas="0,6,12":
    cargo run --release -q -p hydrodb -- drift configs/tow/suboff.ron --beta {{betas}} --reference -0.005948,-0.012795 --out out/tow/suboff-drift

# The drift curve 0–18° on the 64-cells-per-length grid, plotted against Roddy's linear
# derivatives and the OpenFOAM peer's points (docs/towing.md; about 15 min on 2 cores).
drift-suboff-curve:
    cargo run --release -q -p hydrodb -- drift configs/tow/suboff-64.ron --beta 0,3,6,9,12,15,18 --reference -0.005948,-0.012795 --out out/tow/suboff-drift-64
    cargo run --release -q -p hydrodb -- collect out/tow/suboff-drift-64/beta_0 out/tow/suboff-drift-64/beta_3 out/tow/suboff-drift-64/beta_6 out/tow/suboff-drift-64/beta_9 out/tow/suboff-drift-64/beta_12 out/tow/suboff-drift-64/beta_15 out/tow/suboff-drift-64/beta_18 --out out/tow/suboff-drift-64 --title "SUBOFF bare hull, 64 cells/L" --reference -0.005948,-0.012795 --peer validation/openfoam/suboff/results/peer_hydrodb_axes.csv --peer-label "OpenFOAM simpleFoam SA"

# The same sweep on the shipped 96 cells/L grid (~5 min on an idle 2-core machine).
drift-suboff-curve-96:
    cargo run --release -q -p hydrodb -- drift configs/tow/suboff.ron --beta 0,3,6,9,12,15,18 --reference -0.005948,-0.012795 --out out/tow/suboff-drift-96
    cargo run --release -q -p hydrodb -- collect out/tow/suboff-drift-96/beta_0 out/tow/suboff-drift-96/beta_3 out/tow/suboff-drift-96/beta_6 out/tow/suboff-drift-96/beta_9 out/tow/suboff-drift-96/beta_12 out/tow/suboff-drift-96/beta_15 out/tow/suboff-drift-96/beta_18 --out out/tow/suboff-drift-96 --title "SUBOFF bare hull, 96 cells/L" --reference -0.005948,-0.012795 --peer validation/openfoam/suboff/results/peer_hydrodb_axes.csv --peer-label "OpenFOAM simpleFoam SA"

# A real single-node Slurm (installs slurm-wlm and munge if needed; root, no systemd): the
# tiny offset-sphere matrix as a job array, compared bit for bit with the local run; the
# daemons it starts are stopped by pid at the end (docs/addmass.md "Campaigns on Slurm").
slurm-check:
    scripts/slurm-check.sh

# Mesh set-up cost against the analytic REMUS (the 1 M-cell grid; docs/addmass.md).
mesh-setup:
    cargo run --release -q -p flow --example mesh_setup -- 0.006 64 lattice

# Thesis Tables 3.1/3.2 on the sphere.
timestep-study:
    cargo run --release -q -p addmass -- timestep-study configs/sphere-timestep.ron

# Three resolutions, Richardson extrapolation and GCI.
grid-study case="configs/sphere-small.ron":
    cargo run --release -q -p addmass -- grid-study {{case}}

# The grid's own added mass against resolution (no time stepping).
grid-mass case="configs/sphere-small.ron":
    cargo run --release -q -p addmass -- grid-mass {{case}}

# OpenFOAM peer (issue 9): SUBOFF bare hull, simpleFoam + Spalart-Allmaras at Roddy's
# condition, beta = 0, 6, 12 deg on one serial rank each (needs `apt-get install openfoam`;
# about 15 min of CPU a case on one core, 600 iterations). Cases in validation/openfoam/suboff/cases/.
peer-suboff:
    for b in 0 6 12; do validation/openfoam/suboff/run_case.sh $b 1 600 || exit 1; done

# The afterbody's layer against the peer's (docs/towing.md "the stern, profile by profile"):
# the shipped 6° tow with its final field, then speed, Cp and nu_t along lines normal to the
# hull against the peer's samples (validation/openfoam/suboff/results/profiles_beta6.csv).
suboff-profiles:
    cargo run --release -q -p hydrodb -- tow configs/tow/suboff.ron --beta 6 --field --quiet --out out/tow/suboff-b6-field
    python3 validation/openfoam/suboff/profiles.py compare out/tow/suboff-b6-field/field.vtr validation/openfoam/suboff/results/profiles_beta6.csv

# The flow is axisymmetric straight ahead, so what varies around the hull is the grid's.
# Refined grid straight ahead, then its near-wall speed and wall stress by azimuth (~13 min).
suboff-azimuths:
    cargo run --release -q -p hydrodb -- tow configs/tow/suboff-refined.ron --beta 0 --field --quiet --out out/tow/suboff-refined-b0-field
    python3 validation/openfoam/suboff/profiles.py azimuths out/tow/suboff-refined-b0-field/field.vtr

# The convection scheme's numerical diffusion across a flow oblique to the grid (numpy; 2 s).
false-diffusion:
    python3 validation/numerics/false_diffusion.py

# --- fuzzing -------------------------------------------------------------------------

# Coverage-guided fuzzing (libFuzzer via cargo-fuzz) of every input parser for `seconds`
# each: addmass case files, sim6dof scenario and vehicle files, the table CSV, the added-mass
# file (crates/parsefuzz). No sanitizer (safe Rust: the findings are panics), so the stable
# toolchain does; cargo-fuzz is installed when missing. Seeds: the shipped configs/;
# new inputs in out/fuzz/corpus/<target>, crashes in out/fuzz/artifacts/<target>.
fuzz seconds="600":
    command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
    for t in addmass_case sim6dof_scenario sim6dof_vehicle table_csv added_mass_file; do \
        mkdir -p out/fuzz/corpus/$t out/fuzz/artifacts/$t out/fuzz/seeds/$t && \
        cargo run -q --release -p parsefuzz --example seeds -- $t out/fuzz/seeds/$t && \
        cargo fuzz run --fuzz-dir crates/parsefuzz/fuzz --sanitizer none --release $t \
            out/fuzz/corpus/$t out/fuzz/seeds/$t -- -max_total_time={{seconds}} \
            -artifact_prefix=out/fuzz/artifacts/$t/ -print_final_stats=1 || exit 1; \
    done

# The fuzz targets' stable smoke (shipped files + deterministic mutations), as CI runs it.
fuzz-smoke:
    cargo test --release -p parsefuzz

# --- performance -----------------------------------------------------------------------

bench:
    cargo bench --workspace

bench-flow:
    cargo bench -p flow --bench solver

bench-mesh:
    cargo bench -p flow --bench mesh

bench-poisson:
    cargo bench -p flow --bench poisson

# This machine's memory bandwidth for the roofline (docs/performance.md): needs gcc.
triad:
    mkdir -p target
    gcc -O3 -march=native -fopenmp scripts/triad.c -o target/triad
    OMP_NUM_THREADS=1 target/triad
    OMP_NUM_THREADS=2 target/triad

bench-sim6dof:
    cargo bench -p sim6dof --bench step
    cargo bench -p sim6dof --bench closed_loop
