//! The report's model diagnostics of one identification: the residual analysis per
//! validation record and model, and the frequency responses (the truth, the Bode plot and
//! each model's error against the truth and `spa`). Nothing is written for what was not
//! computed, so a run without them reports as before.

use super::summary::IdentifySummary;
use crate::freq::FrfError;
use crate::ident::resid::Residuals;
use crate::report::figures::IdentifyLinks;
use crate::report::plots::format_p;

/// One model the diagnostics tables list: the selection, each other structure's best, the
/// Hammerstein-Wiener model.
struct ModelRef<'a> {
    structure: String,
    label: &'a str,
    selected: bool,
    /// `(record, residual analysis)` per validation record.
    residuals: Vec<(&'a str, Option<&'a Residuals>)>,
    truth: &'a [FrfError],
    spa: &'a [FrfError],
}

/// The models of `id`, the selected one first; a structure's best that is the selection is
/// listed once.
fn models(id: &IdentifySummary) -> Vec<ModelRef<'_>> {
    let mut out = Vec::new();
    let selected = id.selected.as_ref().map(|m| m.label.as_str());
    if let Some(m) = &id.selected {
        let structure = id
            .structure_bests
            .iter()
            .find(|b| b.label == m.label)
            .map(|b| b.structure.clone())
            .unwrap_or_else(|| m.label.split(' ').next().unwrap_or_default().to_string());
        out.push(ModelRef {
            structure,
            label: &m.label,
            selected: true,
            residuals: m
                .validation
                .iter()
                .map(|v| (v.record.as_str(), v.residuals.as_ref()))
                .collect(),
            truth: &m.truth_frf_error,
            spa: &m.spa_frf_error,
        });
    }
    for b in id
        .structure_bests
        .iter()
        .filter(|b| Some(b.label.as_str()) != selected)
    {
        out.push(ModelRef {
            structure: b.structure.clone(),
            label: &b.label,
            selected: false,
            residuals: b
                .validation
                .iter()
                .map(|v| (v.record.as_str(), v.residuals.as_ref()))
                .collect(),
            truth: &b.truth_frf_error,
            spa: &b.spa_frf_error,
        });
    }
    if let Some(hw) = &id.hammerstein_wiener {
        out.push(ModelRef {
            structure: "HW".into(),
            label: &hw.label,
            selected: false,
            residuals: hw
                .validation
                .iter()
                .map(|v| (v.record.as_str(), v.residuals.as_ref()))
                .collect(),
            truth: &hw.truth_frf_error,
            spa: &hw.spa_frf_error,
        });
    }
    out
}

impl ModelRef<'_> {
    fn structure_cell(&self) -> String {
        if self.selected {
            format!("{} (selected)", self.structure)
        } else {
            self.structure.clone()
        }
    }
}

/// The residual-analysis table row of one model on one record.
fn residual_row(m: &ModelRef<'_>, r: &Residuals) -> String {
    let whiteness = match (r.whiteness_expected, r.whiteness_passed) {
        (false, _) => "not expected",
        (true, true) => "passed",
        (true, false) => "failed",
    };
    let outside: usize = r.cross_correlation_outside_band.values().sum();
    let mut independence = if r.independence_passed {
        "passed".to_string()
    } else {
        format!("failed ({outside} lags outside)")
    };
    if r.closed_loop {
        independence.push_str(" (lags >= 0)");
    }
    format!(
        "| {} | {} | {:.2} | {} | {} | {}/{} | {whiteness} | {independence} |\n",
        m.structure_cell(),
        m.label,
        r.ljung_box_q,
        format_p(r.ljung_box_p),
        r.ljung_box_dof,
        r.autocorrelation_outside_band,
        r.lags
    )
}

