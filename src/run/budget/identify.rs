//! An `[[identify]]` entry: its records, correlation delays, preprocessing filters and
//! Hammerstein-Wiener fit, besides the search (`search.rs`).

use super::search::{search_cost, SearchCost};
use super::{mul, samples_of, sum, u, Grain, IdentifyEstimate, Part, ResourceEstimate};
use crate::data::Window;
use crate::scenario::hammerstein_wiener::{HwStageSpec, NonlinearitySpec};
use crate::scenario::identify::IdentifySpec;

/// A record an identification can name: samples, channels, sample time.
pub(super) struct Source {
    pub(super) name: String,
    pub(super) samples: u64,
    pub(super) channels: u64,
    pub(super) ts: f64,
}

/// One `[[identify]]` entry and the key its fields sit under.
struct Entry<'a> {
    key: String,
    spec: &'a IdentifySpec,
}

impl Entry<'_> {
    fn field(&self, f: &str) -> String {
        format!("{}.{f}", self.key)
    }

    fn what(&self, s: &str) -> String {
        format!("identification `{}`{s}", self.spec.name)
    }
}

/// The records an identification reads, and its samples after any split and decimation.
struct Rows<'a> {
    estimation: &'a Source,
    /// The estimation record, then the validation records.
    used: Vec<&'a Source>,
    decimation: u64,
    rows: u64,
    validation_rows: u64,
}

impl<'a> Rows<'a> {
    fn of(spec: &IdentifySpec, estimation: &'a Source, sources: &'a [Source]) -> Self {
        let factor = spec
            .preprocess
            .as_ref()
            .and_then(|p| p.decimate)
            .map_or(1, u)
            .max(1);
        let whole = estimation.samples.div_ceil(factor);
        let (rows, tail) = match spec.estimation_fraction {
            Some(f) if (0.0..=1.0).contains(&f) => {
                let r = (whole as f64 * f).floor() as u64;
                (r, whole.saturating_sub(r))
            }
            _ => (whole, 0),
        };
        let validation: Vec<&Source> = spec
            .validation
            .iter()
            .filter_map(|v| sources.iter().find(|s| &s.name == v))
            .collect();
        let validation_rows = sum(validation
            .iter()
            .map(|s| s.samples.div_ceil(factor))
            .chain([tail]));
        let used = std::iter::once(estimation).chain(validation).collect();
        Self {
            estimation,
            used,
            decimation: factor,
            rows,
            validation_rows,
        }
    }
}

/// Preprocessing FIRs over every series of the records used: the longest, its key, the
/// operations of all and the buffers of the largest.
struct Filters {
    taps: u64,
    key: String,
    operations: u64,
    bytes: u64,
}

impl Filters {
    fn of(entry: &Entry, data: &Rows) -> Self {
        let mut filters = Self {
            taps: 0,
            key: entry.field("preprocess"),
            operations: 0,
            bytes: 0,
        };
        let preprocess = entry.spec.preprocess.as_ref();
        if let Some(lp) = preprocess.and_then(|p| p.lowpass.as_ref()) {
            let (taps, field) = match (lp.taps, lp.transition_hz) {
                (Some(t), _) => (u(t), "preprocess.lowpass.taps"),
                (None, df) => {
                    let width = df.unwrap_or(lp.cutoff_hz) * data.estimation.ts;
                    let taps = if width.is_finite() && width > 0.0 {
                        u(lp.window().taps_for_transition(width))
                    } else {
                        0
                    };
                    let field = if df.is_some() {
                        "preprocess.lowpass.transition_hz"
                    } else {
                        "preprocess.lowpass.cutoff_hz"
                    };
                    (taps, field)
                }
            };
            let passes = if lp.zero_phase { 2 } else { 1 };
            filters.add(data, taps, passes, entry.field(field));
        }
        let factor = data.decimation;
        if factor >= 2 {
            let taps = u(Window::Hamming.taps_for_transition(0.2 / factor as f64));
            filters.add(data, taps, 2, entry.field("preprocess.decimate"));
        }
        filters
    }

    /// A FIR of `taps` run `passes` times over every series, set by `field`.
    fn add(&mut self, data: &Rows, taps: u64, passes: u64, field: String) {
        let ops = sum(data
            .used
            .iter()
            .map(|s| mul(&[s.channels, passes, sum([s.samples, mul(&[taps, 2])]), taps])));
        self.operations = sum([self.operations, ops]);
        let longest = data.used.iter().map(|s| s.samples).max().unwrap_or(0);
        self.bytes = self
            .bytes
            .max(mul(&[sum([longest, mul(&[taps, 2])]), 8, 3]));
        if taps > self.taps {
            self.taps = taps;
            self.key = field;
        }
    }
}

