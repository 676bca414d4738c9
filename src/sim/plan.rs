//! The trial plan: which placements, modes and seeds a validation runs.
//!
//! Placements come from the scenario's `[trials]`: an explicit list,
//! uniform samples over the free space, a sweep per cage set from its
//! tightest separation up to `sweep_max` × its critical distance, moving
//! the fingers apart along the tightest grasp's line, and a sweep per
//! stretching set from its widest grasp inwards to 0.7 σ*. Every placement
//! runs `per_placement` trials in each mode (a stretching sweep's in the
//! fixed mode only); each trial's seed is derived from
//! the scenario seed and the trial's index, so a plan (and a shard of it) is
//! the same on every machine.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::cage::{Answer, CageMap, Placement};
use crate::free_space::FreeSpace;
use crate::geometry::{distance, Point, MAX_COORDINATE};
use crate::sim::{Mode, TrialSpec};

/// Which trials a run records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Selection {
    /// No recording.
    #[default]
    Off,
    /// Every violation, and up to two held and two escaped trials per cage set.
    Default,
    /// Every trial.
    All,
}

/// The scenario's `[trials]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrialOptions {
    /// Finger modes to run.
    pub modes: Vec<Mode>,
    /// Seed of the whole plan (a decimal string in JSON reports; see
    /// [`seed_text`]).
    #[serde(with = "seed_text")]
    pub seed: u64,
    /// Trials per placement and mode.
    pub per_placement: usize,
    /// Uniform random placements over the free space.
    pub uniform: usize,
    /// Placements per cage set in the sweep.
    pub sweep: usize,
    /// The sweep's largest separation, in critical distances.
    pub sweep_max: f64,
    /// How many cage sets are swept: the first ones (strongest first).
    pub sweep_sets: usize,
    /// Explicit placements: `[ax, ay, bx, by]` (or six numbers in 3-D).
    pub explicit: Vec<Vec<f64>>,
    /// Replay the escape path of every clearly free placement.
    pub replay: bool,
    /// Which trials to record for rerun and Foxglove.
    pub record: Selection,
    /// Steps between recorded frames.
    pub record_every: usize,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            modes: vec![Mode::Fixed, Mode::Squeeze, Mode::Guided, Mode::GuidedFixed],
            seed: 1,
            per_placement: 4,
            uniform: 16,
            sweep: 8,
            sweep_max: 1.3,
            sweep_sets: 8,
            explicit: Vec::new(),
            replay: true,
            record: Selection::Off,
            record_every: 8,
        }
    }
}

/// Where a placement came from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Source {
    Explicit {
        index: usize,
    },
    Uniform,
    Sweep {
        cage_set: usize,
    },
    /// Fixed fingers from a stretching set's widest grasp inwards.
    #[serde(rename = "stretch_sweep")]
    StretchSweep {
        stretching_set: usize,
    },
}

/// A placement to test, with the solver's prediction for it.
#[derive(Clone, Debug)]
pub struct Planned<const D: usize> {
    pub placement: Placement<D>,
    pub source: Source,
    pub predicted: Answer,
}

/// One trial of the plan.
#[derive(Clone, Debug)]
pub struct PlannedTrial<const D: usize> {
    /// Index in the whole plan (shards split on it).
    pub index: usize,
    /// Index of its placement.
    pub placement: usize,
    pub spec: TrialSpec<D>,
}

/// Why a plan cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("[trials].explicit[{index}]: expected {expected} numbers, found {found}")]
    ExplicitLength {
        index: usize,
        expected: usize,
        found: usize,
    },
    #[error("[trials].explicit[{index}]: {why}")]
    ExplicitPlacement { index: usize, why: String },
    #[error("[trials].{key}: {why}")]
    Option {
        key: &'static str,
        why: &'static str,
    },
}

