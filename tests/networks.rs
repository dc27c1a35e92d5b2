//! Models as data: the network solvers against closed forms written here,
//! the energy balance on every built-in model, the seed arm as a network,
//! the `report-fingers` collapse, and every refusal of the model file with
//! its message.

use std::f64::consts::TAU;

use handarm::physics::modal::{ChainModes, network_modes};
use handarm::physics::model::Model;
use handarm::physics::network::builtin::{self, Preset, all_presets};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::network::{Network, NetworkError};
use handarm::physics::params::Params;
use handarm::physics::response::{ChainResponse, PowerBasis};
use num_complex::Complex64;

fn network(preset: &str) -> Network {
    builtin::load(preset).expect("built-in").network(preset)
}

fn value(n: &Network, key: &str) -> f64 {
    n.get(n.key(key).unwrap_or_else(|| panic!("{key}")))
}

/// ISO 10068 model 2 solved by hand: two equations, Cramer's rule.
fn model2_closed_form(n: &Network, hz: f64) -> (Complex64, [Complex64; 2]) {
    let w = TAU * hz;
    let z = |k: &str, c: &str| Complex64::new(value(n, k), w * value(n, c));
    let (m1, m2) = (value(n, "hand.mass"), value(n, "fingers.mass"));
    let (m3, m4) = (value(n, "palm-skin.mass"), value(n, "finger-skin.mass"));
    let tie = z("tie.k", "tie.c");
    let link = z("finger-link.k", "finger-link.c");
    let palm = z("palm-contact.k", "palm-contact.c");
    let finger = z("finger-contact.k", "finger-contact.c");
    // m1 x1'' = −tie x1 + palm (x0 − x1) + link (x2 − x1)
    // m2 x2'' = finger (x0 − x2) − link (x2 − x1), per unit x0.
    let a11 = tie + palm + link - w * w * m1;
    let a12 = -link;
    let a22 = finger + link - w * w * m2;
    let det = a11 * a22 - a12 * a12;
    let h1 = (palm * a22 - a12 * finger) / det;
    let h2 = (a11 * finger - a12 * palm) / det;
    let i_w = Complex64::new(0.0, w);
    let palm_share = (palm * (1.0 - h1) - w * w * m3) / i_w;
    let finger_share = (finger * (1.0 - h2) - w * w * m4) / i_w;
    (palm_share + finger_share, [palm_share, finger_share])
}

#[test]
fn model_2_impedance_and_shares_match_the_closed_form() {
    for preset in ["iso10068-c2-xh", "iso10068-c2-yh", "iso10068-c2-zh"] {
        let n = network(preset);
        let lin = Linear::new(&n);
        let harmonic = Harmonic::new(&lin);
        let palm = lin.group_index("palm");
        let fingers = lin.group_index("fingers");
        let arm = lin.group_index("arm");
        for hz in [6.3, 10.0, 31.5, 100.0, 250.0, 500.0, 1250.0] {
            let frf = harmonic.at(hz).expect("solves");
            let p = frf.point(0);
            let (z, [zp, zf]) = model2_closed_form(&n, hz);
            let rel = |a: Complex64, b: Complex64| (a - b).norm() / b.norm();
            assert!(
                rel(p.impedance, z) < 1e-12,
                "{preset} {hz} Hz: {} vs {z}",
                p.impedance
            );
            assert!(
                rel(p.share[palm], zp) < 1e-12,
                "{preset} {hz} Hz palm share"
            );
            assert!(
                rel(p.share[fingers], zf) < 1e-12,
                "{preset} {hz} Hz finger share"
            );
            assert_eq!(
                p.share[arm],
                Complex64::new(0.0, 0.0),
                "the tie does not touch the handle"
            );
            // The handle force from the stretches, apart from the shares.
            let w = TAU * hz;
            assert_eq!(
                lin.stretches.len(),
                p.stretches().len(),
                "{preset}: a stretch per element"
            );
            let force: Complex64 = lin
                .stretches
                .iter()
                .zip(p.stretches())
                .filter(|(s, _)| s.handle != 0.0)
                .map(|(s, d)| Complex64::new(s.k, w * s.c) * d * s.handle)
                .sum::<Complex64>()
                - w * w * lin.rigid.iter().map(|(_, m)| m).sum::<f64>();
            let z_force = force / Complex64::new(0.0, w);
            assert!(
                rel(z_force, p.impedance) < 1e-12,
                "{z_force} vs {}",
                p.impedance
            );
        }
    }
}

