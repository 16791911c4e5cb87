//! A `Dataset` is what an experiment produces and what identification consumes: a sample
//! time and named input, output and reference series. Files: CSV (header `name [unit]`) plus
//! a JSON metadata sidecar.

use serde::{Deserialize, Serialize};

use crate::channel::{Channel, Unit};
use crate::error::{Error, Result};

/// What a series is to the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Applied to the plant (the actuator signal, also under closed loop).
    Input,
    /// Measured from the plant.
    Output,
    /// A closed-loop reference (not applied to the plant directly).
    Reference,
    /// A controller's internal signal: reference-model output, adapted gains.
    Controller,
}

/// One channel's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Name and unit.
    pub channel: Channel,
    /// What the channel is in the record.
    pub role: Role,
    /// One value per sample, in the channel's unit.
    pub values: Vec<f64>,
}

/// A sampled record. Sample `k` is at `t = k * sample_time_secs`; all series have equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// Record name, also its CSV file name (`<name>.csv`).
    pub name: String,
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// Every channel, in CSV column order.
    pub series: Vec<Series>,
}

/// Column description in the JSON sidecar.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ColumnMeta {
    /// Channel name, the CSV column header without its unit.
    pub name: String,
    /// Unit of its values.
    pub unit: Unit,
    /// What the channel is in the record.
    pub role: Role,
    /// The channel's note, e.g. how undefined values are filled (tendon phi).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The JSON sidecar of a dataset CSV.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DatasetMeta {
    /// Record name.
    pub name: String,
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// Number of samples (CSV rows).
    pub samples: usize,
    /// The CSV file this describes (same folder).
    pub csv: String,
    /// Columns after the leading `t [s]` column, in CSV order.
    pub columns: Vec<ColumnMeta>,
}

impl Dataset {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.series.first().map_or(0, |s| s.values.len())
    }

    /// Whether the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Series of one role, in column order.
    pub fn by_role(&self, role: Role) -> impl Iterator<Item = &Series> {
        self.series.iter().filter(move |s| s.role == role)
    }

    /// A series by channel name and role.
    pub fn get(&self, name: &str, role: Role) -> Option<&Series> {
        self.series
            .iter()
            .find(|s| s.role == role && s.channel.name == name)
    }

    /// Header name of a column: references carry a `_ref` suffix so names stay unique.
    fn column_name(s: &Series) -> String {
        match s.role {
            Role::Reference => format!("{}_ref", s.channel.name),
            _ => s.channel.name.clone(),
        }
    }

    /// CSV text: `t [s]` then every series as `name [unit]`; numbers in shortest round-trip form.
    pub fn to_csv(&self) -> Result<Vec<u8>> {
        let encode = |e: csv::Error| Error::encode(format!("{}.csv", self.name), e);
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["t [s]".to_string()];
        header.extend(
            self.series
                .iter()
                .map(|s| format!("{} [{}]", Self::column_name(s), s.channel.unit.symbol())),
        );
        w.write_record(&header).map_err(encode)?;
        let mut row = Vec::with_capacity(header.len());
        for k in 0..self.len() {
            row.clear();
            row.push(format!("{}", k as f64 * self.sample_time_secs));
            row.extend(self.series.iter().map(|s| format!("{}", s.values[k])));
            w.write_record(&row).map_err(encode)?;
        }
        w.into_inner()
            .map_err(|e| Error::encode(format!("{}.csv", self.name), e.into_error()))
    }

    /// The JSON sidecar describing `to_csv`'s output.
    pub fn meta(&self) -> DatasetMeta {
        DatasetMeta {
            name: self.name.clone(),
            sample_time_secs: self.sample_time_secs,
            samples: self.len(),
            csv: format!("{}.csv", self.name),
            columns: self
                .series
                .iter()
                .map(|s| ColumnMeta {
                    name: Self::column_name(s),
                    unit: s.channel.unit,
                    role: s.role,
                    note: s.channel.note.clone(),
                })
                .collect(),
        }
    }
}
