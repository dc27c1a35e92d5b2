//! Tables for reports: the modes and the parameter set as CSV (every digit,
//! for a spreadsheet or a script), Markdown (for `index.md`) and LaTeX
//! (booktabs), all from one [`Table`], so the three never disagree.

use std::borrow::Cow;

use std::fmt::Write as _;

use crate::draw::number::{sci, sig};
use crate::physics::modal::Modes;
use crate::physics::network::linear::Linear;
use crate::physics::network::{Key, Network, Part};
use crate::physics::sweep::best_assignment;

/// One column: its CSV name (as in the JSON outputs), its heading in
/// Markdown and in LaTeX.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// CSV header, e.g. `freq_hz`.
    pub key: Cow<'static, str>,
    /// Markdown heading, e.g. `f (Hz)`.
    pub heading: Cow<'static, str>,
    /// LaTeX heading, e.g. `$f$ (Hz)`.
    pub latex: Cow<'static, str>,
}

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number (written in full in CSV, to 4 significant digits elsewhere).
    Number(f64),
    /// A whole number.
    Count(usize),
    /// Text.
    Text(String),
    /// No value (an undamped mode without a damped twin, ζ of a real root).
    Empty,
}

/// A table: columns and rows of cells, one per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The columns.
    pub columns: Vec<Column>,
    /// The rows.
    pub rows: Vec<Vec<Cell>>,
}

/// Significant digits of the Markdown and LaTeX tables.
const DIGITS: usize = 4;

/// `v` to [`DIGITS`] significant digits, in exponent form where fixed point
/// would not show 4 digits (below 1e-3 or from 1e4).
fn short(v: f64) -> (String, Option<i32>) {
    if v == 0.0 || !v.is_finite() {
        return (format!("{v}"), None);
    }
    let exp = v.abs().log10().floor() as i32;
    if (-3..4).contains(&exp) {
        (sig(v, DIGITS), None)
    } else {
        // The exponent form rounds the mantissa itself, carrying 9.9996e3
        // to 1.000e4.
        let text = sci(v, DIGITS - 1);
        let (mantissa, exponent) = text.split_once('e').expect("exponent form");
        (
            mantissa.to_owned(),
            Some(exponent.parse().expect("an integer exponent")),
        )
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

fn latex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '\\' => out.push_str("\\textbackslash{}"),
            _ => out.push(c),
        }
    }
    out
}

impl Table {
    /// CSV with a header row of the column keys; numbers with every digit
    /// (the shortest text that reads back to the same f64), empty cells
    /// empty.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let header: Vec<&str> = self.columns.iter().map(|c| &*c.key).collect();
        out.push_str(&header.join(","));
        out.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|c| match c {
                    Cell::Number(v) => format!("{v}"),
                    Cell::Count(n) => n.to_string(),
                    Cell::Text(t) => csv_field(t),
                    Cell::Empty => String::new(),
                })
                .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// A Markdown (GitHub) table, numbers right-aligned.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let headings: Vec<&str> = self.columns.iter().map(|c| &*c.heading).collect();
        let _ = writeln!(out, "| {} |", headings.join(" | "));
        let rules: Vec<&str> = self
            .columns
            .iter()
            .enumerate()
            .map(|(i, _)| match self.rows.first().map(|r| &r[i]) {
                Some(Cell::Text(_)) => "---",
                _ => "---:",
            })
            .collect();
        let _ = writeln!(out, "|{}|", rules.join("|"));
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|c| match c {
                    Cell::Number(v) => match short(*v) {
                        (m, None) => m,
                        (m, Some(e)) => format!("{m}e{e}"),
                    },
                    Cell::Count(n) => n.to_string(),
                    Cell::Text(t) => t.replace('|', "\\|"),
                    Cell::Empty => "–".to_owned(),
                })
                .collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        out
    }

    /// A LaTeX `table` with a booktabs `tabular` (needs
    /// `\usepackage{booktabs}`), `caption` and `\label{label}`.
    pub fn to_latex(&self, caption: &str, label: &str) -> String {
        let mut out = String::new();
        let align: String = self
            .columns
            .iter()
            .enumerate()
            .map(|(i, _)| match self.rows.first().map(|r| &r[i]) {
                Some(Cell::Text(_)) => 'l',
                _ => 'r',
            })
            .collect();
        out.push_str("\\begin{table}\n  \\centering\n");
        let _ = writeln!(out, "  \\caption{{{}}}", latex_escape(caption));
        let _ = writeln!(out, "  \\label{{{label}}}");
        let _ = writeln!(out, "  \\begin{{tabular}}{{{align}}}");
        out.push_str("    \\toprule\n");
        let headings: Vec<&str> = self.columns.iter().map(|c| &*c.latex).collect();
        let _ = writeln!(out, "    {} \\\\", headings.join(" & "));
        out.push_str("    \\midrule\n");
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|c| match c {
                    Cell::Number(v) => match short(*v) {
                        (m, None) => format!("${m}$"),
                        (m, Some(e)) => format!("${m}\\times10^{{{e}}}$"),
                    },
                    Cell::Count(n) => n.to_string(),
                    Cell::Text(t) => latex_escape(t),
                    Cell::Empty => "--".to_owned(),
                })
                .collect();
            let _ = writeln!(out, "    {} \\\\", cells.join(" & "));
        }
        out.push_str("    \\bottomrule\n  \\end{tabular}\n\\end{table}\n");
        out
    }
}

