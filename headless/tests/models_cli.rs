//! Models as data through the binary: `models`, `model show` read back by
//! `--model FILE`, `--set`, `modes`, `frf`, `iso10068` and `fit` on
//! networks, and the refusals (exit code 2, nothing on stdout).

mod common;

use common::{run, stdout, temp_file, user_error};

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&stdout(args)).expect("json")
}

#[test]
fn models_lists_every_built_in_with_its_presets() {
    let out = stdout(&["models"]);
    for line in [
        "seed-arm: ",
        "  presets:     report, undamped, iso10068-zh",
        "iso10068-c2: ",
        "  presets:     iso10068-c2-xh, iso10068-c2-yh, iso10068-c2-zh",
        "  coordinates: hand, fingers",
        "report-fingers: ",
    ] {
        assert!(out.contains(line), "{line:?} in\n{out}");
    }
    let v = json(&["models", "--json"]);
    assert_eq!(v.as_array().map(Vec::len), Some(3));
    assert_eq!(
        v[1]["groups"],
        serde_json::json!(["arm", "fingers", "palm"])
    );
}

#[test]
fn a_shown_model_reads_back_to_the_same_numbers() {
    for preset in ["iso10068-c2-yh", "report-fingers", "report"] {
        let text = stdout(&["model", "show", preset]);
        let file = temp_file(&format!("{preset}.toml"), &text);
        let path = file.to_str().expect("path");
        for command in [
            &["modes", "--json"][..],
            &["frf", "--hz", "5,50,500", "--json"],
        ] {
            let a = stdout(&[&["--preset", preset][..], command].concat());
            let b = stdout(&[&["--model", path][..], command].concat());
            assert_eq!(a, b, "{preset} {command:?}");
        }
    }
}

#[test]
fn the_seed_arm_as_a_model_file_prints_the_seeds_digits() {
    // `model show` without a name: the loaded model, --set applied.
    let text = stdout(&["--preset", "report", "--set", "k1=1.5e5", "model", "show"]);
    let file = temp_file("seed.toml", &text);
    let path = file.to_str().expect("path");
    let by_file = stdout(&["--model", path, "modes"]);
    let by_set = stdout(&[
        "--preset",
        "report",
        "--set",
        "handle-palm.k=150000",
        "modes",
    ]);
    let by_params = temp_file("seed-params.toml", "preset = \"report\"\nk1 = 1.5e5\n");
    let by_params = stdout(&["--params", by_params.to_str().expect("path"), "modes"]);
    // The heading names the source; every number below it is the same.
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&by_file), body(&by_params));
    assert_eq!(body(&by_set), body(&by_params));
    assert!(
        by_file.contains("palm         forearm     upper-arm.x     upper-arm.y upper-arm.theta")
    );
    // The seed's chain solver ran, bit for bit (the tree's agree only to
    // about 1e-14).
    let mut values = handarm::Params::preset("report").expect("report").values();
    values.k1 = 1.5e5;
    let p = handarm::Params::new(values).expect("valid");
    let seed = handarm::physics::modal::ChainModes::of(
        &handarm::physics::model::Model::new(p).linearise(),
    )
    .expect("solves");
    let v = json(&["--model", path, "modes", "--json"]);
    let undamped = v["undamped"].as_array().expect("undamped");
    assert_eq!(undamped.len(), seed.undamped.len());
    for (m, j) in seed.undamped.iter().zip(undamped) {
        assert_eq!(j["omega_rad_s"].as_f64(), Some(m.omega_rad_s));
    }
    let damped = v["damped"].as_array().expect("damped");
    assert_eq!(damped.len(), seed.damped.len());
    for (m, j) in seed.damped.iter().zip(damped) {
        assert_eq!(j["re"].as_f64(), Some(m.lambda.re));
        assert_eq!(j["im"].as_f64(), Some(m.lambda.im));
    }
}

