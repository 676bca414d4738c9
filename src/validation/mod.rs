//! A whole validation run: plan the trials for a solved scenario, run them
//! in parallel in the engine, replay the predicted escapes, and compare.

pub mod report;

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::compare::{
    classify, summarize, Class, Expectations, ReplayRecord, Summary, TrialRecord,
};
use crate::free_space::FreeSpace;
use crate::sim::plan::{plan, PlanError, Shard, Source, TrialOptions};
use crate::sim::{escape_motion, replay, run_trial, Engine, PhysicsParams};
use crate::solve::Solution;

/// Wall-clock figures of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunTimings {
    pub solve_s: f64,
    pub trials_s: f64,
    pub replay_s: f64,
    pub trials_per_second: f64,
    pub threads: usize,
}

/// Everything a validation run produced; serialised as `report.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    pub scenario: String,
    pub dimension: usize,
    pub finger_radius: f64,
    /// The classification band τ.
    pub tau: f64,
    pub physics: PhysicsParams,
    pub options: TrialOptions,
    pub expect: Expectations,
    pub shard: Option<Shard>,
    /// Every predicted cage set: (id, critical distance; ∞ as `null`).
    pub predicted_sets: Vec<(usize, Option<f64>)>,
    /// The figures, at the top level of the report.
    #[serde(flatten)]
    pub summary: Summary,
    pub failures: Vec<String>,
    pub timings: RunTimings,
    pub records: Vec<TrialRecord>,
    pub replays: Vec<ReplayRecord>,
    /// Recording files of this run, as written by the caller.
    #[serde(default)]
    pub recordings: Vec<String>,
}

/// The band τ: the widest round-finger bracket plus the engine's contact
/// slop on both fingers and its prediction distance.
pub fn band<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    physics: &PhysicsParams,
    size: f64,
) -> f64 {
    let bracket = s
        .brackets
        .iter()
        .flatten()
        .filter_map(|b| b.upper.map(|u| u - b.lower))
        .filter(|w| w.is_finite())
        .fold(0.0, f64::max);
    bracket + (2.0 * physics.allowed_error + physics.prediction) * size
}

/// Runs a validation. `progress` is called once per finished trial.
#[allow(clippy::too_many_arguments)]
pub fn validate<const D: usize, O: Sync, F: FreeSpace<D>, E: Engine<D>>(
    name: &str,
    solution: &Solution<D, O, F>,
    engine: &E,
    physics: &PhysicsParams,
    options: &TrialOptions,
    expect: &Expectations,
    shard: Option<Shard>,
    progress: &(dyn Fn() + Sync),
) -> Result<Validation, PlanError> {
    let (placements, trials) = plan(&solution.map, options)?;
    let tau = band(solution, physics, engine.size());
    let chosen: Vec<_> = trials
        .iter()
        .filter(|t| shard.is_none_or(|s| s.holds(t.index)))
        .collect();
    let guide = |x: &crate::cage::Placement<D>| {
        solution
            .map
            .escape_path(x)
            .ok()
            .and_then(|p| escape_motion(&p))
    };
    let clock = Instant::now();
    let records: Vec<TrialRecord> = chosen
        .par_iter()
        .map(|t| {
            let result = run_trial(engine, &t.spec, physics, &guide);
            progress();
            let p = &placements[t.placement];
            let d = p.predicted.node_critical_distance;
            TrialRecord {
                trial: t.index,
                placement: t.placement,
                a: p.placement.a.to_vec(),
                b: p.placement.b.to_vec(),
                mode: t.spec.mode,
                seed: t.spec.seed,
                separation: p.predicted.separation,
                critical_distance: d.is_finite().then_some(d),
                cage_set: p.predicted.cage_set,
                swept_from: match p.source {
                    Source::Sweep { cage_set } => Some(cage_set),
                    _ => None,
                },
                class: classify(p.predicted.separation, d, tau),
                result,
            }
        })
        .collect();
    let trials_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    // Replays belong to the first shard so that merged shards hold each once.
    let replays: Vec<ReplayRecord> = if options.replay && shard.is_none_or(|s| s.index == 1) {
        placements
            .par_iter()
            .enumerate()
            .filter(|(_, p)| {
                classify(
                    p.predicted.separation,
                    p.predicted.node_critical_distance,
                    tau,
                ) == Class::ClearlyFree
            })
            .filter_map(|(i, p)| {
                let path = solution.map.escape_path(&p.placement).ok()?;
                let pen = replay(engine, &path);
                Some(ReplayRecord {
                    placement: i,
                    separation: p.predicted.separation,
                    critical_distance: p.predicted.critical_distance,
                    max_penetration: pen,
                    confirmed: pen <= physics.penetration_tolerance,
                })
            })
            .collect()
    } else {
        Vec::new()
    };
    let replay_s = clock.elapsed().as_secs_f64();
    let sets: Vec<(usize, f64)> = solution
        .map
        .cage_sets()
        .iter()
        .map(|c| (c.id, c.critical_distance))
        .collect();
    let summary = summarize(&records, &replays, &sets);
    let failures = expect.failures(&summary);
    Ok(Validation {
        scenario: name.to_string(),
        dimension: D,
        finger_radius: engine.radius(),
        tau,
        physics: *physics,
        options: options.clone(),
        expect: *expect,
        shard,
        predicted_sets: sets
            .iter()
            .map(|&(i, d)| (i, d.is_finite().then_some(d)))
            .collect(),
        summary,
        failures,
        timings: RunTimings {
            solve_s: solution.timings.total().as_secs_f64(),
            trials_s,
            replay_s,
            trials_per_second: if trials_s > 0.0 {
                records.len() as f64 / trials_s
            } else {
                0.0
            },
            threads: rayon::current_num_threads(),
        },
        records,
        replays,
        recordings: Vec::new(),
    })
}