/// The columns of [`modes_table`], named as in `modes --json`.
pub const MODE_COLUMNS: [Column; 7] = [
    Column {
        key: Cow::Borrowed("mode"),
        heading: Cow::Borrowed("mode"),
        latex: Cow::Borrowed("mode"),
    },
    Column {
        key: Cow::Borrowed("omega_rad_s"),
        heading: Cow::Borrowed("ω (rad/s)"),
        latex: Cow::Borrowed("$\\omega$ (rad/s)"),
    },
    Column {
        key: Cow::Borrowed("freq_hz"),
        heading: Cow::Borrowed("f (Hz)"),
        latex: Cow::Borrowed("$f$ (Hz)"),
    },
    Column {
        key: Cow::Borrowed("sigma_1_s"),
        heading: Cow::Borrowed("σ (1/s)"),
        latex: Cow::Borrowed("$\\sigma$ (1/s)"),
    },
    Column {
        key: Cow::Borrowed("omega_d_rad_s"),
        heading: Cow::Borrowed("ω_d (rad/s)"),
        latex: Cow::Borrowed("$\\omega_d$ (rad/s)"),
    },
    Column {
        key: Cow::Borrowed("omega_n_rad_s"),
        heading: Cow::Borrowed("ω_n (rad/s)"),
        latex: Cow::Borrowed("$\\omega_n$ (rad/s)"),
    },
    Column {
        key: Cow::Borrowed("zeta"),
        heading: Cow::Borrowed("ζ"),
        latex: Cow::Borrowed("$\\zeta$"),
    },
];

/// Which damped mode (index into `modes.damped`) belongs to each undamped
/// mode: the assignment of largest total mass-weighted MAC. `None` where
/// there are more undamped modes than damped entries to share.
pub fn damped_twins(lin: &Linear, modes: &Modes) -> Vec<Option<usize>> {
    best_assignment(&modes.mac(&lin.m))
}

/// The modes table: each undamped mode beside its damped twin
/// ([`damped_twins`]), then each damped root without one.
pub fn modes_table(lin: &Linear, modes: &Modes) -> Table {
    modes_rows(modes, &damped_twins(lin, modes))
}

/// The rows of [`modes_table`], each undamped mode's damped twin given.
fn modes_rows<R, C>(modes: &Modes<R, C>, twins: &[Option<usize>]) -> Table {
    let damped_cells = |j: usize| {
        let d = &modes.damped[j];
        [
            Cell::Number(d.lambda.re),
            Cell::Number(d.lambda.im),
            Cell::Number(d.omega_n_rad_s),
            d.zeta.map_or(Cell::Empty, Cell::Number),
        ]
    };
    let mut rows = Vec::new();
    for (i, u) in modes.undamped.iter().enumerate() {
        let mut row = vec![
            Cell::Count(i + 1),
            Cell::Number(u.omega_rad_s),
            Cell::Number(u.freq_hz),
        ];
        match twins.get(i).copied().flatten() {
            Some(j) => row.extend(damped_cells(j)),
            None => row.extend([Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty]),
        }
        rows.push(row);
    }
    for j in (0..modes.damped.len()).filter(|j| !twins.contains(&Some(*j))) {
        let mut row = vec![Cell::Count(rows.len() + 1), Cell::Empty, Cell::Empty];
        row.extend(damped_cells(j));
        rows.push(row);
    }
    Table {
        columns: MODE_COLUMNS.to_vec(),
        rows,
    }
}

/// A network's values as [`params_table`] gives the seed's: every key
/// (`PART.FIELD`, file order), its value, unit and what it is.
pub fn params_table(network: &Network) -> Table {
    let rows = network
        .keys()
        .into_iter()
        .map(|k| {
            vec![
                Cell::Text(network.key_name(k)),
                Cell::Number(network.get(k)),
                Cell::Text(k.field.unit().to_owned()),
                Cell::Text(key_words(network, k)),
            ]
        })
        .collect();
    Table {
        columns: value_columns(),
        rows,
    }
}

/// What a network's key is, in words: "stiffness, handle–hand (palm)".
fn key_words(network: &Network, key: Key) -> String {
    let what = key.field.description();
    match key.part {
        Part::Body(i) => format!("{what} ({})", network.bodies()[i].group),
        Part::Rigid(i) => format!("{what} ({})", network.rigids()[i].group),
        Part::Element(i) => {
            let e = &network.elements()[i];
            format!(
                "{what}, {}–{} ({})",
                network.node_name(e.between[0]),
                network.node_name(e.between[1]),
                e.group
            )
        }
        Part::Link(_) => what.to_owned(),
    }
}