#[test]
fn modes_and_frf_of_model_2_by_coordinate_and_group() {
    let v = json(&["--preset", "iso10068-c2-zh", "modes", "--json"]);
    assert_eq!(v["coordinates"], serde_json::json!(["hand", "fingers"]));
    assert_eq!(v["keys"]["finger-contact.k"], 174542.0);
    assert_eq!(v["undamped"][1]["shape"].as_array().map(Vec::len), Some(2));
    let f = json(&[
        "--preset",
        "iso10068-c2-zh",
        "frf",
        "--hz",
        "10,100,1000",
        "--json",
    ]);
    for i in 0..3 {
        let part = |g: &str, c: &str| f["impedance_share"][g][c][i].as_f64().expect("share");
        for c in ["re", "im"] {
            let sum = part("palm", c) + part("fingers", c) + part("arm", c);
            let z = f["impedance"][c][i].as_f64().expect("z");
            assert!(
                (sum - z).abs() <= 1e-12 * z.abs().max(1.0),
                "{c}: {sum} vs {z}"
            );
        }
        let p = &f["power_w_per_ms2_sq"];
        let groups: f64 = ["palm", "fingers", "arm"]
            .iter()
            .map(|g| p["groups"][g][i].as_f64().expect("power"))
            .sum();
        let total = p["total"][i].as_f64().expect("total");
        assert!((groups - total).abs() <= 1e-12 * total);
    }
    let table = stdout(&["--preset", "iso10068-c2-zh", "frf", "--hz", "10"]);
    assert!(
        table.contains("|Z_fingers|") && table.contains("|Z_palm|"),
        "{table}"
    );
    assert!(
        !table.contains("|Z_arm|"),
        "the tie touches no handle: {table}"
    );
    let csv = stdout(&[
        "--preset",
        "iso10068-c2-zh",
        "frf",
        "--hz",
        "10,20",
        "--csv",
    ]);
    let header = csv.lines().next().expect("header");
    assert!(
        header.starts_with("hz,hand_re,hand_im,fingers_re,fingers_im,"),
        "{header}"
    );
    assert!(
        header.contains("impedance_share_palm_re")
            && header.contains("power_group_fingers_w_per_ms2_sq")
    );
    assert_eq!(csv.lines().count(), 3);
}

#[test]
fn iso10068_takes_the_model_files_axis() {
    let out = stdout(&["--preset", "iso10068-c2-yh", "iso10068"]);
    assert!(out.starts_with("ISO 10068 yh:"), "{out}");
    assert!(
        out.contains("|Z| in 18 of 18 bands (100 %), phase in 18 of 18 (100 %)"),
        "{out}"
    );
    let out = stdout(&["--preset", "iso10068-c2-yh", "iso10068", "--axis", "zh"]);
    assert!(
        out.starts_with("ISO 10068 zh:") && out.contains("the model file says yh"),
        "{out}"
    );
}

#[test]
fn fit_recovers_a_changed_key_of_a_network() {
    // Data made by the model with the palm contact 30 % stiffer, fitted
    // from the shipped value.
    let f = json(&[
        "--preset",
        "iso10068-c2-zh",
        "--set",
        "palm-contact.k=56725.5",
        "frf",
        "--from-hz",
        "10",
        "--to-hz",
        "500",
        "--points",
        "30",
        "--json",
    ]);
    let mut csv = String::from("hz,z_re,z_im\n");
    for i in 0..30 {
        csv += &format!(
            "{},{},{}\n",
            f["hz"][i].as_f64().expect("hz"),
            f["impedance"]["re"][i].as_f64().expect("re"),
            f["impedance"]["im"][i].as_f64().expect("im")
        );
    }
    let data = temp_file("model2-data.csv", &csv);
    let out = temp_file("model2-fitted.toml", "");
    std::fs::remove_file(&out).expect("rm");
    let v = json(&[
        "--preset",
        "iso10068-c2-zh",
        "fit",
        "--data",
        data.to_str().expect("path"),
        "--free",
        "palm-contact.k,tie.c",
        "--out",
        out.to_str().expect("path"),
        "--quiet",
        "--json",
    ]);
    let k = v["params"]["palm-contact.k"].as_f64().expect("fitted");
    assert!((k / 56725.5 - 1.0).abs() < 1e-6, "{k}");
    assert!((v["params"]["tie.c"].as_f64().expect("c") / 111.5 - 1.0).abs() < 1e-6);
    assert_eq!(v["free"][0]["key"], "palm-contact.k");
    // --out writes a model file that reads back.
    let back = json(&["--model", out.to_str().expect("path"), "modes", "--json"]);
    assert_eq!(back["keys"]["palm-contact.k"].as_f64(), Some(k));
}

