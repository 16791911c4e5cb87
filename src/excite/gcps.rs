//! Growing constant pulses (GCPS): constant-amplitude pulses of alternating sign whose width
//! grows over the record, so short pulses excite fast dynamics and long ones reach steady
//! state (friction, gravity, static gain) within one experiment.

use crate::scenario::signal::gcps::Gcps;

impl Gcps {
    /// Width of pulse `k` in samples.
    pub fn width(&self, k: usize) -> usize {
        self.first_width_samples
            .max(1)
            .saturating_add(k.saturating_mul(self.growth_samples))
    }

    pub(super) fn generate(&self, n: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        let mut k = 0;
        while out.len() < n {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let w = self.width(k).min(n - out.len());
            out.extend(std::iter::repeat_n(self.offset + sign * self.amplitude, w));
            k += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gcps_widths_grow_linearly_and_signs_alternate() {
        let g = Gcps {
            amplitude: 2.0,
            offset: 1.0,
            first_width_samples: 5,
            growth_samples: 3,
        };
        let x = g.generate(1000);
        // Split into runs of equal value.
        let mut runs: Vec<(f64, usize)> = Vec::new();
        for &v in &x {
            match runs.last_mut() {
                Some((last, len)) if *last == v => *len += 1,
                _ => runs.push((v, 1)),
            }
        }
        assert!(runs.len() > 20);
        let complete = runs.len() - 1; // the last run is cut by the record end
        for (k, &(v, len)) in runs[..complete].iter().enumerate() {
            assert_eq!(len, 5 + 3 * k, "pulse {k}");
            assert_eq!(v, if k % 2 == 0 { 3.0 } else { -1.0 }, "pulse {k}");
        }
        assert!(runs[complete].1 <= 5 + 3 * complete);
    }
}
