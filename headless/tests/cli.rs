//! The `handarm-headless` binary end to end: outputs, and one clear error
//! with exit code 2 for every kind of bad input.

mod common;

use common::{run, stdout, temp_file, user_error};

#[test]
fn modes_prints_the_reports_table() {
    let out = stdout(&["modes"]);
    for row in [
        "   1      104.30     16.600           0.0790          0.7159          0.7252          0.0000          2.1932",
        "   2      138.40     22.027           0.0000          0.0000          0.0000          0.6901          0.0000",
        "   1      -46.60       96.93      107.55     17.117   0.4333",
        "   5    -1090.21      781.82     1341.57    213.517   0.8126",
    ] {
        assert!(out.contains(row), "missing row {row:?} in\n{out}");
    }
}

/// The JSON value at `v[key]`, which must be there.
fn field<'a>(v: &'a serde_json::Value, key: &str) -> &'a serde_json::Value {
    v.get(key)
        .unwrap_or_else(|| panic!("no field `{key}` in {v}"))
}

/// `v` as an object with exactly the fields `keys`, documented in docs/cli.md.
fn has_exactly(v: &serde_json::Value, keys: &[&str], what: &str) {
    let found: std::collections::BTreeSet<&str> = v
        .as_object()
        .unwrap_or_else(|| panic!("{what}: not an object: {v}"))
        .keys()
        .map(String::as_str)
        .collect();
    let documented: std::collections::BTreeSet<&str> = keys.iter().copied().collect();
    assert_eq!(
        found, documented,
        "{what}: the fields docs/cli.md documents"
    );
}

/// `v` as an array of `len` numbers.
fn numbers(v: &serde_json::Value, len: usize, what: &str) -> Vec<f64> {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"));
    assert_eq!(a.len(), len, "{what}: {v}");
    a.iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{what}: not a number: {x}"))
        })
        .collect()
}

/// `v` as an array of `len` strings.
fn strings(v: &serde_json::Value, len: usize, what: &str) -> Vec<String> {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"));
    assert_eq!(a.len(), len, "{what}: {v}");
    a.iter()
        .map(|x| {
            x.as_str()
                .unwrap_or_else(|| panic!("{what}: not a string: {x}"))
                .to_owned()
        })
        .collect()
}

/// `v` as a `rows` × `cols` matrix of numbers.
fn matrix(v: &serde_json::Value, (rows, cols): (usize, usize), what: &str) -> Vec<Vec<f64>> {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"));
    assert_eq!(a.len(), rows, "{what}: rows");
    a.iter()
        .enumerate()
        .map(|(i, row)| numbers(row, cols, &format!("{what} row {i}")))
        .collect()
}

fn boolean(v: &serde_json::Value, what: &str) -> bool {
    v.as_bool()
        .unwrap_or_else(|| panic!("{what}: not a bool: {v}"))
}

