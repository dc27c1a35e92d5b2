//! Every analysis command's output, for the seed arm's presets and the
//! built-in networks, against a stored fixture (`tests/fixture/`): the
//! numbers that must not move while the seed arm and the networks become
//! one model (issue 26).
//!
//! Each case is one command line; its stdout is stored as
//! `fixture/MODEL/COMMAND.txt` or `.json`. Tables must come back byte for
//! byte (every digit of every number). JSON must have the same fields,
//! strings, booleans and nulls, and every number within 1e-12 relative of
//! the stored one (plus 1e-15 of the largest where it is one of an array
//! of numbers: a shape's noise-level entries move with the arithmetic,
//! its others must not); a simulation's within 1e-9 of
//! the peak of its field (`q`, `qd`, each energy), as the integrator's
//! own error is far above 1e-12.
//!
//! A fit is the exception: it stops where a step is below 1e-9 in the
//! logarithm of each value, on a Jacobian by central differences, so a
//! change in the last bits of the response moves its path (the number of
//! iterations) and its values by up to 1e-7 relative (a new leaf
//! elimination in the network response moved model 2's standard errors by
//! 1e-7 and correlations by 2e-9). Its numbers, in the table and the
//! JSON, are held to [`FIT_RELATIVE`] or one unit of the last printed
//! digit, and the iteration count not at all.
//!
//! Bless a deliberate change with `HANDARM_BLESS=1 cargo test -p
//! handarm-headless --test outputs`, and say in the commit what changed
//! and why.

mod common;

use std::path::{Path, PathBuf};

use serde_json::Value;

/// The models: how the command line names each, and its fixture folder.
const MODELS: [(&str, &[&str]); 5] = [
    ("report", &["--preset", "report"]),
    ("iso10068-zh", &["--preset", "iso10068-zh"]),
    ("iso10068-c2-zh", &["--model", "iso10068-c2-zh"]),
    ("iso10068-c2-xh", &["--model", "iso10068-c2-xh"]),
    ("report-fingers", &["--model", "report-fingers"]),
];

/// A sweep key, its range, and the keys a fit frees, per model (the seed
/// arm's presets take its flat names, which stay as aliases).
fn model_keys(model: &str) -> (&'static str, [&'static str; 2], &'static str) {
    match model {
        "report" | "iso10068-zh" => ("theta_eq", ["0.5", "2.5"], "k1,c1,m1"),
        "report-fingers" => (
            "finger-link.k",
            ["4000", "40000"],
            "handle-palm.k,handle-palm.c,palm.mass",
        ),
        _ => (
            "palm-contact.k",
            ["20000", "80000"],
            "palm-contact.k,palm-contact.c,hand.mass",
        ),
    }
}

/// The commands of one model, each a name and its arguments (after the
/// model's own).
fn commands(model: &str) -> Vec<(String, Vec<String>)> {
    let (sweep_key, [from, to], free) = model_keys(model);
    let linear = model.starts_with("iso10068-c2");
    let mut check_linear = "check-linear --mode 1 --amplitude 0.001 --periods 2".to_owned();
    if linear {
        // No link: the model is linear, and only the method's check runs.
        check_linear.push_str(" --linear");
    }
    let plain = [
        ("modes", "modes".to_owned()),
        // A value set by its key (the seed arm's by its flat alias).
        ("modes-set", format!("--set {sweep_key}={from} modes")),
        ("frf", "frf --from-hz 2 --to-hz 800 --points 30".to_owned()),
        (
            "frf-velocity",
            "frf --hz 5,16.6,63,250 --power-per velocity".to_owned(),
        ),
        (
            "simulate",
            "simulate --excitation sine:amp=0.001,hz=40 --duration 0.1 --sample-hz 400".to_owned(),
        ),
        (
            "sweep",
            format!("sweep --param {sweep_key} --from {from} --to {to} --points 5"),
        ),
        ("iso10068", "iso10068".to_owned()),
        (
            "fit",
            format!("fit --iso zh --free {free} --starts 2 --max-iterations 60"),
        ),
        (
            "glove",
            "glove --k 30000 --c 30 --tool hammer-drill".to_owned(),
        ),
        (
            "exposure",
            "exposure --tool hammer-drill --hours 2".to_owned(),
        ),
        ("check-linear", check_linear),
    ];
    let mut cases = Vec::new();
    for (name, line) in plain {
        let args: Vec<String> = line.split(' ').map(str::to_owned).collect();
        cases.push((format!("{name}.txt"), args.clone()));
        let mut json = args;
        json.push("--json".to_owned());
        cases.push((format!("{name}.json"), json));
    }
    cases
}

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixture")
}

