//! `IdData`: the output and input signals an estimator sees, picked by channel name from a
//! `Dataset`. Kept separate from `Dataset` so estimation can use any subset and range of
//! channels without copying units and roles around.

use std::ops::Range;

use crate::data::{Dataset, Role};
use crate::error::{Error, Result};

/// One output and its inputs, equally sampled. Fields are public so tests and callers can
/// build views directly; estimators check lengths and values themselves (and name the
/// candidate when they refuse).
#[derive(Clone, Debug, PartialEq)]
pub struct IdData {
    /// Channel name of the output signal (used in labels and error messages).
    pub output_name: String,
    /// Output samples y(t), one per sample time.
    pub output: Vec<f64>,
    /// Channel names of the inputs, in the order of `inputs`.
    pub input_names: Vec<String>,
    /// Input signals u_i(t), one vector per input, each as long as `output`.
    pub inputs: Vec<Vec<f64>>,
    /// Sample time [s].
    pub sample_time_secs: f64,
}

impl IdData {
    /// A view from plain signals.
    pub fn new(
        output_name: &str,
        output: Vec<f64>,
        inputs: Vec<(String, Vec<f64>)>,
        sample_time_secs: f64,
    ) -> Self {
        let (input_names, inputs) = inputs.into_iter().unzip();
        Self {
            output_name: output_name.to_string(),
            output,
            input_names,
            inputs,
            sample_time_secs,
        }
    }

    /// The output channel `output` (role Output) and the named inputs (role Input, or a
    /// Reference of that name when no input has it).
    pub fn from_dataset(ds: &Dataset, output: &str, inputs: &[&str]) -> Result<Self> {
        let missing = |name: &str, role: &str| {
            let have: Vec<&str> = ds.series.iter().map(|s| s.channel.name.as_str()).collect();
            Error::ident(
                format!("data view of `{}`", ds.name),
                format!(
                    "no {role} channel `{name}`; the dataset has {}",
                    have.join(", ")
                ),
            )
        };
        let y = ds
            .get(output, Role::Output)
            .ok_or_else(|| missing(output, "output"))?;
        let mut us = Vec::with_capacity(inputs.len());
        for name in inputs {
            let s = ds
                .get(name, Role::Input)
                .or_else(|| ds.get(name, Role::Reference))
                .ok_or_else(|| missing(name, "input"))?;
            us.push((name.to_string(), s.values.clone()));
        }
        Ok(Self::new(output, y.values.clone(), us, ds.sample_time_secs))
    }

    /// Number of output samples.
    pub fn len(&self) -> usize {
        self.output.len()
    }

    /// True when there are no output samples.
    pub fn is_empty(&self) -> bool {
        self.output.is_empty()
    }

    /// Number of input signals.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Samples `range` of every signal (0-based, end exclusive; MATLAB's `z(1:300)` is
    /// `0..300`). Ranges beyond the data are clipped, so an empty range gives empty data that
    /// estimators refuse with a clear error.
    pub fn range(&self, range: Range<usize>) -> Self {
        let clip = |v: &Vec<f64>| {
            let end = range.end.min(v.len());
            v[range.start.min(end)..end].to_vec()
        };
        Self {
            output_name: self.output_name.clone(),
            output: clip(&self.output),
            input_names: self.input_names.clone(),
            inputs: self.inputs.iter().map(clip).collect(),
            sample_time_secs: self.sample_time_secs,
        }
    }

    /// Each signal minus the mean of the same signal in `reference` (the estimation record),
    /// so validation data is centred the way the model was fitted.
    pub fn minus_means_of(&self, reference: &IdData) -> Self {
        let mean = |v: &Vec<f64>| crate::linsys::mean(v);
        let shift = |v: &Vec<f64>, m: f64| v.iter().map(|x| x - m).collect();
        Self {
            output_name: self.output_name.clone(),
            output: shift(&self.output, mean(&reference.output)),
            input_names: self.input_names.clone(),
            inputs: self
                .inputs
                .iter()
                .zip(&reference.inputs)
                .map(|(v, r)| shift(v, mean(r)))
                .collect(),
            sample_time_secs: self.sample_time_secs,
        }
    }

    /// Each signal minus its own mean (MATLAB `detrend(z, 0)`).
    pub fn remove_means(&self) -> Self {
        let centre = |v: &Vec<f64>| {
            let m = crate::linsys::mean(v);
            v.iter().map(|x| x - m).collect()
        };
        Self {
            output_name: self.output_name.clone(),
            output: centre(&self.output),
            input_names: self.input_names.clone(),
            inputs: self.inputs.iter().map(centre).collect(),
            sample_time_secs: self.sample_time_secs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{Channel, Unit};
    use crate::data::Series;

    #[test]
    fn view_from_dataset_by_channel_names() {
        let series = |name: &str, role, values: Vec<f64>| Series {
            channel: Channel::new(name, Unit::V),
            role,
            values,
        };
        let ds = Dataset {
            name: "run".into(),
            sample_time_secs: 0.01,
            series: vec![
                series("tau", Role::Input, vec![1.0, 2.0, 3.0]),
                series("q", Role::Output, vec![0.0, 1.0, 5.0]),
                series("q", Role::Reference, vec![0.0, 0.0, 1.0]),
            ],
        };
        let v = IdData::from_dataset(&ds, "q", &["tau"]).unwrap();
        assert_eq!(
            (
                v.output.as_slice(),
                v.inputs[0].as_slice(),
                v.sample_time_secs
            ),
            (&[0.0, 1.0, 5.0][..], &[1.0, 2.0, 3.0][..], 0.01)
        );
        assert_eq!(v.range(1..3).remove_means().output, vec![-2.0, 2.0]);
        assert!(v.range(5..9).is_empty());
        let e = IdData::from_dataset(&ds, "q", &["volts"])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("no input channel `volts`") && e.contains("tau"),
            "{e}"
        );
    }
}
