//! ISO 10819:2013, the transmissibility of gloves at the palm, computed on
//! a gloved model ([`crate::physics::network::glove`]).
//!
//! - **Band transmissibility**: TR = |X_node / X0| of each contact's node
//!   (the hand's side of the glove) at the nominal one-third-octave
//!   centres 25, 31.5, 40, … 1000, 1250 Hz ([`BANDS_HZ`], 18 bands). The
//!   palm's node is the adapter. The standard divides the gloved ratio of
//!   palm adapter to handle by the bare hand's, to take out the adapter's
//!   own response; in the model the bare hand's adapter rides on the handle
//!   (ratio 1), so the gloved ratio is the TR.
//! - **The averages**: TR_M is the arithmetic mean of the palm's band
//!   values from 25 to 200 Hz (10 bands), TR_H the mean from 200 to
//!   1250 Hz (9 bands; 200 Hz counts in both). This is how analyses of the
//!   2013 edition state the two figures; Hewitt, Dong, Welcome and
//!   McDowell, "Anti-vibration gloves?", Ann. Occup. Hyg. 59 (2015)
//!   127–141, review the edition's test and its criteria. The standard's
//!   text itself was not available to check against.
//! - **The verdict**: an anti-vibration glove has TR_M ≤ 0.90 and
//!   TR_H ≤ 0.60 ([`TR_M_LIMIT`], [`TR_H_LIMIT`]).

use crate::physics::fit::{FitModel, Target};
use crate::physics::measured::TransmissibilityData;
use crate::physics::network::Network;
use crate::physics::network::glove::{Glove, GloveField, Gloved};
use crate::physics::network::linear::Linear;
use crate::physics::network::response::{Frf, Harmonic, Point};
use crate::physics::params::ParamRange;
use crate::physics::response::ResponseError;

/// The nominal one-third-octave centres of ISO 10819:2013, Hz.
pub const BANDS_HZ: [f64; 18] = [
    25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0, 500.0,
    630.0, 800.0, 1000.0, 1250.0,
];

/// The bands TR_M averages: 25 to 200 Hz.
pub const M_BANDS: std::ops::RangeInclusive<usize> = 0..=9;
/// The bands TR_H averages: 200 to 1250 Hz.
pub const H_BANDS: std::ops::RangeInclusive<usize> = 9..=17;

/// The largest TR_M of an anti-vibration glove.
pub const TR_M_LIMIT: f64 = 0.90;
/// The largest TR_H of an anti-vibration glove.
pub const TR_H_LIMIT: f64 = 0.60;

/// The mean of `band_values` (one per [`BANDS_HZ`]) over 25–200 Hz.
pub fn tr_m(band_values: &[f64]) -> f64 {
    mean(&band_values[M_BANDS])
}

/// The mean of `band_values` over 200–1250 Hz.
pub fn tr_h(band_values: &[f64]) -> f64 {
    mean(&band_values[H_BANDS])
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// One branch's band values and averages.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The contact's group (`palm`, `fingers`).
    pub group: String,
    /// The contact element.
    pub element: String,
    /// TR at each of [`BANDS_HZ`].
    pub tr: Vec<f64>,
    /// Mean over 25–200 Hz.
    pub tr_m: f64,
    /// Mean over 200–1250 Hz.
    pub tr_h: f64,
}

/// What ISO 10819 asks of a glove, on a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmissibility {
    /// Every contact's branch, the palm's first.
    pub branches: Vec<Branch>,
    /// The palm's TR_M (the ISO quantity).
    pub tr_m: f64,
    /// The palm's TR_H.
    pub tr_h: f64,
    /// TR_M ≤ 0.90 and TR_H ≤ 0.60.
    pub passes: bool,
}

/// The gloved model's harmonic response at each band centre.
pub fn band_points(gloved: &Gloved) -> Result<Frf, ResponseError> {
    Harmonic::new(&Linear::new(&gloved.network)).sweep(&BANDS_HZ)
}

/// The band transmissibility of every contact and the palm's verdict.
pub fn transmissibility(gloved: &Gloved) -> Result<Transmissibility, ResponseError> {
    Ok(of_points(gloved, &band_points(gloved)?))
}

/// [`transmissibility`] from the band points of [`band_points`].
pub fn of_points(gloved: &Gloved, points: &Frf) -> Transmissibility {
    let mut contacts: Vec<_> = gloved.contacts.iter().collect();
    contacts.sort_by_key(|c| !c.palm);
    let branches: Vec<Branch> = contacts
        .into_iter()
        .map(|c| {
            let tr: Vec<f64> = points.points().map(|p| p.h[c.node].norm()).collect();
            Branch {
                group: c.group.clone(),
                element: c.element.clone(),
                tr_m: tr_m(&tr),
                tr_h: tr_h(&tr),
                tr,
            }
        })
        .collect();
    let (m, h) = (branches[0].tr_m, branches[0].tr_h);
    Transmissibility {
        branches,
        tr_m: m,
        tr_h: h,
        passes: m <= TR_M_LIMIT && h <= TR_H_LIMIT,
    }
}