#[test]
fn model_2_undamped_frequencies_with_the_handle_held() {
    for preset in ["iso10068-c2-xh", "iso10068-c2-yh", "iso10068-c2-zh"] {
        let n = network(preset);
        let (m1, m2) = (value(&n, "hand.mass"), value(&n, "fingers.mass"));
        let (k1, k2) = (value(&n, "tie.k"), value(&n, "finger-link.k"));
        let (k3, k4) = (value(&n, "palm-contact.k"), value(&n, "finger-contact.k"));
        // det([[k1+k2+k3 − σ m1, −k2], [−k2, k2+k4 − σ m2]]) = 0.
        let (a, d) = (k1 + k2 + k3, k2 + k4);
        let b = -(a * m2 + d * m1);
        let c = a * d - k2 * k2;
        let disc = (b * b - 4.0 * m1 * m2 * c).sqrt();
        // The smaller root without cancellation: c / (m1 m2 σ_big).
        let big = (-b + disc) / (2.0 * m1 * m2);
        let small = c / (m1 * m2 * big);
        let modes = network_modes(&Linear::new(&n)).expect("solves");
        assert_eq!(modes.undamped.len(), 2);
        for (m, sigma) in modes.undamped.iter().zip([small, big]) {
            let rel = (m.omega_rad_s - sigma.sqrt()).abs() / sigma.sqrt();
            assert!(
                rel < 1e-13,
                "{preset}: {} vs {}",
                m.omega_rad_s,
                sigma.sqrt()
            );
        }
        let roots: usize = modes
            .damped
            .iter()
            .map(|d| if d.is_real() { 1 } else { 2 })
            .sum();
        assert_eq!(roots, 4, "{preset}: det(λ²M + λC + K) has degree 4");
    }
}

#[test]
fn element_power_sums_to_the_power_put_in_at_the_handle_on_every_model() {
    for preset in all_presets() {
        let lin = Linear::new(&network(preset));
        let harmonic = Harmonic::new(&lin);
        for hz in [2.0, 16.0, 63.0, 200.0, 800.0] {
            let frf = harmonic.at(hz).expect("solves");
            let p = frf.point(0);
            for basis in PowerBasis::ALL {
                let elements: f64 = p.element_power_per(basis).iter().sum();
                let handle = p.absorbed_power_per(basis);
                assert!(
                    (elements - handle).abs() <= 1e-11 * handle.abs(),
                    "{preset} {hz} Hz: Σ element {elements} vs ½ Re(F v̄) {handle}"
                );
                let groups: f64 = p.group_power_per(basis).iter().sum();
                assert!((groups - elements).abs() <= 1e-12 * elements);
            }
        }
    }
}

/// The seed's damper power per unit handle velocity from its
/// transmissibilities `h` at `hz` (`model.md`): ½ c Ω² |Δ|² at X0 = 1/Ω,
/// Δ the stretches of c1, c2, c3 (palm, forearm, elbow), c4, c5 (the
/// shoulder's x and y: the elbow and the lever L on θ3) and ct3 (θ3).
fn seed_damper_power_per_velocity(
    p: &Params,
    h: &nalgebra::Vector5<Complex64>,
    hz: f64,
) -> Vec<f64> {
    let (s, c) = p.theta_eq.sin_cos();
    let stretch = [
        Complex64::new(1.0, 0.0) - h[0],
        h[0] - h[1],
        h[1] - h[2],
        h[2] - h[4] * p.l * s,
        h[3] + h[4] * p.l * c,
        h[4],
    ];
    let w = TAU * hz;
    let x0 = 1.0 / w;
    (stretch.iter().zip(p.dampings()))
        .map(|(d, c)| 0.5 * c * w * w * d.norm_sqr() * x0 * x0)
        .collect()
}

