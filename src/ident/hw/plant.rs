//! `HwPlant`: identified Hammerstein-Wiener models run as a [`Plant`], so controllers can be
//! designed and evaluated on them. One model per output; the models may share inputs.
//! Models are usually fitted with means removed, so the plant adds an operating point:
//! `y_j = y0_j + model_j(u - u0)`. Each linear path is the same [`BfFilter`] that
//! [`HwModel::simulate`] runs over a record, stepped sample by sample, so the plant gives
//! exactly the simulated output, zero initial conditions included.

use std::path::Path;

use super::model::HwModel;
use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::linsys::BfFilter;
use crate::plant::{check_inputs, Plant};

/// History of one input path `w_i = f_i(u_i)`, `v_i = B_i/F_i w_i` of one model.
#[derive(Clone, Debug)]
struct PathState {
    /// Plant input index feeding this path.
    input: usize,
    /// `B_i/F_i` one sample ahead: the numerator without its leading delay zero
    /// (`nk_i >= 1`), so stepping it with `w_i(k)` gives `v_i(k+1)`.
    ahead: BfFilter,
    /// `v_i(k)`, already determined by the past since `nk_i >= 1`.
    now: f64,
}

/// Identified Hammerstein-Wiener models as a plant. Build with [`HwPlant::new`], set the
/// operating point with [`HwPlant::with_operating_point`].
#[derive(Clone, Debug)]
pub struct HwPlant {
    name: String,
    models: Vec<HwModel>,
    inputs: Vec<Channel>,
    outputs: Vec<Channel>,
    input_offsets: Vec<f64>,
    output_offsets: Vec<f64>,
    paths: Vec<Vec<PathState>>,
    sample_time_secs: f64,
    /// Samples stepped since the start (or the last reset).
    sample: usize,
}

impl HwPlant {
    /// `models[j]` gives output `outputs[j]` (matched by name to its `output_name`); every
    /// model input is matched by name to one of `inputs`, and every input must feed some
    /// model. All models share one sample time and have `nk >= 1` on every input: with a
    /// direct feedthrough the measurement at sample k would depend on the input applied at
    /// k, which the plant contract (`observe`, then `step`) cannot express. Operating point
    /// zero.
    pub fn new(
        name: impl Into<String>,
        models: Vec<HwModel>,
        inputs: Vec<Channel>,
        outputs: Vec<Channel>,
    ) -> Result<Self> {
        let name = name.into();
        let fail = |m: String| Err(Error::ident(format!("HW plant `{name}`"), m));
        let Some(first) = models.first() else {
            return fail("give at least one model".into());
        };
        let sample_time_secs = first.sample_time_secs;
        if outputs.len() != models.len() {
            return fail(format!(
                "{} models need {} output channels, got {}",
                models.len(),
                models.len(),
                outputs.len()
            ));
        }
        let mut used = vec![false; inputs.len()];
        let mut paths = Vec::with_capacity(models.len());
        for (j, (m, out)) in models.iter().zip(&outputs).enumerate() {
            m.check()?;
            if m.output_name != out.name {
                return fail(format!(
                    "model {} gives output `{}` but output channel {} is `{}`; list the outputs in model order",
                    j + 1,
                    m.output_name,
                    j + 1,
                    out.name
                ));
            }
            if m.sample_time_secs != sample_time_secs {
                return fail(format!(
                    "model `{}` has sample time {} s, model `{}` {} s; resample to one sample time",
                    m.output_name, m.sample_time_secs, first.output_name, sample_time_secs
                ));
            }
            match input_paths(m, &inputs, &mut used) {
                Ok(ps) => paths.push(ps),
                Err(why) => return fail(why),
            }
        }
        if let Some(i) = used.iter().position(|u| !u) {
            return fail(format!(
                "input channel `{}` feeds no model; drop it from the inputs",
                inputs[i].name
            ));
        }
        Ok(Self {
            name,
            input_offsets: vec![0.0; inputs.len()],
            output_offsets: vec![0.0; outputs.len()],
            models,
            inputs,
            outputs,
            paths,
            sample_time_secs,
            sample: 0,
        })
    }