#[test]
fn model_mistakes_are_one_line_and_exit_code_2() {
    let bad = temp_file("bad-model.toml", "[[body]]\nname = \"a\"\nmass = 1.0\n");
    let e = user_error(&["--model", bad.to_str().expect("path"), "modes"]);
    assert!(e.ends_with("bad-model.toml:1: body `a`: no element touches it: join it to the handle, the ground or another body"), "{e}");
    let e = user_error(&["--model", "nowhere", "modes"]);
    assert!(
        e.starts_with(
            "error: --model nowhere: no such file, and unknown model or preset `nowhere`"
        ),
        "{e}"
    );
    let e = user_error(&["--preset", "iso10068-c2-zh", "--set", "tie.k=-3", "modes"]);
    assert_eq!(
        e,
        "error: --set: tie.k = -3: must be 0 (no element) or between 0.01 and 1e12 N/m"
    );
    let e = user_error(&["--preset", "iso10068-c2-zh", "--set", "tie.k", "modes"]);
    assert_eq!(e, "error: --set tie.k: write KEY=VALUE");
    let e = user_error(&["--preset", "iso10068-c2-zh", "--set", "tie.k=soft", "modes"]);
    assert_eq!(e, "error: --set tie.k=soft: `soft` is not a number");
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "fit",
        "--iso",
        "zh",
        "--free",
        "k1",
    ]);
    assert!(
        e.starts_with("error: --free k1: unknown parameter; the keys are hand.mass, fingers.mass"),
        "{e}"
    );
    // `render` draws a network: its modes are its own (model 2 has two).
    let svg = std::env::temp_dir().join(format!("handarm-models-{}.svg", std::process::id()));
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "render",
        "--mode",
        "3",
        "--svg",
        svg.to_str().expect("path"),
    ]);
    assert!(e.contains("mode 3: the model has modes 1 to 2"), "{e}");
    assert!(!svg.exists());
    let out = run(&[
        "--preset",
        "iso10068-c2-zh",
        "render",
        "--mode",
        "2",
        "--svg",
        svg.to_str().expect("path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).expect("svg written");
    for name in ["fingers", "finger-contact", "palm-skin", "undamped mode 2"] {
        assert!(text.contains(name), "{name} not drawn");
    }
    std::fs::remove_file(&svg).expect("remove");
    let e = user_error(&["--preset", "elbow", "modes"]);
    assert!(
        e.starts_with("error: --preset: unknown model or preset `elbow`"),
        "{e}"
    );
}

#[test]
fn exposure_of_a_network_gives_every_body_and_element() {
    let v = json(&[
        "--preset",
        "report-fingers",
        "exposure",
        "--tool",
        "angle-grinder-125",
        "--hours",
        "2",
        "--json",
    ]);
    let r = &v["response"][0];
    // The points in the model's order (the text's, as the JSON object here
    // sorts its keys).
    let text = stdout(&[
        "--preset",
        "report-fingers",
        "exposure",
        "--tool",
        "angle-grinder-125",
        "--hours",
        "2",
        "--json",
    ]);
    let at = |k: &str| {
        text.find(&format!("\"{k}\":{{\"transmissibility\""))
            .expect(k)
    };
    let order = [
        "palm",
        "forearm",
        "fingers",
        "upper-arm.elbow",
        "upper-arm.shoulder",
    ]
    .map(at);
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    assert_eq!(r["points"]["palm"]["weighted_accel_informative"], false);
    assert_eq!(r["points"]["fingers"]["weighted_accel_informative"], false);
    assert_eq!(r["points"]["forearm"]["weighted_accel_informative"], true);
    let dampers = r["damper_power_w"].as_object().expect("dampers");
    assert!(
        dampers.contains_key("finger-contact")
            && dampers.contains_key("upper-arm.shoulder-rotation")
    );
    let sum: f64 = dampers.values().map(|w| w.as_f64().expect("w")).sum();
    let absorbed = r["absorbed_power_w"].as_f64().expect("absorbed");
    assert!(
        (sum - absorbed).abs() < 1e-9 * absorbed,
        "{sum} vs {absorbed}"
    );
    // The day's exposure does not depend on the model.
    let seed = json(&[
        "exposure",
        "--tool",
        "angle-grinder-125",
        "--hours",
        "2",
        "--json",
    ]);
    assert_eq!(v["a8_ms2"], seed["a8_ms2"]);
}

#[test]
fn a_seed_arm_file_keeps_its_names_and_axis() {
    let text = stdout(&["model", "show", "report"])
        .replace("name = \"palm\"", "name = \"hand\"")
        .replace("\"palm\"]", "\"hand\"]")
        .replace("[\"palm\",", "[\"hand\",")
        .replace("axis = \"zh\"", "axis = \"yh\"");
    let file = temp_file("renamed-seed.toml", &text);
    let path = file.to_str().expect("path");
    // The seed arm under the file's own names and keys.
    let by_name = stdout(&["--model", path, "--set", "hand.mass=0.4", "modes"]);
    let by_alias = stdout(&["--model", path, "--set", "m1=0.4", "modes"]);
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&by_name), body(&by_alias));
    assert!(
        by_name.contains("hand         forearm     upper-arm.x     upper-arm.y upper-arm.theta")
    );
    assert!(stdout(&["--model", path, "model", "show"]).contains("name = \"hand\""));
    // The file's axis is iso10068's default.
    assert!(stdout(&["--model", path, "iso10068"]).starts_with("ISO 10068 yh:"));
    // fit takes the file's names, the seed's network names and flat names.
    let fit = |key: &str| {
        let v = json(&[
            "--model", path, "fit", "--iso", "yh", "--free", key, "--starts", "1", "--quiet",
            "--json",
        ]);
        v["params"]["hand.mass"].as_f64().expect("hand.mass")
    };
    assert_eq!(fit("hand.mass"), fit("m1"));
    let seed = |key: &str| {
        let v = json(&[
            "fit", "--iso", "zh", "--free", key, "--starts", "1", "--quiet", "--json",
        ]);
        v["params"]["handle-palm.k"]
            .as_f64()
            .expect("handle-palm.k")
    };
    assert_eq!(seed("handle-palm.k"), seed("k1"));
}

