//! Benchmarks of the physics hot paths: modal analysis, a 2000-point
//! frequency sweep, and one second of nonlinear simulation.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use handarm::physics::excitation::Excitation;
use handarm::physics::response::{Harmonic, log_spaced};
use handarm::physics::simulate::{SimOptions, simulate};
use handarm::{Model, Modes, Params};

fn report() -> Model {
    Model::new(Params::preset("report").expect("report preset"))
}

fn modal(c: &mut Criterion) {
    let model = report();
    c.bench_function("modes/report (linearise + undamped + damped)", |b| {
        b.iter(|| Modes::of(&black_box(&model).linearise()))
    });
}

fn frf(c: &mut Criterion) {
    let model = report();
    let hz = log_spaced(1.0, 1000.0, 2000).expect("grid");
    c.bench_function("frf/2000 points 1-1000 Hz", |b| {
        b.iter(|| Harmonic::new(black_box(&model)).sweep(black_box(&hz)))
    });
}

fn simulation(c: &mut Criterion) {
    let model = report();
    let e = Excitation::parse("sine:amp=0.001,hz=50", 1.0).expect("spec");
    let opts = SimOptions {
        duration_s: 1.0,
        sample_hz: 1000.0,
        linear: false,
        rtol: 1e-9,
    };
    let mut group = c.benchmark_group("simulate");
    group.sample_size(20);
    group.bench_function("nonlinear 1 s, 50 Hz 1 mm sine, rtol 1e-9", |b| {
        b.iter(|| simulate(black_box(&model), &e, &opts))
    });
    group.finish();
}

criterion_group!(benches, modal, frf, simulation);
criterion_main!(benches);
