//! Prediction against outcome.
//!
//! A placement of separation d in node ν is predicted caged when d < δ*_ν
//! (its critical distance is then δ*_ν, and d itself otherwise). With a band
//! τ (the round-finger approximation's error plus the engine's contact
//! tolerance) it is *clearly caged* when d < δ* − τ, *clearly free* when
//! d > δ* + τ, and *borderline* otherwise. A clearly caged placement that
//! escaped, in any mode, is a *violation*; a clearly free one that escaped,
//! or whose escape path replayed without penetrating, is *confirmed*. A
//! clearly free trial that held is *unconfirmed* unless its placement's
//! escape of the trial's kind replayed clear: the fixed-separation path for
//! fixed fingers, the squeezing path otherwise.

use serde::{Deserialize, Serialize};

use crate::sim::plan::seed_text;
use crate::sim::{Mode, Outcome, TrialResult};

/// The band a prediction is judged with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    ClearlyCaged,
    ClearlyFree,
    Borderline,
}

/// Classifies a separation against a critical distance with band `tau`.
pub fn classify(separation: f64, critical_distance: f64, tau: f64) -> Class {
    if separation < critical_distance - tau {
        Class::ClearlyCaged
    } else if separation > critical_distance + tau {
        Class::ClearlyFree
    } else {
        Class::Borderline
    }
}

/// Classifies a separation against a stretching critical distance σ* of
/// the placement's refined node with band `tau`: the mirror of
/// [`classify`]. Stretch-caged when the separation exceeds σ* (every motion
/// that keeps the fingers at least that far apart keeps the object);
/// σ* = −∞ (a finger shut in) is caged at every separation.
pub fn classify_stretch(separation: f64, stretch_critical_distance: f64, tau: f64) -> Class {
    if separation > stretch_critical_distance + tau {
        Class::ClearlyCaged
    } else if separation < stretch_critical_distance - tau {
        Class::ClearlyFree
    } else {
        Class::Borderline
    }
}

/// The class of a fixed-finger placement: for two fingers a fixed
/// formation is a cage exactly when it is a squeezing or a stretching cage
/// (Vahedi & van der Stappen 2008; Rodriguez, Mason & Ferry 2012). Clearly
/// caged when either says so clearly, clearly free when both do.
pub fn classify_fixed(squeezing: Class, stretching: Class) -> Class {
    match (squeezing, stretching) {
        (Class::ClearlyCaged, _) | (_, Class::ClearlyCaged) => Class::ClearlyCaged,
        (Class::ClearlyFree, Class::ClearlyFree) => Class::ClearlyFree,
        _ => Class::Borderline,
    }
}

/// One simulated trial with its prediction: what a report keeps, and what
/// shard reports are merged from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Index in the scenario's plan.
    pub trial: usize,
    /// Index of the placement in the plan.
    pub placement: usize,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub mode: Mode,
    /// The trial's seed, written as a decimal string: JSON readers in
    /// JavaScript round integers above 2^53, and a rounded seed does not
    /// reproduce the trial. Read back from a string or a number.
    #[serde(with = "seed_text")]
    pub seed: u64,
    pub separation: f64,
    /// δ*_ν of the placement's node (caged when the separation is below
    /// it); `None` stands for ∞.
    pub critical_distance: Option<f64>,
    pub cage_set: Option<usize>,
    /// Cage set the placement was swept from, if any.
    pub swept_from: Option<usize>,
    /// Stretching set the placement was swept from (fixed fingers, from
    /// the set's widest grasp inwards), if any.
    #[serde(default)]
    pub stretch_swept_from: Option<usize>,
    /// σ* of the placement's refined node (caged by stretching when the
    /// separation exceeds it); `None` stands for −∞ (a finger shut in), or
    /// for no stretching prediction (the trial is then judged by δ* alone).
    #[serde(default)]
    pub stretch_critical_distance: Option<f64>,
    /// The class the trial is judged by: against δ* for squeezing fingers;
    /// for fixed fingers, against both δ* and σ* ([`classify_fixed`]).
    pub class: Class,
    #[serde(flatten)]
    pub result: TrialResult,
}

/// The escape path of a clearly free placement, replayed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayRecord {
    pub placement: usize,
    /// Which escape path was replayed: the squeezing one (of a placement
    /// clearly free by δ*), the stretching one (clearly free by σ*, the
    /// fingers only moving apart) or the fixed-separation one (clearly free
    /// by both).
    #[serde(default)]
    pub kind: ReplayKind,
    pub separation: f64,
    /// δ* for a squeezing replay, σ* for a stretching one; for a
    /// fixed-separation one the separation it keeps.
    pub critical_distance: f64,
    /// Deepest penetration along the path, in finger radii.
    pub max_penetration: f64,
    pub confirmed: bool,
}

