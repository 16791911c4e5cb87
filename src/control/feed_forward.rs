//! Feed-forward + PID baseline: `u = PID + kv dr/dt + kc sign(dr/dt)`. The velocity term
//! cancels viscous friction (or back-EMF) and the Coulomb term dry friction along the
//! reference's motion, so the PID only corrects what the model misses. `dr/dt` is a
//! backward difference of the reference, optionally low-passed; use smooth references (a
//! step makes a one-sample spike of `kv * step / ts`).

use super::pid::Pid;
use super::{Controller, ControllerSignal, SignalKind, SignalUnit};
use crate::scenario::controller::feed_forward::FeedForwardSpec;

/// A running feed-forward + PID.
#[derive(Clone, Debug)]
pub struct FeedForward {
    spec: FeedForwardSpec,
    ts_secs: f64,
    pid: Pid,
    rate: f64,
    last_reference: Option<f64>,
    u_ff: f64,
}

impl FeedForward {
    /// A feed-forward + PID at rest with sample time `ts_secs` [s].
    pub fn new(spec: FeedForwardSpec, ts_secs: f64) -> Self {
        Self {
            pid: Pid::new(spec.pid.clone(), ts_secs),
            spec,
            ts_secs,
            rate: 0.0,
            last_reference: None,
            u_ff: 0.0,
        }
    }
}

impl Controller for FeedForward {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        let dr = reference - self.last_reference.unwrap_or(reference);
        self.last_reference = Some(reference);
        let tf = self.spec.rate_filter_secs;
        self.rate = (tf * self.rate + dr) / (tf + self.ts_secs);
        let coulomb = if self.rate.abs() > self.spec.rate_deadband {
            self.spec.kc * self.rate.signum()
        } else {
            0.0
        };
        self.u_ff = self.spec.kv * self.rate + coulomb;
        self.pid
            .update_with_offset(reference, measurement, self.u_ff)
    }

    fn signals(&self) -> Vec<ControllerSignal> {
        vec![
            ControllerSignal::new("r_rate", SignalKind::Other, SignalUnit::One, self.rate),
            ControllerSignal::new("u_ff", SignalKind::Other, SignalUnit::One, self.u_ff),
        ]
    }

    fn output_limit(&self) -> f64 {
        self.spec.pid.output_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::controller::PidSpec;

    fn spec(kv: f64, kc: f64) -> FeedForwardSpec {
        FeedForwardSpec {
            pid: PidSpec {
                kp: 20.0,
                ki: 0.0,
                kd: 0.0,
                derivative_filter_secs: 0.01,
                output_limit: 100.0,
                anti_windup: true,
            },
            kv,
            kc,
            rate_deadband: 1e-6,
            rate_filter_secs: 0.0,
        }
    }

    /// Ramp tracking on a viscous + Coulomb friction plant `m v' = u - b v - fc sign(v)`,
    /// `y' = v`; returns the tracking error at the end of the ramp.
    fn ramp_error(kv: f64, kc: f64) -> f64 {
        let (ts, m, b, fc) = (0.001, 0.1, 2.0, 0.5);
        let mut c = FeedForward::new(spec(kv, kc), ts);
        let (mut y, mut v) = (0.0_f64, 0.0_f64);
        let mut err = 0.0;
        for k in 0..3000 {
            let r = 0.5 * k as f64 * ts; // 0.5 unit/s
            let u = c.update(r, y);
            let friction = if v.abs() > 1e-9 { fc * v.signum() } else { 0.0 };
            v += ts * (u - b * v - friction) / m;
            y += ts * v;
            err = r - y;
        }
        err
    }

    #[test]
    fn matched_feed_forward_removes_the_ramp_following_error() {
        // P control alone lags by (b * 0.5 + fc) / kp = 1.5 / 20 = 0.075.
        let p_only = ramp_error(0.0, 0.0);
        assert!((p_only - 0.075).abs() < 0.005, "P lag {p_only}");
        let matched = ramp_error(2.0, 0.5);
        assert!(matched.abs() < 0.05 * p_only, "with feed-forward {matched}");
    }

    #[test]
    fn feed_forward_signals_follow_the_reference_rate() {
        let mut c = FeedForward::new(spec(2.0, 0.5), 0.01);
        c.update(0.0, 0.0);
        let u = c.update(0.01, 0.0); // dr/dt = 1
        assert_eq!((c.signals()[0].name, c.signals()[0].value), ("r_rate", 1.0));
        assert!((c.signals()[1].value - 2.5).abs() < 1e-12);
        assert!((u - (20.0 * 0.01 + 2.5)).abs() < 1e-12);
    }
}