/// A Hammerstein-Wiener fit: parameters, Jacobian bytes, operations and the key to blame.
struct HwCost {
    parameters: u64,
    bytes: u64,
    operations: u64,
    key: String,
}

impl ResourceEstimate {
    /// The `i`-th `[[identify]]` entry on the records in `sources` (nothing when its
    /// estimation record is not among them).
    pub(super) fn add_identify(&mut self, i: usize, spec: &IdentifySpec, sources: &[Source]) {
        let entry = Entry {
            key: format!("identify[{i}]"),
            spec,
        };
        let Some(estimation) = sources.iter().find(|s| s.name == spec.dataset) else {
            return;
        };
        let data = Rows::of(spec, estimation, sources);
        let m = u(spec.inputs.len()).max(1);
        let search = search_cost(spec, data.rows, data.validation_rows, m);
        let [candidates, search_ops] = search_parts(&entry, &search);
        self.candidates.push(candidates);
        self.identify_ops.push(search_ops);
        if let Some(part) = correlation_part(&entry, &data) {
            self.identify_ops.push(part);
        }
        let filters = Filters::of(&entry, &data);
        if filters.operations > 0 {
            self.signal_ops.push(
                Part::new(
                    filters.key.clone(),
                    entry.what(" (preprocessing filters)"),
                    "use fewer taps (a wider transition) or a smaller decimation factor",
                )
                .of(filters.operations, Grain::Fixed),
            );
        }
        let hw = (spec.hammerstein_wiener.as_ref())
            .map(|hw| hw_cost(hw, &entry.field("hammerstein_wiener"), spec, data.rows, m));
        if let Some(cost) = &hw {
            self.identify_ops.push(
                Part::new(
                    cost.key.clone(),
                    entry.what(" (Hammerstein-Wiener fit)"),
                    "use smaller nonlinearities, fewer iterations or restarts",
                )
                .of(cost.operations, Grain::Fixed),
            );
        }
        self.add_truth(&entry);
        let working = working_part(&entry, &data, m, &search, &filters, hw.as_ref());
        let working_bytes = working.amount;
        self.working.push(working);
        let prefix = format!("{}.", entry.key);
        let operations = sum(self
            .identify_ops
            .iter()
            .filter(|p| p.key.starts_with(&prefix))
            .map(|p| p.amount));
        self.identify.push(IdentifyEstimate {
            key: entry.key,
            name: spec.name.clone(),
            rows: data.rows,
            validation_rows: data.validation_rows,
            candidates: search.candidates,
            max_parameters: search.max_parameters,
            regressor_bytes: search.regressor_bytes,
            filter_taps: filters.taps,
            hw_parameters: hw.as_ref().map_or(0, |h| h.parameters),
            hw_jacobian_bytes: hw.as_ref().map_or(0, |h| h.bytes),
            working_bytes,
            operations,
            filter_operations: filters.operations,
        });
    }
}

/// The search's candidates and operations, each blamed on its order field.
fn search_parts(entry: &Entry, search: &SearchCost) -> [Part; 2] {
    [
        Part::new(
            entry.field(search.widest),
            entry.what(""),
            "narrow the order ranges or search fewer structures",
        )
        .of(search.candidates, Grain::Fixed),
        Part::new(
            entry.field(search.operations_field),
            entry.what(" (search)"),
            "narrow the order ranges, lower the orders or use a shorter record",
        )
        .of(search.operations, Grain::Fixed),
    ]
}

/// Correlation delays: every input-output pair of the record over the lag window.
fn correlation_part(entry: &Entry, data: &Rows) -> Option<Part> {
    let w = entry.spec.correlation_window_secs?;
    let est = data.estimation;
    let ts = est.ts.max(f64::MIN_POSITIVE) * data.decimation as f64;
    let lags = samples_of(w, ts).min(data.rows);
    let pairs = mul(&[est.channels, est.channels]);
    let ops = mul(&[pairs, lags.saturating_add(1), data.rows]);
    Some(
        Part::new(
            entry.field("correlation_window_secs"),
            entry.what(" (correlation delays)"),
            "use a shorter lag window",
        )
        .of(ops, Grain::Fixed),
    )
}