/// A component of a vector (a mode shape, a row of M, C, K or the MAC)
/// may also move by this much of the vector's largest: about 5 units in
/// the last place of that largest, the rounding of a sum over the
/// vector's scale (a shape's noise-level entries, 6e-17 where cos θ̃
/// rounds at θ̃ = π/2, move with the arithmetic; an entry of 1e-3 of the
/// largest or more can move by at most 2e-12 of itself). A series over
/// frequency is no vector: each of its entries is held to itself.
const ARITHMETIC_FLOOR: f64 = 1e-15;

/// Whether the array at `path` is a vector in the sense of
/// [`ARITHMETIC_FLOOR`].
fn is_vector(path: &str) -> bool {
    path.contains("shape") || path.starts_with(".matrices") || path.starts_with(".mac")
}

/// How close a fit's numbers must come back: six digits, far inside what
/// a wrong formula would move, far outside the 1e-7 its path can.
const FIT_RELATIVE: f64 = 1e-6;

/// How close a number must come back.
#[derive(Debug, Clone, Copy)]
enum Tolerance {
    /// Relative to itself (with [`ARITHMETIC_FLOOR`] in vectors).
    Relative(f64),
    /// Relative to the peak of its field (`energy.kinetic`); in a field of
    /// rows (`q`, `qd`: a row a sample), to how far its column moves
    /// (its range; a coordinate that does not move, to 1e-6 of its size).
    OfPeak(f64),
}

/// The largest magnitude of any number in `v`.
fn peak(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().map_or(0.0, f64::abs),
        Value::Array(a) => a.iter().map(peak).fold(0.0, f64::max),
        Value::Object(o) => o.values().map(peak).fold(0.0, f64::max),
        _ => 0.0,
    }
}

/// Every difference between `got` and `want` at `path`, beyond `tol`
/// (`scale`: the magnitude the number is reckoned against, where it is
/// not itself).
fn differences(
    path: &str,
    got: &Value,
    want: &Value,
    tol: Tolerance,
    scale: Option<f64>,
    out: &mut Vec<String>,
) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (
                g.as_f64().unwrap_or(f64::NAN),
                w.as_f64().unwrap_or(f64::NAN),
            );
            let bound = match tol {
                Tolerance::Relative(r) => r * w.abs() + ARITHMETIC_FLOOR * scale.unwrap_or(0.0),
                Tolerance::OfPeak(r) => r * scale.unwrap_or(w.abs()),
            };
            if (g - w).abs() > bound || (g - w).is_nan() {
                out.push(format!("{path}: {g:e}, stored {w:e} (bound {bound:e})"));
            }
        }
        (Value::Array(g), Value::Array(w)) => {
            if g.len() != w.len() {
                out.push(format!("{path}: {} entries, stored {}", g.len(), w.len()));
                return;
            }
            let numbers = w.iter().all(Value::is_number);
            let scale = match tol {
                Tolerance::Relative(_) if numbers && is_vector(path) => Some(peak(want)),
                _ => scale,
            };
            for (i, (g, w)) in g.iter().zip(w).enumerate() {
                differences(&format!("{path}[{i}]"), g, w, tol, scale, out);
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            let (gk, wk): (Vec<_>, Vec<_>) = (g.keys().collect(), w.keys().collect());
            if gk != wk {
                out.push(format!("{path}: fields {gk:?}, stored {wk:?}"));
                return;
            }
            for (key, wv) in w {
                let here = format!("{path}.{key}");
                match (tol, wv, &g[key]) {
                    (Tolerance::OfPeak(r), Value::Array(rows), Value::Array(got))
                        if rows.iter().all(Value::is_array) =>
                    {
                        column_differences(&here, got, rows, r, out);
                    }
                    (Tolerance::OfPeak(_), Value::Array(_), gv) => {
                        differences(&here, gv, wv, tol, Some(peak(wv)), out);
                    }
                    (_, _, gv) => differences(&here, gv, wv, tol, scale, out),
                }
            }
        }
        _ if got == want => {}
        _ => out.push(format!("{path}: {got}, stored {want}")),
    }
}

