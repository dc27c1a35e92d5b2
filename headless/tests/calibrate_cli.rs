//! `iso10068` and `fit` end to end: the band comparison's numbers and
//! JSON, a fit to a CSV a user writes, the fitted file loading in every
//! command, and the refusals.

mod common;

use common::{run, stdout, temp_file, user_error};
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&stdout(args)).expect("JSON")
}

#[test]
fn the_report_arm_lies_in_the_zh_band_in_6_of_18_bands() {
    let v = json(&["iso10068", "--json"]);
    assert_eq!(v["axis"], "zh");
    let bands = v["bands"].as_array().expect("bands");
    assert_eq!(bands.len(), 18);
    let inside = bands.iter().filter(|b| b["inside_abs"] == true).count();
    assert_eq!(inside, 6);
    assert!((v["inside_fraction_abs"].as_f64().expect("f") - 6.0 / 18.0).abs() < 1e-12);
    assert!((v["rms_ln_abs"].as_f64().expect("rms") - 0.677).abs() < 0.001);
    // Band 40 Hz of the shipped table, and the model's |Z| there from frf.
    let b40 = &bands[6];
    assert_eq!(b40["hz"], 40.0);
    assert_eq!(
        (
            b40["iso_mean_abs"].as_f64(),
            b40["iso_lower_abs"].as_f64(),
            b40["iso_upper_abs"].as_f64()
        ),
        (Some(315.0), Some(240.0), Some(358.0))
    );
    let frf = json(&["frf", "--hz", "40", "--json"]);
    let re = frf["impedance"]["re"][0].as_f64().expect("re");
    let im = frf["impedance"]["im"][0].as_f64().expect("im");
    let abs = b40["model_abs"].as_f64().expect("abs");
    assert!((abs - re.hypot(im)).abs() < 1e-9 * abs);
    assert!((b40["model_deg"].as_f64().expect("deg") - im.atan2(re).to_degrees()).abs() < 1e-9);
    // The table says the same.
    let table = stdout(&["iso10068"]);
    assert!(table.contains("|Z| in 6 of 18 bands (33 %)"), "{table}");
    // The other axes exist.
    let x = json(&["iso10068", "--axis", "xh", "--json"]);
    assert_eq!(x["axis"], "xh");
    assert_eq!(x["bands"][17]["iso_mean_abs"], 292.0);
}

#[test]
fn the_calibrated_preset_lies_in_all_18_zh_bands() {
    let v = json(&["--preset", "iso10068-zh", "iso10068", "--json"]);
    assert_eq!(v["axis"], "zh");
    let bands = v["bands"].as_array().expect("bands");
    assert_eq!(bands.len(), 18);
    let abs = bands.iter().filter(|b| b["inside_abs"] == true).count();
    let deg = bands.iter().filter(|b| b["inside_deg"] == true).count();
    assert_eq!((abs, deg), (18, 18));
    assert_eq!(v["inside_fraction_abs"], 1.0);
    assert_eq!(v["inside_fraction_deg"], 1.0);
    assert!((v["rms_ln_abs"].as_f64().expect("rms") - 0.0412).abs() < 5e-4);
    assert!((v["rms_phase_deg"].as_f64().expect("rms") - 1.95).abs() < 0.01);
    let table = stdout(&["--preset", "iso10068-zh", "iso10068"]);
    assert!(
        table.contains("|Z| in 18 of 18 bands (100 %), phase in 18 of 18 (100 %)"),
        "{table}"
    );
}