impl TrialOptions {
    /// Checks the explicit placements for an object of `dimension` (2 or
    /// 3): 2 · `dimension` numbers each, every one finite and within
    /// ±[`MAX_COORDINATE`]; errors name the placement.
    pub fn check_explicit(&self, dimension: usize) -> Result<(), PlanError> {
        for (index, v) in self.explicit.iter().enumerate() {
            if v.len() != 2 * dimension {
                return Err(PlanError::ExplicitLength {
                    index,
                    expected: 2 * dimension,
                    found: v.len(),
                });
            }
            if let Some(x) = v
                .iter()
                .find(|x| !x.is_finite() || x.abs() > MAX_COORDINATE)
            {
                return Err(PlanError::ExplicitPlacement {
                    index,
                    why: format!("{x:e} is not finite or lies beyond ±1e100"),
                });
            }
        }
        Ok(())
    }

    /// Checks ranges; errors name the key.
    pub fn check(&self) -> Result<(), PlanError> {
        if self.modes.is_empty() {
            return Err(PlanError::Option {
                key: "modes",
                why: "give at least one of \"fixed\", \"squeeze\"",
            });
        }
        if self.per_placement == 0 {
            return Err(PlanError::Option {
                key: "per_placement",
                why: "must be at least 1",
            });
        }
        if self.record_every == 0 {
            return Err(PlanError::Option {
                key: "record_every",
                why: "must be at least 1",
            });
        }
        if !(self.sweep_max.is_finite() && self.sweep_max > 1.0) {
            return Err(PlanError::Option {
                key: "sweep_max",
                why: "must be finite and greater than 1",
            });
        }
        Ok(())
    }
}

