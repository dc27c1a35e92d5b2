//! The power columns every response table shares: what the damper power
//! is per (unit acceleration, unit velocity, or a displacement amplitude).

use handarm::physics::network::response::Point;
use handarm::physics::response::PowerBasis;

/// What `frf`'s damper power is reckoned per: a unit handle acceleration
/// or velocity amplitude, or a given displacement amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerSpec {
    basis: PowerBasis,
    /// The displacement amplitude, m, for [`PowerBasis::Displacement`].
    amplitude_m: Option<f64>,
}

impl PowerSpec {
    /// Power per unit amplitude of `basis` (acceleration or velocity).
    pub fn per_unit(basis: PowerBasis) -> PowerSpec {
        PowerSpec {
            basis,
            amplitude_m: None,
        }
    }

    /// Power for a handle displacement amplitude of `amplitude_m`, W.
    pub fn for_displacement(amplitude_m: f64) -> PowerSpec {
        PowerSpec {
            basis: PowerBasis::Displacement,
            amplitude_m: Some(amplitude_m),
        }
    }

    /// The power in each element of a network's point.
    pub fn elements(&self, p: &Point) -> Vec<f64> {
        match self.amplitude_m {
            Some(a) => p.element_power_w(a),
            None => p.element_power_per(self.basis),
        }
    }

    /// `accel`, `velocity` or `displacement`, and the displacement amplitude.
    pub fn basis(&self) -> (&'static str, Option<f64>) {
        (self.basis.name(), self.amplitude_m)
    }

    /// The unit of the figures, plain ASCII.
    pub fn unit(&self) -> &'static str {
        match self.amplitude_m {
            Some(_) => "W",
            None => self.basis.unit(),
        }
    }

    /// The unit as JSON and CSV names write it.
    pub fn key_unit(&self) -> &'static str {
        match (self.amplitude_m, self.basis) {
            (Some(_), _) => "w",
            (None, PowerBasis::Acceleration) => "w_per_ms2_sq",
            (None, PowerBasis::Velocity) => "w_per_ms_sq",
            (None, PowerBasis::Displacement) => "w_per_m_sq",
        }
    }

    /// What the figures are, for a table's heading.
    pub fn describe(&self) -> String {
        match self.amplitude_m {
            Some(a) => format!("power in W for a handle displacement amplitude of {a} m"),
            None => format!(
                "power in {} per unit handle {} amplitude",
                self.basis.unit(),
                self.basis.quantity()
            ),
        }
    }
}
