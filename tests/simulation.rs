//! The time simulation against the frequency domain and against the
//! conservation of energy.

use std::f64::consts::TAU;

use handarm::Params;
use handarm::physics::excitation::Excitation;
use handarm::physics::modal::undamped_modes;
use handarm::physics::model::Model;
use handarm::physics::network::Network;
use handarm::physics::network::dynamics::{Trajectory, simulate};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::simulate::SimOptions;

fn model(preset: &str) -> Model {
    Model::new(Params::preset(preset).expect("preset"))
}

/// The seed arm `model` as the network it runs as.
fn lin(model: &Model) -> Linear {
    Linear::new(&Network::seed(model.params(), None))
}

fn run(model: &Model, spec: &str, duration_s: f64, sample_hz: f64, linear: bool) -> Trajectory {
    let e = Excitation::parse(spec, duration_s).expect("spec");
    let opts = SimOptions {
        duration_s,
        sample_hz,
        linear,
        rtol: 1e-10,
    };
    simulate(&lin(model), &e, &opts).expect("simulation runs")
}

/// Largest deviation, over the last `window_s` of the run, of each
/// coordinate from the steady state Im(H X0 e^{iΩt}), relative to the
/// largest steady amplitude among the translations (θ3 scaled by L).
fn steady_state_error(model: &Model, tr: &Trajectory, amp_m: f64, hz: f64, window_s: f64) -> f64 {
    let frf = Harmonic::new(&lin(model)).at(hz).expect("response");
    let h = frf.point(0).h;
    let l = model.params().l;
    let theta_eq = model.params().theta_eq;
    let scale = (0..5)
        .map(|i| h[i].norm() * if i == 4 { l } else { 1.0 })
        .fold(0.0, f64::max)
        * amp_m;
    let t_end = *tr.t.last().expect("samples");
    let mut worst: f64 = 0.0;
    for (k, &t) in tr.t.iter().enumerate() {
        if t < t_end - window_s {
            continue;
        }
        let rot = num_complex::Complex64::from_polar(amp_m, TAU * hz * t);
        for i in 0..5 {
            let expect = (h[i] * rot).im;
            let got = tr.q[k][i] - if i == 4 { theta_eq } else { 0.0 };
            let w = if i == 4 { l } else { 1.0 };
            worst = worst.max((got - expect).abs() * w / scale);
        }
    }
    worst
}

#[test]
fn small_amplitude_nonlinear_motion_is_the_harmonic_steady_state() {
    let m = model("report");
    for hz in [16.0, 50.0, 120.0] {
        // The slowest excited decay is σ = −46.6 1/s: after 0.8 s the
        // transient is e^−37 of its start, far below the tolerance.
        let tr = run(&m, &format!("sine:amp=1e-5,hz={hz}"), 0.8, 4000.0, false);
        let err = steady_state_error(&m, &tr, 1e-5, hz, 0.1);
        // The nonlinear terms are of relative size θ-deviation ≈ 1e-5/0.3;
        // 1e-4 leaves margin yet fails for any wrong force term (which
        // changes the response by percents). Measured: 1.4e-5 at 16 Hz.
        eprintln!("{hz} Hz: small-amplitude relative error {err:.3e}");
        assert!(err < 1e-4, "{hz} Hz: relative error {err}");
    }
}

#[test]
fn linear_simulation_is_exactly_the_harmonic_steady_state() {
    let m = model("report");
    let tr = run(&m, "sine:amp=1e-3,hz=50", 0.8, 4000.0, true);
    let err = steady_state_error(&m, &tr, 1e-3, 50.0, 0.1);
    // Only the transient (e^−37) and the integrator's error remain.
    eprintln!("linear: relative error {err:.3e}");
    assert!(err < 1e-8, "relative error {err}");
}

#[test]
fn large_amplitude_shows_the_nonlinearity() {
    // At 3 cm the linear prediction is visibly off: the check above must not
    // pass merely because the two models are the same.
    let m = model("report");
    let tr = run(&m, "sine:amp=3e-2,hz=16", 0.8, 4000.0, false);
    let err = steady_state_error(&m, &tr, 3e-2, 16.0, 0.1);
    eprintln!("3 cm: relative error {err:.3e}");
    assert!(err > 1e-3, "relative error {err}");
}

