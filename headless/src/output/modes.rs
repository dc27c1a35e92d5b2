//! `modes`: the rows of the modes tables and the modes JSON, of every
//! model (the seed arm's as a network).

use std::f64::consts::TAU;
use std::io::Write;

use anyhow::Result;
use handarm::physics::modal::{DampedMode, UndampedMode};
use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, OVector};
use num_complex::Complex64;
use serde::Serialize;

use handarm::draw::number::{Digits, cell, fixed};

/// One undamped mode in `modes --json`.
#[derive(Serialize)]
pub struct UndampedJson {
    omega_rad_s: f64,
    freq_hz: f64,
    rigid_body: bool,
    shape: Vec<f64>,
}

/// One damped mode in `modes --json`.
#[derive(Serialize)]
pub struct DampedJson {
    re: f64,
    im: f64,
    /// σ = Re λ (the name of the figures' modes table).
    sigma_1_s: f64,
    /// ω_d = Im λ.
    omega_d_rad_s: f64,
    /// |λ|: the natural frequency of the damped mode (not the undamped ω).
    omega_n_rad_s: f64,
    zeta: Option<f64>,
    overdamped: bool,
    rigid_body: bool,
    shape_re: Vec<f64>,
    shape_im: Vec<f64>,
}

/// The modes of `modes --json` (shapes in the coordinates' order).
pub fn modes_json<D: Dim>(
    modes: &handarm::physics::modal::Modes<OVector<f64, D>, OVector<Complex64, D>>,
) -> (Vec<UndampedJson>, Vec<DampedJson>)
where
    DefaultAllocator: Allocator<D>,
{
    let undamped = (modes.undamped.iter())
        .map(|m| UndampedJson {
            omega_rad_s: m.omega_rad_s,
            freq_hz: m.freq_hz,
            rigid_body: m.rigid_body,
            shape: m.shape.iter().copied().collect(),
        })
        .collect();
    let damped = (modes.damped.iter())
        .map(|d| DampedJson {
            re: d.lambda.re,
            im: d.lambda.im,
            sigma_1_s: d.lambda.re,
            omega_d_rad_s: d.lambda.im,
            omega_n_rad_s: d.omega_n_rad_s,
            zeta: d.zeta,
            overdamped: d.overdamped,
            rigid_body: d.rigid_body,
            shape_re: d.shape.iter().map(|z| z.re).collect(),
            shape_im: d.shape.iter().map(|z| z.im).collect(),
        })
        .collect();
    (undamped, damped)
}

/// Shape components below this fraction of the shape's largest are shown
/// as 0 in the tables: at θ̃ = π/2, cos θ̃ is 6e-17 in f64, not 0, and
/// couples y3 by that much; the JSON keeps every value.
pub const SHAPE_FLOOR: f64 = 1e-14;

/// Undamped mode `n`'s row of a modes table: ω, f and its `shape`, each
/// component `width` wide, those below [`SHAPE_FLOOR`] of the largest
/// (rounding noise) printed as zero.
pub fn undamped_row<S>(
    out: &mut Vec<u8>,
    n: usize,
    m: &UndampedMode<S>,
    shape: &[f64],
    width: usize,
) -> Result<()> {
    let floor = SHAPE_FLOOR * shape.iter().fold(0.0, |a: f64, x| a.max(x.abs()));
    let shape: Vec<String> = (shape.iter())
        .map(|x| {
            cell(
                if x.abs() < floor { 0.0 } else { *x },
                width,
                Digits::Places(4),
            )
        })
        .collect();
    let note = if m.rigid_body { "  rigid-body" } else { "" };
    writeln!(
        out,
        "{n:>4} {} {}  {}{note}",
        cell(m.omega_rad_s, 11, Digits::Places(2)),
        cell(m.freq_hz, 10, Digits::Places(3)),
        shape.join(" ")
    )?;
    Ok(())
}

/// The damped eigenvalues' table, of any model.
pub fn damped_table<S>(out: &mut Vec<u8>, damped: &[DampedMode<S>]) -> Result<()> {
    writeln!(
        out,
        "Damped modes: det(l^2 M + l C + K) = 0, l = sigma +- i w_d; w_n = |l| (natural frequency of the damped mode); zeta = -sigma/|l|"
    )?;
    writeln!(
        out,
        "{:>4} {:>11} {:>11} {:>11} {:>10} {:>8}",
        "mode", "sigma 1/s", "w_d rad/s", "w_n rad/s", "f_n Hz", "zeta"
    )?;
    for (r, d) in damped.iter().enumerate() {
        let zeta = match d.zeta {
            Some(z) => cell(z, 8, Digits::Places(4)),
            None if d.rigid_body => "rigid-body".to_owned(),
            None => "overdamped".to_owned(),
        };
        writeln!(
            out,
            "{:>4} {} {} {} {} {zeta}",
            r + 1,
            cell(d.lambda.re, 11, Digits::Places(2)),
            cell(d.lambda.im, 11, Digits::Places(2)),
            cell(d.omega_n_rad_s, 11, Digits::Places(2)),
            cell(d.omega_n_rad_s / TAU, 10, Digits::Places(3)),
        )?;
    }
    Ok(())
}

/// The mass-weighted MAC of undamped modes (rows) against damped modes
/// (columns), of any model.
pub fn mac_table(out: &mut Vec<u8>, mac: &DMatrix<f64>) -> Result<()> {
    writeln!(
        out,
        "\nMass-weighted MAC |phi^H M psi|^2 / ((phi^H M phi)(psi^H M psi)), undamped modes (rows) against damped modes (columns):"
    )?;
    write!(out, "{:>4}", "")?;
    for j in 0..mac.ncols() {
        write!(out, " {:>6}", j + 1)?;
    }
    writeln!(out)?;
    for i in 0..mac.nrows() {
        write!(out, "{:>4}", i + 1)?;
        for j in 0..mac.ncols() {
            write!(out, " {:>6}", fixed(mac[(i, j)], 3))?;
        }
        writeln!(out)?;
    }
    Ok(())
}
