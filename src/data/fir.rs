//! Linear-phase FIR low-pass filters by the windowed-sinc method, and their causal and
//! zero-phase application.
//!
//! Design: the ideal low-pass impulse response `2 fc sinc(2 fc (j - M/2))` (fc the cut-off in
//! cycles per sample, `M = taps - 1`) times a window, then scaled to unit DC gain. The tap
//! count is odd and the taps symmetric, so the phase is exactly linear with a delay of
//! `(taps - 1) / 2` samples. `cutoff_hz` is the middle of the transition band, where the gain
//! is about 0.5 (-6 dB), as with MATLAB `fir1`.
//!
//! Transition width `df` (stop-band edge minus pass-band edge, in cycles per sample) from the
//! textbook formulas, the typical stop-band attenuation, and the attenuation this module
//! promises (verified by the tests on a dense grid over the whole stop band up to Nyquist):
//!
//! | window   | `df`                                        | typical | promised |
//! |----------|---------------------------------------------|---------|----------|
//! | Hamming  | `3.3 / (taps - 1)`                          | 53 dB   | 46 dB    |
//! | Blackman | `5.5 / (taps - 1)`                          | 74 dB   | 67 dB    |
//! | Kaiser   | `(A + 7 - 7.95) / (14.36 (taps - 1))`       |         | `A` dB   |
//!
//! The typical figures hold for one isolated band edge. When the pass band (`0..fc`) or the
//! gap to Nyquist is only a few transition widths wide, the side lobes of the edge at `fc` and
//! of its image (at `-fc` or `1 - fc`) add and can be up to about 6 dB higher; hence the 7 dB
//! margin. For Kaiser the margin goes into the design: the window and the tap count are
//! computed for `A + 7` dB by Kaiser's (1974) empirical formulas,
//! `beta = 0.1102 (A - 8.7)` for `A > 50`, `0.5842 (A - 21)^0.4 + 0.07886 (A - 21)` for
//! `21 <= A <= 50`, `0` below, and `taps - 1 = (A - 7.95) / (14.36 df)` (A here being the
//! design attenuation `A + 7`). The pass-band gain stays within 0.1 dB of 1 for Hamming,
//! Blackman and Kaiser with `A >= 40`.
//!
//! Written here: no maintained Rust crate designs windowed-sinc FIR filters with MATLAB
//! `fir1`'s conventions (DSP crates filter with given taps but do not design them).

use std::f64::consts::PI;

use nalgebra::Complex;

use super::{check_sample_time, check_signal};
use crate::error::{Error, Result};

/// The most taps a design may have; beyond this the transition band asked for is
/// unreasonably narrow for the sample rate.
pub const MAX_TAPS: usize = 1_000_001;

/// Margin in dB between the typical single-edge attenuation and the promised one.
pub const EDGE_MARGIN_DB: f64 = 7.0;

/// The window shaping the truncated sinc: it sets the trade-off between transition width and
/// stop-band attenuation (see the module table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// `0.54 - 0.46 cos(2 pi j / M)`: 46 dB promised (53 typical), pass-band ripple about
    /// 0.02 dB. The default.
    Hamming,
    /// `0.42 - 0.5 cos(2 pi j / M) + 0.08 cos(4 pi j / M)`: 67 dB promised (74 typical),
    /// transition 5/3 as wide as Hamming's.
    Blackman,
    /// Kaiser window promising a stop-band attenuation of `attenuation_db` (> 0; designed
    /// for `attenuation_db + 7`).
    Kaiser {
        /// Promised stop-band attenuation [dB], > 0.
        attenuation_db: f64,
    },
}

impl Window {
    /// Kaiser's formula for the shape parameter beta from the attenuation in dB.
    pub fn kaiser_beta(attenuation_db: f64) -> f64 {
        let a = attenuation_db;
        if a > 50.0 {
            0.1102 * (a - 8.7)
        } else if a >= 21.0 {
            0.5842 * (a - 21.0).powf(0.4) + 0.07886 * (a - 21.0)
        } else {
            0.0
        }
    }

