//! Gloves (ISO 10819) on the networks: an almost rigid glove changes
//! nothing but the adapter's mass, a single branch against its closed
//! form, the energy balance with the glove's damper, the averages from
//! the band values, and every refusal with its message.

use std::f64::consts::TAU;

use handarm::physics::excitation::Excitation;
use handarm::physics::iso10819::{self, BANDS_HZ, TR_H_LIMIT, TR_M_LIMIT};
use handarm::physics::network::builtin;
use handarm::physics::network::dynamics::simulate;
use handarm::physics::network::glove::{DEFAULT_ADAPTER_KG, Glove};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::network::{Field, Network};
use handarm::physics::simulate::SimOptions;
use num_complex::Complex64;

fn network(preset: &str) -> Network {
    builtin::load(preset).expect("built-in").network(preset)
}

/// A hand of mass `m` on a spring–damper to the handle, group palm.
fn one_branch(m: f64, k: f64, c: f64) -> Network {
    let text = format!(
        "[[body]]\nname = \"hand\"\nmass = {m:?}\ngroup = \"palm\"\n\n[[element]]\nbetween = [\"handle\", \"hand\"]\nk = {k:?}\nc = {c:?}\n"
    );
    Network::from_toml_str(&text, "one branch").expect("valid")
}

#[test]
fn an_almost_rigid_glove_transmits_everything_and_adds_only_the_adapter() {
    let stiffest = Field::K.range().max;
    for preset in ["iso10068-c2-zh", "report-fingers", "report"] {
        let bare = network(preset);
        let glove = Glove::new(stiffest, 0.0, DEFAULT_ADAPTER_KG).expect("valid");
        let gloved = glove.apply(&bare).expect("gloved");
        let t = iso10819::transmissibility(&gloved).expect("solves");
        for b in &t.branches {
            for (hz, tr) in BANDS_HZ.iter().zip(&b.tr) {
                // The nodes' resonances on 1e12 N/m lie near 1 MHz: TR − 1
                // is of the order (f / f_node)².
                assert!(
                    (tr - 1.0).abs() < 5e-3,
                    "{preset} {} at {hz} Hz: {tr}",
                    b.group
                );
            }
        }
        // The impedance: the bare model's, plus the masses the glove's
        // nodes add moving with the handle (the adapter; a node's skin
        // where the model had none there).
        let added: f64 = gloved.network.bodies().iter().map(|b| b.mass).sum::<f64>()
            - bare.bodies().iter().map(|b| b.mass).sum::<f64>()
            - (gloved.network.rigids().iter().map(|r| r.mass).sum::<f64>()
                - bare.rigids().iter().map(|r| r.mass).sum::<f64>())
            .abs();
        let (zb, zg) = (
            Harmonic::new(&Linear::new(&bare)),
            Harmonic::new(&Linear::new(&gloved.network)),
        );
        for hz in [10.0, 100.0, 1000.0] {
            let w = TAU * hz;
            let want = zb.at(hz).expect("bare").impedance()[0] + Complex64::new(0.0, w * added);
            let got = zg.at(hz).expect("gloved").impedance()[0];
            assert!(
                (got - want).norm() < 5e-3 * want.norm(),
                "{preset} at {hz} Hz: {got} vs {want}"
            );
        }
    }
}

#[test]
fn one_branch_matches_its_closed_form() {
    let (m, k, c) = (1.2, 40000.0, 90.0);
    let (kg, cg, ma) = (60000.0, 25.0, 0.02);
    let gloved = Glove::new(kg, cg, ma)
        .expect("valid")
        .apply(&one_branch(m, k, c))
        .expect("gloved");
    let t = iso10819::transmissibility(&gloved).expect("solves");
    assert_eq!(t.branches.len(), 1);
    for (i, &hz) in BANDS_HZ.iter().enumerate() {
        // −ω² ma Xn = zg (X0 − Xn) + z (Xb − Xn), −ω² m Xb = z (Xn − Xb).
        let w = TAU * hz;
        let z = Complex64::new(k, w * c);
        let zg = Complex64::new(kg, w * cg);
        let body = z / (z - w * w * m);
        let xn = zg / (zg + z - w * w * ma - z * body);
        let tr = t.branches[0].tr[i];
        assert!(
            (tr - xn.norm()).abs() < 1e-10 * xn.norm(),
            "{hz} Hz: {tr} vs {}",
            xn.norm()
        );
    }
    // The averages are the means of those band values.
    let tr = &t.branches[0].tr;
    let m_mean = tr[..10].iter().sum::<f64>() / 10.0;
    let h_mean = tr[9..].iter().sum::<f64>() / 9.0;
    assert!((t.tr_m - m_mean).abs() < 1e-15);
    assert!((t.tr_h - h_mean).abs() < 1e-15);
    assert_eq!(t.passes, t.tr_m <= TR_M_LIMIT && t.tr_h <= TR_H_LIMIT);
}

