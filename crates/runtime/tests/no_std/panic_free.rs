//! A `#![no_std]`, `#![no_main]` program that exercises the runtime; built and linked by
//! `tests/no_std_build.rs` with `-C panic=abort`. The panic handler calls a symbol that does not
//! exist, so linking fails if any panic path of the runtime survives optimisation for the
//! instantiations below. Every input goes through `black_box`, so nothing is constant-folded and
//! the optimiser may assume nothing about the data (NaN, ∞, huge values are all possible).
#![no_std]
#![no_main]

use core::hint::black_box;
use odsmc_runtime::{Config, Controller, Matrices, Real, Saturation};

unsafe extern "C" {
    /// Deliberately undefined: referenced only if a panic can happen.
    fn odsmc_runtime_panic_path_is_reachable() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe { odsmc_runtime_panic_path_is_reachable() }
}

/// Builds, steps, resets and re-steps one controller shape with opaque data; returns a value
/// that depends on every result so that nothing is dead code.
fn exercise<T: Real, const NX: usize, const NY: usize, const NR: usize, const NU: usize>(seed: T) -> T {
    let m: Matrices<T, NX, NY, NR, NU> = black_box(Matrices::zeros());
    let sat = Saturation { u_min: black_box([-seed; NU]), u_max: black_box([seed; NU]) };
    let configs = [
        black_box(Config::linear(m)),
        black_box(Config::linear(m).with_integrator_states(black_box([true; NX])).with_saturation(sat)),
        black_box(
            Config::linear(m)
                .with_integrator_states(black_box([true; NX]))
                .with_saturation(sat)
                .with_conditional_integration(true)
                .with_back_calculation(black_box([[seed; NU]; NX])),
        ),
    ];
    let mut acc = T::ZERO;
    for cfg in configs {
        match Controller::new(cfg) {
            Ok(mut k) => {
                for _ in 0..black_box(3) {
                    let s = k.step(&black_box([seed; NY]), &black_box([seed; NR]));
                    acc = acc + s.u.iter().fold(T::ZERO, |a, &b| a + b);
                }
                if k.bumpless_reset(&black_box([seed; NY]), &black_box([seed; NR]), &black_box([seed; NU])).is_ok() {
                    acc = acc + T::ONE;
                }
                if k.set_state(&black_box([seed; NX])).is_ok() {
                    acc = acc + T::ONE;
                }
                k.clear_fault();
                let s = k.step(&black_box([seed; NY]), &black_box([seed; NR]));
                acc = acc + s.u.iter().fold(T::ZERO, |a, &b| a + b);
                k.reset();
                acc = acc + k.state().iter().fold(T::ZERO, |a, &b| a + b);
            }
            Err(_) => acc = acc - T::ONE,
        }
    }
    acc
}

#[unsafe(no_mangle)]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    let mut acc = 0.0f64;
    acc += exercise::<f64, 3, 2, 1, 2>(black_box(1.0));
    acc += exercise::<f64, 1, 1, 1, 1>(black_box(1.0));
    acc += exercise::<f64, 0, 2, 0, 1>(black_box(1.0));
    acc += exercise::<f64, 6, 3, 3, 3>(black_box(1.0));
    acc += f64::from(exercise::<f32, 3, 2, 1, 2>(black_box(1.0)));
    acc += f64::from(exercise::<f32, 4, 1, 1, 1>(black_box(1.0)));
    acc += f64::from(exercise::<f32, 2, 0, 2, 2>(black_box(1.0)));
    i32::from(black_box(acc) < 0.0)
}
