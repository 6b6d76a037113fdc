//! Microseconds per step of the nonlinear multibody hexapod: one RKMK4 step (four evaluations of
//! `M(q) ν̇ = Q(q, ν)`) of the paper's hexapod ringing after a Table A2 impulse in every
//! direction, with massless struts (a rigid platform on six spring-dampers: the model Exudyn's
//! RK44 runs, `exudyn_hexapod.py`) and with strut bodies (1% of the platform each, two bodies per
//! strut: the model Exudyn's constrained generalised-alpha runs, `exudyn_hexapod_struts.py`); and
//! a whole run with the energy watched every tenth step (`hexaflex validate`'s sampling).
//! Criterion's time per iteration is the time per step; the README's "Speed of the nonlinear
//! model" gives the numbers side by side.
//!
//! `cargo bench -p hexaflex --bench multibody_step -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use hexaflex::Model;
use hexaflex::multibody::body::Speeds;
use hexaflex::multibody::strut::with_leg_mass_ratio;
use hexaflex::multibody::{Hexapod, Rkmk4, SimulationOptions, simulate};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::athena();
    // 200 steps per period of the highest mode (399.7 Hz): the validation's default.
    let step_s = 1.0 / (200.0 * 399.7358);
    let mut group = c.benchmark_group("multibody step");
    for (name, m) in [
        ("massless struts", model.clone()),
        (
            "strut bodies 1%",
            with_leg_mass_ratio(&model, 0.01).expect("a valid ratio"),
        ),
    ] {
        let hexapod = Hexapod::try_new(&m).expect("the paper's model");
        let mut impulse = Speeds::zeros();
        for i in 0..6 {
            impulse[i] = 0.01;
        }
        let initial = hexapod.impulse_state(&impulse).expect("at equilibrium");
        let integrator = Rkmk4 { step_s };
        group.bench_function(format!("one step, {name}"), |b| {
            let mut state = initial;
            b.iter(|| {
                state = integrator
                    .step(black_box(&hexapod), black_box(&state))
                    .expect("a small motion");
            })
        });
        let options = SimulationOptions {
            step_s,
            duration_s: 1000.0 * step_s,
            sample_every: 10,
        };
        group.bench_function(format!("1000 steps watched, {name}"), |b| {
            b.iter(|| simulate(black_box(&hexapod), &initial, &options).expect("a small motion"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
