//! Degrees in scenario and robot files: the one place they become radians.
//!
//! Files take angles in degrees under `_deg` keys (and `unit = "deg"`); everything past
//! loading works in radians. Every conversion goes through [`deg_to_rad`] or, where a
//! conversion is kept as a factor applied later, [`RAD_PER_DEG`], so the two can never
//! disagree by a rounding.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::channel::Unit;

/// Radians per degree, `PI / 180`.
pub const RAD_PER_DEG: f64 = std::f64::consts::PI / 180.0;

/// An angle in degrees as radians: `deg * (PI / 180)`, bit for bit `f64::to_radians`.
pub fn deg_to_rad(deg: f64) -> f64 {
    deg * RAD_PER_DEG
}

/// The unit a signal's values are written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ValueUnit {
    /// The channel's own SI unit.
    #[default]
    Si,
    /// Degrees, for angle channels; converted to radians at load.
    Deg,
}

impl ValueUnit {
    /// The factor from this unit to the SI unit of a channel in `unit`, or `None` where the
    /// two do not go together (degrees on a channel that is not an angle).
    pub fn to_si(self, unit: Unit) -> Option<f64> {
        match self {
            Self::Si => Some(1.0),
            Self::Deg if unit == Unit::Rad => Some(RAD_PER_DEG),
            Self::Deg => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_to_radians_bit_for_bit() {
        for deg in [0.0, 1.0, -45.0, 90.0, 120.0, 240.0, 359.9, 1e-7, 12345.678] {
            assert_eq!(
                deg_to_rad(deg).to_bits(),
                f64::to_radians(deg).to_bits(),
                "{deg}"
            );
        }
        assert_eq!(deg_to_rad(180.0), std::f64::consts::PI);
        assert_eq!(deg_to_rad(90.0), std::f64::consts::FRAC_PI_2);
    }
}
