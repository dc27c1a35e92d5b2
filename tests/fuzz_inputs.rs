//! Property tests: random text and random values thrown at every parser
//! and at the validator never panic, and whatever is accepted obeys the
//! rules.

use std::f64::consts::PI;
use std::path::Path;

use handarm::physics::excitation::{Excitation, Recording};
use handarm::physics::modal::ChainModes;
use handarm::physics::model::Model;
use handarm::{ParamKey, Params};
use proptest::prelude::*;

/// A value of any TOML type, biased towards numbers near the rules' edges.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        (-3.0f64..4.0).prop_map(|x| format!("{x}")),
        any::<i64>().prop_map(|x| x.to_string()),
        Just("nan".to_owned()),
        Just("-inf".to_owned()),
        Just("0".to_owned()),
        Just("\"report\"".to_owned()),
        Just("true".to_owned()),
        Just("[1, 2]".to_owned()),
        "[a-z]{0,6}".prop_map(|s| format!("\"{s}\"")),
    ]
}

fn toml_key() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::sample::select(ParamKey::ALL.map(ParamKey::name).to_vec())
            .prop_map(str::to_owned),
        Just("preset".to_owned()),
        "[a-z_]{1,8}",
    ]
}

fn assert_obeys_rules(p: &Params) {
    for key in ParamKey::ALL {
        let v = p.get(key);
        assert!(v.is_finite(), "{key}");
        assert!(
            key.range().contains(v),
            "{key} = {v} outside {:?}",
            key.range()
        );
    }
    assert!(p.lg <= p.l);
    assert!(p.theta_eq > 0.0 && p.theta_eq < PI);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let _ = Params::from_toml_str(&text, "fuzz.toml");
        let _ = Excitation::parse(&text, 1.0);
        let _ = Recording::from_csv_str(&text, Path::new("fuzz.csv"), 1.0);
    }

    #[test]
    fn random_parameter_files_are_accepted_only_when_valid(
        entries in proptest::collection::vec((toml_key(), toml_value()), 0..24),
        with_preset in any::<bool>(),
    ) {
        let mut text = if with_preset { "preset = \"report\"\n".to_owned() } else { String::new() };
        for (k, v) in &entries {
            text += &format!("{k} = {v}\n");
        }
        if let Ok(p) = Params::from_toml_str(&text, "fuzz.toml") {
            assert_obeys_rules(&p);
            // Whatever is accepted can be analysed without NaN.
            let modes = ChainModes::of(&Model::new(p).linearise()).expect("whatever is accepted solves");
            for m in &modes.undamped {
                prop_assert!(m.omega_rad_s.is_finite());
                prop_assert!(m.shape.iter().all(|x| x.is_finite()));
            }
            for d in &modes.damped {
                prop_assert!(d.lambda.re.is_finite() && d.lambda.im.is_finite());
            }
        }
    }

    #[test]
    fn random_specs_never_panic(
        kind in proptest::sample::select(vec!["sine", "sines", "chirp", "step", "csv", "free", "x", ""]),
        pairs in proptest::collection::vec(("[a-z_]{0,9}", toml_value()), 0..6),
        duration in prop_oneof![Just(1.0), any::<f64>()],
    ) {
        let body: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let spec = format!("{kind}:{}", body.join(","));
        if let Ok(e) = Excitation::parse(&spec, duration) {
            // Accepted motions evaluate (no panic); amplitudes stay as given.
            let _ = e.handle().eval(0.37);
            prop_assert!(e.handle().amplitude_m().is_finite());
        }
    }
}
