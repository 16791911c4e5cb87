//! Random streams: one independent generator per (scenario seed, record, purpose).
//!
//! A stream's ChaCha8 key is the SHA-256 digest of a length-prefixed encoding of
//!
//! ```text
//! len(VERSION) VERSION | seed | len(record) record | len(purpose) purpose
//! ```
//!
//! where every length is a `u64` in little-endian bytes, `seed` is the scenario seed as a
//! little-endian `u64`, and the strings are UTF-8. The length prefixes make the encoding
//! injective, so two different (seed, record, purpose) triples never share a key, however
//! their names are spelled. Nothing depends on the order of experiments, channels or
//! controller sets: adding one leaves every other stream as it was, and renaming a record
//! is the only way to get another record's numbers.
//!
//! Records are keyed by name: an experiment by its name, a control run by
//! `control/<name>`, an identification by `identify/<name>` (scenario names cannot contain
//! `/`, so they never meet). Purposes name what the numbers are for: `excitation/<input>`,
//! `reference/<output>`, `disturbance/<input>/<i>`, `sensor_noise/<output>`, `camera_noise`,
//! `camera_dropped_frames`, `hw_restarts` (the Hammerstein-Wiener stage's perturbed starts).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};

/// Version tag hashed into every stream key; changing it changes every stream.
pub const STREAMS_VERSION: &str = "plantbench-random-streams/v1";

/// Purpose of an open-loop signal or closed-loop reference driving input `input`.
pub fn excitation(input: &str) -> String {
    format!("excitation/{input}")
}

/// Purpose of the reference a control run gives output `output` (shared by every
/// controller set evaluated on the run).
pub fn reference(output: &str) -> String {
    format!("reference/{output}")
}

/// Purpose of the `index`-th disturbance (counted per input) added to input `input`.
pub fn disturbance(input: &str, index: usize) -> String {
    format!("disturbance/{input}/{index}")
}

/// Purpose of the measurement noise on output `output`.
pub fn sensor_noise(output: &str) -> String {
    format!("sensor_noise/{output}")
}

/// Purpose of the camera's pose noise (tendon chains).
pub const CAMERA_NOISE: &str = "camera_noise";

/// Purpose of the camera's dropped-frame draws (tendon chains).
pub const CAMERA_DROPPED_FRAMES: &str = "camera_dropped_frames";

/// Purpose of the perturbed restarts of an identification's Hammerstein-Wiener stage.
pub const HW_RESTARTS: &str = "hw_restarts";

/// The random streams of one scenario seed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RandomStreams {
    seed: u64,
}

impl RandomStreams {
    /// Streams of scenario seed `seed`.
    pub fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// The scenario seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The streams of the record keyed `record` (see [`Self::experiment`] and
    /// [`Self::control`] for the keys the runner uses).
    pub fn record(&self, record: &str) -> RecordStreams {
        RecordStreams {
            seed: self.seed,
            record: record.to_string(),
        }
    }

    /// The streams of experiment `name`.
    pub fn experiment(&self, name: &str) -> RecordStreams {
        self.record(name)
    }

    /// The streams of `[[control]]` run `name`: every controller set evaluated on it sees
    /// the same numbers, so the sets can be compared pairwise.
    pub fn control(&self, name: &str) -> RecordStreams {
        self.record(&format!("control/{name}"))
    }

    /// The streams of `[[identify]]` search `name`: its numbers do not depend on any other
    /// identification, experiment or control run.
    pub fn identify(&self, name: &str) -> RecordStreams {
        self.record(&format!("identify/{name}"))
    }

    /// The generator of (`record`, `purpose`).
    pub fn rng(&self, record: &str, purpose: &str) -> ChaCha8Rng {
        ChaCha8Rng::from_seed(stream_key(self.seed, record, purpose))
    }
}

/// The random streams of one record (an experiment or a control run), by purpose.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordStreams {
    seed: u64,
    record: String,
}

impl RecordStreams {
    /// The scenario seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The record key the streams are scoped to.
    pub fn record(&self) -> &str {
        &self.record
    }

