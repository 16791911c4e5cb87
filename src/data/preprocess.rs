//! Applying the `preprocess` steps of a scenario file to a dataset, always in the order
//! detrend -> low-pass -> decimate. The table itself is `scenario::preprocess`.

use super::decimate::decimate_dataset;
use super::detrend::{detrend, Trend};
use super::fir::{LowPass, Window};
use super::{check_sample_time, Dataset, Role, Series};
use crate::error::{Error, Result};
use crate::scenario::preprocess::{LowpassSpec, PreprocessSpec, WindowKind};

/// A trend removed from one series.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesTrend {
    /// Name of the series' channel.
    pub channel: String,
    /// Whether the series is an input or an output.
    pub role: Role,
    /// Trend that was subtracted (offset and slope per sample).
    pub trend: Trend,
}

impl LowpassSpec {
    /// The window the design uses.
    pub fn window(&self) -> Window {
        match self.window {
            WindowKind::Hamming => Window::Hamming,
            WindowKind::Blackman => Window::Blackman,
            WindowKind::Kaiser => Window::Kaiser {
                attenuation_db: self.attenuation_db.unwrap_or(60.0),
            },
        }
    }

    /// The filter for a sample time.
    pub fn design(&self, sample_time_secs: f64) -> Result<LowPass> {
        let w = self.window();
        match (self.taps, self.transition_hz) {
            (Some(taps), _) => LowPass::with_taps(self.cutoff_hz, taps, sample_time_secs, w),
            (None, Some(df)) => LowPass::with_transition(self.cutoff_hz, df, sample_time_secs, w),
            (None, None) => {
                LowPass::with_transition(self.cutoff_hz, self.cutoff_hz, sample_time_secs, w)
            }
        }
    }
}

impl PreprocessSpec {
    /// Apply the steps to every series.
    pub fn apply(&self, ds: &Dataset) -> Result<Dataset> {
        self.apply_with_trends(ds).map(|(d, _)| d)
    }

    /// Apply the steps and also return the trends removed (empty without `detrend`), to map
    /// an identified model back to absolute signals.
    pub fn apply_with_trends(&self, ds: &Dataset) -> Result<(Dataset, Vec<SeriesTrend>)> {
        const STEP: &str = "preprocess";
        check_sample_time(STEP, ds.sample_time_secs)?;
        let in_series = |s: &Series, e: Error| {
            Error::context(
                format!("{STEP}: dataset `{}`, series `{}`", ds.name, s.channel.name),
                e,
            )
        };
        let mut out = ds.clone();
        let mut trends = Vec::new();
        if let Some(kind) = self.detrend {
            for s in &mut out.series {
                let (v, trend) = detrend(&s.values, kind).map_err(|e| in_series(s, e))?;
                s.values = v;
                trends.push(SeriesTrend {
                    channel: s.channel.name.clone(),
                    role: s.role,
                    trend,
                });
            }
        }
        if let Some(lp) = &self.lowpass {
            let f = lp
                .design(ds.sample_time_secs)
                .map_err(|e| Error::context(format!("{STEP}: dataset `{}`", ds.name), e))?;
            for s in &mut out.series {
                let v = if lp.zero_phase {
                    f.apply_zero_phase(&s.values)
                } else {
                    f.apply_causal(&s.values)
                };
                s.values = v.map_err(|e| in_series(s, e))?;
            }
        }
        if let Some(r) = self.decimate {
            out = decimate_dataset(&out, r)?;
        }
        Ok((out, trends))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{Channel, Unit};
    use crate::config::Check;
    use crate::scenario::preprocess::TrendKind;
    use serde::Deserialize;
    use std::f64::consts::PI;

    fn check() -> Check<'static> {
        Check {
            path: std::path::Path::new("scenario.toml"),
            text: None,
        }
    }

    #[derive(Deserialize)]
    struct File {
        preprocess: PreprocessSpec,
    }

    fn parse(text: &str) -> std::result::Result<PreprocessSpec, String> {
        toml::from_str::<File>(text)
            .map(|f| f.preprocess)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn preprocess_spec_parses_validates_and_applies() {
        let spec = parse("[preprocess]\ndetrend = \"linear\"\nlowpass = { cutoff_hz = 0.2, zero_phase = true }\ndecimate = 2\n").unwrap();
        spec.validate(&check(), "preprocess").unwrap();
        let ts = 0.04;
        let n = 3000;
        let slow = |k: usize| (2.0 * PI * 0.05 * k as f64 * ts).sin();
        let ds = Dataset {
            name: "tendon".into(),
            sample_time_secs: ts,
            series: vec![
                Series {
                    channel: Channel::new("tau", Unit::Nm),
                    role: Role::Input,
                    values: (0..n).map(|k| 2.0 + 0.001 * k as f64 + slow(k)).collect(),
                },
                Series {
                    channel: Channel::new("phi", Unit::Rad),
                    role: Role::Output,
                    values: (0..n)
                        .map(|k| slow(k) + (2.0 * PI * 3.0 * k as f64 * ts).sin())
                        .collect(),
                },
            ],
        };
        let (out, trends) = spec.apply_with_trends(&ds).unwrap();
        assert_eq!(out.len(), 1500);
        assert!((out.sample_time_secs - 0.08).abs() < 1e-15);
        assert_eq!(trends.len(), 2);
        // The fitted line also absorbs the sine's own (small) correlation with time.
        assert!(
            (trends[0].trend.slope_per_sample - 0.001).abs() < 2e-4,
            "{:?}",
            trends[0]
        );
        // The 3 Hz component is gone, the slow sine (detrended) stays.
        let (want, _) = detrend(&(0..n).map(slow).collect::<Vec<_>>(), TrendKind::Linear).unwrap();
        let interior = 300..1200;
        let err = interior
            .map(|i| (out.series[1].values[i] - want[2 * i]).abs())
            .fold(0.0, f64::max);
        assert!(err < 0.02, "{err}");
    }

    #[test]
    fn preprocess_spec_rejects_bad_values() {
        for text in [
            "[preprocess]\nlowpass = { cutoff_hz = -1.0 }\n",
            "[preprocess]\nlowpass = { cutoff_hz = 1.0, taps = 100 }\n",
            "[preprocess]\nlowpass = { cutoff_hz = 1.0, taps = 101, transition_hz = 0.5 }\n",
            "[preprocess]\nlowpass = { cutoff_hz = 1.0, attenuation_db = 60.0 }\n",
            "[preprocess]\ndecimate = 0\n",
        ] {
            let spec = parse(text).unwrap();
            assert!(spec.validate(&check(), "preprocess").is_err(), "{text}");
        }
        assert!(parse("[preprocess]\ndetrend = \"quadratic\"\n").is_err());
        assert!(parse("[preprocess]\nsmooth = 1\n").is_err());
        // Above Nyquist only shows with the sample time.
        let spec = parse("[preprocess]\nlowpass = { cutoff_hz = 30.0 }\n").unwrap();
        spec.validate(&check(), "preprocess").unwrap();
        let ds = Dataset {
            name: "d".into(),
            sample_time_secs: 0.04,
            series: vec![Series {
                channel: Channel::new("u", Unit::V),
                role: Role::Input,
                values: vec![0.0; 100],
            }],
        };
        let e = spec.apply(&ds).unwrap_err().report();
        assert!(e.contains("Nyquist"), "{e}");
    }
}
