//! Writes a two-panel demo figure to /tmp/plot-demo.{png,svg}.
fn main() {
    let pts: Vec<(f64, f64)> = (0..400)
        .map(|i| (i as f64 * 0.01, (i as f64 * 0.05).sin()))
        .collect();
    let a =
        plot::Chart::new("Depth", "t [s]", "z [m]").with(plot::Series::line("CFD", pts.clone()));
    let mut b = plot::Chart::new("Period vs Re", "Re", "T [s]").with(plot::Series::markers(
        "cycles",
        (1..50)
            .map(|i| (i as f64 * 100.0, 0.6 + 0.001 * i as f64))
            .collect(),
    ));
    b.log_x = true;
    plot::save_panels(
        std::path::Path::new("/tmp/plot-demo"),
        &[a, b],
        2,
        (500, 350),
    )
    .expect("plot");
}
