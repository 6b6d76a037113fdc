//! The whole `hexaflex validate` pipeline on the paper's case (target: under 10 s on the
//! project's 2-core machine), and its parts: one massless impulse case, one massive one, the
//! linearisation.

use criterion::{Criterion, criterion_group, criterion_main};
use hexaflex::Model;
use hexaflex::multibody::strut::with_leg_mass_ratio;
use hexaflex::multibody::{Hexapod, linearize};
use hexaflex::validation::{ValidateSettings, run_impulse, run_parameters, validate};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::athena();
    let mut group = c.benchmark_group("validate");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(60));
    group.bench_function("whole command, paper case", |b| {
        b.iter(|| validate(black_box(&model), &ValidateSettings::default()).unwrap())
    });
    let settings = ValidateSettings::default();
    let run = run_parameters(&settings, 399.7358, 120.2847).unwrap();
    for (name, m) in [
        ("one case, massless struts", model.clone()),
        (
            "one case, 1% struts",
            with_leg_mass_ratio(&model, 0.01).unwrap(),
        ),
    ] {
        let hexapod = Hexapod::try_new(&m).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| {
                run_impulse(black_box(&hexapod), &[0.01, 0.0, 0.0, 0.0, 0.0, 0.0], &run).unwrap()
            })
        });
    }
    let hexapod = Hexapod::try_new(&with_leg_mass_ratio(&model, 0.01).unwrap()).unwrap();
    group.bench_function("linearisation, 1% struts", |b| {
        b.iter(|| linearize(black_box(&hexapod)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
