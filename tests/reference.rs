//! The `report` preset against the report's printed frequencies, eigenvalues
//! and undamped mode shapes (src/model.md, "The reference parameter set
//! report"), to the printed digits, through one table helper: a preset in, a
//! fixed-precision table out, compared with the stored expectation.

use handarm::Params;
use handarm::physics::modal::ChainModes;
use handarm::physics::model::Model;

fn modes(preset: &str) -> ChainModes {
    let model = Model::new(Params::preset(preset).expect("preset"));
    ChainModes::of(&model.linearise()).expect("solves")
}

/// Fixed-precision text that never prints "-0.0000".
fn fixed(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

/// The report's tables: frequencies and eigenvalues in 10³ rad/s with four
/// decimals, shapes and damping ratios with four decimals.
fn table(preset: &str) -> String {
    let modes = modes(preset);
    let mut out = String::new();
    for (r, m) in modes.undamped.iter().enumerate() {
        let shape: Vec<String> = m.shape.iter().map(|x| fixed(*x, 4)).collect();
        out += &format!(
            "undamped {} w {}e3 phi [{}]\n",
            r + 1,
            fixed(m.omega_rad_s / 1e3, 4),
            shape.join(", ")
        );
    }
    for (r, d) in modes.damped.iter().enumerate() {
        let zeta = d.zeta.map_or("none".to_owned(), |z| fixed(z, 4));
        out += &format!(
            "damped {} lambda {}e3 +- {}e3i zeta {}\n",
            r + 1,
            fixed(d.lambda.re / 1e3, 4),
            fixed(d.lambda.im / 1e3, 4),
            zeta
        );
    }
    out
}

fn check(preset: &str, expect: &str) {
    let got = table(preset);
    assert_eq!(got.trim(), expect.trim(), "\n--- got ---\n{got}");
}

#[test]
fn report_preset_reproduces_the_report() {
    // Every ω and λ, mode 2's shape, and the first four components of every
    // mode are the report's to the digit; ζ = −σ/|λ| follows from its λ
    // (its printed ratios are wrong: src/model.md, "Errata in the report").
    // The θ3 components are this program's output (and scipy's, below).
    //
    // Mode 1's θ3 component: the report prints 2.1934, the preset's values
    // give 2.19319 (scipy.linalg.eigh on the same M and K: 2.193187511);
    // modes 3 to 5 differ from its print by one unit in the last digit too.
    // The direction differs by 1e-4 relative, what rounding the
    // reconstructed parameters to 4–5 digits leaves; see
    // `mode_one_rotation_is_within_the_reconstruction_error` for the
    // bound.
    check(
        "report",
        "
undamped 1 w 0.1043e3 phi [0.0790, 0.7159, 0.7252, 0.0000, 2.1932]
undamped 2 w 0.1384e3 phi [0.0000, 0.0000, 0.0000, 0.6901, 0.0000]
undamped 3 w 0.6627e3 phi [1.4078, -0.0106, -0.0667, 0.0000, -0.0096]
undamped 4 w 0.7703e3 phi [-0.1082, 0.3542, -0.2088, 0.0000, 2.1563]
undamped 5 w 1.3913e3 phi [0.0101, -0.3205, 1.3915, 0.0000, 7.2829]
damped 1 lambda -0.0466e3 +- 0.0969e3i zeta 0.4333
damped 2 lambda -0.0119e3 +- 0.1379e3i zeta 0.0860
damped 3 lambda -0.2029e3 +- 0.6218e3i zeta 0.3102
damped 4 lambda -0.1493e3 +- 0.7706e3i zeta 0.1902
damped 5 lambda -1.0902e3 +- 0.7818e3i zeta 0.8126
",
    );
}

#[test]
fn mode_one_rotation_is_within_the_reconstruction_error() {
    let phi = modes("report").undamped[0].shape;
    // 3e-4 absolute on 2.19: the 1e-4 relative disagreement described above,
    // with margin; a formula error (a wrong Lg, a swapped term) moves it by
    // more: Lg 1 % off moves it by 0.006, J3g 1 % off by 0.0007.
    assert!((phi[4] - 2.1934).abs() < 3e-4, "{}", phi[4]);
}

#[test]
fn agrees_with_an_independent_solver_to_many_digits() {
    // numpy/scipy 2.x on the same matrices (scipy.linalg.eigh(K, M) and
    // numpy.linalg.eigvals of the state matrix), printed to 12 digits.
    let modes = modes("report");
    let omega = [
        104.29822028,
        138.40072942,
        662.70700107,
        770.3005269,
        1391.26356917,
    ];
    for (m, w) in modes.undamped.iter().zip(omega) {
        assert!(
            (m.omega_rad_s - w).abs() < 1e-8 * w,
            "{} vs {w}",
            m.omega_rad_s
        );
    }
    let phi5 = [
        1.010640952818e-02,
        -3.204638577365e-01,
        1.391489264241e+00,
        0.0,
        7.282867926218e+00,
    ];
    for (a, b) in modes.undamped[4].shape.iter().zip(phi5) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let lambda = [
        (-46.600312986893385, 96.93232235426551, 0.43328110466361514),
        (-11.900000000000023, 137.88818624074324, 0.0859822057992709),
        (-202.88326709696517, 621.7755265651214, 0.31020077784498773),
        (-149.30374672829223, 770.6043271672378, 0.19021165454877378),
        (-1090.2128586558383, 781.8153969541926, 0.812641972562811),
    ];
    for (d, (re, im, zeta)) in modes.damped.iter().zip(lambda) {
        assert!(
            (d.lambda.re - re).abs() < 1e-9 * d.omega_n_rad_s,
            "{} vs {re}",
            d.lambda.re
        );
        assert!(
            (d.lambda.im - im).abs() < 1e-9 * d.omega_n_rad_s,
            "{} vs {im}",
            d.lambda.im
        );
        assert!((d.zeta.expect("underdamped") - zeta).abs() < 1e-10);
    }
}