#[test]
fn a_soft_glove_passes_and_a_stiff_one_fails() {
    let bare = network("iso10068-c2-zh");
    let soft = Glove::new(2000.0, 2.0, DEFAULT_ADAPTER_KG).expect("valid");
    let t = iso10819::transmissibility(&soft.apply(&bare).expect("gloved")).expect("solves");
    assert!(t.passes, "TR_M {} TR_H {}", t.tr_m, t.tr_h);
    let stiff = Glove::new(5e6, 50.0, DEFAULT_ADAPTER_KG).expect("valid");
    let t = iso10819::transmissibility(&stiff.apply(&bare).expect("gloved")).expect("solves");
    assert!(!t.passes, "TR_M {} TR_H {}", t.tr_m, t.tr_h);
}

#[test]
fn the_gloved_model_keeps_its_energy_balance() {
    let gloved = Glove::new(30000.0, 40.0, DEFAULT_ADAPTER_KG)
        .expect("valid")
        .apply(&network("report-fingers"))
        .expect("gloved");
    let lin = Linear::new(&gloved.network);
    let opts = SimOptions {
        duration_s: 0.2,
        sample_hz: 5000.0,
        ..SimOptions::default()
    };
    let e = Excitation::parse("sine:amp=0.001,hz=120", opts.duration_s).expect("spec");
    let tr = simulate(&lin, &e, &opts).expect("runs");
    let input = tr.energy.input.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let worst = (0..tr.t.len())
        .map(|i| tr.energy.imbalance(i).abs())
        .fold(0.0, f64::max);
    assert!(input > 0.0);
    assert!(worst < 1e-6 * input, "imbalance {worst} J of {input} J");
    // The glove's damper dissipates: its stretch moves.
    let glove = gloved.palm().glove;
    assert!(lin.stretches[glove].c > 0.0);
}

#[test]
fn the_glove_sits_where_the_issue_says() {
    let bare = network("iso10068-c2-zh");
    let glove = Glove::from_toml_str(
        "k = 30000.0\nc = 20.0\nadapter_kg = 0.02\n\n[groups.fingers]\nk = 80000.0\n",
        "test glove",
    )
    .expect("valid");
    let gloved = glove.apply(&bare).expect("gloved");
    let n = &gloved.network;
    let palm = gloved.palm();
    assert_eq!(palm.group, "palm");
    assert_eq!(palm.element, "palm-contact");
    // The palm's node carries the palm skin and the adapter; the fingers'
    // node the finger skin; no rigid mass is left on the handle.
    assert_eq!(n.bodies()[palm.node].name, "inside-palm-contact");
    assert!((n.bodies()[palm.node].mass - (0.02 + 0.02)).abs() < 1e-15);
    let fingers = gloved
        .contacts
        .iter()
        .find(|c| c.group == "fingers")
        .expect("fingers");
    assert!((n.bodies()[fingers.node].mass - 0.01).abs() < 1e-15);
    assert!(n.rigids().is_empty());
    // The fingers' glove is their own material, the palm's the default.
    assert_eq!(n.elements()[fingers.glove].k, 80000.0);
    assert_eq!(n.elements()[fingers.glove].c, 20.0);
    assert_eq!(n.elements()[palm.glove].k, 30000.0);
    // The contact now joins the node to the hand.
    let contact = n
        .elements()
        .iter()
        .find(|e| e.name == "palm-contact")
        .expect("kept");
    assert_eq!(n.node_name(contact.between[0]), "inside-palm-contact");
    assert_eq!(n.node_name(contact.between[1]), "hand");
    // A model without skin under a contact: its node carries skin_kg.
    let g = Glove::new(30000.0, 20.0, 0.015).expect("valid");
    let rf = g.apply(&network("report-fingers")).expect("gloved");
    let f = rf
        .contacts
        .iter()
        .find(|c| c.group == "fingers")
        .expect("fingers");
    assert_eq!(rf.network.bodies()[f.node].mass, g.skin_kg);
    // The glove file reads back from its own text.
    assert_eq!(
        Glove::from_toml_str(&glove.to_toml(), "again").expect("reads"),
        glove
    );
}