    /// Stop-band attenuation in dB this module promises for the window (see the module table).
    pub fn attenuation_db(&self) -> f64 {
        match self {
            Self::Hamming => 53.0 - EDGE_MARGIN_DB,
            Self::Blackman => 74.0 - EDGE_MARGIN_DB,
            Self::Kaiser { attenuation_db } => *attenuation_db,
        }
    }

    /// The attenuation the Kaiser formulas are evaluated for.
    fn kaiser_design_db(attenuation_db: f64) -> f64 {
        attenuation_db + EDGE_MARGIN_DB
    }

    /// `df * (taps - 1)`: the transition width in cycles per sample times the filter order.
    fn width_times_order(&self) -> f64 {
        match self {
            Self::Hamming => 3.3,
            Self::Blackman => 5.5,
            // Kaiser's formula is meant for A above about 21 dB (a rectangular window below).
            Self::Kaiser { attenuation_db } => {
                (Self::kaiser_design_db(*attenuation_db).max(21.0) - 7.95) / 14.36
            }
        }
    }

    /// Transition width in cycles per sample of a filter with `taps` taps.
    pub fn transition_width(&self, taps: usize) -> f64 {
        self.width_times_order() / (taps.max(2) - 1) as f64
    }

    /// The smallest odd tap count whose transition width is at most `width` cycles per sample.
    pub fn taps_for_transition(&self, width: f64) -> usize {
        let order = (self.width_times_order() / width).ceil();
        let order = if order.is_finite() {
            order.min(MAX_TAPS as f64) as usize
        } else {
            MAX_TAPS
        };
        let order = order.max(2);
        // Odd tap count = even order.
        order + order % 2 + 1
    }

    /// The window's values for `taps` taps.
    pub fn values(&self, taps: usize) -> Vec<f64> {
        let m = taps.max(2) as f64 - 1.0;
        let beta = match self {
            Self::Kaiser { attenuation_db } => {
                Self::kaiser_beta(Self::kaiser_design_db(*attenuation_db))
            }
            _ => 0.0,
        };
        (0..taps)
            .map(|j| {
                let a = 2.0 * PI * j as f64 / m;
                match self {
                    Self::Hamming => 0.54 - 0.46 * a.cos(),
                    Self::Blackman => 0.42 - 0.5 * a.cos() + 0.08 * (2.0 * a).cos(),
                    Self::Kaiser { .. } => {
                        let r = 2.0 * j as f64 / m - 1.0;
                        bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / bessel_i0(beta)
                    }
                }
            })
            .collect()
    }
}

/// Modified Bessel function of the first kind, order 0, by its power series (converges for
/// all arguments; Kaiser betas stay below about 20).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut sum, mut term, mut k) = (1.0, 1.0, 1.0);
    while term > 1e-17 * sum {
        term *= q / (k * k);
        sum += term;
        k += 1.0;
    }
    sum
}

/// A designed low-pass filter with what its design promises.
#[derive(Clone, Debug, PartialEq)]
pub struct LowPass {
    /// The coefficients, odd in number and symmetric.
    pub taps: Vec<f64>,
    /// Cut-off [Hz], the middle of the transition band (gain about 0.5).
    pub cutoff_hz: f64,
    /// Width of the transition band, centred on the cut-off.
    pub transition_hz: f64,
    /// Window the ideal response was multiplied by.
    pub window: Window,
    /// Sample time the filter was designed for [s].
    pub sample_time_secs: f64,
}

const DESIGN: &str = "FIR low-pass design";

