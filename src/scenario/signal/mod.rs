//! The signal of a scenario entry (`signal = { kind = ... }`): one tagged enum over every
//! kind, its validation, and [`ValidSignal`], the checked form the generators accept. Each
//! family's entry has its own file; generating samples is in `excite`.

pub mod aprbs;
pub mod chirp;
pub mod compose;
pub mod gcps;
pub mod multisine;
pub mod noise;
pub mod prbs;
pub mod trajectory;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use aprbs::Aprbs;
pub use chirp::{Chirp, Sweep};
pub use compose::{After, Concat, Part, Staircase, Steps, Sum};
pub use gcps::Gcps;
pub use multisine::{Multisine, Normalize};
pub use noise::FilteredNoise;
pub use prbs::Prbs;
pub use trajectory::{CubicChain, Trapezoid};

use crate::config::Check;
use crate::error::Result;

/// A signal, in the unit of the channel it drives (or of the `unit` its entry declares).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalSpec {
    /// A constant value.
    Constant {
        /// Value held over the whole record.
        value: f64,
    },
    /// `from` before `at_secs`, `to` from then on.
    Step {
        /// Switching time from the record start [s], >= 0.
        at_secs: f64,
        /// Value before `at_secs` (default 0).
        #[serde(default)]
        from: f64,
        /// Value from `at_secs` on.
        to: f64,
    },
    /// Piecewise-constant levels: `[time_secs, value]` pairs in increasing time; the first
    /// value also holds before the first time.
    Levels {
        /// `[time_secs, value]` pairs, at least one; times >= 0 and strictly increasing.
        levels: Vec<[f64; 2]>,
    },
    /// Random binary signal: at each sample the level flips with `switch_probability`.
    /// The mean switching interval is `1 / switch_probability` samples.
    Rbs {
        /// Lower level.
        low: f64,
        /// Upper level.
        high: f64,
        /// Probability of a flip at each sample after the first, in [0, 1]; the first level
        /// is drawn with even odds.
        switch_probability: f64,
    },
    /// Cubic point-to-point segments through `[time_secs, value]` way-points with zero
    /// velocity at each way-point; holds the last value afterwards.
    Cubic {
        /// `[time_secs, value]` way-points, at least one; times >= 0 and strictly increasing.
        points: Vec<[f64; 2]>,
    },
    /// Maximum-length pseudo-random binary sequence from a linear feedback shift register.
    Prbs(Prbs),
    /// Amplitude-modulated PRBS: a random level in `[low, high]` at each PRBS switch. The
    /// register start is drawn from the signal's random stream unless `shift_clocks` is set.
    Aprbs(Aprbs),
    /// Growing constant pulses of alternating sign.
    Gcps(Gcps),
    /// Periodic sum of cosines at chosen harmonics with Schroeder phases.
    Multisine(Multisine),
    /// Linear or logarithmic swept sine.
    Chirp(Chirp),
    /// Gaussian white noise through a windowed-sinc low-pass FIR.
    FilteredNoise(FilteredNoise),
    /// Random cubic point-to-point chain inside a range.
    CubicChain(CubicChain),
    /// Trapezoidal-velocity point-to-point moves through way-points.
    Trapezoid(Trapezoid),
    /// Sum of signals.
    Sum(Sum),
    /// Signals placed back to back.
    Concat(Concat),
    /// Equally spaced levels held for equal times.
    Staircase(Staircase),
    /// Given levels held for equal times.
    Steps(Steps),
}

impl SignalSpec {
    /// Check values; `key` is the signal's path in the scenario, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        match self {
            Self::Constant { value } => check.finite(&k("value"), *value),
            Self::Step { at_secs, from, to } => {
                check.non_negative(&k("at_secs"), *at_secs)?;
                check.finite(&k("from"), *from)?;
                check.finite(&k("to"), *to)
            }
            Self::Levels { levels: points } | Self::Cubic { points } => {
                let name = if matches!(self, Self::Levels { .. }) {
                    "levels"
                } else {
                    "points"
                };
                if points.is_empty() {
                    return Err(check.error(&k(name), "needs at least one [time_secs, value] pair"));
                }
                for (i, [t, v]) in points.iter().enumerate() {
                    check.non_negative(&k(&format!("{name}[{i}][0]")), *t)?;
                    check.finite(&k(&format!("{name}[{i}][1]")), *v)?;
                }
                if points.windows(2).any(|w| w[1][0] <= w[0][0]) {
                    return Err(check.error(&k(name), "times must increase strictly"));
                }
                Ok(())
            }
            Self::Rbs {
                low,
                high,
                switch_probability,
            } => {
                check.finite(&k("low"), *low)?;
                check.finite(&k("high"), *high)?;
                check.in_range(&k("switch_probability"), *switch_probability, 0.0, 1.0)
            }
            Self::Prbs(s) => s.validate(check, key),
            Self::Aprbs(s) => s.validate(check, key),
            Self::Gcps(s) => s.validate(check, key),
            Self::Multisine(s) => s.validate(check, key),
            Self::Chirp(s) => s.validate(check, key),
            Self::FilteredNoise(s) => s.validate(check, key),
            Self::CubicChain(s) => s.validate(check, key),
            Self::Trapezoid(s) => s.validate(check, key),
            Self::Sum(s) => s.validate(check, key),
            Self::Concat(s) => s.validate(check, key),
            Self::Staircase(s) => s.validate(check, key),
            Self::Steps(s) => s.validate(check, key),
        }
    }

    /// Check values and return the signal as a [`ValidSignal`], the only form that
    /// generates samples; `key` is the signal's path in the scenario, for messages.
    pub fn check(&self, check: &Check, key: &str) -> Result<ValidSignal> {
        self.validate(check, key)?;
        Ok(ValidSignal(self.clone()))
    }
}

/// A signal whose values passed [`SignalSpec::check`]; the field is private, so this is the
/// only way to one, and generating from it cannot panic.
///
/// ```compile_fail,E0624
/// // An unvalidated spec cannot generate: `SignalSpec::generate` is private to `excite`.
/// use plantbench::scenario::signal::SignalSpec;
/// use rand::SeedableRng;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// let s = SignalSpec::Levels { levels: vec![] };
/// let _ = s.generate(10, 0.01, 1.0, &mut rng);
/// ```
///
/// ```compile_fail,E0423
/// // Nor can one be wrapped without the check.
/// use plantbench::scenario::signal::{SignalSpec, ValidSignal};
/// let _ = ValidSignal(SignalSpec::Levels { levels: vec![] });
/// ```
///
/// ```compile_fail,E0624
/// // Nor can a family's entry generate on its own: its generator is private to `excite`.
/// use plantbench::scenario::signal::Prbs;
/// let p = Prbs { order: 1, clock_samples: 0, shift_clocks: 0, low: 0.0, high: 1.0 };
/// let _ = p.generate(10);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ValidSignal(SignalSpec);

impl ValidSignal {
    /// The checked spec, read-only.
    pub fn spec(&self) -> &SignalSpec {
        &self.0
    }
}
