//! The identification's models judged side by side: the selected model, each structure's
//! best and the Hammerstein-Wiener model, on residuals and frequency responses.

use super::{Context, FitData, HwOutcome, Records, Selection};
use crate::error::Result;
use crate::freq::FrfError;
use crate::ident::integrate::integrated;
use crate::ident::resid::ResidOptions;
use crate::ident::search::SearchResult;
use crate::ident::{score, IdentifyPlan, PolyModel};
use crate::record::frequency_summary::{FrfSummary, TruthSummary};
use crate::record::structure_comparison::StructureBest;
use crate::record::summary::ValidationScore;
use crate::report::traces::{BodeCurve, BodeTrace, ResidualTrace};
use crate::scenario::identify::IdentifySpec;

use super::super::assess::{assess_hw, assess_linear, Assessment, References, ValidationRecord};

/// The references of one identification and the records its models are judged on.
pub(super) struct Judged<'a> {
    refs: References<'a>,
    names: &'a [String],
    data: &'a FitData,
    closed_loop: Vec<bool>,
}

impl<'a> Judged<'a> {
    pub(super) fn new(
        spec: &IdentifySpec,
        sets: &'a Records,
        data: &'a FitData,
        context: &Context<'a>,
    ) -> Result<Self> {
        let ts = data.estimation.sample_time_secs;
        let cutoff = spec
            .preprocess
            .as_ref()
            .and_then(|p| p.lowpass.as_ref())
            .map_or(f64::INFINITY, |l| l.cutoff_hz);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let offsets: Vec<f64> = data
            .raw
            .inputs
            .iter()
            .map(|u| if spec.remove_means { mean(u) } else { 0.0 })
            .collect();
        let resid = ResidOptions {
            lags: spec.resid_lags,
            ..ResidOptions::default()
        };
        let refs = References::new(
            &data.estimation,
            context.truth,
            context.periodic,
            cutoff.min(0.5 / ts),
            (resid, &offsets),
        )?;
        Ok(Self {
            refs,
            names: &sets.validation_names,
            data,
            closed_loop: sets.closed_loop(),
        })
    }

    fn records(&self) -> Vec<ValidationRecord<'_>> {
        self.names
            .iter()
            .zip(&self.data.validation)
            .zip(&self.closed_loop)
            .map(|((name, data), closed_loop)| ValidationRecord {
                name,
                data,
                closed_loop: *closed_loop,
            })
            .collect()
    }

    /// Judge every model and write the figures into the summaries; returns the residual
    /// traces (the selected model first) and the Bode plot.
    pub(super) fn apply(
        &self,
        spec: &IdentifySpec,
        result: &SearchResult,
        chosen: &mut Selection,
        bests: &mut [StructureBest],
        hw: Option<&mut HwOutcome>,
    ) -> Result<(Vec<ResidualTrace>, BodeTrace)> {
        let records = self.records();
        let mut traces = Vec::new();
        let mut curves = self.refs.curves(&spec.inputs);
        let selected_label = chosen.label.clone();
        if let (Some(model), Some(summary)) = (&chosen.model, chosen.summary.as_mut()) {
            let a = assess_linear(model, &self.refs, &self.data.estimation, &records)?;
            for (v, r) in summary.validation.iter_mut().zip(&a.residuals) {
                v.residuals = Some(r.clone());
            }
            summary.truth_frf_error = a.truth_frf_error.clone();
            summary.spa_frf_error = a.spa_frf_error.clone();
            self.collect(
                &a,
                model.structure().label(),
                true,
                &mut traces,
                &mut curves,
            );
        }
        for best in bests.iter_mut() {
            let Some(model) = best_model(result, &best.label, spec.integrating_output)? else {
                continue;
            };
            let a = assess_linear(&model, &self.refs, &self.data.estimation, &records)?;
            best.validation = self.scores(spec, &model, &a)?;
            (best.truth_frf_error, best.spa_frf_error) = errors(&a);
            if Some(&best.label) != selected_label.as_ref() {
                self.collect(&a, &best.structure, false, &mut traces, &mut curves);
            }
        }
        if let Some(hw) = hw {
            let a = assess_hw(
                &hw.identified.model,
                &self.refs,
                &self.data.estimation,
                &records,
            )?;
            for (v, r) in hw.summary.validation.iter_mut().zip(&a.residuals) {
                v.residuals = Some(r.clone());
            }
            (hw.summary.truth_frf_error, hw.summary.spa_frf_error) = errors(&a);
            self.collect(&a, "HW", false, &mut traces, &mut curves);
        }
        let bode = BodeTrace {
            inputs: spec.inputs.clone(),
            band_hz: self.refs.truth.as_ref().map(|t| [t.band_hz.0, t.band_hz.1]),
            curves,
        };
        Ok((traces, bode))
    }

    /// Per validation record: fit, error % and residuals of a structure's best.
    fn scores(
        &self,
        spec: &IdentifySpec,
        model: &PolyModel,
        a: &Assessment,
    ) -> Result<Vec<ValidationScore>> {
        let mut out = Vec::with_capacity(self.names.len());
        for ((name, d), r) in self
            .names
            .iter()
            .zip(&self.data.validation)
            .zip(&a.residuals)
        {
            let s = score(model, d, spec.horizon())?;
            out.push(ValidationScore {
                record: name.clone(),
                fit_percent: s.fit_percent,
                error_percent: s.error_percent,
                residuals: Some(r.clone()),
            });
        }
        Ok(out)
    }

    fn collect(
        &self,
        a: &Assessment,
        structure: &str,
        selected: bool,
        traces: &mut Vec<ResidualTrace>,
        curves: &mut Vec<BodeCurve>,
    ) {
        for (name, r) in self.names.iter().zip(&a.residuals) {
            traces.push(ResidualTrace {
                record: name.clone(),
                structure: structure.to_string(),
                model: a.curve.label.clone(),
                selected,
                residuals: r.clone(),
            });
        }
        curves.push(a.curve.clone());
    }

    /// `spa` on the estimation record.
    pub(super) fn spa_summary(&self, inputs: &[String]) -> FrfSummary {
        FrfSummary::from_frf(&self.refs.spa, inputs)
    }

    /// `etfe` on the estimation record, when computed.
    pub(super) fn etfe_summary(&self, inputs: &[String]) -> Option<FrfSummary> {
        self.refs
            .etfe
            .as_ref()
            .map(|e| FrfSummary::from_frf(e, inputs))
    }

    /// The truth, when measured.
    pub(super) fn truth_summary(&self, inputs: &[String]) -> Option<TruthSummary> {
        self.refs
            .truth
            .as_ref()
            .map(|t| t.run.summary(&t.frf, inputs))
    }
}

fn errors(a: &Assessment) -> (Vec<FrfError>, Vec<FrfError>) {
    (a.truth_frf_error.clone(), a.spa_frf_error.clone())
}

/// The fitted model of the candidate labelled `label`, as scored (integrated back for an
/// integrating output).
fn best_model(result: &SearchResult, label: &str, integrating: bool) -> Result<Option<PolyModel>> {
    let found = result
        .candidates
        .iter()
        .filter_map(|c| c.estimate.as_ref().ok())
        .find(|e| e.label() == label);
    Ok(match found {
        Some(e) if integrating => Some(integrated(&e.model)?),
        Some(e) => Some(e.model.clone()),
        None => None,
    })
}
