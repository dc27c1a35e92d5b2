//! Benchmarks of the physics hot paths: the modes and a 2000-point
//! frequency response of the seed arm, ISO 10068 model 2 and
//! `report-fingers` (`modes/NAME`, `frf/NAME`), a 100-step parameter
//! sweep of the modes, one second of nonlinear simulation, a glove, and
//! fits.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use handarm::physics::excitation::Excitation;
use handarm::physics::fit::{FitModel, FitOptions, FreeParam, Target, fit};
use handarm::physics::iso10819::{self, GloveFit, GloveKey};
use handarm::physics::modal::network_modes;
use handarm::physics::network::Network;
use handarm::physics::network::builtin;
use handarm::physics::network::dynamics::simulate;
use handarm::physics::network::glove::{DEFAULT_ADAPTER_KG, Glove};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::response::log_spaced;
use handarm::physics::simulate::SimOptions;
use handarm::physics::sweep::{sweep_modes, sweep_values};

/// The seed arm's report preset as the network it runs as.
fn report() -> Network {
    builtin::load("report").expect("built-in").network("report")
}

/// The models of the modal and response benchmarks: the seed arm
/// (`report`), ISO 10068 model 2 (zh) and `report-fingers`, with the
/// benchmarks' names for them.
const MODELS: [(&str, &str); 3] = [
    ("seed-arm", "report"),
    ("model2", "iso10068-c2-zh"),
    ("report-fingers", "report-fingers"),
];

/// The modes (linearisation included) of each model by the one modal
/// entry point (the seed arm's by its chain underneath).
fn modal(c: &mut Criterion) {
    for (bench, name) in MODELS {
        let network = builtin::load(name).expect("built-in").network(name);
        c.bench_function(&format!("modes/{bench}"), |b| {
            b.iter(|| network_modes(&Linear::new(black_box(&network))))
        });
    }
}

/// The response at 2000 log-spaced frequencies, 1 to 1000 Hz, of each
/// model, by the one harmonic-response path.
fn frf(c: &mut Criterion) {
    let hz = log_spaced(1.0, 1000.0, 2000).expect("grid");
    for (bench, name) in MODELS {
        let lin = Linear::new(&builtin::load(name).expect("built-in").network(name));
        c.bench_function(&format!("frf/{bench}"), |b| {
            b.iter(|| Harmonic::new(black_box(&lin)).sweep(black_box(&hz)))
        });
    }
}

/// One glove evaluation on model 2: the glove put on and its TR in all
/// 18 bands (ISO 10819).
fn glove(c: &mut Criterion) {
    let network = builtin::load("iso10068-c2-zh")
        .expect("built-in")
        .network("iso10068-c2-zh");
    let glove = Glove::new(30000.0, 20.0, DEFAULT_ADAPTER_KG).expect("valid");
    c.bench_function("glove/iso10068-c2-zh 18 bands", |b| {
        b.iter(|| {
            let gloved = glove.apply(black_box(&network)).expect("gloved");
            iso10819::transmissibility(&gloved).expect("solves")
        })
    });
}

/// A glove identified from its own TR in the 18 bands on model 2 (k and c
/// free, the default six starts).
fn glove_fit(c: &mut Criterion) {
    let bare = builtin::load("iso10068-c2-zh")
        .expect("built-in")
        .network("iso10068-c2-zh");
    let truth = Glove::new(40000.0, 35.0, DEFAULT_ADAPTER_KG).expect("valid");
    let t = iso10819::transmissibility(&truth.apply(&bare).expect("gloved")).expect("solves");
    let target = Target::modulus(
        iso10819::BANDS_HZ.to_vec(),
        &t.branches[0].tr,
        vec![1.0; iso10819::BANDS_HZ.len()],
    );
    let start = GloveFit {
        bare,
        glove: Glove::new(10000.0, 10.0, DEFAULT_ADAPTER_KG).expect("valid"),
    };
    let free: Vec<FreeParam<GloveKey>> = [GloveKey::K, GloveKey::C]
        .into_iter()
        .map(|k| FreeParam::around_in(k, start.value(k), start.key_range(k)))
        .collect();
    let opts = FitOptions::default();
    c.bench_function("glove fit/iso10068-c2-zh k, c", |b| {
        b.iter(|| fit(black_box(&start), &target, &free, &opts, |_| true))
    });
}

/// The modes of the report arm at 100 values of k1 (log-spaced, 1e4 to
/// 1e6 N/m), tracked: what a sweep figure or table costs.
fn parameter_sweep(c: &mut Criterion) {
    let base = report();
    let key = base.key("k1").expect("the seed's alias");
    let values = sweep_values("handle-palm.k", 1e4, 1e6, 100, true).expect("range");
    let mut group = c.benchmark_group("sweep");
    group.sample_size(20);
    group.bench_function("modes at 100 values of k1", |b| {
        b.iter(|| sweep_modes(black_box(&base), key, black_box(&values)))
    });
    group.finish();
}

fn simulation(c: &mut Criterion) {
    let lin = Linear::new(&report());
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
        b.iter(|| simulate(black_box(&lin), &e, &opts))
    });
    group.finish();
}

/// Four parameters (k1, c1, m1, c2) of the report arm fitted to the
/// impedance of another arm at 40 log-spaced points, 10–500 Hz, from the
/// report values, one start (what each start of `fit` costs).
fn identification(c: &mut Criterion) {
    let start = report();
    let keys: Vec<_> = ["k1", "c1", "m1", "c2"]
        .map(|k| start.key(k).expect("the seed's alias"))
        .into();
    let hidden = start
        .with_all(&[
            (keys[0], 1.4e5),
            (keys[1], 55.0),
            (keys[2], 0.32),
            (keys[3], 240.0),
        ])
        .expect("valid");
    let h = Harmonic::new(&Linear::new(&hidden));
    let hz = log_spaced(10.0, 500.0, 40).expect("grid");
    let z = h.sweep(&hz).expect("response").impedance().to_vec();
    let target = Target {
        ln_abs: z.iter().map(|z| z.norm().ln()).collect(),
        phase_rad: z.iter().map(|z| z.arg()).collect(),
        weight: vec![1.0; hz.len()],
        hz,
        match_phase: true,
    };
    let free: Vec<_> = (keys.iter())
        .map(|&k| FreeParam::around_in(k, start.value(k), start.key_range(k)))
        .collect();
    let mut group = c.benchmark_group("fit");
    for starts in [1, FitOptions::default().starts] {
        let opts = FitOptions {
            starts,
            ..FitOptions::default()
        };
        group.bench_function(format!("4 parameters, 40 points, {starts} start(s)"), |b| {
            b.iter(|| fit(black_box(&start), &target, &free, &opts, |_| true))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    modal,
    glove,
    glove_fit,
    frf,
    parameter_sweep,
    simulation,
    identification
);
criterion_main!(benches);