#[test]
fn bad_gloves_are_refused_with_their_rule() {
    let err = |r: Result<Glove, handarm::physics::network::NetworkError>| {
        r.expect_err("refused").to_string()
    };
    assert_eq!(
        err(Glove::new(-1.0, 2.0, 0.015)),
        "glove.k = -1: must be between 0.01 and 1e12 N/m"
    );
    assert!(
        err(Glove::new(1e4, f64::NAN, 0.015)).contains("glove.c = NaN: must be a finite number")
    );
    assert!(err(Glove::new(1e4, 2.0, 0.0)).contains("glove.adapter_kg = 0: must be between"));
    let file = |text: &str| err(Glove::from_toml_str(text, "g.toml"));
    assert_eq!(
        file("c = 2.0\n"),
        "g.toml:1: k: missing (must be between 0.01 and 1e12 N/m)"
    );
    assert!(file("k = 1e4\nc = 2.0\nmass = 1\n").starts_with("g.toml: line 3"));
    assert_eq!(
        file("k = 1e4\nc = -2.0\n"),
        "g.toml:2: c = -2: must be 0 or between 0.001 and 1e6 N s/m"
    );
    assert!(
        file("k = 1e4\nc = 2.0\n\n[groups.fingers]\nk = -5.0\n")
            .starts_with("g.toml:5: groups.fingers.k = -5"),
        "{}",
        file("k = 1e4\nc = 2.0\n\n[groups.fingers]\nk = -5.0\n")
    );
    // A group the model has no contact of; a model with no contact; a
    // model whose palm cannot be told.
    let g = Glove::from_toml_str("k = 1e4\nc = 2.0\n[groups.thumb]\nk = 5e4\n", "g.toml")
        .expect("valid file");
    let e = g
        .apply(&network("iso10068-c2-zh"))
        .expect_err("no thumb")
        .to_string();
    assert!(
        e.contains("groups.thumb: the model has no contact of group `thumb`"),
        "{e}"
    );
    let floating = Network::from_toml_str(
        "[[body]]\nname = \"hand\"\nmass = 1.0\n[[element]]\nbetween = [\"hand\", \"ground\"]\nk = 1000.0\n",
        "floating",
    )
    .expect("a valid model the handle does not touch");
    let e = Glove::new(1e4, 2.0, 0.015)
        .expect("valid")
        .apply(&floating)
        .expect_err("no contact");
    assert!(e.to_string().contains("no element at the handle"), "{e}");
    let two = Network::from_toml_str(
        "[[body]]\nname = \"a\"\nmass = 1.0\n[[body]]\nname = \"b\"\nmass = 1.0\n[[element]]\nbetween = [\"handle\", \"a\"]\nk = 1000.0\n[[element]]\nbetween = [\"handle\", \"b\"]\nk = 1000.0\n",
        "two contacts",
    )
    .expect("valid");
    let e = Glove::new(1e4, 2.0, 0.015)
        .expect("valid")
        .apply(&two)
        .expect_err("which palm");
    assert!(e.to_string().contains("none of group `palm`"), "{e}");
}

#[test]
fn a_glove_is_recovered_from_its_own_tr_with_1_percent_noise() {
    use handarm::physics::fit::{FitOptions, FreeParam, fit};
    use handarm::physics::iso10819::{GloveFit, GloveKey};
    use handarm::physics::measured::{TrPoint, TransmissibilityData};
    let bare = network("iso10068-c2-zh");
    let truth = Glove::new(40000.0, 35.0, DEFAULT_ADAPTER_KG).expect("valid");
    let t = iso10819::transmissibility(&truth.apply(&bare).expect("gloved")).expect("solves");
    // ±1 % of each band value, from a fixed sequence (a linear
    // congruential generator), so the test is the same every run.
    let mut state = 12345u64;
    let mut noise = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let data = TransmissibilityData {
        points: (BANDS_HZ.iter().zip(&t.branches[0].tr))
            .map(|(&hz, &tr)| TrPoint {
                hz,
                tr: tr * (1.0 + 0.01 * noise()),
                weight: 1.0,
            })
            .collect(),
    };
    let start = GloveFit {
        bare,
        glove: Glove::new(10000.0, 10.0, DEFAULT_ADAPTER_KG).expect("valid"),
    };
    let free: Vec<FreeParam<GloveKey>> = [GloveKey::K, GloveKey::C]
        .into_iter()
        .map(|k| {
            use handarm::physics::fit::FitModel;
            FreeParam::around_in(k, start.value(k), start.key_range(k))
        })
        .collect();
    let target = iso10819::target(&data);
    let report = fit(&start, &target, &free, &FitOptions::default(), |_| true).expect("fits");
    assert!(report.converged);
    assert_eq!(report.rms_phase_deg, 0.0, "the phase is not matched");
    // The residual is the noise: about 1 % / √3 r.m.s. in ln TR.
    assert!(report.rms_ln_abs < 0.01, "{}", report.rms_ln_abs);
    for (f, want) in report.free.iter().zip([40000.0, 35.0]) {
        let err = (f.value - want).abs();
        assert!(f.identifiable && !f.at_bound, "{f:?}");
        assert!(err < 0.05 * want, "{:?}: {} vs {want}", f.key, f.value);
        assert!(
            err < 3.0 * f.std_error,
            "{:?}: {} ± {} vs {want}",
            f.key,
            f.value,
            f.std_error
        );
    }
}