/// The kind of a replayed escape path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReplayKind {
    #[default]
    Squeezing,
    Stretching,
    Fixed,
}

/// Per cage set: the predicted critical distance against what the sweep saw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CageSetSummary {
    pub id: usize,
    /// `None` stands for ∞.
    pub critical_distance: Option<f64>,
    pub trials: usize,
    pub min_escaped_separation: Option<f64>,
    pub max_held_separation: Option<f64>,
    pub min_escaped_ratio: Option<f64>,
    pub max_held_ratio: Option<f64>,
    /// The smallest escaping separation per mode, in critical distances
    /// (modes where nothing escaped are absent): the random pushes of
    /// `fixed` and `squeeze` beside the escape search of `guided`.
    #[serde(default)]
    pub min_escaped_ratio_by_mode: std::collections::BTreeMap<Mode, f64>,
    /// Escape rate per swept separation: (d / δ*, escaped, trials), by mode.
    pub escape_rate: Vec<RatePoint>,
}

/// Escapes at one swept separation and mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatePoint {
    pub mode: Mode,
    pub ratio: f64,
    pub escaped: usize,
    pub trials: usize,
}

/// Per stretching set: its σ* against what the sweep of fixed fingers (from
/// the widest grasp inwards) saw. Caged above σ*: the widest separation
/// that escaped should be below σ* and the narrowest that held above it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StretchSetSummary {
    pub id: usize,
    /// `None` stands for −∞ (a finger shut in).
    pub critical_distance: Option<f64>,
    pub trials: usize,
    pub max_escaped_ratio: Option<f64>,
    pub min_held_ratio: Option<f64>,
}

/// What a validation found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub trials: usize,
    pub valid: usize,
    pub invalid: usize,
    pub invalid_share: f64,
    pub escaped: usize,
    pub held: usize,
    pub borderline: usize,
    /// Clearly caged yet escaped.
    pub violations: Vec<TrialRecord>,
    /// Confirmations of either kind.
    pub confirmed: usize,
    /// Clearly free and escaped.
    pub confirmed_by_escape: usize,
    /// Clearly free placements whose escape path replayed clear.
    pub confirmed_by_replay: usize,
    /// Clearly free, yet held: physics did not find the escape.
    #[serde(default)]
    pub held_free: usize,
    /// The held clearly free trials by the mode they ran in.
    #[serde(default)]
    pub held_free_by_mode: std::collections::BTreeMap<Mode, usize>,
    /// Clearly free, held, and no replay of the placement's escape of the
    /// trial's kind (fixed-separation for fixed fingers, squeezing
    /// otherwise) came out clear: a prediction nothing confirmed.
    pub unconfirmed: usize,
    /// The unconfirmed trials by cause: the mode they ran in (`fixed`: no
    /// escape found at the fixed separation; `squeeze`: random pushes did
    /// not find the squeezing escape; `guided`: the escape search did not
    /// follow it out).
    #[serde(default)]
    pub unconfirmed_by_mode: std::collections::BTreeMap<Mode, usize>,
    /// Deepest replayed penetration, in finger radii.
    pub replay_max_penetration: f64,
    pub cage_sets: Vec<CageSetSummary>,
    #[serde(default)]
    pub stretching_sets: Vec<StretchSetSummary>,
}