impl LowPass {
    /// Design from the cut-off and the tap count (odd, >= 3). The transition width follows
    /// from the window's formula; it must leave a pass band (`transition < 2 cutoff`) and a
    /// stop band below Nyquist, else the error says how many taps would do.
    pub fn with_taps(
        cutoff_hz: f64,
        taps: usize,
        sample_time_secs: f64,
        window: Window,
    ) -> Result<Self> {
        check_sample_time(DESIGN, sample_time_secs)?;
        check_window(&window)?;
        if taps < 3 || taps.is_multiple_of(2) || taps > MAX_TAPS {
            return Err(Error::signal(
                DESIGN,
                format!(
                    "{taps} taps: a linear-phase low-pass needs an odd tap count in 3..={MAX_TAPS}"
                ),
            ));
        }
        let transition_hz = window.transition_width(taps) / sample_time_secs;
        let f = Self {
            taps: Vec::new(),
            cutoff_hz,
            transition_hz,
            window,
            sample_time_secs,
        };
        f.check_bands()?;
        Ok(Self {
            taps: windowed_sinc(cutoff_hz * sample_time_secs, taps, &window),
            ..f
        })
    }

    /// Design from the cut-off and the transition width: the fewest (odd) taps whose
    /// transition band is at most `transition_hz` wide.
    pub fn with_transition(
        cutoff_hz: f64,
        transition_hz: f64,
        sample_time_secs: f64,
        window: Window,
    ) -> Result<Self> {
        check_sample_time(DESIGN, sample_time_secs)?;
        check_window(&window)?;
        if !(transition_hz.is_finite() && transition_hz > 0.0) {
            return Err(Error::signal(
                DESIGN,
                format!("transition width {transition_hz} Hz must be a finite number > 0"),
            ));
        }
        let probe = Self {
            taps: Vec::new(),
            cutoff_hz,
            transition_hz,
            window,
            sample_time_secs,
        };
        probe.check_bands()?;
        let taps = window.taps_for_transition(transition_hz * sample_time_secs);
        if taps >= MAX_TAPS {
            return Err(Error::signal(
                DESIGN,
                format!(
                    "a {transition_hz} Hz transition at {} Hz sampling needs more than {MAX_TAPS} taps; \
                     widen the transition band or decimate first",
                    1.0 / sample_time_secs
                ),
            ));
        }
        Self::with_taps(cutoff_hz, taps, sample_time_secs, window)
    }

    /// Hamming design with a transition band as wide as the cut-off (pass band up to
    /// `cutoff / 2`, stop band from `1.5 cutoff`): a sensible default for smoothing, e.g. the
    /// tendon study's `LowPass::hamming(0.2, ds.sample_time_secs)?.apply_zero_phase(&x)`.
    pub fn hamming(cutoff_hz: f64, sample_time_secs: f64) -> Result<Self> {
        Self::with_transition(cutoff_hz, cutoff_hz, sample_time_secs, Window::Hamming)
    }

    fn check_bands(&self) -> Result<()> {
        let nyquist = 0.5 / self.sample_time_secs;
        let fc = self.cutoff_hz;
        if !(fc.is_finite() && fc > 0.0 && fc < nyquist) {
            return Err(Error::signal(
                DESIGN,
                format!("cut-off {fc} Hz must lie strictly between 0 and the Nyquist frequency {nyquist} Hz"),
            ));
        }
        let df = self.transition_hz;
        if df >= 2.0 * fc {
            let need = self.window.taps_for_transition(fc * self.sample_time_secs);
            return Err(Error::signal(
                DESIGN,
                format!(
                    "the transition band ({df:.4} Hz wide) swallows the whole pass band below the {fc} Hz cut-off; \
                     use at least {need} taps (a transition as wide as the cut-off) or a narrower transition"
                ),
            ));
        }
        if fc + df / 2.0 > nyquist {
            return Err(Error::signal(
                DESIGN,
                format!(
                    "the stop band would start at {:.4} Hz, above the Nyquist frequency {nyquist} Hz; \
                     lower the cut-off or use more taps",
                    fc + df / 2.0
                ),
            ));
        }
        Ok(())
    }

    /// Highest frequency of the pass band, `cutoff - transition / 2`.
    pub fn pass_band_edge_hz(&self) -> f64 {
        self.cutoff_hz - self.transition_hz / 2.0
    }

