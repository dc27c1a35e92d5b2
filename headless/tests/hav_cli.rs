//! The `exposure`, `sweep` and `check-linear` subcommands end to end: the
//! standards' worked examples through the binary, the documented JSON and
//! CSV shapes, and one clear error with exit code 2 for bad input.

mod common;

use common::{run, stdout, user_error};

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&stdout(args)).expect("json")
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn exposure_reproduces_the_iso_5349_2_examples() {
    // E.2.1: 7.4 m/s² for 2.5 h gives A(8) = 4.1 m/s².
    let v = json(&["exposure", "--task", "7.4:2.5", "--json"]);
    assert_eq!(format!("{:.1}", num(&v["a8_ms2"])), "4.1");
    // E.3: 4.6 × 2 h, 6.0 × 1 h, 3.6 × 2 h: partials 2.30, 2.12, 1.80, A(8) 3.6.
    let v = json(&[
        "exposure", "--task", "4.6:2", "--task", "6.0:1", "--task", "3.6:2", "--json",
    ]);
    let partials: Vec<String> = v["tasks"]
        .as_array()
        .expect("tasks")
        .iter()
        .map(|t| format!("{:.2}", num(&t["a8_ms2"])))
        .collect();
    assert_eq!(partials, ["2.30", "2.12", "1.80"]);
    assert_eq!(format!("{:.1}", num(&v["a8_ms2"])), "3.6");
    assert_eq!(v["verdict"], "action_value_reached");
    // No frequencies given: no arm response.
    assert_eq!(v["response"].as_array().map(Vec::len), Some(0));
    // HSE: 5 m/s² for 3 h is 150 points.
    let v = json(&[
        "exposure",
        "--accel-ms2",
        "5",
        "--hz",
        "50",
        "--hours",
        "3",
        "--json",
    ]);
    assert!((num(&v["points"]) - 150.0).abs() < 1e-9);
}

#[test]
fn exposure_of_a_tool_preset() {
    let v = json(&[
        "exposure",
        "--tool",
        "hammer-drill",
        "--hours",
        "2",
        "--json",
    ]);
    let task = &v["tasks"][0];
    assert_eq!(task["accel_ms2"], 9.0);
    assert_eq!(task["freq_hz"], 72.0);
    assert!(task["source"].as_str().expect("source").contains("HSE"));
    // 9 √(2/8) = 4.5 m/s²; 2 · 81 · 2 = 324 points; 8 (2.5/9)² h to the EAV.
    assert!((num(&v["a8_ms2"]) - 4.5).abs() < 1e-12);
    assert!((num(&v["points"]) - 324.0).abs() < 1e-9);
    assert!((num(&task["hours_to_action"]) - 8.0 * (2.5f64 / 9.0).powi(2)).abs() < 1e-12);
    assert!((num(&task["hours_to_limit"]) - 8.0 * (5.0f64 / 9.0).powi(2)).abs() < 1e-12);
    // D_y = 31.8 · 4.5^-1.06 (ISO 5349-1 Annex C).
    assert!((num(&v["vwf_years"]) - 31.8 * 4.5f64.powf(-1.06)).abs() < 1e-9);
    let r = &v["response"][0];
    // |Wh(72 Hz)| = 0.22371; x0 = √2 (9/0.22371) / (2π 72)².
    assert!((num(&r["wh_magnitude"]) - 0.22371).abs() < 5e-6);
    assert!((num(&r["handle_amplitude_m"]) - 2.78e-4).abs() < 5e-7);
    // The power absorbed at the handle, ½|V|² Re Z, is the dampers' sum.
    let p = &r["damper_power_w"];
    let sum: f64 = [
        "handle-palm",
        "palm-forearm",
        "forearm-elbow",
        "upper-arm.shoulder-x",
        "upper-arm.shoulder-y",
        "upper-arm.shoulder-rotation",
    ]
    .iter()
    .map(|k| num(&p[*k]))
    .sum();
    let absorbed = num(&r["absorbed_power_w"]);
    assert!(
        (sum - absorbed).abs() < 1e-9 * absorbed,
        "{sum} vs {absorbed}"
    );
    assert!((num(&r["damper_power_sum_w"]) - sum).abs() < 1e-12 * sum);
    // Only the palm touches the handle: the others' weighted values are
    // informative.
    for (point, informative) in [
        ("palm", false),
        ("forearm", true),
        ("upper-arm.elbow", true),
        ("upper-arm.shoulder", true),
    ] {
        let pm = &r["points"][point];
        let t = num(&pm["transmissibility"]);
        assert!(
            (num(&pm["weighted_accel_ms2"]) - 9.0 * t).abs() < 1e-9,
            "{point}"
        );
        // Wh is defined for the hand only.
        assert_eq!(pm["weighted_accel_informative"], informative, "{point}");
    }
    let table = stdout(&["exposure", "--tool", "hammer-drill", "--hours", "2"]);
    for line in [
        "hammer-drill                 9.00    2.00       4.50     324           37 min       2 h 28 min",
        "Verdict (Directive 2002/44/EC): A(8) = 4.50 m/s², 324 points: at or above the exposure action value",
        "The whole vibration value is applied along the model's axis, ISO 5349-1's zh.",
        "* informative: Wh (ISO 5349-1, ISO 8041-1) is defined for the hand only",
        "sum over the dampers",
    ] {
        assert!(table.contains(line), "missing {line:?} in\n{table}");
    }
    // The weighted values of the points the handle does not touch carry
    // the mark, the palm's does not.
    for (point, marked) in [
        ("palm ", false),
        ("forearm ", true),
        ("upper-arm.elbow ", true),
        ("upper-arm.shoulder ", true),
    ] {
        let row = table
            .lines()
            .find(|l| l.starts_with(point))
            .unwrap_or_else(|| panic!("no row {point:?} in\n{table}"));
        assert_eq!(row.ends_with('*'), marked, "{row}");
    }
}