/// Summarises trial and replay records. `sets` gives each cage set's id and
/// critical distance, `stretching` each swept stretching set's id and σ*.
pub fn summarize(
    records: &[TrialRecord],
    replays: &[ReplayRecord],
    sets: &[(usize, f64)],
    stretching: &[(usize, f64)],
) -> Summary {
    let invalid = records
        .iter()
        .filter(|r| matches!(r.result.outcome, Outcome::Invalid { .. }))
        .count();
    let escaped_of = |r: &TrialRecord| matches!(r.result.outcome, Outcome::Escaped { .. });
    let held_of = |r: &TrialRecord| matches!(r.result.outcome, Outcome::Held);
    let violations: Vec<TrialRecord> = records
        .iter()
        .filter(|r| r.class == Class::ClearlyCaged && escaped_of(r))
        .cloned()
        .collect();
    let cage_sets = sets
        .iter()
        .map(|&(id, d)| {
            let swept: Vec<&TrialRecord> = records
                .iter()
                .filter(|r| {
                    r.swept_from == Some(id) && !matches!(r.result.outcome, Outcome::Invalid { .. })
                })
                .collect();
            let min_escaped = swept
                .iter()
                .filter(|r| escaped_of(r))
                .map(|r| r.separation)
                .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.min(s))));
            let max_held = swept
                .iter()
                .filter(|r| held_of(r))
                .map(|r| r.separation)
                .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.max(s))));
            let finite = d.is_finite().then_some(d);
            let mut rate: Vec<RatePoint> = Vec::new();
            for r in &swept {
                let ratio = finite.map_or(f64::NAN, |d| r.separation / d);
                match rate.iter_mut().find(|p| {
                    p.mode == r.mode && (p.ratio - ratio).abs() <= 1e-9 * ratio.abs().max(1.0)
                }) {
                    Some(p) => {
                        p.trials += 1;
                        p.escaped += usize::from(escaped_of(r));
                    }
                    None => rate.push(RatePoint {
                        mode: r.mode,
                        ratio,
                        escaped: usize::from(escaped_of(r)),
                        trials: 1,
                    }),
                }
            }
            rate.sort_by(|x, y| x.mode.cmp(&y.mode).then(x.ratio.total_cmp(&y.ratio)));
            let mut by_mode = std::collections::BTreeMap::new();
            if let Some(d) = finite {
                for r in swept.iter().filter(|r| escaped_of(r)) {
                    let ratio = r.separation / d;
                    by_mode
                        .entry(r.mode)
                        .and_modify(|m: &mut f64| *m = m.min(ratio))
                        .or_insert(ratio);
                }
            }
            CageSetSummary {
                id,
                critical_distance: finite,
                trials: swept.len(),
                min_escaped_separation: min_escaped,
                max_held_separation: max_held,
                min_escaped_ratio: finite.and_then(|d| min_escaped.map(|s| s / d)),
                max_held_ratio: finite.and_then(|d| max_held.map(|s| s / d)),
                min_escaped_ratio_by_mode: by_mode,
                escape_rate: if finite.is_some() { rate } else { Vec::new() },
            }
        })
        .collect();
    let confirmed_by_escape = records
        .iter()
        .filter(|r| r.class == Class::ClearlyFree && escaped_of(r))
        .count();
    let confirmed_by_replay = replays.iter().filter(|r| r.confirmed).count();
    let held_free: Vec<&TrialRecord> = records
        .iter()
        .filter(|r| r.class == Class::ClearlyFree && held_of(r))
        .collect();
    let replayed: std::collections::BTreeSet<(usize, ReplayKind)> = replays
        .iter()
        .filter(|r| r.confirmed)
        .map(|r| (r.placement, r.kind))
        .collect();
    let unconfirmed: Vec<&TrialRecord> = held_free
        .iter()
        .copied()
        .filter(|r| {
            let kind = if r.mode.fixed() {
                ReplayKind::Fixed
            } else {
                ReplayKind::Squeezing
            };
            !replayed.contains(&(r.placement, kind))
        })
        .collect();
    let by_mode = |rs: &[&TrialRecord]| {
        rs.iter()
            .fold(std::collections::BTreeMap::new(), |mut m, r| {
                *m.entry(r.mode).or_insert(0) += 1;
                m
            })
    };
    let stretching_sets = stretching
        .iter()
        .map(|&(id, sigma)| {
            let swept: Vec<&TrialRecord> = records
                .iter()
                .filter(|r| {
                    r.stretch_swept_from == Some(id)
                        && !matches!(r.result.outcome, Outcome::Invalid { .. })
                })
                .collect();
            let finite = sigma.is_finite().then_some(sigma);
            let ratio = |pick: &dyn Fn(&TrialRecord) -> bool, max: bool| {
                finite.and_then(|d| {
                    swept
                        .iter()
                        .filter(|r| pick(r))
                        .map(|r| r.separation / d)
                        .reduce(if max { f64::max } else { f64::min })
                })
            };
            StretchSetSummary {
                id,
                critical_distance: finite,
                trials: swept.len(),
                max_escaped_ratio: ratio(&|r| escaped_of(r), true),
                min_held_ratio: ratio(&|r| held_of(r), false),
            }
        })
        .collect();
    Summary {
        stretching_sets,
        confirmed: confirmed_by_escape + confirmed_by_replay,
        trials: records.len(),
        valid: records.len() - invalid,
        invalid,
        invalid_share: if records.is_empty() {
            0.0
        } else {
            invalid as f64 / records.len() as f64
        },
        escaped: records.iter().filter(|r| escaped_of(r)).count(),
        held: records.iter().filter(|r| held_of(r)).count(),
        borderline: records
            .iter()
            .filter(|r| r.class == Class::Borderline)
            .count(),
        violations,
        confirmed_by_escape: records
            .iter()
            .filter(|r| r.class == Class::ClearlyFree && escaped_of(r))
            .count(),
        confirmed_by_replay: replays.iter().filter(|r| r.confirmed).count(),
        held_free: held_free.len(),
        held_free_by_mode: by_mode(&held_free),
        unconfirmed: unconfirmed.len(),
        unconfirmed_by_mode: by_mode(&unconfirmed),
        replay_max_penetration: replays
            .iter()
            .map(|r| r.max_penetration)
            .fold(0.0, f64::max),
        cage_sets,
    }
}

