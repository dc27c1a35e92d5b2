//! The `handarm-headless` binary end to end: outputs, and one clear error
//! with exit code 2 for every kind of bad input.

mod common;

use common::{run, stdout, temp_file, user_error};

#[test]
fn modes_prints_the_reports_table() {
    let out = stdout(&["modes"]);
    for row in [
        "   1      104.30     16.600     0.0790    0.7159    0.7252    0.0000    2.1932",
        "   2      138.40     22.027     0.0000    0.0000    0.0000    0.6901    0.0000",
        "   1      -46.60       96.93      107.55     17.117   0.4333",
        "   5    -1090.21      781.82     1341.57    213.517   0.8126",
    ] {
        assert!(out.contains(row), "missing row {row:?} in\n{out}");
    }
}

#[test]
fn modes_json_has_the_documented_shape() {
    let v: serde_json::Value = serde_json::from_str(&stdout(&["modes", "--json"])).expect("json");
    assert_eq!(v["params"]["k1"], 195810.0);
    assert_eq!(v["matrices"]["k"].as_array().map(Vec::len), Some(5));
    let u = v["undamped"].as_array().expect("undamped");
    assert_eq!(u.len(), 5);
    let w = u[0]["omega_rad_s"].as_f64().expect("omega");
    assert!((w - 104.29822028).abs() < 1e-6);
    assert!((u[0]["freq_hz"].as_f64().expect("hz") - w / std::f64::consts::TAU).abs() < 1e-9);
    let d = v["damped"].as_array().expect("damped");
    assert_eq!(d.len(), 5);
    assert!((d[4]["zeta"].as_f64().expect("zeta") - 0.812641972562811).abs() < 1e-9);
    assert_eq!(d[0]["overdamped"], false);
    assert!(d.iter().all(|m| m["im"].as_f64().expect("im") > 0.0));
    assert_eq!(d[1]["shape_re"].as_array().map(Vec::len), Some(5));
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
    assert!((v["response"]["x1"]["re"][0].as_f64().expect("re") - 1.077791960154).abs() < 1e-9);
    assert!((v["impedance"]["re"][0].as_f64().expect("re") - 253.29439692915807).abs() < 1e-7);
    assert!((v["impedance"]["im"][0].as_f64().expect("im") - 61.82166120042576).abs() < 1e-7);
    // The default power is per unit handle acceleration amplitude.
    assert_eq!(v["power_basis"], "accel");
    assert!(v.get("amplitude_m").is_none() && v.get("power_w").is_none());
    let per_accel = &v["power_w_per_ms2_sq"];
    assert_eq!(per_accel["ct3"].as_array().map(Vec::len), Some(2));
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
    assert!(lines[0].starts_with("hz,x1_re,x1_im"));
    assert!(lines[0].ends_with(",power_ct3_w_per_ms2_sq,power_total_w_per_ms2_sq"));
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

#[test]
fn every_subcommand_has_help() {
    for sub in ["modes", "frf", "simulate"] {
        let out = stdout(&[sub, "--help"]);
        assert!(
            out.contains("--preset") && out.contains("--params"),
            "{sub}: {out}"
        );
    }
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