/// The fields `modes --json` writes on any model, with `n` coordinates:
/// matrices, undamped and damped modes, their MAC (docs/cli.md).
fn check_modes_fields(v: &serde_json::Value, n: usize) {
    let matrices = field(v, "matrices");
    has_exactly(matrices, &["m", "c", "k"], "matrices");
    for name in ["m", "c", "k"] {
        matrix(field(matrices, name), (n, n), name);
    }
    let undamped = field(v, "undamped").as_array().expect("undamped array");
    assert_eq!(undamped.len(), n, "one undamped mode per coordinate");
    let mut last = 0.0;
    for (i, m) in undamped.iter().enumerate() {
        let what = format!("undamped[{i}]");
        has_exactly(m, &["omega_rad_s", "freq_hz", "rigid_body", "shape"], &what);
        let w = field(m, "omega_rad_s").as_f64().expect("omega_rad_s");
        let f = field(m, "freq_hz").as_f64().expect("freq_hz");
        assert!(w >= last, "{what}: ascending");
        last = w;
        assert!((f - w / std::f64::consts::TAU).abs() <= 1e-12 * w, "{what}");
        assert_eq!(boolean(field(m, "rigid_body"), &what), w == 0.0, "{what}");
        numbers(field(m, "shape"), n, &format!("{what}.shape"));
    }
    let damped = field(v, "damped").as_array().expect("damped array");
    assert!(!damped.is_empty() && damped.len() <= 2 * n, "{damped:?}");
    for (i, d) in damped.iter().enumerate() {
        let what = format!("damped[{i}]");
        has_exactly(
            d,
            &[
                "re",
                "im",
                "sigma_1_s",
                "omega_d_rad_s",
                "omega_n_rad_s",
                "zeta",
                "overdamped",
                "rigid_body",
                "shape_re",
                "shape_im",
            ],
            &what,
        );
        let num = |k: &str| {
            field(d, k)
                .as_f64()
                .unwrap_or_else(|| panic!("{what}.{k}: not a number"))
        };
        let (re, im) = (num("re"), num("im"));
        // λ = re + i im = sigma_1_s + i omega_d_rad_s, omega_n_rad_s = |λ|.
        assert_eq!((num("sigma_1_s"), num("omega_d_rad_s")), (re, im), "{what}");
        assert!((num("omega_n_rad_s") - re.hypot(im)).abs() <= 1e-12 * re.hypot(im));
        assert!(im >= 0.0, "{what}: a pair appears once, with im > 0");
        let overdamped = boolean(field(d, "overdamped"), &what);
        let rigid = boolean(field(d, "rigid_body"), &what);
        let zeta = field(d, "zeta");
        if overdamped || rigid {
            assert!(zeta.is_null() && im == 0.0, "{what}: {d}");
        } else {
            let z = zeta.as_f64().expect("zeta a number");
            assert!((z + re / re.hypot(im)).abs() < 1e-12, "{what}: ζ = −σ/|λ|");
        }
        numbers(field(d, "shape_re"), n, &format!("{what}.shape_re"));
        numbers(field(d, "shape_im"), n, &format!("{what}.shape_im"));
    }
    let mac = matrix(field(v, "mac"), (n, damped.len()), "mac");
    assert!(
        mac.iter()
            .flatten()
            .all(|x| (-1e-12..=1.0 + 1e-12).contains(x))
    );
}

/// `modes --json` of `model` (command-line words) in the one schema
/// docs/cli.md documents: every field with its type and dimensions, no
/// other; its name, coordinates, units, and every key with its value.
fn check_modes_json(
    source: &[&str],
    name: &str,
    coordinates: &[&str],
    units: &[&str],
) -> serde_json::Value {
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&[source, &["modes", "--json"]].concat())).expect("json");
    has_exactly(
        &v,
        &[
            "model",
            "coordinates",
            "units",
            "keys",
            "matrices",
            "undamped",
            "damped",
            "mac",
        ],
        name,
    );
    assert_eq!(field(&v, "model").as_str(), Some(name));
    let n = coordinates.len();
    assert_eq!(
        strings(field(&v, "coordinates"), n, "coordinates"),
        coordinates
    );
    assert_eq!(strings(field(&v, "units"), n, "units"), units);
    let network = handarm::physics::network::builtin::load(name)
        .expect("built-in")
        .network(name);
    let keys = field(&v, "keys");
    let names: Vec<String> = network
        .keys()
        .into_iter()
        .map(|k| network.key_name(k))
        .collect();
    has_exactly(
        keys,
        &names.iter().map(String::as_str).collect::<Vec<_>>(),
        "keys: every key NAME.FIELD",
    );
    for key in network.keys() {
        let k = network.key_name(key);
        assert_eq!(keys[&k].as_f64(), Some(network.get(key)), "{k}");
    }
    check_modes_fields(&v, n);
    v
}

/// Every field docs/cli.md documents for `modes --json`, with its type and
/// dimensions, on the seed arm and on a network: one schema, no other field.
#[test]
fn modes_json_has_the_documented_shape() {
    let v = check_modes_json(
        &[],
        "report",
        &[
            "palm",
            "forearm",
            "upper-arm.x",
            "upper-arm.y",
            "upper-arm.theta",
        ],
        &["m", "m", "m", "m", "rad"],
    );
    // The seed arm's keys are its model file's names, with its preset's
    // values under them (k1 is handle-palm.k).
    let report = handarm::Params::preset("report").expect("report");
    assert_eq!(v["keys"]["handle-palm.k"].as_f64(), Some(report.k1));
    assert_eq!(
        v["keys"]["upper-arm.rest_angle"].as_f64(),
        Some(report.theta_eq)
    );
    let u = v["undamped"].as_array().expect("undamped");
    let w = u[0]["omega_rad_s"].as_f64().expect("omega");
    assert!((w - 104.29822028).abs() < 1e-6);
    let d = v["damped"].as_array().expect("damped");
    assert_eq!(d.len(), 5);
    assert!((d[4]["zeta"].as_f64().expect("zeta") - 0.812641972562811).abs() < 1e-9);
    assert_eq!(d[0]["overdamped"], false);
    assert!(d.iter().all(|m| m["im"].as_f64().expect("im") > 0.0));
    check_modes_json(
        &["--model", "iso10068-c2-zh"],
        "iso10068-c2-zh",
        &["hand", "fingers"],
        &["m", "m"],
    );
}

