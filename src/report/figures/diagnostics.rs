//! The plots of an identification's model diagnostics: the selected model's residual
//! analysis on each validation record, and the Bode plot.

use super::{drawable, file_stem, Kind, Planner};
use crate::error::Result;
use crate::report::plots;
use crate::report::traces::{BodeTrace, IdentifyTraces};

impl Planner {
    /// The selected model's residual analysis per record, and the Bode plot.
    pub(super) fn diagnostics(&mut self, i: usize, t: &IdentifyTraces, id: &str) {
        for (trace, r) in t.residuals.iter().enumerate() {
            if !r.selected || !drawable(&r.residuals.autocorrelation) {
                continue;
            }
            self.push(
                format!(
                    "{}: residual analysis of {} on {}",
                    t.name, r.model, r.record
                ),
                format!("residuals_{id}_{}", file_stem(&r.record)),
                Kind::Residuals { identify: i, trace },
            );
        }
        let drawable_bode = t.bode.as_ref().is_some_and(|b| {
            !b.inputs.is_empty()
                && b.curves.iter().any(|c| {
                    c.frf
                        .frequencies_hz
                        .iter()
                        .any(|f| f.is_finite() && *f > 0.0)
                        && c.frf.gain_db.iter().any(|g| drawable(g))
                })
        });
        if drawable_bode {
            self.push(
                format!(
                    "{}: gain and phase of the data estimates, the truth and the models",
                    t.name
                ),
                format!("bode_{id}"),
                Kind::Bode { identify: i },
            );
        }
    }
}

/// Residual analysis `trace` of an entry (an index the plan took from the entry).
pub(super) fn residuals_plot(t: &IdentifyTraces, trace: usize) -> Result<String> {
    let r = &t.residuals[trace];
    plots::residual_panels(
        &format!("{}: residuals of {} on {}", t.name, r.model, r.record),
        &r.residuals,
    )
}

/// The Bode plot of an entry (planned only when it has one; without, the plot's error).
pub(super) fn bode_plot(t: &IdentifyTraces) -> Result<String> {
    let empty = BodeTrace {
        inputs: Vec::new(),
        band_hz: None,
        curves: Vec::new(),
    };
    plots::bode(
        &format!("{}: frequency response of {}", t.name, t.output),
        t.bode.as_ref().unwrap_or(&empty),
    )
}
