//! What the limits and capacity tests share: the offline datasets, one effort by `/effort`'s
//! own code, and a seeded generator (SplitMix64) so every "random" case is the same on every
//! run.

use std::sync::{Arc, LazyLock};

use elbow_effort::app::effort::{evaluate, EffortInput, EffortResponse};
use elbow_effort::app::startup::offline_registry;
use elbow_effort::dataset::{DatasetRegistry, Method, MuscleMask, SegmentsCache, Sharing};

pub static REGISTRY: LazyLock<Arc<DatasetRegistry>> =
    LazyLock::new(|| offline_registry().expect("the offline datasets build"));

/// An empty cache of condensed segments: the questions of these tests are the fits' (the FE's
/// own answers are tested in tests/http/fe.rs, beside a warm cache).
pub static NO_FE: LazyLock<SegmentsCache> = LazyLock::new(|| SegmentsCache::new(None, 1));

/// The settings an effort is evaluated with, apart from angle and load.
#[derive(Debug, Clone, Copy)]
pub struct Setting {
    pub dataset: &'static str,
    pub method: Method,
    pub include_forearm: bool,
}

/// One muscle's effort in N, as `GET /effort` answers it (extrapolating, so any angle in 0–180°).
pub fn effort_n(setting: Setting, muscle: &str, angle_deg: f64, load_n: f64) -> f64 {
    let input = EffortInput {
        muscle,
        angle_deg: Some(angle_deg),
        flexion_deg: None,
        load_n: Some(load_n),
        mass_kg: None,
        dataset: Some(setting.dataset),
        method: setting.method,
        include_forearm: setting.include_forearm,
        extrapolate: true,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    };
    let request = input.validate().expect("a valid effort question");
    match evaluate(&REGISTRY, &request).expect("an effort") {
        EffortResponse::One(e) => e.effort_n,
        EffortResponse::Group(_) => panic!("{muscle} is one muscle"),
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny deterministic generator.
pub struct Seeded(u64);

impl Seeded {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next_u64() % items.len() as u64) as usize]
    }
}

/// Every dataset, method and forearm setting the property tests draw from.
pub const DATASETS: [&str; 2] = ["paper", "fe"];
pub const METHODS: [Method; 2] = [Method::Curve, Method::Surface];