/// The differences of a field of rows (`q`: a row a sample), each number
/// within `r` of how far its column moves.
fn column_differences(path: &str, got: &[Value], want: &[Value], r: f64, out: &mut Vec<String>) {
    if got.len() != want.len() {
        out.push(format!("{path}: {} rows, stored {}", got.len(), want.len()));
        return;
    }
    let column = |j: usize| want.iter().filter_map(move |row| row.get(j)?.as_f64());
    let width = want.first().and_then(Value::as_array).map_or(0, Vec::len);
    for j in 0..width {
        let (lo, hi) = column(j).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        let size = column(j).fold(0.0, |m: f64, x| m.max(x.abs()));
        let scale = (hi - lo).max(1e-6 * size);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let here = format!("{path}[{i}][{j}]");
            match (g.get(j), w.get(j)) {
                (Some(g), Some(w)) => {
                    differences(&here, g, w, Tolerance::OfPeak(r), Some(scale), out);
                }
                _ => out.push(format!("{here}: missing")),
            }
        }
    }
}

/// A line with its numbers taken out (each replaced by `#`) and the
/// numbers' texts.
fn split_numbers(line: &str) -> (String, Vec<&str>) {
    let bytes = line.as_bytes();
    let (mut words, mut numbers) = (String::new(), Vec::new());
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        // A digit inside a word (`x1`, `c2-zh`) is part of the word.
        let in_word = i > 0 && (bytes[i - 1].is_ascii_alphabetic() || bytes[i - 1] == b'_');
        if !starts || in_word {
            words.push(char::from(bytes[i]));
            i += 1;
            continue;
        }
        let from = i;
        i += 1;
        while i < bytes.len() {
            let b = bytes[i];
            let exponent_sign = (b == b'-' || b == b'+') && bytes[i - 1] == b'e';
            if b.is_ascii_digit() || b == b'.' || b == b'e' || exponent_sign {
                i += 1;
            } else {
                break;
            }
        }
        words.push('#');
        numbers.push(&line[from..i]);
    }
    (words, numbers)
}

/// One unit of the last printed digit of `text` (`2.002` → 1e-3,
/// `1.96e7` → 1e5, `949042` → 1); none for a whole number below 100,
/// which in a fit's report is a count (of starts, of bands) and exact.
fn last_digit(text: &str) -> f64 {
    if !text.contains(['.', 'e']) {
        let whole = text.trim_start_matches('-').parse::<u64>().unwrap_or(0);
        return if whole >= 100 { 1.0 } else { 0.0 };
    }
    let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
    let places = mantissa.split_once('.').map_or(0, |(_, f)| f.len());
    10f64.powi(exponent.parse::<i32>().unwrap_or(0) - places as i32)
}

