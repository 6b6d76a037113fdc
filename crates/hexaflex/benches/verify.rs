//! The cost of the verification: the whole `hexaflex verify` on the paper's case (six
//! impulses, simulation and identification of every output), its parts, and the convergence
//! study. Run with `cargo bench -p hexaflex --bench verify`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexaflex::identify::{IdentifyOptions, identify};
use hexaflex::sim::{Excitation, Integrator, SimSettings, simulate};
use hexaflex::verification::{CONVERGENCE_STEPS_PER_PERIOD, VerifySettings, convergence, verify};
use hexaflex::{LinearSystem, Model};
use nalgebra::DVector;

fn settings(integrator: Integrator) -> VerifySettings {
    VerifySettings {
        sim: SimSettings {
            integrator,
            ..SimSettings::default()
        },
        ..VerifySettings::default()
    }
}

fn bench(c: &mut Criterion) {
    let model = Model::athena();
    let system = LinearSystem::of_model(&model);
    for integrator in Integrator::ALL {
        let s = settings(integrator);
        c.bench_function(&format!("verify paper case ({integrator})"), |b| {
            b.iter(|| verify(black_box(&model), black_box(&s)).unwrap())
        });
    }
    let mut load = DVector::zeros(6);
    load[0] = 0.01;
    let impulse = Excitation::Impulse { load };
    for integrator in Integrator::ALL {
        let s = SimSettings {
            integrator,
            ..SimSettings::default()
        };
        c.bench_function(&format!("simulate one case ({integrator})"), |b| {
            b.iter(|| simulate(black_box(&system), black_box(&impulse), &s).unwrap())
        });
    }
    let series = simulate(&system, &impulse, &SimSettings::default()).unwrap();
    let x = series.displacements[0].clone();
    c.bench_function("identify one output (x under fx, 6648 samples)", |b| {
        b.iter(|| identify(black_box(&x), series.step_s, &IdentifyOptions::default()).unwrap())
    });
    let mut group = c.benchmark_group("slow");
    group.sample_size(10);
    group.bench_function("convergence study", |b| {
        b.iter(|| {
            convergence(
                black_box(&system),
                &VerifySettings::default(),
                &CONVERGENCE_STEPS_PER_PERIOD,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