    /// [`HwPlant::new`] on models read from JSON files (as [`HwModel::to_json`] writes
    /// them), one file per output in output order.
    pub fn from_json_files(
        name: impl Into<String>,
        paths: &[impl AsRef<Path>],
        inputs: Vec<Channel>,
        outputs: Vec<Channel>,
    ) -> Result<Self> {
        let models = paths
            .iter()
            .map(|p| {
                let p = p.as_ref();
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, "reading", e))?;
                HwModel::from_json(&text).map_err(|e| match e {
                    // The file, not the generic name, is what the reader needs.
                    Error::Encode {
                        message, source, ..
                    } => Error::Encode {
                        path: p.to_path_buf(),
                        message,
                        source,
                    },
                    other => Error::ident(format!("HW model file {}", p.display()), other.report()),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(name, models, inputs, outputs)
    }

    /// Sets the operating point: `u0` per input channel, `y0` per output channel, so that
    /// `y = y0 + model(u - u0)` (the means removed before estimation, typically).
    pub fn with_operating_point(
        mut self,
        input_offsets: Vec<f64>,
        output_offsets: Vec<f64>,
    ) -> Result<Self> {
        if input_offsets.len() != self.inputs.len()
            || output_offsets.len() != self.outputs.len()
            || input_offsets
                .iter()
                .chain(&output_offsets)
                .any(|x| !x.is_finite())
        {
            return Err(Error::ident(
                format!("HW plant `{}`", self.name),
                format!(
                    "the operating point needs {} finite input and {} finite output offsets, got {:?} and {:?}",
                    self.inputs.len(),
                    self.outputs.len(),
                    input_offsets,
                    output_offsets
                ),
            ));
        }
        self.input_offsets = input_offsets;
        self.output_offsets = output_offsets;
        Ok(self)
    }

    /// The models, one per output in output order.
    pub fn models(&self) -> &[HwModel] {
        &self.models
    }

    /// Back to zero initial conditions at sample 0.
    pub fn reset(&mut self) {
        for p in self.paths.iter_mut().flatten() {
            p.ahead.reset();
            p.now = 0.0;
        }
        self.sample = 0;
    }

    fn output_now(&self) -> Vec<f64> {
        self.models
            .iter()
            .zip(&self.paths)
            .zip(&self.output_offsets)
            .map(|((m, ps), y0)| {
                // Summed from 0.0 in input order, as `HwModel::trace` does.
                let mut x = 0.0;
                for p in ps {
                    x += p.now;
                }
                y0 + m.output_nl.eval(x)
            })
            .collect()
    }
}

/// The filter paths of model `m`'s inputs, each matched by name to one of `inputs` (marked
/// in `used`); an input not found or with a direct feedthrough is the message returned.
fn input_paths(
    m: &HwModel,
    inputs: &[Channel],
    used: &mut [bool],
) -> std::result::Result<Vec<PathState>, String> {
    let mut ps = Vec::with_capacity(m.n_inputs());
    for (i, input_name) in m.input_names.iter().enumerate() {
        let Some(at) = inputs.iter().position(|c| &c.name == input_name) else {
            let have: Vec<&str> = inputs.iter().map(|c| c.name.as_str()).collect();
            return Err(format!(
                "model `{}` reads input `{input_name}`, which is not among the input channels [{}]",
                m.output_name,
                have.join(", ")
            ));
        };
        if m.nk[i] == 0 {
            return Err(format!(
                "model `{}` has nk = 0 on input `{input_name}` (direct feedthrough); a plant's measurement must not depend on the input applied at the same sample; estimate with nk >= 1",
                m.output_name
            ));
        }
        used[at] = true;
        ps.push(PathState {
            input: at,
            ahead: BfFilter::new(&m.b[i][1..], &m.f[i]),
            now: 0.0,
        });
    }
    Ok(ps)
}

impl Plant for HwPlant {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> &[Channel] {
        &self.inputs
    }

    fn outputs(&self) -> &[Channel] {
        &self.outputs
    }

    fn sample_time_secs(&self) -> f64 {
        self.sample_time_secs
    }

    fn observe(&mut self) -> Vec<f64> {
        self.output_now()
    }

    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        let t = self.sample as f64 * self.sample_time_secs;
        check_inputs(self, u, t)?;
        for (m, ps) in self.models.iter().zip(self.paths.iter_mut()) {
            for (i, p) in ps.iter_mut().enumerate() {
                let w = m.input_nl[i].eval(u[p.input] - self.input_offsets[p.input]);
                // v(k+1) = sum_{j>=1} b_j w(k+1-j) - sum_{j>=1} f_j v(k+1-j); b_0 = 0.
                p.now = p.ahead.step(w);
            }
        }
        self.sample += 1;
        let y = self.output_now();
        if let Some(j) = y.iter().position(|v| !v.is_finite()) {
            return Err(Error::Diverged {
                time_secs: self.sample as f64 * self.sample_time_secs,
                what: format!(
                    "output `{}` of the identified model `{}` is {}",
                    self.outputs[j].name,
                    self.models[j].label(),
                    y[j]
                ),
            });
        }
        Ok(y)
    }
}