/// Where a fit's report parts from the stored one: its words exactly, its
/// numbers within `rel` or one unit of the last printed digit, the
/// iteration count not at all.
fn fit_text_differences(got: &str, want: &str, rel: f64) -> Vec<String> {
    let (g, w): (Vec<_>, Vec<_>) = (got.lines().collect(), want.lines().collect());
    if g.len() != w.len() {
        return vec![format!("{} lines, stored {}", g.len(), w.len())];
    }
    let mut out = Vec::new();
    for (i, (g, w)) in g.iter().zip(&w).enumerate() {
        let ((gw, gn), (ww, wn)) = (split_numbers(g), split_numbers(w));
        if gw != ww || gn.len() != wn.len() {
            out.push(format!("line {}: got\n  {g}\nstored\n  {w}", i + 1));
            continue;
        }
        let iterations = ww.contains("converged after # iterations")
            || ww.contains("did not converge in # iterations");
        for (k, (a, b)) in gn.iter().zip(&wn).enumerate() {
            if iterations && k == 0 {
                continue;
            }
            let (x, y) = (a.parse::<f64>(), b.parse::<f64>());
            let close = match (x, y) {
                (Ok(x), Ok(y)) => (x - y).abs() <= (rel * y.abs()).max(last_digit(b) * 1.0001),
                _ => a == b,
            };
            if !close {
                out.push(format!("line {}: {a}, stored {b}: {w}", i + 1));
            }
        }
    }
    out
}

/// A fit's JSON without its iteration count.
fn without_iterations(text: &str) -> String {
    let mut v: Value = serde_json::from_str(text).expect("the command writes JSON");
    if let Some(o) = v.as_object_mut() {
        o.remove("iterations");
    }
    v.to_string()
}

/// The differences between two JSON texts, as lines.
fn json_differences(got: &str, want: &str, tol: Tolerance) -> Vec<String> {
    let got: Value = serde_json::from_str(got).expect("the command writes JSON");
    let want: Value = serde_json::from_str(want).expect("the fixture is JSON");
    let mut out = Vec::new();
    differences("", &got, &want, tol, None, &mut out);
    out
}

/// The first line where two texts part, or `None` where they are equal.
fn text_difference(got: &str, want: &str) -> Option<String> {
    if got == want {
        return None;
    }
    let (g, w): (Vec<_>, Vec<_>) = (got.lines().collect(), want.lines().collect());
    let i = g.iter().zip(&w).take_while(|(a, b)| a == b).count();
    Some(format!(
        "line {}: got\n  {}\nstored\n  {}",
        i + 1,
        g.get(i).unwrap_or(&"<end>"),
        w.get(i).unwrap_or(&"<end>")
    ))
}