#[test]
fn overdamped_modes_have_null_zeta_in_json() {
    let p = temp_file("heavy.toml", "preset = \"report\"\nc3 = 2e5\nc5 = 5e4\n");
    let v: serde_json::Value = serde_json::from_str(&stdout(&[
        "modes",
        "--json",
        "--params",
        p.to_str().expect("path"),
    ]))
    .expect("json");
    let real: Vec<_> = v["damped"]
        .as_array()
        .expect("damped")
        .iter()
        .filter(|m| m["overdamped"] == true)
        .collect();
    assert!(!real.is_empty());
    assert!(real.iter().all(|m| m["zeta"].is_null() && m["im"] == 0.0));
}

#[test]
fn frf_json_and_csv() {
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&["frf", "--hz", "50,100", "--json"])).expect("json");
    assert_eq!(v["hz"], serde_json::json!([50.0, 100.0]));
    // numpy.linalg.solve on the same matrices at 50 Hz.
    assert!((v["response"]["palm"]["re"][0].as_f64().expect("re") - 1.077791960154).abs() < 1e-9);
    assert!((v["impedance"]["re"][0].as_f64().expect("re") - 253.29439692915807).abs() < 1e-7);
    assert!((v["impedance"]["im"][0].as_f64().expect("im") - 61.82166120042576).abs() < 1e-7);
    // The default power is per unit handle acceleration amplitude.
    assert_eq!(v["power_basis"], "accel");
    assert!(v.get("amplitude_m").is_none() && v.get("power_w").is_none());
    let per_accel = &v["power_w_per_ms2_sq"];
    let rotation = &per_accel["elements"]["upper-arm.shoulder-rotation"];
    assert_eq!(rotation.as_array().map(Vec::len), Some(2));
    // The one schema: the seed's coordinates by name, its shoulder as a
    // link's.
    assert_eq!(v["coordinates"][0], "palm");
    assert_eq!(
        v["shoulder"]["upper-arm"]["x"]["re"]
            .as_array()
            .map(Vec::len),
        Some(2)
    );
    // The same motion as 1 mm of displacement: power × (Ω² X0)².
    let d: serde_json::Value = serde_json::from_str(&stdout(&[
        "frf",
        "--hz",
        "50,100",
        "--json",
        "--power-per",
        "displacement",
    ]))
    .expect("json");
    assert_eq!(d["power_basis"], "displacement");
    assert_eq!(d["amplitude_m"], 0.001);
    let vel: serde_json::Value = serde_json::from_str(&stdout(&[
        "frf",
        "--hz",
        "50,100",
        "--json",
        "--power-per",
        "velocity",
    ]))
    .expect("json");
    for (i, hz) in [50.0, 100.0].into_iter().enumerate() {
        let w = std::f64::consts::TAU * hz;
        let watts = d["power_w"]["total"][i].as_f64().expect("W");
        let a = per_accel["total"][i].as_f64().expect("per accel");
        let v = vel["power_w_per_ms_sq"]["total"][i]
            .as_f64()
            .expect("per velocity");
        let (acc, speed) = (w * w * 1e-3, w * 1e-3);
        assert!((a * acc * acc - watts).abs() < 1e-12 * watts, "{hz} Hz");
        assert!((v * speed * speed - watts).abs() < 1e-12 * watts, "{hz} Hz");
    }
    let csv = stdout(&[
        "frf",
        "--from-hz",
        "10",
        "--to-hz",
        "100",
        "--points",
        "5",
        "--csv",
    ]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("hz,palm_re,palm_im"));
    assert!(lines[0].contains(",upper-arm.shoulder_x_re,"));
    assert!(lines[0].ends_with(",power_group_upper-arm_w_per_ms2_sq,power_total_w_per_ms2_sq"));
    assert_eq!(lines[1].split(',').count(), lines[0].split(',').count());
}