#[test]
fn network_edge_cases_are_answered_or_refused_clearly() {
    // free:mode beyond the model's modes.
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "simulate",
        "--excitation",
        "free:mode=3,amp=0.001",
        "--duration",
        "0.1",
    ]);
    assert!(
        e.contains("`mode` = `3`: must be a whole number from 1 to 2"),
        "{e}"
    );
    // Unnamed elements in parallel are named apart.
    let parallel = temp_file(
        "parallel.toml",
        "[[body]]\nname = \"a\"\nmass = 1.0\n[[element]]\nbetween = [\"handle\", \"a\"]\nk = 1e4\n[[element]]\nbetween = [\"handle\", \"a\"]\nc = 10.0\n",
    );
    let v = json(&[
        "--model",
        parallel.to_str().expect("path"),
        "frf",
        "--hz",
        "10",
        "--json",
    ]);
    let elements = v["power_w_per_ms2_sq"]["elements"]
        .as_object()
        .expect("elements");
    assert!(elements.contains_key("handle-a") && elements.contains_key("handle-a-2"));
    // No element to the handle: modes answer, the impedance's commands refuse.
    let grounded = temp_file(
        "grounded.toml",
        "[[body]]\nname = \"a\"\nmass = 1.0\n[[element]]\nbetween = [\"ground\", \"a\"]\nk = 1e4\nc = 10.0\n",
    );
    let path = grounded.to_str().expect("path");
    assert!(stdout(&["--model", path, "modes"]).contains("100.00     15.915"));
    let e = user_error(&["--model", path, "iso10068"]);
    assert!(e.contains("no element joins the handle"), "{e}");
    // An undamped arm's exposure has no NaN.
    let out = stdout(&[
        "--preset",
        "undamped",
        "exposure",
        "--tool",
        "hammer-drill",
        "--hours",
        "1",
    ]);
    assert!(!out.contains("NaN"), "{out}");
}

