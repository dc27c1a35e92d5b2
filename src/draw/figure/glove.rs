//! ISO 10819's figure and table of a glove on a model: each branch's band
//! transmissibility against frequency, with the two averaging ranges, their
//! criteria and the palm's averages drawn, and the band values as a table.

use std::borrow::Cow;

use crate::draw::figure::captions;
use crate::draw::figure::plot::{self, Panel, Plot, SERIES_COLOURS, Series, Style};
use crate::draw::figure::table::{Cell, Column, Table};
use crate::draw::figure::{Figure, FigureKind, PrintSize, figure, line};
use crate::physics::iso10819::{BANDS_HZ, TR_H_LIMIT, TR_M_LIMIT, Transmissibility};

/// The criteria's colour (red, as a limit).
const LIMIT: crate::draw::scene::Rgba = [0.839, 0.153, 0.157, 1.0];

/// TR of every branch over the bands; the criteria TR_M ≤ 0.90 over
/// 25–200 Hz and TR_H ≤ 0.60 over 200–1250 Hz dashed across their ranges;
/// the palm's TR_M and TR_H as lines across the same ranges.
pub fn glove_tr_plot(t: &Transmissibility) -> Plot {
    let (m0, m1) = (BANDS_HZ[0], BANDS_HZ[9]);
    let (h0, h1) = (BANDS_HZ[9], BANDS_HZ[17]);
    let mut series: Vec<Series> = (t.branches.iter().enumerate())
        .map(|(i, b)| {
            let points = BANDS_HZ.iter().zip(&b.tr).map(|(&f, &v)| [f, v]).collect();
            line(&format!("TR {}", b.group), points, SERIES_COLOURS[i])
        })
        .collect();
    let segment = |label: String, (a, b): (f64, f64), y: f64, color, style| Series {
        label,
        points: vec![[a, y], [b, y]],
        color,
        style,
    };
    series.push(segment(
        // The numbers are the caption's; the legend stays narrow.
        "ISO 10819 limits".to_owned(),
        (m0, m1),
        TR_M_LIMIT,
        LIMIT,
        Style::Dashed,
    ));
    series.push(segment(
        String::new(),
        (h0, h1),
        TR_H_LIMIT,
        LIMIT,
        Style::Dashed,
    ));
    series.push(segment(
        format!("{} TR_M, TR_H", t.branches[0].group),
        (m0, m1),
        t.tr_m,
        plot::INK,
        Style::Line,
    ));
    series.push(segment(
        String::new(),
        (h0, h1),
        t.tr_h,
        plot::INK,
        Style::Line,
    ));
    Plot {
        x_label: "frequency, Hz".to_owned(),
        x_log: true,
        x_range: Some([20.0, 1600.0]),
        panels: vec![Panel {
            y_label: "transmissibility TR = |X_node / X0|".to_owned(),
            series,
            ..Panel::default()
        }],
        ..Plot::default()
    }
}

/// The TR figure of `t` (stem `glove-tr`), `glove` the material in words.
pub fn glove_figure(t: &Transmissibility, set: &str, glove: &str, size: &PrintSize) -> Figure {
    let others: Vec<String> = t.branches[1..].iter().map(|b| b.group.clone()).collect();
    let caption = captions::glove_tr(set, glove, (t.tr_m, t.tr_h, t.passes), &others);
    figure(
        FigureKind::GloveTr,
        "glove-tr".to_owned(),
        caption,
        &glove_tr_plot(t),
        *size,
    )
}

/// The band values: the centre frequency and each branch's TR, then the
/// two averages of each branch as the last rows.
pub fn glove_table(t: &Transmissibility) -> Table {
    let mut columns = vec![Column {
        key: Cow::Borrowed("band_hz"),
        heading: Cow::Borrowed("band (Hz)"),
        latex: Cow::Borrowed("band (Hz)"),
    }];
    for b in &t.branches {
        columns.push(Column {
            key: Cow::Owned(format!("tr_{}", b.group)),
            heading: Cow::Owned(format!("TR {}", b.group)),
            latex: Cow::Owned(format!("TR {}", b.group.replace('_', "\\_"))),
        });
    }
    let mut rows: Vec<Vec<Cell>> = (0..BANDS_HZ.len())
        .map(|i| {
            let mut row = vec![Cell::Number(BANDS_HZ[i])];
            row.extend(t.branches.iter().map(|b| Cell::Number(b.tr[i])));
            row
        })
        .collect();
    for (name, of) in [
        (
            "TR_M (25–200 Hz)",
            (|b| b.tr_m) as fn(&crate::physics::iso10819::Branch) -> f64,
        ),
        ("TR_H (200–1250 Hz)", |b| b.tr_h),
    ] {
        let mut row = vec![Cell::Text(name.to_owned())];
        row.extend(t.branches.iter().map(|b| Cell::Number(of(b))));
        rows.push(row);
    }
    Table { columns, rows }
}