#[test]
fn simulate_json_and_csv() {
    let v: serde_json::Value = serde_json::from_str(&stdout(&[
        "simulate",
        "--excitation",
        "sine:amp=0.001,hz=50",
        "--duration",
        "0.1",
        "--sample-hz",
        "1000",
        "--json",
    ]))
    .expect("json");
    assert_eq!(v["t"].as_array().map(Vec::len), Some(101));
    assert_eq!(
        v["q"][0],
        serde_json::json!([0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2])
    );
    assert_eq!(v["energy"]["input"].as_array().map(Vec::len), Some(101));
    let csv = stdout(&[
        "simulate",
        "--excitation",
        "free:mode=1,amp=0.001",
        "--duration",
        "0.01",
        "--csv",
        "--linear",
    ]);
    assert_eq!(csv.lines().count(), 12);
    let table = stdout(&[
        "simulate",
        "--excitation",
        "step:amp=0.001",
        "--duration",
        "0.05",
    ]);
    assert!(
        table.contains("largest |T + V + E_diss - W_in - E_0|"),
        "{table}"
    );
}

/// The subcommands a `--help` lists under "Commands:" (less `help`).
fn listed_commands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_owned)
        .collect()
}

/// The long flags a `--help` lists as options (`  -h, --help`,
/// `      --from-hz <F>`), not those its descriptions mention.
fn listed_flags(help: &str) -> std::collections::BTreeSet<String> {
    help.lines()
        .filter(|l| {
            let indent = l.len() - l.trim_start().len();
            indent <= 6 && l.trim_start().starts_with('-')
        })
        .flat_map(|l| {
            l.split_whitespace()
                .take_while(|t| t.starts_with('-'))
                .filter(|t| t.starts_with("--"))
                .map(|t| t.trim_end_matches(',').to_owned())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Every subcommand, as its words on the command line, with the flags of
/// its own (those of headless/src/main.rs and each command's file): what
/// its `--help` must list beside the global ones.
const SUBCOMMANDS: [(&str, &[&str]); 13] = [
    ("models", &["--json"]),
    ("model show", &[]),
    ("modes", &["--json"]),
    (
        "frf",
        &[
            "--from-hz",
            "--to-hz",
            "--points",
            "--hz",
            "--power-per",
            "--amplitude-m",
            "--json",
            "--csv",
        ],
    ),
    (
        "simulate",
        &[
            "--excitation",
            "--duration",
            "--sample-hz",
            "--linear",
            "--rtol",
            "--json",
            "--csv",
        ],
    ),
    (
        "figures",
        &[
            "--out",
            "--formats",
            "--width-mm",
            "--height-mm",
            "--dpi",
            "--no-gif",
            "--simulate",
            "--duration",
            "--iso-axis",
            "--data",
            "--sweep",
        ],
    ),
    (
        "render",
        &[
            "--mode",
            "--damped",
            "--decay",
            "--excitation",
            "--duration",
            "--frames",
            "--slow-motion",
            "--fps",
            "--size",
            "--amplitude",
            "--out",
            "--png-dir",
            "--png",
            "--svg",
            "--pdf",
            "--transparent",
            "--no-labels",
            "--no-ghost",
            "--quiet",
        ],
    ),
    (
        "exposure",
        &[
            "--tool",
            "--accel-ms2",
            "--hz",
            "--hours",
            "--task",
            "--json",
        ],
    ),
    (
        "sweep",
        &[
            "--param", "--from", "--to", "--points", "--log", "--json", "--csv", "--png", "--size",
        ],
    ),
    ("iso10068", &["--axis", "--json"]),
    (
        "fit",
        &[
            "--data",
            "--iso",
            "--glove-data",
            "--adapter-kg",
            "--free",
            "--bounds",
            "--out",
            "--starts",
            "--max-iterations",
            "--json",
            "--quiet",
        ],
    ),
    (
        "check-linear",
        &[
            "--mode",
            "--amplitude",
            "--periods",
            "--rtol",
            "--linear",
            "--json",
        ],
    ),
    ("glove", &["--k", "--c", "--adapter-kg", "--tool", "--json"]),
];

/// The flags every command takes (docs/cli.md).
const GLOBAL_FLAGS: [&str; 6] = [
    "--preset", "--params", "--model", "--set", "--glove", "--help",
];

/// Every subcommand the binary lists (and every subcommand of those) has a
/// help of its own: its usage line, the global flags and each flag of its
/// own, described; a subcommand added without an entry here fails.
#[test]
fn every_subcommand_has_help() {
    let top = stdout(&["--help"]);
    let mut listed = Vec::new();
    for command in listed_commands(&top) {
        let nested = listed_commands(&stdout(&[&command, "--help"]));
        if nested.is_empty() {
            listed.push(command);
        } else {
            listed.extend(nested.iter().map(|n| format!("{command} {n}")));
        }
    }
    let covered: Vec<&str> = SUBCOMMANDS.iter().map(|(path, _)| *path).collect();
    assert_eq!(
        listed, covered,
        "the subcommands `--help` lists, and those this test covers"
    );
    let top_flags = listed_flags(&top);
    for (path, own) in SUBCOMMANDS {
        let words: Vec<&str> = path.split(' ').collect();
        let help = stdout(&[&words[..], &["--help"]].concat());
        assert!(
            help.contains(&format!("Usage: handarm-headless {path} [OPTIONS]")),
            "{path}: its own usage line in\n{help}"
        );
        let flags = listed_flags(&help);
        for flag in GLOBAL_FLAGS.iter().chain(own.iter()) {
            assert!(flags.contains(*flag), "{path}: no {flag} in\n{help}");
        }
        for flag in own {
            assert!(!top_flags.contains(*flag), "{path}: {flag} is global");
            // Its own line (the flag, then a space or the end: `--png` is
            // not `--png-dir`) carries its help text after the name, or
            // the next line does (help text, not the next flag's line).
            let own_line = |l: &&str| {
                (l.trim_start().strip_prefix(flag))
                    .is_some_and(|rest| rest.is_empty() || rest.starts_with(' '))
            };
            let mut lines = help.lines().skip_while(|l| !own_line(l));
            let line = lines.next().unwrap_or_default();
            let described = line.trim_start().len() > flag.len() + 20
                || lines.next().is_some_and(|l| {
                    let t = l.trim_start();
                    !t.is_empty() && !t.starts_with('-')
                });
            assert!(described, "{path} {flag} has no help: {line}");
        }
    }
    // `model show` takes the name of a built-in model or preset.
    assert!(stdout(&["model", "show", "--help"]).contains("[NAME]"));
}

#[test]
fn bad_input_gets_one_clear_error() {
    let missing = user_error(&["modes", "--params", "/nonexistent/arm.toml"]);
    assert!(
        missing.starts_with("error: /nonexistent/arm.toml: cannot read the file"),
        "{missing}"
    );

    let syntax = temp_file("syntax.toml", "preset = \"report\"\nk1 = = 2\n");
    let e = user_error(&["modes", "--params", syntax.to_str().expect("path")]);
    assert!(
        e.contains("syntax.toml: TOML syntax error at line 2, column 6"),
        "{e}"
    );

    let unknown = temp_file("unknown.toml", "preset = \"report\"\nstiffness = 2\n");
    let e = user_error(&["modes", "--params", unknown.to_str().expect("path")]);
    assert!(e.contains("unknown.toml: unknown key `stiffness`"), "{e}");

    let rule = temp_file("rule.toml", "preset = \"report\"\nm3 = -2.1\n");
    let e = user_error(&["modes", "--params", rule.to_str().expect("path")]);
    assert!(
        e.ends_with("rule.toml: key `m3` = -2.1: must be between 1e-4 and 1000 kg"),
        "{e}"
    );

    let e = user_error(&["modes", "--preset", "strong"]);
    assert!(
        e.contains(
            "unknown model or preset `strong`; the models are seed-arm, iso10068-c2, report-fingers, the presets report, undamped"
        ),
        "{e}"
    );

    let e = user_error(&[
        "simulate",
        "--excitation",
        "sine:amp=0.001",
        "--duration",
        "1",
    ]);
    assert!(
        e.contains("excitation `sine:amp=0.001`: missing key `hz`"),
        "{e}"
    );

    let e = user_error(&[
        "simulate",
        "--excitation",
        "sine:amp=0.001,hz=5",
        "--duration",
        "-1",
    ]);
    assert!(
        e.contains("duration (s) = -1: must be a finite number > 0"),
        "{e}"
    );

    let rec = temp_file("rec.csv", "t,x\n0,0\n0.1,1\n0.1,2\n");
    let spec = format!("csv:path={}", rec.display());
    let e = user_error(&["simulate", "--excitation", &spec, "--duration", "1"]);
    assert!(
        e.contains("rec.csv: line 4: time 0.1 s does not increase"),
        "{e}"
    );

    let e = user_error(&["frf", "--from-hz", "100", "--to-hz", "10"]);
    assert!(e.contains("the end must be above the start"), "{e}");

    let e = user_error(&["frf", "--hz", "50,-3"]);
    assert!(
        e.contains("frequency -3 Hz: must be a finite number > 0"),
        "{e}"
    );

    let e = user_error(&[
        "frf",
        "--hz",
        "50",
        "--power-per",
        "displacement",
        "--amplitude-m",
        "0",
    ]);
    assert!(
        e.contains("--amplitude-m 0: must be a finite number > 0"),
        "{e}"
    );
    let e = user_error(&["frf", "--hz", "50", "--amplitude-m", "0.002"]);
    assert!(e.contains("--power-per displacement"), "{e}");

    let e = user_error(&[
        "simulate",
        "--excitation",
        "sine:amp=1e200,hz=50",
        "--duration",
        "0.1",
    ]);
    assert!(e.contains("diverged") && e.contains("at t = "), "{e}");
}

#[test]
fn clap_errors_are_exit_code_two() {
    let out = run(&["modes", "--preset", "report", "--params", "x.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let out = run(&["simulate", "--excitation", "sine:amp=1,hz=1"]);
    assert_eq!(out.status.code(), Some(2));
}

/// Whether `line` holds a run of more than `n` digits.
fn has_digit_run(line: &str, n: usize) -> bool {
    line.split(|c: char| !c.is_ascii_digit())
        .any(|run| run.len() > n)
}

#[test]
fn tables_stay_readable_at_the_edges_of_the_parameter_ranges() {
    // Masses, stiffnesses and j3g at the ends of their ranges: frequencies
    // near 1e9 Hz, impedances near 1e7 N s/m, shape components from 1e-12
    // to 3e4.
    let p = temp_file(
        "edges.toml",
        "preset = \"report\"\nk1 = 1e12\nm1 = 1e-4\nk2 = 1e12\nk3 = 1e12\nk4 = 1e12\nk5 = 1e12\nm2 = 1e3\nm3 = 1e-4\nj3g = 1e-9\nkt3 = 1e6\nc1 = 0\nct3 = 1e-4\n",
    );
    let mild = temp_file("mild.toml", "preset = \"report\"\nk1 = 1e12\nm1 = 1e-4\n");
    for file in [&p, &mild] {
        let f = file.to_str().expect("path");
        let commands: [&[&str]; 5] = [
            &["--params", f, "modes"],
            &["--params", f, "frf", "--hz", "1,1000"],
            &[
                "--params",
                f,
                "frf",
                "--hz",
                "1e-3,1e5",
                "--power-per",
                "velocity",
            ],
            &[
                "--params", f, "sweep", "--param", "k1", "--from", "1e11", "--to", "1e12",
                "--points", "3", "--log",
            ],
            &[
                "--params",
                f,
                "exposure",
                "--accel-ms2",
                "1000",
                "--hz",
                "10000",
                "--hours",
                "24",
            ],
        ];
        for args in commands {
            let out = stdout(args);
            for line in out.lines() {
                assert!(line.chars().count() < 200, "{args:?}: long line {line:?}");
                assert!(!has_digit_run(line, 12), "{args:?}: digits in {line:?}");
            }
            // The frf rows line up with their header.
            if args.contains(&"frf") {
                let lines: Vec<&str> = out.lines().skip(3).collect();
                let width = lines[0].chars().count();
                for line in &lines {
                    assert_eq!(line.chars().count(), width, "{args:?}: {line:?}");
                }
            }
        }
    }
    // The exposure table at its own edges (the smallest value and time).
    let out = stdout(&[
        "exposure",
        "--accel-ms2",
        "0.001",
        "--hz",
        "1",
        "--hours",
        "0.001",
    ]);
    for line in out.lines() {
        assert!(!has_digit_run(line, 12), "digits in {line:?}");
    }
}