#[test]
fn the_seed_arm_as_a_network_has_the_seeds_response() {
    // Harmonic takes the seed's chain for the coordinates (the
    // elimination is held to it in network/response.rs); what is checked
    // here is the network's own part: the permutation, the stretches, the
    // shares that sum to the impedance and the power per element, against
    // the seed's formulas.
    for preset in ["report", "undamped", "iso10068-zh"] {
        let p = Params::preset(preset).expect("preset");
        let seed = ChainResponse::new(&Model::new(p));
        let net = Harmonic::new(&Linear::new(&Network::seed(&p, None)));
        for hz in [3.0, 22.0, 110.0, 480.0, 1000.0] {
            let (a, frf) = (seed.at(hz).expect("seed"), net.at(hz).expect("network"));
            let b = frf.point(0);
            let rel = (a.impedance - b.impedance).norm() / a.impedance.norm();
            assert!(
                rel < 1e-12,
                "{preset} {hz} Hz: {} vs {}",
                a.impedance,
                b.impedance
            );
            for i in 0..5 {
                assert!((a.h[i] - b.h[i]).norm() < 1e-12 * (1.0 + a.h[i].norm()));
            }
            let (pa, pb) = (
                seed_damper_power_per_velocity(&p, &a.h, hz),
                b.element_power_per(PowerBasis::Velocity),
            );
            // The seed's order c1, c2, c3 (elements), c4, c5, ct3 (link).
            assert_eq!(pa.len(), 6, "{preset}: the seed's six dampers");
            assert_eq!(pb.len(), pa.len(), "{preset}: a damper per element");
            for (x, y) in pa.iter().zip(&pb) {
                assert!(
                    (x - y).abs() <= 1e-11 * pa.iter().sum::<f64>(),
                    "{x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn a_seed_arm_model_file_is_recognised_and_keeps_its_digits() {
    let report = Params::preset("report").expect("report");
    let text = builtin::show("report").expect("shows");
    let back = Network::from_toml_str(&text, "report.toml").expect("reads");
    assert_eq!(back.as_seed(), Some(report));
    // The seed's flat keys are aliases on it.
    let k1 = back.key("k1").expect("alias");
    assert_eq!(back.key_name(k1), "handle-palm.k");
    assert_eq!(
        back.with_setting("m3", 2.5, "--set")
            .expect("valid")
            .as_seed()
            .map(|p| p.m3),
        Some(2.5)
    );
    // Elements written the other way round and in another order: still the seed.
    let swapped = text
        .replace(
            "between = [\"handle\", \"palm\"]",
            "between = [\"palm\", \"handle\"]",
        )
        .replace("name = \"forearm-elbow\"", "name = \"elbow\"");
    let n = Network::from_toml_str(&swapped, "swapped.toml").expect("reads");
    assert_eq!(n.as_seed(), Some(report));
}

#[test]
fn report_fingers_without_its_finger_elements_is_the_report_arm() {
    let fingers = network("report-fingers");
    let mut without = fingers.clone();
    for key in [
        "finger-contact.k",
        "finger-contact.c",
        "finger-link.k",
        "finger-link.c",
    ] {
        without = without
            .with_setting(key, 0.0, "test")
            .expect("0 removes an element");
    }
    let report = Params::preset("report").expect("report");
    // The response: the fingers, held by nothing, carry nothing.
    let seed = ChainResponse::new(&Model::new(report));
    let net = Harmonic::new(&Linear::new(&without));
    for hz in [5.0, 40.0, 300.0] {
        let (a, b) = (seed.at(hz).expect("seed"), net.at(hz));
        // The free fingers make K − Ω²M + iΩC singular only at Ω = 0.
        let b = b.expect("solves at Ω > 0").impedance()[0];
        assert!((a.impedance - b).norm() < 1e-12 * a.impedance.norm());
    }
    // The modes: the report arm's, and the fingers free (a double zero:
    // no spring and no damper holds them).
    let seed_modes = ChainModes::of(&Model::new(report).linearise()).expect("seed");
    let modes = network_modes(&Linear::new(&without)).expect("solves");
    assert_eq!(modes.undamped.iter().filter(|m| m.rigid_body).count(), 1);
    let elastic: Vec<f64> = modes
        .undamped
        .iter()
        .filter(|m| !m.rigid_body)
        .map(|m| m.omega_rad_s)
        .collect();
    assert_eq!(
        elastic.len(),
        seed_modes.undamped.len(),
        "an elastic mode per mode of the seed arm"
    );
    for (a, b) in seed_modes.undamped.iter().zip(&elastic) {
        assert!(
            (a.omega_rad_s - b).abs() < 1e-13 * a.omega_rad_s,
            "{} vs {b}",
            a.omega_rad_s
        );
    }
    assert_eq!(modes.damped.iter().filter(|d| d.rigid_body).count(), 2);
    // And without the fingers at all, the seed arm to every digit.
    let text = fingers.to_toml();
    let cut = text[..text.find("[[body]]\nname = \"fingers\"").expect("fingers")].to_owned()
        + &text[text.find("[[link]]").expect("link")
            ..text
                .find("[[element]]\nname = \"finger-contact\"")
                .expect("contact")];
    let seed_again = Network::from_toml_str(&cut, "cut.toml").expect("reads");
    assert_eq!(seed_again.as_seed(), Some(report));
}

fn refused(text: &str) -> String {
    match Network::from_toml_str(text, "m.toml") {
        Ok(n) => panic!("expected a refusal, got {n:?}"),
        Err(e) => e.to_string(),
    }
}

const TWO: &str = "[[body]]\nname = \"a\"\nmass = 1.0\n[[body]]\nname = \"b\"\nmass = 0.5\n";

#[test]
fn every_rule_is_refused_with_file_line_key_value_and_rule() {
    let contact = "[[element]]\nbetween = [\"handle\", \"a\"]\nk = 1000.0\n";
    let link_ab = "[[element]]\nbetween = [\"a\", \"b\"]\nk = 10.0\n";
    let ok = format!("{TWO}{contact}{link_ab}");
    assert!(Network::from_toml_str(&ok, "m.toml").is_ok());
    let cases: Vec<(String, &str)> = vec![
        ("[[body]\n".into(), "m.toml: line 1, column"),
        (format!("{ok}colour = \"red\"\n"), "unknown field `colour`"),
        (
            format!("{TWO}{contact}[[element]]\nbetween = [\"a\", \"c\"]\n"),
            "m.toml:11: between = [\"a\", \"c\"]: `c` is no node",
        ),
        (
            format!("{TWO}{contact}{link_ab}[[element]]\nbetween = [\"b\", \"b\"]\nk = 1.0\n"),
            "m.toml:13: element `b-b`: joins a node to itself",
        ),
        (
            format!("{ok}[[element]]\nbetween = [\"handle\", \"ground\"]\nk = 1.0\n"),
            "m.toml:13: element `handle-ground`: joins the handle to the ground",
        ),
        (
            format!("{TWO}{contact}"),
            "m.toml:4: body `b`: no element touches it",
        ),
        (
            format!("{ok}[[body]]\nname = \"a\"\nmass = 1.0\n"),
            "m.toml:13: body name = \"a\": names must be unique",
        ),
        (
            format!("{ok}[[body]]\nname = \"handle\"\nmass = 1.0\n"),
            "m.toml:13: body name = \"handle\": `handle` and `ground` are reserved",
        ),
        (
            "[[body]]\nname = \"a\"\n[[element]]\nbetween = [\"handle\", \"a\"]\n".into(),
            "m.toml:1: a.mass: missing (body mass, kg;",
        ),
        (
            format!("{TWO}{contact}{link_ab}").replace("mass = 0.5", "mass = -0.5"),
            "m.toml:6: b.mass = -0.5: must be between 1e-4 and 1000 kg",
        ),
        (
            format!("{TWO}{contact}{link_ab}").replace("k = 10.0", "k = nan"),
            "m.toml:12: a-b.k = NaN: must be a finite number",
        ),
        (
            format!("{TWO}{contact}{link_ab}").replace("k = 10.0", "k = inf"),
            "m.toml:12: a-b.k = inf: must be a finite number",
        ),
        (
            format!("{ok}[[element]]\nbetween = [\"b\", \"ground\"]\nc = 1e9\n"),
            "m.toml:15: b-ground.c = 1e9: must be 0 (no element) or between 0.001 and 1e6 N s/m",
        ),
        (
            format!(
                "{ok}[[body]]\nname = \"c\"\nmass = 1.0\n[[element]]\nbetween = [\"b\", \"c\"]\n[[element]]\nname = \"x\"\nbetween = [\"c\", \"a\"]\n"
            ),
            "m.toml:18: element `x`: closes a loop of free bodies (c - b - a)",
        ),
        (
            format!("{ok}[[element]]\nbetween = [\"a\"]\n"),
            "m.toml:14: between = [\"a\"]: must name exactly two nodes",
        ),
        (
            format!("axis = \"z\"\n{ok}"),
            "m.toml:1: axis = \"z\": must be xh, yh or zh",
        ),
        (
            format!("{ok}[[rigid]]\nname = \"skin\"\nmass = -1.0\n"),
            "m.toml:15: skin.mass = -1: must be 0 (none) or between 1e-4 and 1000 kg",
        ),
        (
            format!("{ok}[[body]]\nname = \"a.b\"\nmass = 1.0\n"),
            "may hold only letters, digits",
        ),
    ];
    for (text, expect) in cases {
        let e = refused(&text);
        assert!(e.contains(expect), "{text}\n→ {e}\nexpected: {expect}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
    // A loop through the elbow of a link.
    let link = "[[link]]\nname = \"arm\"\nmass = 2.0\ninertia = 0.01\nlength = 0.3\ncom = 0.15\nrest_angle = 1.5\nkx = 1e5\ncx = 10.0\nky = 1e4\ncy = 10.0\nkt = 5.0\nct = 1.0\n";
    let e = refused(&format!(
        "{ok}{link}[[element]]\nbetween = [\"a\", \"arm\"]\n[[element]]\nbetween = [\"b\", \"arm\"]\n"
    ));
    assert!(
        e.contains("closes a loop of free bodies (b - a - arm)"),
        "{e}"
    );
    let e = refused(&format!("{ok}{link}").replace("com = 0.15", "com = 0.5"));
    assert!(
        e.contains("arm.com = 0.5: must be <= arm.length = 0.3"),
        "{e}"
    );
    // Parallel elements close no loop.
    assert!(
        Network::from_toml_str(
            &format!("{ok}{link_ab}").replace(
                "[[element]]\nbetween = [\"a\", \"b\"]\nk = 10.0\n[[element]]",
                "[[element]]\nname = \"p\"\nbetween = [\"a\", \"b\"]\nk = 10.0\n[[element]]"
            ),
            "m.toml"
        )
        .is_ok()
    );
}

#[test]
fn settings_are_checked_against_the_rules() {
    let n = network("iso10068-c2-zh");
    let e = n
        .with_setting("hand.mass", -1.0, "--set")
        .expect_err("negative");
    assert_eq!(
        e.to_string(),
        "--set: hand.mass = -1: must be between 1e-4 and 1000 kg"
    );
    let e = n
        .with_setting("hand.k", 1.0, "--set")
        .expect_err("no such key");
    assert!(e.to_string().starts_with("--set: key `hand.k`: not a key of this model; its keys are hand.mass, fingers.mass, tie.k"), "{e}");
    assert!(matches!(e, NetworkError::Rule { .. }));
    let changed = n.with_setting("tie.k", 2000.0, "--set").expect("valid");
    assert_eq!(value(&changed, "tie.k"), 2000.0);
}

#[test]
fn every_built_in_network_solves() {
    for preset in all_presets() {
        let p = builtin::load(preset).expect("loads");
        let n = p.network(preset);
        let modes = network_modes(&Linear::new(&n)).unwrap_or_else(|e| panic!("{preset}: {e}"));
        assert_eq!(modes.undamped.len(), Linear::new(&n).dof());
        assert!(matches!(p, Preset::Seed(_)) == n.as_seed().is_some());
    }
}

#[test]
fn model_2_lies_inside_the_iso_10068_band_of_its_own_axis() {
    use handarm::hav::iso10068::compare;
    for preset in ["iso10068-c2-xh", "iso10068-c2-yh", "iso10068-c2-zh"] {
        let n = network(preset);
        let axis = n.axis().expect("the file names its axis");
        let c = compare(&Linear::new(&n), axis).expect("solves");
        assert_eq!(c.bands.len(), 18);
        let inside_abs = c.bands.iter().filter(|b| b.inside_abs).count();
        let inside_deg = c.bands.iter().filter(|b| b.inside_deg).count();
        assert_eq!((inside_abs, inside_deg), (18, 18), "{preset}: {c:?}");
        // And not inside another axis's band: the axes differ.
        let other = if axis.name() == "zh" { "xh" } else { "zh" };
        let c = compare(
            &Linear::new(&n),
            handarm::hav::iso10068::Axis::from_name(other).expect("axis"),
        )
        .expect("solves");
        assert!(
            c.bands.iter().filter(|b| b.inside_abs).count() < 18,
            "{preset} on {other}"
        );
    }
}

#[test]
fn a_network_simulation_closes_its_energy_account() {
    use handarm::physics::excitation::Excitation;
    use handarm::physics::network::dynamics::simulate;
    use handarm::physics::simulate::SimOptions;
    // The seed arm under a sine, from a mode, and linearised under a chirp.
    let p = Params::preset("report").expect("report");
    for (spec, linear) in [
        ("sine:amp=0.001,hz=50", false),
        ("free:mode=1,amp=0.05", false),
        ("chirp:amp=0.001,from=10,to=200", true),
    ] {
        let e = Excitation::parse(spec, 0.2).expect("spec");
        let opts = SimOptions {
            duration_s: 0.2,
            sample_hz: 1000.0,
            linear,
            rtol: 1e-10,
        };
        let net = simulate(&Linear::new(&Network::seed(&p, None)), &e, &opts).expect("network");
        assert_eq!(net.q.len(), net.t.len(), "{spec}: a state per sample");
        assert_eq!(net.t.len(), 201, "{spec}");
        let worst = (0..net.t.len())
            .map(|i| net.energy.imbalance(i).abs())
            .fold(0.0, f64::max);
        let input = net.energy.input.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let stored = net.energy.kinetic[0] + net.energy.potential[0];
        assert!(
            worst <= 1e-6 * input.max(stored),
            "{spec}: imbalance {worst} of {input}, {stored}"
        );
    }
    // Model 2 and report-fingers under a sine: the account closes.
    for preset in ["iso10068-c2-zh", "report-fingers"] {
        let e = Excitation::parse("sine:amp=0.001,hz=80", 0.1).expect("spec");
        let opts = SimOptions {
            duration_s: 0.1,
            ..SimOptions::default()
        };
        let tr = simulate(&Linear::new(&network(preset)), &e, &opts).expect("runs");
        let input = tr.energy.input.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let worst = (0..tr.t.len())
            .map(|i| tr.energy.imbalance(i).abs())
            .fold(0.0, f64::max);
        assert!(
            input > 0.0 && worst <= 1e-6 * input,
            "{preset}: {worst} of {input}"
        );
    }
}

#[test]
fn model_2_steady_state_matches_its_harmonic_response() {
    use handarm::physics::excitation::Excitation;
    use handarm::physics::network::dynamics::simulate;
    use handarm::physics::simulate::SimOptions;
    // After the transient has decayed (ζ ≈ 0.47 and 0.67: e^{-104 t}), the
    // hand's motion is |H| X0 with the phase of H.
    let n = network("iso10068-c2-zh");
    let lin = Linear::new(&n);
    let hz = 40.0;
    let h = Harmonic::new(&lin).at(hz).expect("solves").point(0).h[0];
    let e = Excitation::parse("sine:amp=0.001,hz=40", 0.5).expect("spec");
    let opts = SimOptions {
        duration_s: 0.5,
        sample_hz: 4000.0,
        linear: false,
        rtol: 1e-10,
    };
    let tr = simulate(&lin, &e, &opts).expect("runs");
    assert_eq!(tr.q.len(), tr.t.len(), "a state per sample");
    for (t, q) in tr.t.iter().zip(&tr.q).filter(|(t, _)| **t > 0.4) {
        // x0 = A sin(Ωt) → x1 = A |H| sin(Ωt + arg H).
        let expect = 0.001 * h.norm() * (TAU * hz * t + h.arg()).sin();
        assert!(
            (q[0] - expect).abs() < 1e-8,
            "t = {t}: {} vs {expect}",
            q[0]
        );
    }
}
