//! The hand-arm frequency weighting Wh of ISO 8041-1 (summarised in
//! ISO 5349-1, Table A.1), as its exact analog transfer function.
//!
//! `H(s) = Hh(s) · Hl(s) · Ht(s)` with `s = j2πf`:
//! - `Hh`, a 2nd-order Butterworth high-pass at f1 = 10^0.8 Hz (band limit);
//! - `Hl`, a 2nd-order Butterworth low-pass at f2 = 10^3.1 Hz (band limit);
//! - `Ht = (1 + s/ω3) / (1 + s/(Q4 ω4) + (s/ω4)²)`, the
//!   acceleration–velocity transition, f3 = f4 = 100/(2π) Hz, Q4 = 0.64.
//!
//! Wh has no upward step and gain 1. Each factor is written as a ratio of
//! polynomials in s (`Hh = s² / (s² + s ω1/Q1 + ω1²)` rather than the
//! standard's `1 / (1 + ω1/(Q1 s) + (ω1/s)²)`), which is the same function
//! but stays finite at s = 0, where Wh is exactly 0.

use std::f64::consts::{FRAC_1_SQRT_2, TAU};

use num_complex::Complex64;

/// High-pass band limit f1 = 10^0.8 Hz.
pub const F1_HZ: f64 = 6.309573444801933;
/// Low-pass band limit f2 = 10^3.1 Hz.
pub const F2_HZ: f64 = 1258.9254117941675;
/// Corner of the a–v transition's numerator, f3 = 100/(2π) Hz.
pub const F3_HZ: f64 = 100.0 / TAU;
/// Corner of the a–v transition's denominator, f4 = 100/(2π) Hz.
pub const F4_HZ: f64 = 100.0 / TAU;
/// Quality factor of both band limits (Butterworth), 1/√2.
pub const Q_BAND: f64 = FRAC_1_SQRT_2;
/// Quality factor of the a–v transition, Q4.
pub const Q4: f64 = 0.64;

/// Wh(s) at a complex frequency `s`, 1/s.
pub fn wh_s(s: Complex64) -> Complex64 {
    let w1 = TAU * F1_HZ;
    let w2 = TAU * F2_HZ;
    let w3 = TAU * F3_HZ;
    let w4 = TAU * F4_HZ;
    let s2 = s * s;
    let high = s2 / (s2 + s * (w1 / Q_BAND) + w1 * w1);
    let low = Complex64::new(w2 * w2, 0.0) / (s2 + s * (w2 / Q_BAND) + w2 * w2);
    let transition = (s + w3) * (w4 * w4 / w3) / (s2 + s * (w4 / Q4) + w4 * w4);
    high * low * transition
}

/// Wh at angular frequency `omega_rad_s` (s = jω).
pub fn wh_omega(omega_rad_s: f64) -> Complex64 {
    wh_s(Complex64::new(0.0, omega_rad_s))
}

/// Wh at frequency `freq_hz` (s = j2πf).
pub fn wh(freq_hz: f64) -> Complex64 {
    wh_omega(TAU * freq_hz)
}

/// |Wh| at `freq_hz`: the factor by which a sinusoidal acceleration at that
/// frequency counts towards the frequency-weighted value a_hw.
pub fn wh_magnitude(freq_hz: f64) -> f64 {
    wh(freq_hz).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tolerance a printed figure implies: half a unit in its last
    /// printed digit (so "0.9514" allows ±0.00005, "165.0" ±0.05).
    fn half_unit(printed: &str) -> f64 {
        let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
        0.5 * 10f64.powi(-(decimals as i32))
    }

    /// Checks |Wh| and its phase in degrees against printed figures.
    fn check(freq_hz: f64, magnitude: &str, phase_deg: Option<&str>) {
        let h = wh(freq_hz);
        let want: f64 = magnitude.parse().expect("number");
        assert!(
            (h.norm() - want).abs() <= half_unit(magnitude),
            "|Wh({freq_hz} Hz)| = {} , printed {magnitude}",
            h.norm()
        );
        if let Some(phase) = phase_deg {
            let want: f64 = phase.parse().expect("number");
            let got = h.arg().to_degrees();
            assert!(
                (got - want).abs() <= half_unit(phase),
                "arg Wh({freq_hz} Hz) = {got}°, printed {phase}°"
            );
        }
    }

    #[test]
    fn band_constants_are_the_standards_exponents() {
        assert_eq!(F1_HZ, 10f64.powf(0.8));
        assert_eq!(F2_HZ, 10f64.powf(3.1));
        assert!((F3_HZ - 15.915494309189533).abs() < 1e-12);
    }

    #[test]
    fn issue_values_to_four_significant_digits() {
        // ISO 8041-1 values. 10 and 100 Hz are exact nominal frequencies;
        // 501.2 Hz is the printed label of 10^2.7 Hz, tested as printed.
        check(10.0, "0.9514", Some("29.15"));
        check(100.0, "0.1602", Some("-86.06"));
        check(501.2, "0.03137", None);
        // ISO 8041-1 Annex B's reference point: 0.2020 at ω = 500 rad/s.
        let h = wh_omega(500.0).norm();
        assert!((h - 0.2020).abs() <= half_unit("0.2020"), "{h}");
    }

    #[test]
    fn every_design_goal_value_of_iso_8041_annex_b() {
        // ISO 8041-1 Annex B: (exponent n of the nominal frequency
        // 10^(n/10) Hz, printed label, |Wh|, phase in degrees). The labels
        // are the nominal frequencies rounded to 4 digits; the design goals
        // are the transfer function at the exact nominal frequency, and
        // agree with it to the last printed digit there.
        let table: [(i32, &str, &str, &str); 11] = [
            (0, "1.000", "0.02514", "165.0"),
            (8, "6.310", "0.7272", "74.91"),
            (10, "10.00", "0.9514", "29.15"),
            (11, "12.59", "0.9576", "7.81"),
            (12, "15.85", "0.8958", "-12.05"),
            (16, "39.81", "0.4111", "-64.78"),
            (20, "100.0", "0.1602", "-86.06"),
            (24, "251.2", "0.06338", "-102.3"),
            (27, "501.2", "0.03137", "-121.7"),
            (30, "1000", "0.01346", "-160.8"),
            (31, "1259", "0.00894", "-179.2"),
        ];
        for (n, label, magnitude, phase) in table {
            let nominal = 10f64.powf(f64::from(n) / 10.0);
            let printed: f64 = label.parse().expect("number");
            assert!((nominal - printed).abs() <= half_unit(label), "{label}");
            check(nominal, magnitude, Some(phase));
        }
    }

    #[test]
    fn at_the_printed_label_6_310_hz_the_last_digit_differs() {
        // Documents why the table above uses nominal frequencies: at the
        // rounded label 6.310 Hz (not 10^0.8 = 6.3096 Hz) |Wh| is 0.72726,
        // which prints as 0.7273, one unit off the design goal 0.7272.
        let at_label = wh_magnitude(6.310);
        assert!((at_label - 0.72726).abs() < 5e-6, "{at_label}");
    }

    #[test]
    fn zero_and_very_high_frequencies_are_finite() {
        assert_eq!(wh(0.0).norm(), 0.0);
        assert!(wh(1e6).norm() < 1e-6);
        // Between the band limits the weighting is close to a velocity
        // weighting: |Wh| ≈ ω3/ω = 15.9/f for f well above 16 Hz.
        assert!((wh_magnitude(200.0) * 200.0 / F3_HZ - 1.0).abs() < 0.05);
    }
}