#[test]
fn energy_account_closes() {
    let m = model("report");
    for spec in [
        "sine:amp=0.001,hz=50",
        "sines:amp=0.001/0.0005,hz=30/140,phase_deg=0/45",
        "chirp:amp=0.001,from=10,to=300",
        "step:amp=0.002,rise=0.01,at=0.05",
    ] {
        for linear in [false, true] {
            let tr = run(&m, spec, 0.5, 2000.0, linear);
            let w_in = tr.energy.input.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            assert!(w_in > 0.0, "{spec}: the handle did work");
            let worst = (0..tr.t.len())
                .map(|i| tr.energy.imbalance(i).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-6 * w_in,
                "{spec} linear={linear}: {worst} vs W_in {w_in}"
            );
        }
    }
}

#[test]
fn undamped_free_vibration_keeps_its_energy() {
    let m = model("undamped");
    for mode in 1..=5 {
        let tr = run(
            &m,
            &format!("free:mode={mode},amp=0.001"),
            0.5,
            2000.0,
            false,
        );
        let e0 = tr.energy.kinetic[0] + tr.energy.potential[0];
        assert!(e0 > 0.0);
        for i in 0..tr.t.len() {
            let e = tr.energy.kinetic[i] + tr.energy.potential[i];
            assert!(
                (e - e0).abs() < 1e-7 * e0,
                "mode {mode} t {}: {e} vs {e0}",
                tr.t[i]
            );
            assert_eq!(tr.energy.input[i], 0.0);
            assert!(tr.energy.dissipated[i].abs() < 1e-12 * e0);
        }
    }
}

#[test]
fn linear_free_vibration_is_the_mode_itself() {
    // q(t) = a φ cos(ω t) exactly for the undamped linear model.
    let m = model("undamped");
    let modes = undamped_modes(&m.linearise()).expect("solves");
    for (r, mode) in modes.iter().enumerate() {
        let tr = run(
            &m,
            &format!("free:mode={},amp=0.001", r + 1),
            0.1,
            5000.0,
            true,
        );
        let q0: Vec<f64> = (0..5)
            .map(|i| tr.q[0][i] - if i == 4 { m.params().theta_eq } else { 0.0 })
            .collect();
        let a = m.peak_point_displacement(&mode.shape);
        assert!(
            (0.001 / a * mode.shape - nalgebra::Vector5::from_column_slice(&q0)).norm() < 1e-15
        );
        for (k, t) in tr.t.iter().enumerate() {
            let c = (mode.omega_rad_s * t).cos();
            for i in 0..5 {
                let got = tr.q[k][i] - if i == 4 { m.params().theta_eq } else { 0.0 };
                assert!(
                    (got - q0[i] * c).abs() < 1e-8 * 0.001 * 8.0,
                    "mode {} t {t} coord {i}",
                    r + 1
                );
            }
        }
    }
}

#[test]
fn recorded_excitation_matches_the_equivalent_sine() {
    // A 50 Hz cosine sampled at 20 kHz over 15 whole periods, written as a
    // recording: at rest at both ends, as the recording's clamped spline
    // is, and in between accurate to ~ (2π·50/20000)⁴/384 relative, so both
    // runs agree.
    let dir = std::env::temp_dir().join(format!("handarm-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("rec.csv");
    let mut text = String::from("time_s,displacement_m\n");
    for k in 0..=6000 {
        let t = k as f64 / 20000.0;
        text += &format!("{t},{}\n", 1e-3 * (TAU * 50.0 * t).cos());
    }
    std::fs::write(&path, text).expect("write");
    let m = model("report");
    let rec = run(
        &m,
        &format!("csv:path={}", path.display()),
        0.3,
        1000.0,
        false,
    );
    let sine = run(&m, "sine:amp=0.001,hz=50,phase_deg=90", 0.3, 1000.0, false);
    for k in 0..rec.t.len() {
        for i in 0..4 {
            assert!(
                (rec.q[k][i] - sine.q[k][i]).abs() < 1e-8,
                "t {} coord {i}",
                rec.t[k]
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