#[test]
fn exposure_bad_input_gets_one_clear_error() {
    let e = user_error(&["exposure", "--tool", "jackhammer", "--hours", "1"]);
    assert!(
        e.contains("unknown tool `jackhammer`; the tools are"),
        "{e}"
    );
    let e = user_error(&["exposure", "--tool", "hammer-drill"]);
    assert!(e.contains("--hours"), "{e}");
    let e = user_error(&["exposure", "--tool", "hammer-drill", "--hours", "-2"]);
    assert!(
        e.contains("daily duration (h) of `hammer-drill` = -2: must be > 0 and at most 24"),
        "{e}"
    );
    let e = user_error(&["exposure", "--task", "9@72:20", "--task", "5:10"]);
    assert!(e.contains("the tasks add up to 30 h"), "{e}");
    let e = user_error(&["exposure", "--task", "hammer-drill"]);
    assert!(
        e.contains("task `hammer-drill`: expected TOOL:HOURS"),
        "{e}"
    );
    let e = user_error(&["exposure", "--accel-ms2", "5", "--hz", "0", "--hours", "1"]);
    assert!(e.contains("= 0: must lie between 1 and 10000"), "{e}");
    // clap's own refusals are exit code 2 too.
    let out = run(&["exposure", "--tool", "hammer-drill", "--task", "4:1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

#[test]
fn sweep_tracks_the_modes_through_json_and_csv() {
    let v = json(&[
        "sweep", "--param", "k5", "--from", "1e3", "--to", "2e6", "--points", "11", "--log",
        "--json",
    ]);
    // The seed's flat name is an alias of the model file's key.
    assert_eq!(v["param"], "upper-arm.ky");
    let steps = v["steps"].as_array().expect("steps");
    assert_eq!(steps.len(), 11);
    // The y3 mode (ω² = k5/m3 at theta_eq = pi/2) is curve 1: its frequency
    // follows √(k5/m3) at every step while its mode number climbs.
    let mut numbers = Vec::new();
    for s in steps {
        let w = (num(&s["value"]) / 2.1).sqrt();
        let c1 = &s["undamped"][0];
        assert!((num(&c1["omega_rad_s"]) - w).abs() < 1e-9 * w);
        numbers.push(c1["mode"].as_u64().expect("mode"));
        assert_eq!(s["damped"].as_array().map(Vec::len), Some(5));
    }
    assert_eq!(numbers.first(), Some(&1));
    assert_eq!(numbers.last(), Some(&4));
    assert!(steps[0]["undamped"][0]["mac"].is_null());
    assert!(num(&steps[1]["undamped"][0]["mac"]) > 0.999_999);

    let csv = stdout(&[
        "sweep", "--param", "theta_eq", "--from", "0.5", "--to", "2.5", "--points", "3", "--csv",
    ]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "step,upper-arm.rest_angle,kind,curve,mode,omega_rad_s,freq_hz,sigma_1_s,omega_d_rad_s,zeta,mac"
    );
    // 3 steps × (5 undamped + 5 damped) rows.
    assert_eq!(lines.len(), 1 + 30);
    assert!(lines.iter().skip(1).all(|l| l.split(',').count() == 11));

    let table = stdout(&[
        "sweep", "--param", "theta_eq", "--from", "0.5", "--to", "2.5", "--points", "9",
    ]);
    // Between 0.5 and 0.75 rad the arm mode (curve 3) passes the palm mode
    // (105.47 Hz, curve 4): their mode numbers swap.
    assert!(table.contains("  0.500000  1 2 3 4 5 "), "{table}");
    assert!(table.contains("  0.750000  1 2 4 3 5 "), "{table}");
}

#[test]
fn sweep_bad_input_gets_one_clear_error() {
    let e = user_error(&[
        "sweep", "--param", "lg", "--from", "0.1", "--to", "0.4", "--points", "7",
    ]);
    assert_eq!(
        e,
        "error: sweep step 6 of 7: upper-arm.com = 0.35: must be <= upper-arm.length = 0.328 (the centre of mass lies on the link)"
    );
    let e = user_error(&[
        "sweep",
        "--param",
        "stiffness",
        "--from",
        "1",
        "--to",
        "2",
        "--points",
        "3",
    ]);
    assert!(
        e.contains("--param stiffness: preset `report` has no such key; its keys are palm.mass,")
            && e.ends_with("(or the seed arm's flat names m1 ... theta_eq)"),
        "{e}"
    );
    let e = user_error(&[
        "sweep", "--param", "k1", "--from", "-1", "--to", "2", "--points", "3", "--log",
    ]);
    assert!(e.ends_with("a log sweep needs both ends > 0"), "{e}");
    let e = user_error(&[
        "sweep", "--param", "theta_eq", "--from", "1", "--to", "4", "--points", "4",
    ]);
    assert!(
        e.contains(
            "sweep step 4 of 4: upper-arm.rest_angle = 4: must lie between 0.001 and pi - 0.001"
        ),
        "{e}"
    );
}

#[test]
fn check_linear_agrees_at_small_and_parts_at_large_amplitude() {
    let small = json(&[
        "check-linear",
        "--mode",
        "1",
        "--amplitude",
        "1e-5",
        "--json",
    ]);
    let large = json(&[
        "check-linear",
        "--mode",
        "1",
        "--amplitude",
        "0.02",
        "--json",
    ]);
    for v in [&small, &large] {
        assert_eq!(v["mode"], 1);
        // The eigenvalue of `modes`: λ1 = −46.60 + 96.93i.
        assert!((num(&v["linear"]["sigma_1_s"]) + 46.60).abs() < 5e-3);
        assert!((num(&v["linear"]["omega_d_rad_s"]) - 96.93).abs() < 5e-3);
    }
    // The acceptance bound: 0.1 % at small amplitude.
    assert!(num(&small["difference_pct"]["sigma_1_s"]).abs() < 0.1);
    assert!(num(&small["difference_pct"]["omega_d_rad_s"]).abs() < 0.1);
    // At 2 cm they part by far more than the small-amplitude difference.
    let (s, l) = (
        num(&small["relative_distance"]),
        num(&large["relative_distance"]),
    );
    assert!(l > 1000.0 * s && l > 1e-5, "small {s}, large {l}");
    let table = stdout(&["check-linear", "--mode", "3", "--amplitude", "1e-5"]);
    for row in [
        "sigma 1/s",
        "w_d rad/s",
        "f_d Hz",
        "w_n rad/s",
        "zeta",
        "diff %",
    ] {
        assert!(table.contains(row), "missing {row} in\n{table}");
    }
}

#[test]
fn check_linear_bad_input_gets_one_clear_error() {
    let e = user_error(&["check-linear", "--mode", "9", "--amplitude", "1e-3"]);
    assert_eq!(
        e,
        "error: mode 9: the model has 5 damped modes; give 1 to 5"
    );
    let e = user_error(&["check-linear", "--mode", "1", "--amplitude", "-1"]);
    assert_eq!(e, "error: amplitude (m) = -1: must be a finite number > 0");
    let e = user_error(&[
        "check-linear",
        "--mode",
        "1",
        "--amplitude",
        "1e-3",
        "--rtol",
        "1",
    ]);
    assert!(
        e.contains("relative tolerance = 1: must lie between"),
        "{e}"
    );
}