    /// Lowest frequency of the stop band, `cutoff + transition / 2`.
    pub fn stop_band_edge_hz(&self) -> f64 {
        self.cutoff_hz + self.transition_hz / 2.0
    }

    /// Designed stop-band attenuation of one pass (twice this for zero-phase filtering).
    pub fn attenuation_db(&self) -> f64 {
        self.window.attenuation_db()
    }

    /// Delay of the causal filter in samples.
    pub fn delay_samples(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// Filter causally: output delayed by `delay_samples()`, as MATLAB `filter(b, 1, x)`.
    pub fn apply_causal(&self, x: &[f64]) -> Result<Vec<f64>> {
        apply_causal(&self.taps, x)
    }

    /// Filter forwards and backwards: no delay, squared magnitude, as MATLAB `filtfilt`.
    pub fn apply_zero_phase(&self, x: &[f64]) -> Result<Vec<f64>> {
        apply_zero_phase(&self.taps, x)
    }

    /// Complex gain of one (causal) pass at `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        frequency_response(&self.taps, f_hz, self.sample_time_secs)
    }
}

fn check_window(window: &Window) -> Result<()> {
    if let Window::Kaiser { attenuation_db } = window {
        if !(attenuation_db.is_finite() && *attenuation_db > 0.0) {
            return Err(Error::signal(
                DESIGN,
                format!(
                    "Kaiser attenuation {attenuation_db} dB must be a finite number > 0 (e.g. 60)"
                ),
            ));
        }
    }
    Ok(())
}

/// Windowed sinc with cut-off `fc` in cycles per sample, scaled to unit DC gain and made
/// exactly symmetric (mirror taps are copied, not recomputed, so rounding cannot break
/// linear phase).
fn windowed_sinc(fc: f64, taps: usize, window: &Window) -> Vec<f64> {
    let w = window.values(taps);
    let mid = (taps - 1) / 2;
    let mut h: Vec<f64> = (0..taps)
        .map(|j| {
            let x = j as f64 - mid as f64;
            let ideal = if j == mid {
                2.0 * fc
            } else {
                (2.0 * PI * fc * x).sin() / (PI * x)
            };
            ideal * w[j]
        })
        .collect();
    for j in 0..mid {
        h[taps - 1 - j] = h[j];
    }
    // Equal taps divided by the same sum stay equal.
    let dc: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= dc);
    h
}

fn check_taps(step: &'static str, taps: &[f64]) -> Result<()> {
    check_signal(step, "taps", taps)
}

/// `y[k] = sum_j taps[j] x[k - j]` with zero initial state (MATLAB `filter(taps, 1, x)`).
/// For a linear-phase low-pass the output lags by `(taps.len() - 1) / 2` samples and its first
/// `taps.len() - 1` samples carry the start-up transient.
pub fn apply_causal(taps: &[f64], x: &[f64]) -> Result<Vec<f64>> {
    const STEP: &str = "causal FIR filter";
    check_taps(STEP, taps)?;
    check_signal(STEP, "x", x)?;
    Ok(convolve_causal(taps, x))
}

fn convolve_causal(taps: &[f64], x: &[f64]) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let jmax = k.min(taps.len() - 1);
            (0..=jmax).map(|j| taps[j] * x[k - j]).sum()
        })
        .collect()
}

