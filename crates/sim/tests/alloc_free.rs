//! `Simulation::run_into` must not allocate once the simulation and its trajectory buffer exist
//! (checked with a counting global allocator; this file is its own test binary, and its single
//! test keeps other threads from allocating meanwhile).

use faer::Mat;
use odsmc_lti::{Controller, StateSpace};
use odsmc_sim::integrate::DopriSettings;
use odsmc_sim::law::{LtiLaw, StateLayout};
use odsmc_sim::models::pvtol::Pvtol;
use odsmc_sim::signal::{Disturbance, DisturbanceTerm, Noise, NoiseKind, Reference};
use odsmc_sim::{Integrator, Plant, SimOptions, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn count<F: FnOnce()>(f: F) -> usize {
    let before = ALLOCS.load(Ordering::SeqCst);
    f();
    ALLOCS.load(Ordering::SeqCst) - before
}

#[test]
fn stepping_is_allocation_free() {
    // 1. Discrete LTI with everything switched on.
    let plant =
        StateSpace::discrete(m(&[&[0.9, 0.1], &[0.0, 0.8]]), m(&[&[0.0], &[0.1]]), m(&[&[1.0, 0.0]]), 0.1).unwrap();
    let k = Controller::new(0.1, m(&[&[1.0]]), m(&[&[-0.1]]), m(&[&[0.1]]), m(&[&[1.0]]), m(&[&[-0.5]]), m(&[&[0.0]]))
        .unwrap();
    let o = SimOptions {
        sample_time: 0.1,
        duration: 20.0,
        reference: Some(Reference::steps(1, vec![(1.0, vec![1.0])])),
        disturbance: Disturbance {
            terms: vec![
                DisturbanceTerm::Sine { amplitude: vec![0.1], omega: 1.0, phase: 0.0 },
                DisturbanceTerm::Random { bound: vec![0.01], seed: 1 },
            ],
        },
        noise: Some(Noise { level: vec![0.01], kind: NoiseKind::Gaussian, seed: 2 }),
        lyapunov: Some((Mat::identity(3, 3), StateLayout::ControllerPlant)),
        surface: Some((m(&[&[1.0, 1.0, 1.0]]), StateLayout::ControllerPlant)),
        ..Default::default()
    };
    let mut sim = Simulation::new(Plant::Discrete(plant), Box::new(LtiLaw::new(k)), o).unwrap();
    let mut tr = sim.new_trajectory();
    assert_eq!(count(|| sim.run_into(&mut tr).unwrap()), 0);
    assert!(tr.x.max_abs() > 0.0);

    // 2. Nonlinear PVTOL with RK4 sub-steps and dense output, and with Dormand–Prince.
    for integrator in [Integrator::Rk4 { substeps: 8 }, Integrator::Dopri(DopriSettings::default())] {
        let k = Controller::static_gain(0.2, Mat::zeros(2, 2)).unwrap();
        let o = SimOptions {
            sample_time: 0.2,
            duration: 4.0,
            integrator,
            dense_points: 4,
            initial_state: Some(vec![0.0, 0.0, 0.1, 0.0, 0.0, 0.0]),
            ..Default::default()
        };
        let plant = Plant::nonlinear(Pvtol::new(0.5).hover_deviation());
        let mut sim = Simulation::new(plant, Box::new(LtiLaw::new(k)), o).unwrap();
        let mut tr = sim.new_trajectory();
        assert_eq!(count(|| sim.run_into(&mut tr).unwrap()), 0, "{integrator:?}");
        assert!(tr.dense.as_ref().unwrap().x.max_abs() > 0.0);
    }
}