#[test]
fn a_fit_to_a_users_csv_recovers_the_arm_that_made_it() {
    // Data written from the frf of a hidden arm (k1 and c1 changed), as
    // apparent mass; the fit starts from the report arm.
    let hidden = temp_file("hidden.toml", "preset = \"report\"\nk1 = 120000\nc1 = 60\n");
    let hidden_s = hidden.to_str().expect("path");
    let frf = json(&[
        "--params",
        hidden_s,
        "frf",
        "--from-hz",
        "10",
        "--to-hz",
        "500",
        "--points",
        "30",
        "--json",
    ]);
    let mut csv = String::from("# apparent mass of a hidden arm\nhz,m_re,m_im\n");
    let hz = frf["hz"].as_array().expect("hz");
    for (i, f) in hz.iter().enumerate() {
        let re = frf["apparent_mass"]["re"][i].as_f64().expect("re");
        let im = frf["apparent_mass"]["im"][i].as_f64().expect("im");
        csv += &format!("{},{re},{im}\n", f.as_f64().expect("hz"));
    }
    let data = temp_file("measured.csv", &csv);
    let fitted = data.with_file_name("fitted.toml");
    let v = json(&[
        "fit",
        "--data",
        data.to_str().expect("path"),
        "--free",
        "k1,c1",
        "--out",
        fitted.to_str().expect("path"),
        "--json",
        "--quiet",
    ]);
    assert_eq!(v["converged"], true);
    let free = v["free"].as_array().expect("free");
    let k1 = free[0]["value"].as_f64().expect("k1");
    let c1 = free[1]["value"].as_f64().expect("c1");
    assert!((k1 - 120000.0).abs() < 1e-4 * 120000.0, "{k1}");
    assert!((c1 - 60.0).abs() < 1e-4 * 60.0, "{c1}");
    assert!(v["rms_ln_abs"].as_f64().expect("rms") < 1e-6);
    assert!(v["rms_ln_abs_before"].as_f64().expect("rms") > 0.01);
    assert_eq!(v["residuals"].as_array().expect("residuals").len(), 30);
    assert_eq!(v["correlation"].as_array().expect("corr").len(), 2);
    assert_eq!(v["params"]["palm.mass"], 0.5);
    // The fitted file loads in every command.
    let modes = json(&["--model", fitted.to_str().expect("path"), "modes", "--json"]);
    assert!((modes["keys"]["handle-palm.k"].as_f64().expect("k1") - k1).abs() < 1e-9 * k1);
    // The report names what it fitted.
    let text = stdout(&[
        "fit",
        "--data",
        data.to_str().expect("path"),
        "--free",
        "k1,c1,k5",
        "--quiet",
    ]);
    assert!(text.contains("NOT IDENTIFIABLE"), "{text}");
}

#[test]
fn bad_fits_are_one_line() {
    let e = user_error(&["fit", "--iso", "zz", "--free", "k1"]);
    assert!(e.contains("zz") && e.contains("zh"), "{e}");
    let e = user_error(&["fit", "--iso", "zh", "--free", "k9"]);
    assert!(e.contains("k9"), "{e}");
    let e = user_error(&["fit", "--iso", "zh", "--free", "k1", "--bounds", "k1=5..1"]);
    assert!(e.contains("0 < lower < upper"), "{e}");
    let e = user_error(&["fit", "--iso", "zh", "--free", "k1", "--bounds", "c1=1..5"]);
    assert!(e.contains("not a free parameter"), "{e}");
    let bad = temp_file("bad.csv", "hz,z_abs,z_deg\n10,100,5\n10,120,6\n");
    let e = user_error(&["fit", "--data", bad.to_str().expect("path"), "--free", "k1"]);
    assert!(e.contains("line 3, column `hz`"), "{e}");
    let two = temp_file("two.csv", "hz,z_abs,z_deg\n10,100,5\n20,120,6\n");
    let e = user_error(&[
        "fit",
        "--data",
        two.to_str().expect("path"),
        "--free",
        "k1,c1,m1",
    ]);
    assert!(e.contains("2 data points for 3 free parameters"), "{e}");
    let e = user_error(&[
        "fit",
        "--iso",
        "zh",
        "--free",
        "k1",
        "--out",
        "/no/such/dir/f.toml",
    ]);
    assert!(e.contains("does not exist"), "{e}");
    let out = run(&["fit", "--free", "k1"]);
    assert_eq!(out.status.code(), Some(2));
}