/// Forward-backward filtering (MATLAB `filtfilt(taps, 1, x)`): zero phase, gain `|H(f)|^2`
/// (so pass-band ripple and stop-band attenuation in dB double). Edges: `x` is extended at each
/// end by `taps.len() - 1` samples of odd reflection about the end sample
/// (`2 x[0] - x[i]`, `2 x[n-1] - x[n-1-i]`), which continues value and slope and so avoids an
/// edge step; both start-up transients fall inside the extension. `filtfilt` extends by
/// `3 (taps - 1)` samples, but only the nearest `taps - 1` reach the kept output of an FIR, so
/// the results agree. Needs `x.len() >= taps.len()`.
pub fn apply_zero_phase(taps: &[f64], x: &[f64]) -> Result<Vec<f64>> {
    const STEP: &str = "zero-phase FIR filter";
    check_taps(STEP, taps)?;
    check_signal(STEP, "x", x)?;
    let (n, pad) = (x.len(), taps.len() - 1);
    if n < taps.len() {
        return Err(Error::signal(
            STEP,
            format!(
                "the signal has {n} samples but {} taps need at least as many for the edge reflection; \
                 use fewer taps (a wider transition) or a longer record",
                taps.len()
            ),
        ));
    }
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    let mut y = convolve_causal(taps, &ext);
    y.reverse();
    let mut z = convolve_causal(taps, &y);
    z.reverse();
    Ok(z[pad..pad + n].to_vec())
}

/// Complex gain `sum_j taps[j] exp(-i 2 pi f j ts)` of one causal pass at `f_hz`.
pub fn frequency_response(taps: &[f64], f_hz: f64, sample_time_secs: f64) -> Complex<f64> {
    let w = 2.0 * PI * f_hz * sample_time_secs;
    taps.iter()
        .enumerate()
        .fold(Complex::new(0.0, 0.0), |acc, (j, h)| {
            let a = w * j as f64;
            acc + Complex::new(h * a.cos(), -h * a.sin())
        })
}