/// The time-averaged power at `p` (a point of `lin`'s response) for a
/// handle displacement amplitude `a` (m), W: each group's elements and link
/// pairs (in [`Linear::groups`] order), then the glove's elements
/// (`glove`, their indices; left out where there are none), then the
/// total the handle puts in.
pub fn power_by_group(lin: &Linear, p: &Point, glove: &[usize], a: f64) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = lin.groups.iter().map(|g| (g.clone(), 0.0)).collect();
    let mut worn = 0.0;
    for (i, (s, w)) in lin.stretches.iter().zip(p.element_power_w(a)).enumerate() {
        if glove.contains(&i) {
            worn += w;
        } else if let Some(slot) = out.iter_mut().find(|(g, _)| *g == s.group) {
            slot.1 += w;
        }
    }
    if !glove.is_empty() {
        out.push(("glove".to_owned(), worn));
    }
    out.push(("total".to_owned(), p.absorbed_power_w(a)));
    out
}

/// What a glove fit can change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GloveKey {
    /// `glove.k`, the material's stiffness.
    K,
    /// `glove.c`, its damping.
    C,
    /// `glove.adapter_kg`, the palm adapter's mass.
    AdapterKg,
}

impl GloveKey {
    /// Every key.
    pub const ALL: [GloveKey; 3] = [GloveKey::K, GloveKey::C, GloveKey::AdapterKg];

    /// Its name: `glove.k`, `glove.c`, `glove.adapter_kg`.
    pub fn name(self) -> &'static str {
        match self {
            GloveKey::K => "glove.k",
            GloveKey::C => "glove.c",
            GloveKey::AdapterKg => "glove.adapter_kg",
        }
    }

    /// The key named `name`.
    pub fn from_name(name: &str) -> Option<GloveKey> {
        GloveKey::ALL.into_iter().find(|k| k.name() == name)
    }

    fn field(self) -> GloveField {
        match self {
            GloveKey::K => GloveField::K,
            GloveKey::C => GloveField::C,
            GloveKey::AdapterKg => GloveField::AdapterKg,
        }
    }
}

/// A glove on a bare model, as the fit sees it: its keys are the glove's,
/// its response the palm's transmissibility X_adapter / X0 (a rig's
/// measured TR is matched by modulus, [`Target::modulus`]). Per-group
/// materials keep their values; the fitted k and c are the glove's own.
#[derive(Debug, Clone, PartialEq)]
pub struct GloveFit {
    /// The model without the glove.
    pub bare: Network,
    /// The glove.
    pub glove: Glove,
}

impl FitModel for GloveFit {
    type Key = GloveKey;
    fn value(&self, key: GloveKey) -> f64 {
        match key {
            GloveKey::K => self.glove.material.k,
            GloveKey::C => self.glove.material.c,
            GloveKey::AdapterKg => self.glove.adapter_kg,
        }
    }
    fn key_name(&self, key: GloveKey) -> String {
        key.name().to_owned()
    }
    fn key_range(&self, key: GloveKey) -> ParamRange {
        let (min, max, _) = key.field().range();
        ParamRange {
            min,
            max,
            zero_allowed: false,
        }
    }
    fn key_unit(&self, key: GloveKey) -> &'static str {
        key.field().range().2
    }
    fn with_values(&self, values: &[(GloveKey, f64)]) -> Result<GloveFit, String> {
        let mut glove = self.glove.clone();
        for &(key, v) in values {
            match key {
                GloveKey::K => glove.material.k = v,
                GloveKey::C => glove.material.c = v,
                GloveKey::AdapterKg => glove.adapter_kg = v,
            }
        }
        // Checked by the same rules as a glove given on the command line.
        Glove::new(glove.material.k, glove.material.c, glove.adapter_kg)
            .map_err(|e| e.to_string())?;
        glove.apply(&self.bare).map_err(|e| e.to_string())?;
        Ok(GloveFit {
            bare: self.bare.clone(),
            glove,
        })
    }
    fn response(&self, hz: &[f64]) -> Option<Vec<num_complex::Complex64>> {
        let gloved = self.glove.apply(&self.bare).ok()?;
        let node = gloved.palm().node;
        let frf = Harmonic::new(&Linear::new(&gloved.network))
            .sweep(hz)
            .ok()?;
        Some(frf.points().map(|p| p.h[node]).collect())
    }
}

/// A rig's measured TR as the fit's target.
pub fn target(data: &TransmissibilityData) -> Target {
    let p = &data.points;
    let tr: Vec<f64> = p.iter().map(|d| d.tr).collect();
    Target::modulus(
        p.iter().map(|d| d.hz).collect(),
        &tr,
        p.iter().map(|d| d.weight).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_averages_are_the_band_means_over_their_ranges() {
        // Band i has the value i: TR_M the mean of 0..=9, TR_H of 9..=17.
        let v: Vec<f64> = (0..18).map(f64::from).collect();
        assert_eq!(tr_m(&v), 4.5);
        assert_eq!(tr_h(&v), 13.0);
        assert_eq!(BANDS_HZ[*M_BANDS.end()], 200.0);
        assert_eq!(BANDS_HZ[*H_BANDS.start()], 200.0);
        assert_eq!(BANDS_HZ[*H_BANDS.end()], 1250.0);
    }
}