/// The entry's working set: copies of its records and identification data, plus the
/// largest of the regressor, the Hammerstein-Wiener Jacobian and the filter buffers.
fn working_part(
    entry: &Entry,
    data: &Rows,
    m: u64,
    search: &SearchCost,
    filters: &Filters,
    hw: Option<&HwCost>,
) -> Part {
    let copies = sum(data.used.iter().map(|s| mul(&[s.samples, s.channels, 8])));
    let rows = sum([data.rows, data.validation_rows]);
    let id_data = mul(&[m.saturating_add(1), rows, 8, 4]);
    let hw_bytes = hw.map_or(0, |h| h.bytes);
    let transient = search.regressor_bytes.max(hw_bytes).max(filters.bytes);
    let working = sum([copies, id_data, transient]);
    let (key, fix) = if copies.saturating_add(id_data) >= transient {
        (entry.field("dataset"), "use a shorter record")
    } else if transient == hw_bytes {
        let key = hw.map_or_else(|| entry.field("hammerstein_wiener"), |h| h.key.clone());
        (key, "use smaller nonlinearities")
    } else if transient == filters.bytes {
        (filters.key.clone(), "use fewer taps (a wider transition)")
    } else {
        (
            entry.field(search.operations_field),
            "lower the orders or use a shorter record",
        )
    };
    Part::new(key, entry.what(""), fix).of(working, Grain::Fixed)
}

/// Estimated parameters of a nonlinearity (as `Nonlinearity::n_params` counts them).
fn nonlinearity_parameters(nl: &NonlinearitySpec) -> u64 {
    match *nl {
        NonlinearitySpec::Identity => 0,
        NonlinearitySpec::Saturation | NonlinearitySpec::DeadZone => 2,
        NonlinearitySpec::PiecewiseLinear { breakpoints } => u(breakpoints),
        NonlinearitySpec::Polynomial { degree } => u(degree).saturating_add(1),
        NonlinearitySpec::Network {
            units, linear_term, ..
        } => sum([mul(&[u(units), 3]), 1, u64::from(linear_term)]),
    }
}

/// The key of a nonlinearity's size.
fn nonlinearity_key(nl: &NonlinearitySpec, key: &str) -> String {
    match nl {
        NonlinearitySpec::Network { .. } => format!("{key}.units"),
        NonlinearitySpec::PiecewiseLinear { .. } => format!("{key}.breakpoints"),
        NonlinearitySpec::Polynomial { .. } => format!("{key}.degree"),
        _ => key.to_string(),
    }
}

/// The Hammerstein-Wiener fit on `rows` samples of `m` inputs: a dense Jacobian of every
/// parameter over the record.
fn hw_cost(hw: &HwStageSpec, key: &str, spec: &IdentifySpec, rows: u64, m: u64) -> HwCost {
    let mut blame = (0u64, format!("{key}.max_iterations"));
    let mut params = 0u64;
    for i in 0..spec.inputs.len().max(1) {
        let nl = hw.input(i);
        let p = nonlinearity_parameters(nl);
        params = params.saturating_add(p);
        let at = if hw.input_nonlinearity.len() == 1 {
            0
        } else {
            i
        };
        if p > blame.0 {
            blame = (
                p,
                nonlinearity_key(nl, &format!("{key}.input_nonlinearity[{at}]")),
            );
        }
    }
    let p = nonlinearity_parameters(&hw.output_nonlinearity);
    if p > blame.0 {
        blame = (
            p,
            nonlinearity_key(
                &hw.output_nonlinearity,
                &format!("{key}.output_nonlinearity"),
            ),
        );
    }
    params = params.saturating_add(p);
    // The linear block: the largest B and F (or A) the search may select.
    let linear_order = sum([u(spec.nb[1]), u(spec.nf[1]), u(spec.na[1])]);
    params = params.saturating_add(mul(&[m, linear_order]));
    let rows_p = sum([rows, params]);
    let bytes = sum([mul(&[rows_p, params, 8]), mul(&[params, params, 8])]);
    let starts = u(hw.restarts).saturating_add(1);
    let operations = mul(&[
        starts,
        u(hw.max_iterations),
        rows_p,
        params,
        sum([params, linear_order, 1]),
    ]);
    let key = if blame.0 >= 20 {
        blame.1
    } else {
        format!("{key}.max_iterations")
    };
    HwCost {
        parameters: params,
        bytes,
        operations,
        key,
    }
}

impl ResourceEstimate {
    /// The truth measurement's physics steps: `cost_ratio` times its simulated estimation
    /// record's, once per record and settings (the run measures each once).
    fn add_truth(&mut self, entry: &Entry<'_>) {
        let Some(truth) = entry.spec.truth_spec() else {
            return;
        };
        let key = (entry.spec.dataset.clone(), format!("{truth:?}"));
        if self.truths.contains(&key) {
            return;
        }
        self.truths.push(key);
        let Some(record) = self
            .records
            .iter()
            .find(|r| r.kept && r.name == entry.spec.dataset && r.physics_steps > 0)
        else {
            return;
        };
        let steps = (record.physics_steps as f64 * truth.cost_ratio).ceil();
        self.steps.push(
            Part::new(
                entry.field("truth.cost_ratio"),
                entry.what(" (truth measurement)"),
                "lower truth.cost_ratio, or set truth = { enabled = false }",
            )
            .of(steps.min(u64::MAX as f64) as u64, Grain::Fixed),
        );
    }
}
