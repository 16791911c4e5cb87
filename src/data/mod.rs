//! Datasets: sampled, named, unit-carrying input/output records and their files, and the
//! preprocessing and analysis steps applied before identification (detrending, low-pass
//! filtering, decimation, estimation/validation splits, cross-correlation and delay estimates).

pub mod correlation;
pub mod dataset;
pub mod decimate;
pub mod detrend;
pub mod fir;
pub mod load;
pub mod preprocess;
pub mod split;

pub use correlation::{
    cross_correlation, dataset_delays, estimate_delay, ChannelDelay, CrossCorrelation, Delay,
};
pub use dataset::{Dataset, Role, Series};
pub use decimate::{decimate, decimate_dataset, decimation_filter};
pub use detrend::{detrend, Trend};
pub use fir::{apply_causal, apply_zero_phase, frequency_response, gain_db, LowPass, Window};
pub use load::{load_dataset, read_columns};
pub use preprocess::SeriesTrend;
pub use split::{split_fraction, split_ranges, Split};

use crate::error::{Error, Result};

/// Common input checks of the signal functions: `x` (called `name` in messages) must be
/// non-empty and finite.
pub(crate) fn check_signal(step: &'static str, name: &str, x: &[f64]) -> Result<()> {
    if x.is_empty() {
        return Err(Error::signal(
            step,
            format!("signal `{name}` is empty; pass at least one sample"),
        ));
    }
    if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::signal(
            step,
            format!("signal `{name}` has the non-finite value {v} at sample {k}; remove or interpolate it first"),
        ));
    }
    Ok(())
}

/// The sample time must be finite and positive.
pub(crate) fn check_sample_time(step: &'static str, sample_time_secs: f64) -> Result<()> {
    if sample_time_secs.is_finite() && sample_time_secs > 0.0 {
        Ok(())
    } else {
        Err(Error::signal(
            step,
            format!("sample time {sample_time_secs} s must be a finite number > 0"),
        ))
    }
}
