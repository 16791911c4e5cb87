//! The excitation an experiment applies, generated from its random streams, and the
//! scenario warnings that compare it between estimation and validation records.

use super::Scenario;
use crate::channel::Channel;
use crate::engine::streams::{excitation, RecordStreams};
use crate::scenario::Experiment;

impl Experiment {
    /// The signal of each drive (the open-loop input, or the reference of a closed loop),
    /// in the order of `drives`. Drive `d` draws from the stream `excitation/<input>` of
    /// `streams`; `inputs` are the plant's input channels.
    pub fn signals(
        &self,
        streams: &RecordStreams,
        inputs: &[Channel],
        ts_secs: f64,
    ) -> Vec<Vec<f64>> {
        self.drives
            .iter()
            .map(|d| {
                let name = inputs.get(d.input).map_or("", |c| c.name.as_str());
                let mut rng = streams.rng(&excitation(name));
                d.signal.generate(self.samples, ts_secs, d.scale, &mut rng)
            })
            .collect()
    }
}

/// What drives one input of an experiment: the tracked output (closed loop) and the signal,
/// or nothing (held at 0).
type Excitation = Option<(Option<usize>, Vec<f64>)>;

impl Scenario {
    /// Warnings about the scenario that do not stop it from running. Today: an `[[identify]]`
    /// entry whose estimation experiment and one of its validation experiments apply the
    /// same excitation (same loop and bit-identical signal over their common length) on
    /// every input the entry names; the validation then tests the model on the data it was
    /// fitted to, up to noise. Measured datasets are not compared.
    pub fn warnings(&self) -> Vec<String> {
        let ts = self.file.simulation.sample_time_secs;
        let streams = self.streams();
        // What drives each plant input, per experiment.
        let excitation_of = |e: &Experiment| -> Vec<Excitation> {
            let signals = e.signals(&streams.experiment(&e.name), &self.inputs, ts);
            let mut by_input: Vec<Excitation> = vec![None; self.inputs.len()];
            for (d, s) in e.drives.iter().zip(signals) {
                if let Some(slot) = by_input.get_mut(d.input) {
                    *slot = Some((d.track.as_ref().map(|(o, _)| *o), s));
                }
            }
            by_input
        };
        let same = |a: &Excitation, b: &Excitation, n: usize| match (a, b) {
            (None, None) => true,
            (Some((ta, a)), Some((tb, b))) => {
                ta == tb
                    && a.iter()
                        .zip(b)
                        .take(n)
                        .all(|(x, y)| x.to_bits() == y.to_bits())
            }
            (Some((_, s)), None) | (None, Some((_, s))) => s.iter().take(n).all(|v| *v == 0.0),
        };
        let experiment = |name: &str| self.experiments.iter().find(|e| e.name == name);
        let mut warnings = Vec::new();
        for spec in &self.file.identify {
            let Some(est) = experiment(&spec.dataset) else {
                continue;
            };
            let inputs: Vec<usize> = spec
                .inputs
                .iter()
                .filter_map(|u| self.inputs.iter().position(|c| &c.name == u))
                .collect();
            if inputs.is_empty() {
                continue;
            }
            for val_name in &spec.validation {
                let Some(val) = experiment(val_name) else {
                    continue;
                };
                let n = est.samples.min(val.samples);
                let (a, b) = (excitation_of(est), excitation_of(val));
                let repeated = inputs.iter().all(|&i| same(&a[i], &b[i], n));
                if repeated {
                    warnings.push(format!(
                        "identify `{}`: validation record `{val_name}` applies the same excitation as \
                         estimation record `{}` on {} (over their first {n} samples), so it tests the \
                         model on the data it was fitted to, up to noise; give it other signals \
                         (a deterministic signal such as prbs, chirp or multisine repeats itself: \
                         change its parameters, or use a random one)",
                        spec.name,
                        spec.dataset,
                        spec.inputs.join(", "),
                    ));
                }
            }
        }
        warnings
    }
}

#[cfg(test)]
mod tests {
    use crate::run::Scenario;

    /// A servomotor scenario: estimation record `est` (2 s) and validation record `val`
    /// (1 s) driven by the given signals, and an identification on them.
    fn scenario(est_signal: &str, val_signal: &str) -> Scenario {
        let dir = tempfile::tempdir().unwrap();
        let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let robot = root.join("robots/servomotor/servomotor.toml");
        let text = format!(
            r#"name = "warn"
seed = 3
robot = "{}"
[[experiments]]
name = "est"
duration_secs = 2.0
[[experiments.channels]]
input = "r"
signal = {est_signal}
[[experiments]]
name = "val"
duration_secs = 1.0
[[experiments.channels]]
input = "r"
signal = {val_signal}
[[identify]]
name = "m"
dataset = "est"
validation = ["val"]
output = "theta"
inputs = ["r"]
structures = ["arx"]
"#,
            robot.display()
        );
        let path = dir.path().join("warn.toml");
        std::fs::write(&path, text).unwrap();
        Scenario::load(&path).unwrap()
    }

    const PRBS: &str = r#"{ kind = "prbs", order = 6, low = -1.0, high = 1.0 }"#;

    #[test]
    fn a_repeated_prbs_is_flagged_and_a_shifted_one_is_not() {
        let w = scenario(PRBS, PRBS).warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("`val`") && w[0].contains("`est`"), "{}", w[0]);
        let shifted = r#"{ kind = "prbs", order = 6, shift_clocks = 9, low = -1.0, high = 1.0 }"#;
        let w = scenario(PRBS, shifted).warnings();
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn aprbs_records_are_not_flagged_as_their_levels_differ() {
        // Random levels differ per record even with a fixed start; the warning is about
        // identical signals, so neither form is flagged.
        for aprbs in [
            r#"{ kind = "aprbs", order = 6, low = -1.0, high = 1.0 }"#,
            r#"{ kind = "aprbs", order = 6, shift_clocks = 3, low = -1.0, high = 1.0 }"#,
        ] {
            assert!(scenario(aprbs, aprbs).warnings().is_empty(), "{aprbs}");
        }
    }
}