/// How the residuals were formed: one sentence, or one line per method with its structures.
fn methods_note(models: &[ModelRef<'_>]) -> String {
    let mut methods: Vec<(&str, Vec<&str>)> = Vec::new();
    for m in models {
        for r in m.residuals.iter().filter_map(|(_, r)| *r) {
            match methods.iter_mut().find(|(x, _)| *x == r.method) {
                Some((_, s)) if !s.contains(&m.structure.as_str()) => s.push(&m.structure),
                Some(_) => {}
                None => methods.push((&r.method, vec![&m.structure])),
            }
        }
    }
    match methods.as_slice() {
        [] => String::new(),
        [(method, _)] => format!("\nResiduals: {method}.\n"),
        many => {
            let mut md = String::from("\nResiduals:\n\n");
            for (method, structures) in many {
                md.push_str(&format!("- {}: {method}.\n", structures.join(", ")));
            }
            md
        }
    }
}

/// `### Residual analysis`: per validation record, a table of every model's whiteness and
/// independence tests and the selected model's plot; empty when none was computed.
pub(super) fn residuals_markdown(id: &IdentifySummary, links: &IdentifyLinks) -> String {
    let models = models(id);
    // Records in order of first appearance, the selected model's first.
    let mut records: Vec<&str> = Vec::new();
    for m in &models {
        for (record, _) in m.residuals.iter().filter(|(_, r)| r.is_some()) {
            if !records.contains(record) {
                records.push(record);
            }
        }
    }
    for (record, _) in &links.residuals {
        if !records.contains(&record.as_str()) {
            records.push(record);
        }
    }
    if records.is_empty() {
        return String::new();
    }
    let mut md = String::from("\n### Residual analysis\n");
    md.push_str(&methods_note(&models));
    let mut closed_loop = false;
    for record in records {
        let rows: Vec<String> = models
            .iter()
            .filter_map(|m| {
                let (_, r) = m.residuals.iter().find(|(name, _)| *name == record)?;
                let r = (*r)?;
                closed_loop |= r.closed_loop;
                Some(residual_row(m, r))
            })
            .collect();
        md.push_str(&format!("\nOn `{record}`:\n"));
        if !rows.is_empty() {
            md.push_str("\n| structure | model | Ljung-Box Q | p | dof | lags outside | whiteness | independence |\n|---|---|---|---|---|---|---|---|\n");
            md.push_str(&rows.concat());
        }
        for (_, link) in links.residuals.iter().filter(|(r, _)| r == record) {
            md.push_str(&link.markdown());
        }
    }
    if closed_loop {
        md.push_str("\nOn a closed-loop record the input depends on past residuals through the feedback, so independence is judged on lags >= 0 only.\n");
    }
    md
}

/// One error cell pair: mean relative error and worst gain error, or dashes.
fn error_cells(errors: &[FrfError], input: &str) -> String {
    match errors.iter().find(|e| e.input == input) {
        Some(e) => format!(
            "{:.4} | {:.2}",
            e.mean_relative_error, e.worst_gain_error_db
        ),
        None => "- | -".into(),
    }
}

/// The rows of the frequency-response error table, one per model and input.
fn error_rows(models: &[ModelRef<'_>]) -> String {
    let mut md = String::new();
    for m in models {
        let mut inputs: Vec<&str> = Vec::new();
        for e in m.truth.iter().chain(m.spa) {
            if !inputs.contains(&e.input.as_str()) {
                inputs.push(&e.input);
            }
        }
        for input in inputs {
            md.push_str(&format!(
                "| {} | {} | {input} | {} | {} |\n",
                m.structure_cell(),
                m.label,
                error_cells(m.truth, input),
                error_cells(m.spa, input)
            ));
        }
    }
    md
}

/// `### Frequency response`: the data estimates, the truth and how it was measured, the Bode
/// plot, and each model's error against the truth and `spa`; empty when none was computed.
pub(super) fn frequency_markdown(id: &IdentifySummary, links: &IdentifyLinks) -> String {
    let mut body = String::new();
    let estimates: Vec<String> = [("spa", &id.spa), ("etfe", &id.etfe)]
        .iter()
        .filter_map(|(name, f)| f.as_ref().map(|f| format!("{name} ({})", f.method)))
        .collect();
    if !estimates.is_empty() {
        body.push_str(&format!(
            "\nData estimates from `{}`: {}.\n",
            id.dataset,
            estimates.join("; ")
        ));
    }
    if let Some(t) = &id.truth {
        let excited: Vec<String> = t
            .excited
            .iter()
            .map(|e| {
                format!(
                    "`{}` ({}, RMS {:.4} about {:.4})",
                    e.channel, e.kind, e.rms, e.offset
                )
            })
            .collect();
        body.push_str(&format!(
            "\nThe truth is {} Measured over {:.4} - {:.4} Hz by exciting {}; {} realisations x {} periods of {} samples after {} settling period(s) ({:.1} s simulated).\n",
            t.note.trim_end(),
            t.band_hz[0],
            t.band_hz[1],
            excited.join(", "),
            t.realisations,
            t.periods,
            t.period_samples,
            t.settling_periods,
            t.simulated_secs
        ));
    }
    if let Some(link) = &links.bode {
        body.push_str(&link.markdown());
    }
    let rows = error_rows(&models(id));
    if !rows.is_empty() {
        body.push_str("\nFrequency-response error over the excited band (mean relative error of the complex response, worst gain error in dB):\n\n| structure | model | input | vs truth: mean rel. error | vs truth: worst gain (dB) | vs spa: mean rel. error | vs spa: worst gain (dB) |\n|---|---|---|---|---|---|---|\n");
        body.push_str(&rows);
    }
    if body.is_empty() {
        return body;
    }
    format!("\n### Frequency response\n{body}")
}