#[test]
fn every_command_prints_what_the_fixture_holds() {
    let bless = std::env::var_os("HANDARM_BLESS").is_some();
    let mut failures = Vec::new();
    let mut cases = 0;
    for (model, source) in MODELS {
        let dir = fixture_dir().join(model);
        if bless {
            std::fs::create_dir_all(&dir).expect("the fixture folder");
        }
        for (file, args) in commands(model) {
            let mut line: Vec<&str> = source.to_vec();
            line.extend(args.iter().map(String::as_str));
            let out = common::run(&line);
            let stdout = String::from_utf8(out.stdout).expect("utf-8");
            if !out.status.success() {
                failures.push(format!(
                    "{model}/{file}: {line:?} failed: {}",
                    String::from_utf8_lossy(&out.stderr)
                ));
                continue;
            }
            cases += 1;
            let path = dir.join(&file);
            if bless {
                std::fs::write(&path, &stdout).expect("write the fixture");
                continue;
            }
            let want = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e} (bless with HANDARM_BLESS=1)", path.display()));
            let fit = file.starts_with("fit");
            let found = if file.ends_with(".json") {
                let tol = if file.starts_with("simulate") {
                    Tolerance::OfPeak(1e-9)
                } else if fit {
                    Tolerance::Relative(FIT_RELATIVE)
                } else {
                    Tolerance::Relative(1e-12)
                };
                let (got, want) = if fit {
                    (without_iterations(&stdout), without_iterations(&want))
                } else {
                    (stdout.clone(), want)
                };
                json_differences(&got, &want, tol)
            } else if fit {
                fit_text_differences(&stdout, &want, FIT_RELATIVE)
            } else {
                text_difference(&stdout, &want).into_iter().collect()
            };
            if !found.is_empty() {
                let shown: Vec<_> = found.iter().take(8).collect();
                failures.push(format!(
                    "{model}/{file} ({} differences): {shown:#?}",
                    found.len()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // 5 models, 11 command lines, table and JSON.
    assert_eq!(cases, 110);
}

#[test]
fn the_comparison_refuses_what_it_must() {
    let rel = Tolerance::Relative(1e-12);
    let want = r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#;
    assert!(json_differences(want, want, rel).is_empty());
    let big =
        r#"{"shape": [1.0, 1e-17, -2000.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#;
    // A noise-level entry may move by 1e-15 of its array's largest…
    let noise =
        r#"{"shape": [1.0, 1.5e-15, -2.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#;
    assert!(json_differences(noise, want, rel).is_empty());
    // …but not beyond it, an entry of an array is reckoned against
    // itself, and so is a scalar.
    for wrong in [
        r#"{"shape": [1.0, 1e-17, -2.00000000001], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.00000000001, 1e-17, -2000.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-11, -2.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "x", "d": null, "e": true}, "f": 3.00000000001}"#,
        r#"{"shape": [1.0, 1e-17], "b": {"c": "x", "d": null, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "y", "d": null, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "x", "d": 0.0, "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "x", "e": true}, "f": 3.0}"#,
        r#"{"shape": [1.0, 1e-17, -2.0], "b": {"c": "x", "d": null, "e": false}, "f": 3.0}"#,
    ] {
        let stored = if wrong.contains("2000") { big } else { want };
        assert_eq!(json_differences(wrong, stored, rel).len(), 1, "{wrong}");
    }
    // A series over frequency is no vector: each entry is held to itself,
    // however small beside the largest.
    let series = r#"{"power": [1.0, 1e-13]}"#;
    let moved = r#"{"power": [1.0, 1.01e-13]}"#;
    assert_eq!(json_differences(moved, series, rel).len(), 1);
    // A simulation's field is reckoned against its peak, and a field of
    // rows column by column, against how far the column moves (an angle
    // near 1.57 moving by 1e-3).
    let run = r#"{"q": [[1.0, 1.5708], [0.5, 1.5718]], "e": [0.0, 2.0]}"#;
    let near = r#"{"q": [[1.0, 1.5708000000005], [0.5, 1.5718]], "e": [1e-9, 2.0]}"#;
    let far = r#"{"q": [[1.0, 1.570800000002], [0.5, 1.5718]], "e": [3e-9, 2.0]}"#;
    assert!(json_differences(near, run, Tolerance::OfPeak(1e-9)).is_empty());
    assert_eq!(json_differences(far, run, Tolerance::OfPeak(1e-9)).len(), 2);
    // A fit's report: its numbers to six digits or the last printed one,
    // its iteration count free, its words exact.
    let report = "k1  195810  1.6479e6  63.6%\nconverged after 57 iterations (best of 2 starts); Jacobian condition 2.002\n";
    let moved = "k1  195811  1.6479e6  63.6%\nconverged after 52 iterations (best of 2 starts); Jacobian condition 2.003\n";
    assert!(fit_text_differences(moved, report, FIT_RELATIVE).is_empty());
    for wrong in [
        "k1  195810  1.6481e6  63.6%\nconverged after 57 iterations (best of 2 starts); Jacobian condition 2.002\n",
        "k1  195810  1.6479e6  63.6%\nconverged after 57 iterations (best of 3 starts); Jacobian condition 2.002\n",
        "k1  195812  1.6479e6  63.6%\nconverged after 57 iterations (best of 2 starts); Jacobian condition 2.002\n",
        "k1  195810  1.6479e6  63.6%\nconverged after 57 iterations (best of 2 starts); Jacobian condition 2.004\n",
        "c1  195810  1.6479e6  63.6%\nconverged after 57 iterations (best of 2 starts); Jacobian condition 2.002\n",
    ] {
        assert_eq!(
            fit_text_differences(wrong, report, FIT_RELATIVE).len(),
            1,
            "{wrong}"
        );
    }
    // Tables: any changed digit.
    assert!(text_difference("a 1.0\nb 2.0\n", "a 1.0\nb 2.0\n").is_none());
    let part = text_difference("a 1.0\nb 2.01\n", "a 1.0\nb 2.0\n").expect("differs");
    assert!(part.starts_with("line 2"), "{part}");
}