/// SplitMix64: a well-mixed seed for trial `k` of a plan seeded `seed`.
fn mix(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Builds the plan for a solved scenario. `stretching` lists the
/// stretching sets to sweep with fixed fingers: (id, σ*, widest grasp).
pub fn plan<const D: usize, F: FreeSpace<D>>(
    map: &CageMap<D, F>,
    stretching: &[(usize, f64, Placement<D>)],
    options: &TrialOptions,
) -> Result<(Vec<Planned<D>>, Vec<PlannedTrial<D>>), PlanError> {
    let mut placements: Vec<Planned<D>> = Vec::new();
    let add =
        |x: Placement<D>, source: Source, placements: &mut Vec<Planned<D>>| -> Result<(), String> {
            let predicted = map.query(&x).map_err(|e| e.to_string())?;
            placements.push(Planned {
                placement: x,
                source,
                predicted,
            });
            Ok(())
        };
    options.check_explicit(D)?;
    for (index, v) in options.explicit.iter().enumerate() {
        let x = Placement {
            a: std::array::from_fn(|i| v[i]),
            b: std::array::from_fn(|i| v[D + i]),
        };
        add(x, Source::Explicit { index }, &mut placements)
            .map_err(|why| PlanError::ExplicitPlacement { index, why })?;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(mix(options.seed, u64::MAX));
    let b = map.space().bounds();
    let mut made = 0;
    let mut tries = 0;
    while made < options.uniform && tries < 1000 * (options.uniform + 1) {
        tries += 1;
        let mut p = || -> Point<D> {
            std::array::from_fn(|i| b.min[i] + rng.random::<f64>() * (b.max[i] - b.min[i]))
        };
        let x = Placement { a: p(), b: p() };
        if add(x, Source::Uniform, &mut placements).is_ok() {
            made += 1;
        }
    }
    let size = b.longest_side();
    for set in map.cage_sets().iter().take(options.sweep_sets) {
        let t = set.tightest;
        let s0 = t.separation();
        if s0 <= 0.0 {
            continue;
        }
        let u: Point<D> = std::array::from_fn(|i| (t.a[i] - t.b[i]) / s0);
        // Separations: a third of the sweep spread below δ*, the rest
        // above it, crowded towards δ* (quadratic spacing) where the
        // threshold is to be found.
        let start = s0 + 1e-3 * size;
        let n = options.sweep;
        let below = n / 3;
        let separations: Vec<f64> = if set.critical_distance.is_finite() {
            let d = set.critical_distance;
            let low =
                (0..below).map(|k| start + (0.98 * d - start) * k as f64 / below.max(1) as f64);
            let high = (0..n - below).map(|j| {
                d * (1.0
                    + (options.sweep_max - 1.0) * ((j as f64 + 0.5) / (n - below) as f64).powi(2))
            });
            low.chain(high).collect()
        } else {
            (0..n)
                .map(|k| start + 0.3 * size * k as f64 / n.max(1) as f64)
                .collect()
        };
        for s in separations {
            let h = s - s0;
            // Widened along the grasp's axis about its midpoint or, where
            // that pushes a finger into the object, by one finger alone;
            // skipped when every way does.
            for (ha, hb) in [(0.5 * h, 0.5 * h), (h, 0.0), (0.0, h)] {
                let x = Placement {
                    a: std::array::from_fn(|i| t.a[i] + ha * u[i]),
                    b: std::array::from_fn(|i| t.b[i] - hb * u[i]),
                };
                if distance(x.a, x.b) > 0.0
                    && add(x, Source::Sweep { cage_set: set.id }, &mut placements).is_ok()
                {
                    break;
                }
            }
        }
    }
    // Stretching sets: fixed fingers from the widest grasp inwards to
    // 0.7 σ*, shrunk about the grasp's midpoint (a finite σ* only).
    for &(id, sigma, widest) in stretching.iter().take(options.sweep_sets) {
        let w = widest.separation();
        if !(sigma.is_finite() && sigma > 0.0 && w > 0.0) {
            continue;
        }
        let low = 0.7 * sigma;
        let n = options.sweep.max(2);
        let m: Point<D> = std::array::from_fn(|i| 0.5 * (widest.a[i] + widest.b[i]));
        for k in 0..n {
            let s = w - (w - low) * k as f64 / (n - 1) as f64;
            let f = s / w;
            let x = Placement {
                a: std::array::from_fn(|i| m[i] + f * (widest.a[i] - m[i])),
                b: std::array::from_fn(|i| m[i] + f * (widest.b[i] - m[i])),
            };
            // Fingers pushed into the object by the sweep are skipped.
            let _ = add(
                x,
                Source::StretchSweep { stretching_set: id },
                &mut placements,
            );
        }
    }
    // Random-push trials first, then the escape search: adding or removing
    // `guided` leaves the other trials' indices, and so their seeds, as
    // they were.
    let mut trials = Vec::new();
    for guided in [false, true] {
        for (pi, planned) in placements.iter().enumerate() {
            // A stretching sweep is for fixed fingers only.
            let stretch = matches!(planned.source, Source::StretchSweep { .. });
            for &mode in options
                .modes
                .iter()
                .filter(|&&m| m.searches() == guided && (!stretch || m == Mode::Fixed))
            {
                for _ in 0..options.per_placement {
                    let index = trials.len();
                    trials.push(PlannedTrial {
                        index,
                        placement: pi,
                        spec: TrialSpec {
                            placement: planned.placement,
                            mode,
                            seed: mix(options.seed, index as u64),
                        },
                    });
                }
            }
        }
    }
    Ok((placements, trials))
}

/// A share `K/N` of a plan: trials whose index is `K − 1` modulo `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}` is not K/N"))?;
        let (k, n): (usize, usize) = (
            k.trim()
                .parse()
                .map_err(|_| format!("`{k}` is not a number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("`{n}` is not a number"))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k}/{n}: need 1 <= K <= N"));
        }
        Ok(Shard { index: k, count: n })
    }

    /// True when trial `i` belongs to this shard.
    pub fn holds(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }
}

/// A `u64` seed as a decimal JSON string (read from a string or a number).
pub mod seed_text {
    use serde::{de, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(seed)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        struct Seed;
        impl de::Visitor<'_> for Seed {
            type Value = u64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a seed: an unsigned integer or its decimal string")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
                Ok(v)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
                u64::try_from(v).map_err(|_| E::custom(format!("negative seed {v}")))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
                v.parse()
                    .map_err(|_| E::custom(format!("`{v}` is not a seed (an unsigned integer)")))
            }
        }
        d.deserialize_any(Seed)
    }
}