/// The columns of a table of values.
fn value_columns() -> Vec<Column> {
    vec![
        Column {
            key: Cow::Borrowed("key"),
            heading: Cow::Borrowed("key"),
            latex: Cow::Borrowed("key"),
        },
        Column {
            key: Cow::Borrowed("value"),
            heading: Cow::Borrowed("value"),
            latex: Cow::Borrowed("value"),
        },
        Column {
            key: Cow::Borrowed("unit"),
            heading: Cow::Borrowed("unit"),
            latex: Cow::Borrowed("unit"),
        },
        Column {
            key: Cow::Borrowed("description"),
            heading: Cow::Borrowed("description"),
            latex: Cow::Borrowed("description"),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::modal::network_modes;
    use crate::physics::params::Params;

    fn seed(p: &Params) -> (Linear, Modes) {
        let lin = Linear::new(&Network::seed(p, Some("report")));
        let modes = network_modes(&lin).expect("modes");
        (lin, modes)
    }

    fn report() -> (Linear, Modes) {
        seed(&Params::preset("report").expect("report"))
    }

    #[test]
    fn the_modes_csv_holds_every_digit_of_the_analysis() {
        let (lin, modes) = report();
        let csv = modes_table(&lin, &modes).to_csv();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("mode,omega_rad_s,freq_hz,sigma_1_s,omega_d_rad_s,omega_n_rad_s,zeta")
        );
        let twins = damped_twins(&lin, &modes);
        for (i, line) in lines.enumerate() {
            let f: Vec<f64> = line
                .split(',')
                .map(|s| s.parse().expect("number"))
                .collect();
            assert_eq!(f[0], (i + 1) as f64);
            assert_eq!(f[1], modes.undamped[i].omega_rad_s);
            assert_eq!(f[2], modes.undamped[i].freq_hz);
            let d = &modes.damped[twins[i].expect("a twin")];
            assert_eq!(f[3], d.lambda.re);
            assert_eq!(f[4], d.lambda.im);
            assert_eq!(f[5], d.omega_n_rad_s);
            assert_eq!(Some(f[6]), d.zeta);
        }
        assert_eq!(csv.lines().count(), 6);
    }

    #[test]
    fn the_report_twins_are_the_modes_of_like_shape() {
        // The report arm's undamped and damped modes pair in order (the
        // MAC's diagonal is 0.88 … 1.0), except none: ω_n sorts them alike.
        let (lin, modes) = report();
        assert_eq!(
            damped_twins(&lin, &modes),
            vec![Some(0), Some(1), Some(2), Some(3), Some(4)]
        );
    }

    #[test]
    fn an_overdamped_root_gets_its_own_row() {
        let mut v = Params::preset("report").expect("report").values();
        v.set(crate::physics::params::ParamKey::C1, 1e5);
        let (lin, modes) = seed(&Params::new(v).expect("valid"));
        let t = modes_table(&lin, &modes);
        let extra = modes.damped.len() - 5;
        assert!(extra > 0, "c1 = 1e5 overdamps a mode");
        assert_eq!(t.rows.len(), 5 + extra);
        assert_eq!(t.rows[5][1], Cell::Empty);
        assert!(matches!(t.rows[5][3], Cell::Number(s) if s < 0.0));
    }

    #[test]
    fn markdown_and_latex_round_to_four_digits() {
        let (lin, modes) = report();
        let t = modes_table(&lin, &modes);
        let md = t.to_markdown();
        assert!(md.starts_with("| mode | ω (rad/s) | f (Hz) |"), "{md}");
        // Mode 1: ω = 104.298 rad/s, f = 16.5996 Hz, ζ = 0.43328.
        assert!(
            md.contains("| 1 | 104.3 | 16.60 | -46.60 | 96.93 | 107.6 | 0.4333 |"),
            "{md}"
        );
        let tex = t.to_latex("Modes of the report arm", "tab:modes");
        assert!(tex.contains("\\toprule") && tex.contains("\\bottomrule"));
        assert!(tex.contains("1 & $104.3$ & $16.60$ & $-46.60$"), "{tex}");
        assert!(tex.contains("\\label{tab:modes}"));
    }

    #[test]
    fn large_and_small_numbers_take_an_exponent() {
        assert_eq!(short(195810.0), ("1.958".to_owned(), Some(5)));
        assert_eq!(short(0.016), ("0.01600".to_owned(), None));
        assert_eq!(short(9.9996e-5), ("1.000".to_owned(), Some(-4)));
        assert_eq!(short(-1090.21), ("-1090".to_owned(), None));
    }

    #[test]
    fn the_parameter_table_lists_all_19_keys_with_units() {
        let p = Params::preset("report").expect("report");
        let t = params_table(&Network::seed(&p, Some("report")));
        assert_eq!(t.rows.len(), 19);
        let csv = t.to_csv();
        assert!(csv.starts_with("key,value,unit,description\n"));
        assert!(csv.contains("\nhandle-palm.k,195810,N/m,"), "{csv}");
        let tex = t.to_latex("Parameters", "tab:params");
        assert!(
            tex.contains("handle-palm.k & $1.958\\times10^{5}$ & N/m"),
            "{tex}"
        );
        assert!(tex.contains("upper-arm.rest\\_angle"), "{tex}");
    }
}