    /// The generator of `purpose` in this record.
    pub fn rng(&self, purpose: &str) -> ChaCha8Rng {
        ChaCha8Rng::from_seed(stream_key(self.seed, &self.record, purpose))
    }
}

/// The 32-byte ChaCha key of (`seed`, `record`, `purpose`): SHA-256 of the length-prefixed
/// encoding described in the module documentation.
pub fn stream_key(seed: u64, record: &str, purpose: &str) -> [u8; 32] {
    fn field(h: &mut Sha256, bytes: &[u8]) {
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    }
    let mut h = Sha256::new();
    field(&mut h, STREAMS_VERSION.as_bytes());
    h.update(seed.to_le_bytes());
    field(&mut h, record.as_bytes());
    field(&mut h, purpose.as_bytes());
    h.finalize().into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    fn first(seed: u64, record: &str, purpose: &str) -> Vec<u64> {
        let mut rng = RandomStreams::new(seed).rng(record, purpose);
        (0..8).map(|_| rng.next_u64()).collect()
    }

    #[test]
    fn same_inputs_give_the_same_numbers() {
        assert_eq!(
            first(7, "step", "excitation/v1"),
            first(7, "step", "excitation/v1")
        );
        let r = RandomStreams::new(7).experiment("step");
        let mut a = r.rng("sensor_noise/q1");
        let mut b = RandomStreams::new(7).rng("step", "sensor_noise/q1");
        assert_eq!(a.next_u64(), b.next_u64());
    }

    #[test]
    fn changing_any_one_input_changes_the_numbers() {
        let base = first(7, "step", "excitation/v1");
        assert_ne!(first(8, "step", "excitation/v1"), base);
        assert_ne!(first(7, "step2", "excitation/v1"), base);
        assert_ne!(first(7, "step", "excitation/v2"), base);
        assert_ne!(first(7, "step", "sensor_noise/q1"), base);
    }

    #[test]
    fn length_prefixes_keep_shifted_boundaries_apart() {
        // "ab" + "c" and "a" + "bc" concatenate alike; the encoding must not.
        assert_ne!(stream_key(1, "ab", "c"), stream_key(1, "a", "bc"));
        assert_ne!(stream_key(1, "", "ab"), stream_key(1, "ab", ""));
    }

    #[test]
    fn control_runs_and_experiments_of_one_name_do_not_share_streams() {
        let s = RandomStreams::new(3);
        let (e, c) = (s.experiment("step"), s.control("step"));
        assert_ne!(e, c);
        assert_ne!(
            e.rng(CAMERA_NOISE).next_u64(),
            c.rng(CAMERA_NOISE).next_u64()
        );
    }

    #[test]
    fn identifications_have_their_own_records() {
        let s = RandomStreams::new(3);
        assert_eq!(s.identify("joint1").record(), "identify/joint1");
        assert_ne!(
            s.identify("joint1").rng(HW_RESTARTS).next_u64(),
            s.identify("joint2").rng(HW_RESTARTS).next_u64()
        );
        assert_ne!(s.identify("step"), s.experiment("step"));
        assert_ne!(s.identify("step"), s.control("step"));
    }

    #[test]
    fn derivation_is_pinned_by_a_golden_value() {
        // Changing the encoding, the hash or the version tag changes every dataset: these
        // values may only change together with STREAMS_VERSION. The key is SHA-256 of
        // u64le(28) "plantbench-random-streams/v1" u64le(7) u64le(10) "estimation"
        // u64le(13) "excitation/v1", as any SHA-256 tool computes it.
        let key: String = stream_key(7, "estimation", "excitation/v1")
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(
            key,
            "bc375c4944d5d868ed3aed54be242d2ef897beb663ad1bbda2249e6cdeb52170"
        );
        let mut rng = RandomStreams::new(7).rng("estimation", "excitation/v1");
        assert_eq!(rng.next_u64(), 17_413_747_456_068_462_226);
    }
}
