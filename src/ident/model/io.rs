//! JSON form and MATLAB-like printing of a [`PolyModel`].

use std::path::Path;

use super::PolyModel;
use crate::error::{Error, Result};
use crate::linsys::poly;

impl PolyModel {
    /// JSON text of the model.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Encode {
            path: "model JSON".into(),
            message: format!("encoding {}", self.label()),
            source: Some(e.into()),
        })
    }

    /// A model from JSON text (validated).
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| Error::Encode {
            path: "model JSON".into(),
            message: "expected the fields of PolyParts".into(),
            source: Some(e.into()),
        })
    }

    /// Writes the JSON form to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json()?).map_err(|e| Error::io(path, "write", e))
    }

    /// Reads and validates a model written by [`PolyModel::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
        Self::from_json(&text)
    }
}

impl std::fmt::Display for PolyModel {
    /// MATLAB-like listing: `A(q) = 1 - 1.274 q^-1 + 0.3935 q^-2`, `B1(q) = 0.06662 q^-3 + ...`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.parts;
        writeln!(
            f,
            "{} model, output `{}`, {}",
            p.structure,
            p.output_name,
            self.label()
        )?;
        if p.structure.uses_a() {
            writeln!(f, "A(q) = {}", poly::format_q(&p.a))?;
        }
        for (i, b) in p.b.iter().enumerate() {
            writeln!(f, "B{}(q) = {}", i + 1, poly::format_q(b))?;
        }
        if p.structure.uses_c() {
            writeln!(f, "C(q) = {}", poly::format_q(&p.c))?;
        }
        if p.structure.uses_d() {
            writeln!(f, "D(q) = {}", poly::format_q(&p.d))?;
        }
        if p.structure.uses_f() {
            for (i, fi) in p.f.iter().enumerate() {
                writeln!(f, "F{}(q) = {}", i + 1, poly::format_q(fi))?;
            }
        }
        if !p.input_names.is_empty() {
            writeln!(f, "Inputs: {}", p.input_names.join(", "))?;
        }
        write!(f, "Sample time: {} s", p.sample_time_secs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ident::model::simulate::tests::first_order;

    #[test]
    fn display_prints_matlab_like_polynomials() {
        let m = PolyModel::arx(
            vec![1.0, -2.186, 1.586],
            vec![vec![0.0, 0.0, 0.0, 0.0666, 0.04448]],
            vec![3],
            0.04,
        )
        .unwrap();
        let text = m.to_string();
        assert!(
            text.contains("A(q) = 1 - 2.186 q^-1 + 1.586 q^-2"),
            "{text}"
        );
        assert!(
            text.contains("B1(q) = 0.0666 q^-3 + 0.04448 q^-4"),
            "{text}"
        );
    }

    #[test]
    fn json_round_trip_and_validation() {
        let m = first_order().with_noise_variance(0.01).unwrap();
        let back = PolyModel::from_json(&m.to_json().unwrap()).unwrap();
        assert_eq!(back, m);
        // Deserialising validates: a non-monic A is refused.
        let bad = m.to_json().unwrap().replacen("1.0,", "2.0,", 1);
        assert!(PolyModel::from_json(&bad).is_err());
        // B must carry its delay zeros.
        assert!(PolyModel::arx(vec![1.0], vec![vec![0.5, 0.5]], vec![1], 1.0).is_err());
    }
}