/// Runs the trials `selection` picks again, recording them; each replayed
/// placement's trace carries the solver's escape path.
pub fn record_traces<const D: usize, O: Sync, F: FreeSpace<D>, E: Engine<D>>(
    solution: &Solution<D, O, F>,
    engine: &E,
    v: &Validation,
    selection: crate::sim::plan::Selection,
) -> Vec<crate::record::TrialTrace> {
    let guide = |x: &crate::cage::Placement<D>| {
        solution
            .map
            .escape_path(x)
            .ok()
            .and_then(|p| escape_motion(&p))
    };
    let up = |q: [f64; D]| -> [f64; 3] { std::array::from_fn(|i| if i < D { q[i] } else { 0.0 }) };
    let chosen = crate::record::select(&v.records, &v.summary.violations, selection);
    chosen
        .par_iter()
        .map(|&i| {
            let r = &v.records[i];
            let path = v
                .replays
                .iter()
                .any(|p| p.placement == r.placement)
                .then(|| {
                    let x = crate::cage::Placement {
                        a: std::array::from_fn(|k| r.a[k]),
                        b: std::array::from_fn(|k| r.b[k]),
                    };
                    solution
                        .map
                        .escape_path(&x)
                        .ok()
                        .map(|p| p.waypoints.iter().map(|w| (up(w.a), up(w.b))).collect())
                });
            crate::record::trace(
                engine,
                r,
                &v.physics,
                &guide,
                v.options.record_every,
                path.flatten(),
            )
        })
        .collect()
}

/// Why shard reports cannot be merged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("no reports to merge")]
    Empty,
    #[error("report {index} is of scenario {found:?}, not {expected:?}")]
    Scenario {
        index: usize,
        expected: String,
        found: String,
    },
    #[error("report {index} was run with different physics or trial options")]
    Options { index: usize },
}

/// Merges shard reports of one scenario: records are pooled (each trial
/// once) and the summary recomputed.
pub fn merge(parts: Vec<Validation>) -> Result<Validation, MergeError> {
    let mut it = parts.into_iter();
    let mut out = it.next().ok_or(MergeError::Empty)?;
    for (k, p) in it.enumerate() {
        if p.scenario != out.scenario {
            return Err(MergeError::Scenario {
                index: k + 1,
                expected: out.scenario.clone(),
                found: p.scenario,
            });
        }
        if p.physics != out.physics || p.options != out.options {
            return Err(MergeError::Options { index: k + 1 });
        }
        out.records.extend(p.records);
        out.replays.extend(p.replays);
        out.timings.trials_s += p.timings.trials_s;
        out.timings.replay_s += p.timings.replay_s;
    }
    out.records.sort_by_key(|r| r.trial);
    out.records.dedup_by_key(|r| r.trial);
    out.replays.sort_by_key(|r| r.placement);
    out.replays.dedup_by_key(|r| r.placement);
    let sets: Vec<(usize, f64)> = out
        .predicted_sets
        .iter()
        .map(|&(i, d)| (i, d.unwrap_or(f64::INFINITY)))
        .collect();
    out.summary = summarize(&out.records, &out.replays, &sets);
    out.failures = out.expect.failures(&out.summary);
    out.shard = None;
    out.timings.trials_per_second = if out.timings.trials_s > 0.0 {
        out.records.len() as f64 / out.timings.trials_s
    } else {
        0.0
    };
    Ok(out)
}