#[test]
fn sweep_follows_a_networks_key_and_names_its_mistakes() {
    // Each step's frequencies are those of `modes` with the key set there.
    let v = json(&[
        "--preset",
        "iso10068-c2-zh",
        "sweep",
        "--param",
        "palm-contact.k",
        "--from",
        "1e4",
        "--to",
        "1e5",
        "--points",
        "3",
        "--log",
        "--json",
    ]);
    assert_eq!(v["param"], "palm-contact.k");
    assert_eq!(v["unit"], "N/m");
    for step in v["steps"].as_array().expect("steps") {
        let value = step["value"].as_f64().expect("value");
        let set = format!("palm-contact.k={value:e}");
        let modes = json(&[
            "--preset",
            "iso10068-c2-zh",
            "--set",
            &set,
            "modes",
            "--json",
        ]);
        let mut want: Vec<f64> = modes["undamped"]
            .as_array()
            .expect("undamped")
            .iter()
            .map(|m| m["freq_hz"].as_f64().expect("f"))
            .collect();
        let mut got: Vec<f64> = step["undamped"]
            .as_array()
            .expect("undamped")
            .iter()
            .map(|m| m["freq_hz"].as_f64().expect("f"))
            .collect();
        want.sort_by(f64::total_cmp);
        got.sort_by(f64::total_cmp);
        assert_eq!(got, want, "palm-contact.k = {value}");
    }
    // The seed arm takes its network names as aliases of the flat keys.
    let sweep = |param: &str| {
        stdout(&[
            "sweep", "--param", param, "--from", "1e4", "--to", "1e5", "--points", "3", "--csv",
        ])
    };
    let by_flat = sweep("k1");
    assert_eq!(sweep("handle-palm.k"), by_flat);
    // Mistakes: one line, exit code 2.
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "sweep",
        "--param",
        "palm.k",
        "--from",
        "1",
        "--to",
        "2",
        "--points",
        "3",
    ]);
    assert!(
        e.starts_with("error: --param palm.k: preset `iso10068-c2-zh` has no such key; its keys are hand.mass, "),
        "{e}"
    );
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "sweep",
        "--param",
        "hand.mass",
        "--from",
        "1",
        "--to",
        "-1",
        "--points",
        "3",
    ]);
    assert!(e.contains("sweep step 2 of 3: hand.mass = 0"), "{e}");
}

#[test]
fn check_linear_takes_a_network_with_a_link_and_refuses_a_linear_one() {
    // report-fingers keeps the seed's upper-arm link: its nonlinearity
    // shows as a measured shift of λ that the linearised run does not have.
    let run = |extra: &[&str]| {
        let mut args = vec![
            "--preset",
            "report-fingers",
            "check-linear",
            "--mode",
            "1",
            "--amplitude",
            "0.005",
            "--json",
        ];
        args.extend(extra);
        let v = json(&args);
        let rel = |e: &serde_json::Value| {
            let (s, w) = (
                e["sigma_1_s"].as_f64().expect("sigma"),
                e["omega_d_rad_s"].as_f64().expect("omega_d"),
            );
            (s, w)
        };
        let (ls, lw) = rel(&v["linear"]);
        let (ms, mw) = rel(&v["measured"]);
        (
            (ms - ls).hypot(mw - lw) / ls.hypot(lw),
            v["nonlinear"].clone(),
        )
    };
    let (shift, nonlinear) = run(&[]);
    assert_eq!(nonlinear, true);
    assert!(shift > 1e-6 && shift < 1e-3, "{shift:e}");
    let (method, nonlinear) = run(&["--linear"]);
    assert_eq!(nonlinear, false);
    assert!(method < 1e-8, "{method:e}");
    let e = user_error(&[
        "--preset",
        "iso10068-c2-zh",
        "check-linear",
        "--mode",
        "1",
        "--amplitude",
        "0.001",
    ]);
    assert!(
        e.contains("has no nonlinear element (no [[link]]): its equations are linear"),
        "{e}"
    );
}
