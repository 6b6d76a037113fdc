//! How fast the model evaluates: geometry and `K` assembly, the modal solution, one Monte Carlo
//! sample, and Monte Carlo throughput on all cores. Run with `cargo bench -p hexaflex`; the
//! README reports the numbers with the machine they were measured on.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use hexaflex::fast::batch_eigen::symmetric_eigen_batch;
use hexaflex::fast::{FastModel, LANES};
use hexaflex::geometry::{Geometry, SixThree};
use hexaflex::math::to_dynamic;
use hexaflex::model::{Distribution, Tolerances};
use hexaflex::modes::Modes;
use hexaflex::stiffness::hexapod_stiffness;
use hexaflex::uncertainty::{MonteCarlo, RunOptions};
use hexaflex::{Analysis, Model};
use nalgebra::{Matrix6, SymmetricEigen};

/// The tolerances of `examples/athena.toml`.
fn tolerances() -> Tolerances {
    Tolerances::from_values([0.02, 1e-4, 1e-4, 0.01, 0.002, 1e-3], Distribution::Normal)
}

fn assembly(c: &mut Criterion) {
    let model = Model::athena();
    let params = SixThree {
        platform_radius_m: 1.2,
        base_radius_m: 1.32,
        base_angle_rad: 26f64.to_radians(),
        leg_length_m: 0.685,
    };
    let k = model.axial_stiffnesses_n_per_m();
    let mut g = c.benchmark_group("geometry_and_stiffness");
    g.bench_function("six_three_geometry_then_K_paper_route", |b| {
        b.iter(|| {
            let geometry = Geometry::try_six_three(black_box(params)).unwrap();
            hexapod_stiffness(&geometry, &k, &model.reference_m)
        })
    });
    g.bench_function("K_closed_form_sum_k_JtJ", |b| {
        b.iter(|| {
            let o = black_box(model.reference_m);
            let mut m = Matrix6::zeros();
            for (leg, &k) in model.geometry.legs().iter().zip(&k) {
                let j = hexaflex::leg::jacobian_row(leg, &o);
                m += k * j * j.transpose();
            }
            m
        })
    });
    g.finish();
}

fn modal(c: &mut Criterion) {
    let model = Model::athena();
    let (k, m) = (model.stiffness().matrix, model.mass_matrix());
    let (kd, md) = (to_dynamic(&k), to_dynamic(&m));
    let l = m.cholesky().unwrap().l().try_inverse().unwrap();
    let a = l * k * l.transpose();
    let batch = [a; LANES];
    let mut g = c.benchmark_group("modal_solution");
    g.bench_function("modes_try_new_general_path", |b| {
        b.iter(|| Modes::try_new(black_box(&kd), black_box(&md)).unwrap())
    });
    g.bench_function("nalgebra_symmetric_eigen_matrix6", |b| {
        b.iter(|| SymmetricEigen::new(black_box(a)))
    });
    g.throughput(Throughput::Elements(LANES as u64));
    g.bench_function("batched_jacobi_8_dense_matrices", |b| {
        b.iter(|| symmetric_eigen_batch(hexaflex::fast::Backend::detect(), black_box(&batch)))
    });
    g.finish();
    let mut g = c.benchmark_group("core_analysis");
    g.bench_function("analysis_try_new_paper_case", |b| {
        b.iter(|| Analysis::try_new(black_box(&model), 0.01).unwrap())
    });
    g.finish();
}

/// The paper's case with its legs as clamped Timoshenko beams (`fast::full`'s kernel), with
/// the same tolerances as the axial case.
fn beam_legs() -> MonteCarlo {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/athena_clamped_beams.toml"
    ))
    .unwrap();
    let beams = Model::from_toml_str(&text).unwrap().0;
    MonteCarlo::try_new(&beams, tolerances(), 1).unwrap()
}

fn monte_carlo(c: &mut Criterion) {
    let model = Model::athena();
    let mc = MonteCarlo::try_new(&model, tolerances(), 1).unwrap();
    let beams = beam_legs();
    let fast = FastModel::try_new(&model).unwrap();
    let mut g = c.benchmark_group("monte_carlo");
    g.throughput(Throughput::Elements(1));
    let mut index = 0u64;
    g.bench_function("one_sample_alone", |b| {
        b.iter(|| {
            index += 1;
            mc.sample(black_box(index))
        })
    });
    g.throughput(Throughput::Elements(LANES as u64));
    g.bench_function("one_batch_of_8_samples_draw_and_solve", |b| {
        let mut start = 0u64;
        b.iter_batched(
            || {
                start += LANES as u64;
                start
            },
            |first| {
                let parts: Vec<_> = (0..LANES as u64)
                    .map(|i| mc.sampler().draw(first + i).0)
                    .collect();
                let lanes = std::array::from_fn(|l| Some(&parts[l]));
                fast.solve_lanes(lanes)
            },
            BatchSize::SmallInput,
        )
    });
    for (name, mc) in [
        ("one_batch_of_8_samples_run_axial_legs", &mc),
        ("one_batch_of_8_samples_run_beam_legs", &beams),
    ] {
        let mut start = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                start += LANES as u64;
                let fast = mc.fast_model().expect("a fixed base");
                let parts: Vec<_> = (0..LANES as u64)
                    .map(|i| mc.sampler().draw(start + i).0)
                    .collect();
                fast.solve_lanes(std::array::from_fn(|l| Some(&parts[l])))
            })
        });
    }
    g.finish();
    let samples = 1u64 << 20;
    let mut g = c.benchmark_group("monte_carlo_throughput");
    g.throughput(Throughput::Elements(samples));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    for (mc, threads, name) in [
        (&mc, None, "all_cores"),
        (&mc, Some(1), "1_thread"),
        (&beams, None, "beam_legs_all_cores"),
        (&beams, Some(1), "beam_legs_1_thread"),
    ] {
        let options = RunOptions {
            samples,
            threads,
            percentiles: vec![1.0, 5.0, 50.0, 95.0, 99.0],
            keep_samples: false,
            keep_frequencies: false,
            max_table_samples: hexaflex::uncertainty::DEFAULT_MAX_TABLE_SAMPLES,
        };
        g.bench_function(name, |b| {
            b.iter(|| mc.run(&options, &|_| {}, &mut |_| Ok(())).unwrap())
        });
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = assembly, modal, monte_carlo
}
criterion_main!(benches);
