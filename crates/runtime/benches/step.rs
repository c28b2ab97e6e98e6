//! Execution time of `Controller::step` (the bounded-time claim, measured): nanoseconds per step
//! for controller shapes from the DC-motor law (1, 1, 1, 1) to (12, 4, 4, 4), in f32 and f64,
//! with saturation and both anti-windup schemes on (the longest path). Run with
//! `cargo bench -p odsmc-runtime`. Data-independent: the same figures for any input (the inputs
//! cycle through a seeded table so that nothing is constant-folded).

use odsmc_runtime::{Config, Controller, Matrices, Real, Saturation};
use std::hint::black_box;
use std::time::Instant;

fn bench<T: Real, const NX: usize, const NY: usize, const NR: usize, const NU: usize>(name: &str) {
    // A deterministic, stable, fully populated controller: A = 0.9/NX · (sign pattern), integrator
    // marks on the first NU states.
    let mut m = Matrices::<f64, NX, NY, NR, NU>::zeros();
    let s = |i: usize, j: usize| if (i * 7 + j * 3) % 5 < 2 { -1.0 } else { 1.0 };
    for i in 0..NX {
        for j in 0..NX {
            m.a[i][j] = 0.9 / NX as f64 * s(i, j);
        }
        for j in 0..NY {
            m.b_y[i][j] = 0.1 * s(i, j + 1);
        }
        for j in 0..NR {
            m.b_r[i][j] = 0.1 * s(i + 1, j);
        }
    }
    for i in 0..NU {
        for j in 0..NX {
            m.c[i][j] = 0.5 * s(j, i);
        }
        for j in 0..NY {
            m.d_y[i][j] = -0.3 * s(i, j);
        }
        for j in 0..NR {
            m.d_r[i][j] = 0.2 * s(j, i);
        }
    }
    let ints: [bool; NX] = core::array::from_fn(|i| i < NU);
    let cfg = Config::linear(m)
        .with_integrator_states(ints)
        .with_saturation(Saturation { u_min: [-0.5; NU], u_max: [0.5; NU] })
        .with_conditional_integration(true)
        .with_back_calculation([[0.1; NU]; NX])
        .convert::<T>();
    let mut k = Controller::new(cfg).unwrap();
    let inputs: Vec<([T; NY], [T; NR])> = (0..1024)
        .map(|i| {
            let v = |j: usize| T::from_f64(((i * 37 + j * 11) % 101) as f64 / 50.0 - 1.0);
            (core::array::from_fn(v), core::array::from_fn(|j| v(j + 5)))
        })
        .collect();
    let n = 2_000_000usize;
    let t = Instant::now();
    for i in 0..n {
        let (y, r) = &inputs[i & 1023];
        black_box(k.step(black_box(y), black_box(r)));
    }
    let ns = t.elapsed().as_secs_f64() * 1e9 / n as f64;
    println!("step/{name}: {ns:.1} ns");
}

fn main() {
    bench::<f64, 1, 1, 1, 1>("f64/nx1_ny1_nr1_nu1");
    bench::<f32, 1, 1, 1, 1>("f32/nx1_ny1_nr1_nu1");
    bench::<f64, 5, 2, 2, 2>("f64/nx5_ny2_nr2_nu2");
    bench::<f32, 5, 2, 2, 2>("f32/nx5_ny2_nr2_nu2");
    bench::<f64, 12, 4, 4, 4>("f64/nx12_ny4_nr4_nu4");
    bench::<f64, 16, 4, 4, 4>("f64/nx16_ny4_nr4_nu4 (odsmc run's padded size)");
}