/// The scenario's `[expect]`: what a passing validation looks like.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Expectations {
    /// Most violations allowed.
    pub violations: usize,
    /// Largest share of invalid (physics-failure) trials allowed.
    pub max_invalid_share: f64,
    /// Fewest confirmations (by escape or replay) required.
    pub min_confirmed: usize,
    /// If set: every swept finite cage set's smallest escaping separation
    /// must be at most this many critical distances (and one must escape).
    pub max_escape_ratio: Option<f64>,
}

impl Default for Expectations {
    fn default() -> Self {
        Expectations {
            violations: 0,
            max_invalid_share: 0.02,
            min_confirmed: 0,
            max_escape_ratio: None,
        }
    }
}

impl Expectations {
    /// What fails, one line each; empty when the expectations hold.
    pub fn failures(&self, s: &Summary) -> Vec<String> {
        let mut out = Vec::new();
        if s.violations.len() > self.violations {
            out.push(format!(
                "{} violations (at most {} expected)",
                s.violations.len(),
                self.violations
            ));
        }
        if s.invalid_share > self.max_invalid_share {
            out.push(format!(
                "invalid share {:.3} above {:.3}",
                s.invalid_share, self.max_invalid_share
            ));
        }
        let confirmed = s.confirmed_by_escape + s.confirmed_by_replay;
        if confirmed < self.min_confirmed {
            out.push(format!(
                "{confirmed} confirmations (at least {} expected)",
                self.min_confirmed
            ));
        }
        if let Some(max) = self.max_escape_ratio {
            for c in s
                .cage_sets
                .iter()
                .filter(|c| c.critical_distance.is_some() && c.trials > 0)
            {
                match c.min_escaped_ratio {
                    Some(r) if r <= max => {}
                    Some(r) => out.push(format!(
                        "cage set {}: smallest escape at {r:.3} δ*, above {max}",
                        c.id
                    )),
                    None => out.push(format!("cage set {}: no swept placement escaped", c.id)),
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands() {
        assert_eq!(classify(0.9, 1.0, 0.05), Class::ClearlyCaged);
        assert_eq!(classify(0.97, 1.0, 0.05), Class::Borderline);
        assert_eq!(classify(1.06, 1.0, 0.05), Class::ClearlyFree);
        assert_eq!(classify(5.0, f64::INFINITY, 0.05), Class::ClearlyCaged);
    }

    fn held(placement: usize, mode: Mode) -> TrialRecord {
        TrialRecord {
            trial: placement,
            placement,
            a: vec![0.0, 0.0],
            b: vec![1.0, 0.0],
            mode,
            seed: 0,
            separation: 1.0,
            critical_distance: Some(0.5),
            cage_set: None,
            swept_from: None,
            stretch_swept_from: None,
            stretch_critical_distance: Some(2.0),
            class: Class::ClearlyFree,
            result: TrialResult {
                outcome: Outcome::Held,
                max_penetration: 0.0,
                steps: 1,
            },
        }
    }

    fn replayed(placement: usize, kind: ReplayKind, confirmed: bool) -> ReplayRecord {
        ReplayRecord {
            placement,
            kind,
            separation: 1.0,
            critical_distance: 0.5,
            max_penetration: if confirmed { 0.0 } else { 1.0 },
            confirmed,
        }
    }

    #[test]
    fn a_held_free_trial_is_unconfirmed_unless_its_own_kind_of_escape_replayed_clear() {
        // Placement 0: its fixed-separation path replayed clear. Placement
        // 1: only its squeezing path did, which says nothing of fixed
        // fingers. Placement 2: its fixed path hit the object.
        let records = [
            held(0, Mode::Fixed),
            held(1, Mode::Fixed),
            held(1, Mode::Squeeze),
            held(2, Mode::Fixed),
        ];
        let replays = [
            replayed(0, ReplayKind::Fixed, true),
            replayed(1, ReplayKind::Squeezing, true),
            replayed(2, ReplayKind::Fixed, false),
        ];
        let s = summarize(&records, &replays, &[], &[]);
        assert_eq!(s.held_free, 4);
        assert_eq!(s.held_free_by_mode[&Mode::Fixed], 3);
        assert_eq!(s.unconfirmed, 2);
        assert_eq!(s.unconfirmed_by_mode[&Mode::Fixed], 2);
        assert!(!s.unconfirmed_by_mode.contains_key(&Mode::Squeeze));
        assert_eq!(s.confirmed_by_replay, 2);
    }
}
