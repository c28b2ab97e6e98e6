//! Figures: PNG and SVG files are written, decodable in size, and carry their text.

use faer::Mat;
use odsmc_lti::{Controller, StateSpace};
use odsmc_sim::law::{LtiLaw, StateLayout};
use odsmc_sim::plot::{Figure, Panel, Quantity, render, series, trajectory_figure};
use odsmc_sim::signal::{Disturbance, Reference};
use odsmc_sim::{Integrator, Plant, SimOptions, simulate};

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn out_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join("odsmc-sim-plot-test");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run() -> odsmc_sim::Trajectory {
    // Continuous double integrator with an integral controller, dense output for the states.
    let sys = StateSpace::continuous(m(&[&[0.0, 1.0], &[0.0, -0.5]]), m(&[&[0.0], &[1.0]]), m(&[&[1.0, 0.0]])).unwrap();
    let k = Controller::new(0.1, m(&[&[1.0]]), m(&[&[-0.1]]), m(&[&[0.1]]), m(&[&[0.8]]), m(&[&[-2.0]]), m(&[&[0.0]]))
        .unwrap();
    let o = SimOptions {
        sample_time: 0.1,
        duration: 15.0,
        integrator: Integrator::Rk4 { substeps: 10 },
        dense_points: 10,
        reference: Some(Reference::steps(1, vec![(1.0, vec![1.0])])),
        disturbance: Disturbance::sine(1, 0.1, 2.0),
        lyapunov: Some((Mat::identity(3, 3), StateLayout::ControllerPlant)),
        surface: Some((m(&[&[1.0, 1.0, 0.5]]), StateLayout::ControllerPlant)),
        ..Default::default()
    };
    simulate(Plant::ContinuousLti(sys), Box::new(LtiLaw::new(k)), o).unwrap()
}

#[test]
fn png_and_svg_of_a_run() {
    let tr = run();
    let fig = trajectory_figure(&tr, "integral control of a damped double integrator");
    assert_eq!(fig.panels.len(), 6);
    let dir = out_dir();
    let png = dir.join("run.png");
    let svg = dir.join("run.svg");
    render(&fig, &png).unwrap();
    render(&fig, &svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR width/height (big-endian at offsets 16 and 20).
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (1400, 60 + 3 * 300));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("integral control of a damped double integrator"));
    assert!(text.contains("t [s]") && text.contains("|ΔV(k)|"));
    assert!(render(&fig, &dir.join("run.jpg")).unwrap_err().to_string().contains(".png or .svg"));
}

#[test]
fn comparison_figure_of_two_runs() {
    let tr = run();
    let fig = Figure::new(
        "comparison",
        vec![Panel {
            title: "output".into(),
            x_label: "t [s]".into(),
            y_label: "y [m]".into(),
            series: vec![series(&tr, Quantity::Output(0), "y"), series(&tr, Quantity::Reference(0), "r")],
            y_range: None,
        }],
    );
    let p = out_dir().join("compare.png");
    render(&fig, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 5_000);
}

#[test]
fn sampled_smc_figure_with_dense_states() {
    // The Beaver CSMC of §2.3 sampled at 0.25 s: stairs for u, dense intersample states.
    use odsmc_sim::law::{UnitVectorSmc, regular_form_surface};
    use odsmc_sim::models::dh_beaver;
    let sys = dh_beaver::continuous();
    let (s, _) = regular_form_surface(sys.a(), sys.b(), &[-1.0, -2.0]).unwrap();
    let ex = dh_beaver::csmc_example();
    let law = UnitVectorSmc::new(sys.a(), sys.b(), s.as_ref(), ex.phi.as_ref(), ex.rho, 0.0).unwrap();
    let o = SimOptions {
        sample_time: 0.25,
        duration: 10.0,
        integrator: Integrator::Rk4 { substeps: 25 },
        dense_points: 25,
        initial_state: Some(ex.x0.clone()),
        surface: Some((s, StateLayout::Plant)),
        ..Default::default()
    };
    let tr = simulate(Plant::ContinuousLti(sys), Box::new(law), o).unwrap();
    let fig = trajectory_figure(&tr, "DH-Beaver unit-vector SMC sampled at 0.25 s");
    let p = out_dir().join("beaver_025.png");
    render(&fig, &p).unwrap();
    assert_eq!(tr.dense.as_ref().unwrap().t.len(), 40 * 25 + 1);
}