/// Gain of one pass in dB, `20 log10 |H(f)|`.
pub fn gain_db(taps: &[f64], f_hz: f64, sample_time_secs: f64) -> f64 {
    20.0 * frequency_response(taps, f_hz, sample_time_secs)
        .norm()
        .log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn designs() -> Vec<LowPass> {
        let mut v = Vec::new();
        for window in [
            Window::Hamming,
            Window::Blackman,
            Window::Kaiser {
                attenuation_db: 60.0,
            },
            Window::Kaiser {
                attenuation_db: 80.0,
            },
        ] {
            for (fc, taps) in [(10.0, 41), (5.0, 101), (12.0, 61), (20.0, 201), (1.0, 401)] {
                v.push(LowPass::with_taps(fc, taps, 0.01, window).unwrap());
            }
            v.push(LowPass::with_transition(0.2, 0.2, 0.04, window).unwrap());
            v.push(LowPass::with_transition(3.0, 0.7, 0.01, window).unwrap());
            // Narrow pass band or narrow gap to Nyquist, where the band edges' side lobes add.
            v.push(LowPass::with_transition(1.0, 1.9, 0.01, window).unwrap());
            v.push(LowPass::with_transition(45.0, 9.0, 0.01, window).unwrap());
            v.push(LowPass::with_transition(25.0, 10.0, 0.01, window).unwrap());
        }
        v
    }

    #[test]
    fn fir_taps_are_odd_symmetric_with_unit_dc_gain() {
        for f in designs() {
            let h = &f.taps;
            assert_eq!(h.len() % 2, 1);
            for j in 0..h.len() {
                assert!((h[j] - h[h.len() - 1 - j]).abs() <= 1e-15, "{f:?}");
            }
            assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            // Linear phase: H(f) exp(+i 2 pi f ts delay) is real, i.e. the phase is -2 pi f ts delay.
            let r = f.response(0.3 * f.cutoff_hz)
                * Complex::from_polar(
                    1.0,
                    2.0 * PI * 0.3 * f.cutoff_hz * f.sample_time_secs * f.delay_samples() as f64,
                );
            assert!(r.im.abs() < 1e-12, "{r}");
        }
    }

    #[test]
    fn fir_pass_band_within_0p1_db_and_stop_band_meets_the_design() {
        for f in designs() {
            let nyquist = 0.5 / f.sample_time_secs;
            let grid = (16 * f.taps.len()).max(4000);
            let (mut worst_pass, mut worst_stop) = (0.0f64, f64::NEG_INFINITY);
            for i in 0..=grid {
                let fp = f.pass_band_edge_hz() * i as f64 / grid as f64;
                worst_pass = worst_pass.max(gain_db(&f.taps, fp, f.sample_time_secs).abs());
                let fs = f.stop_band_edge_hz()
                    + (nyquist - f.stop_band_edge_hz()) * i as f64 / grid as f64;
                worst_stop = worst_stop.max(gain_db(&f.taps, fs, f.sample_time_secs));
            }
            assert!(
                worst_pass < 0.1,
                "pass-band deviation {worst_pass} dB: {:?} {} taps",
                f.window,
                f.taps.len()
            );
            assert!(
                worst_stop <= -f.attenuation_db(),
                "stop-band gain {worst_stop} dB, designed -{} dB: {:?} {} taps fc {}",
                f.attenuation_db(),
                f.window,
                f.taps.len(),
                f.cutoff_hz
            );
        }
    }

    #[test]
    fn fir_design_tap_counts_follow_the_transition_formulas() {
        let ts = 0.04; // 25 Hz, the tendon scenarios' rate
        let f = LowPass::hamming(0.2, ts).unwrap();
        // 3.3 / (0.2 Hz * 0.04 s) = 412.5 -> order 414 (even) -> 415 taps.
        assert_eq!(f.taps.len(), 415);
        assert!(f.transition_hz <= 0.2 && f.transition_hz > 0.199);
        let b = LowPass::with_transition(0.2, 0.2, ts, Window::Blackman).unwrap();
        assert_eq!(b.taps.len(), 689); // 5.5 / 0.008 = 687.5 -> 688 -> 689
        let k = LowPass::with_transition(
            0.2,
            0.2,
            ts,
            Window::Kaiser {
                attenuation_db: 60.0,
            },
        )
        .unwrap();
        assert_eq!(k.taps.len(), 517); // (67 - 7.95) / (14.36 * 0.008) = 514.02 -> 515 -> 516 -> 517
        assert!((Window::kaiser_beta(60.0) - 5.65326).abs() < 1e-5);
        assert_eq!(k.attenuation_db(), 60.0);
        assert_eq!(f.attenuation_db(), 46.0);
        assert!(
            (Window::kaiser_beta(40.0) - (0.5842 * 19f64.powf(0.4) + 0.07886 * 19.0)).abs() < 1e-12
        );
    }

    #[test]
    fn fir_design_rejects_bad_parameters() {
        let ts = 0.01;
        for taps in [0, 1, 2, 100] {
            assert!(
                LowPass::with_taps(5.0, taps, ts, Window::Hamming).is_err(),
                "{taps}"
            );
        }
        let e = LowPass::with_taps(60.0, 101, ts, Window::Hamming)
            .unwrap_err()
            .to_string();
        assert!(e.contains("Nyquist"), "{e}");
        assert!(LowPass::with_taps(0.0, 101, ts, Window::Hamming).is_err());
        assert!(LowPass::with_taps(f64::NAN, 101, ts, Window::Hamming).is_err());
        // 0.2 Hz at 25 Hz with 101 taps: the transition (0.82 Hz) swallows the pass band.
        let e = LowPass::with_taps(0.2, 101, 0.04, Window::Hamming)
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least 415 taps"), "{e}");
        // Stop band beyond Nyquist.
        assert!(LowPass::with_taps(48.0, 31, ts, Window::Hamming).is_err());
        assert!(LowPass::with_transition(5.0, 0.0, ts, Window::Hamming).is_err());
        assert!(LowPass::with_transition(5.0, 1e-9, ts, Window::Hamming).is_err());
        assert!(LowPass::with_taps(5.0, 101, 0.0, Window::Hamming).is_err());
        assert!(LowPass::with_taps(
            5.0,
            101,
            ts,
            Window::Kaiser {
                attenuation_db: -3.0
            }
        )
        .is_err());
    }

    fn sine(n: usize, f_hz: f64, ts: f64) -> Vec<f64> {
        (0..n)
            .map(|k| (2.0 * PI * f_hz * k as f64 * ts + 0.3).sin())
            .collect()
    }

    #[test]
    fn fir_causal_delays_a_pass_band_sine_by_half_the_order() {
        let ts = 0.01;
        let f = LowPass::with_taps(10.0, 101, ts, Window::Blackman).unwrap();
        let d = f.delay_samples();
        assert_eq!(d, 50);
        let x = sine(2000, 2.0, ts);
        let y = f.apply_causal(&x).unwrap();
        let g = f.response(2.0).norm();
        // After the start-up transient, y[k] = |H| x[k - d] exactly (up to rounding).
        let err = (f.taps.len()..x.len())
            .map(|k| (y[k] - g * x[k - d]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "{err}");
        // A delay off by one sample would be clearly wrong.
        let off = (f.taps.len()..x.len())
            .map(|k| (y[k] - g * x[k - d - 1]).abs())
            .fold(0.0, f64::max);
        assert!(off > 0.05, "{off}");
    }

    #[test]
    fn fir_zero_phase_keeps_a_pass_band_sine_and_kills_a_stop_band_sine() {
        let ts = 0.04;
        let n = 5000;
        let kill = sine(n, 1.0, ts);
        for window in [Window::Hamming, Window::Blackman] {
            let f = LowPass::with_transition(0.2, 0.2, ts, window).unwrap();
            let interior = f.taps.len()..n - f.taps.len();
            for f_pass in [0.01, 0.05, 0.09] {
                let keep = sine(n, f_pass, ts);
                let x: Vec<f64> = keep.iter().zip(&kill).map(|(a, b)| a + b).collect();
                let y = f.apply_zero_phase(&x).unwrap();
                // Undelayed: exactly the pass-band sine scaled by |H|^2, with no phase shift.
                let g2 = f.response(f_pass).norm_sqr();
                let err = interior
                    .clone()
                    .map(|k| (y[k] - g2 * keep[k]).abs())
                    .fold(0.0, f64::max);
                assert!(err < 1e-5, "{window:?} {f_pass} Hz: error to |H|^2 x {err}");
                // Blackman's ripple (0.002 dB) keeps it within 1e-3 of the input; Hamming's
                // 0.02 dB ripple, doubled, allows up to 0.5 %.
                let err = interior
                    .clone()
                    .map(|k| (y[k] - keep[k]).abs())
                    .fold(0.0, f64::max);
                let tol = if window == Window::Blackman {
                    1e-3
                } else {
                    5e-3
                };
                assert!(err < tol, "{window:?} {f_pass} Hz: interior error {err}");
            }
            // The stop-band sine alone comes out below the twice-applied attenuation.
            let z = f.apply_zero_phase(&kill).unwrap();
            let peak = interior.map(|k| z[k].abs()).fold(0.0, f64::max);
            assert!(
                peak < 10f64.powf(-2.0 * f.attenuation_db() / 20.0),
                "{window:?} {peak}"
            );
        }
        // Edges: the odd reflection passes a ramp unchanged right to the ends.
        let f = LowPass::hamming(0.2, ts).unwrap();
        let ramp: Vec<f64> = (0..n).map(|k| 1.0 + 1e-3 * k as f64).collect();
        let r = f.apply_zero_phase(&ramp).unwrap();
        let edge = r
            .iter()
            .zip(&ramp)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(edge < 1e-9, "{edge}");
    }

    #[test]
    fn fir_apply_rejects_bad_signals() {
        let h = [0.25, 0.5, 0.25];
        assert!(apply_causal(&h, &[]).is_err());
        assert!(apply_causal(&[], &[1.0]).is_err());
        assert!(apply_causal(&h, &[1.0, f64::INFINITY]).is_err());
        assert!(apply_zero_phase(&h, &[1.0, 2.0]).is_err());
        assert!(apply_zero_phase(&h, &[1.0, 2.0, 3.0]).is_ok());
        assert!(apply_zero_phase(&h, &[f64::NAN, 2.0, 3.0]).is_err());
    }
}
