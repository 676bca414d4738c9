//! A whole validation run: solve the object for the simulated finger radius,
//! build its engine from the same solid, plan the trials, run them in
//! parallel, replay the predicted escapes, compare, and record the chosen
//! trials. [`run`] does all of it for an object of either dimension;
//! [`validate`] is the trial stage for a solution and engine already built.

pub mod report;

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::compare::{
    classify, classify_fixed, classify_stretch, summarize, Class, Expectations, ReplayKind,
    ReplayRecord, Summary, TrialRecord,
};
use crate::decompose::{plane, space};
use crate::fixed::{self, FixedPathOptions};
use crate::free_space::FreeSpace;
use crate::object::Object;
use crate::record::{Scene, TrialTrace};
use crate::sim::plan::{plan, PlanError, Selection, Shard, Source, TrialOptions};
use crate::sim::{lift3, replay, run_trial, Engine, Mode, PhysicsParams};
use crate::sim::{plane as sim2, space as sim3};
use crate::solve::{
    solve_planar_with_progress, solve_spatial_with_progress, Solution, SolveError, SolverOptions,
};

/// What a validation is told: the scenario's `[fingers]` radius and its
/// `[solver]`, `[physics]`, `[trials]` and `[expect]` tables, and the shard
/// to run.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The scenario's finger radius (0 for point fingers).
    pub radius: f64,
    pub solver: SolverOptions,
    pub physics: PhysicsParams,
    pub trials: TrialOptions,
    pub expect: Expectations,
    /// Run only this share of the trials.
    pub shard: Option<Shard>,
}

impl Settings {
    /// The finger radius simulated, and so solved for: the scenario's, or
    /// for point fingers (which cannot be simulated) `[physics].finger_radius`,
    /// by default 1% of the object's `size`.
    pub fn simulated_radius(&self, size: f64) -> f64 {
        if self.radius > 0.0 {
            self.radius
        } else {
            self.physics.finger_radius.unwrap_or(0.01 * size)
        }
    }

    /// A quick plan: at most two trials per placement and mode, at most 4
    /// uniform placements, and the full sweep (with full-length trials) over
    /// at most the 2 strongest cage sets, so that it still reaches the
    /// escapes just above δ*. A smoke test: with so few trials a single
    /// invalid trial or a missed escape can break an `[expect]` threshold
    /// set for the full plan.
    pub fn quick(&mut self) {
        let t = &mut self.trials;
        t.per_placement = t.per_placement.min(2);
        t.uniform = t.uniform.min(4);
        t.sweep_sets = t.sweep_sets.min(2);
    }
}

/// How far a run has come, reported as it goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// Solving the object for the simulated radius.
    Solving,
    /// A stage of that solve starting, running or finishing.
    Solve(crate::solve::Progress),
    /// The plan is made: this many trials will run.
    Planned { trials: usize },
    /// One more trial finished.
    TrialDone,
    /// Running the chosen trials again to record them.
    Recording { trials: usize },
}

/// Why a run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Solve(#[from] SolveError),
    #[error("convex pieces of the object: {0}")]
    Pieces(#[from] crate::decompose::plane::DecomposeError),
    #[error("physics: {0}")]
    Engine(String),
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// A finished run: the report and, when `[trials].record` chose any, the
/// recorded trials with the scene they play in.
pub struct Run {
    pub validation: Validation,
    pub recorded: Option<(Scene, Vec<TrialTrace>)>,
}

/// Validates `object` as `settings` say: solves it for the simulated radius
/// ([`Settings::simulated_radius`]), builds the engine's colliders from the
/// convex pieces of the same solid, runs the plan ([`validate`]) and records
/// the trials `settings.trials.record` selects ([`record_traces`]).
pub fn run(
    name: &str,
    object: &Object,
    settings: &Settings,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Run, RunError> {
    let r = settings.simulated_radius(object.size());
    progress(Progress::Solving);
    let hook = |p| progress(Progress::Solve(p));
    match object {
        Object::Planar(o) => {
            let s = solve_planar_with_progress(o, r, &settings.solver, &hook)?;
            let pieces = plane::convex_pieces(o)?;
            let engine = sim2::RapierEngine::new(&pieces, o.bounds(), r, settings.physics)
                .map_err(RunError::Engine)?;
            finish(name, &s, &engine, settings, progress, || {
                Scene::planar(&s, r)
            })
        }
        Object::Spatial(o, _) => {
            let s = solve_spatial_with_progress(o, r, &settings.solver, &hook)?;
            let pieces = space::convex_pieces(o);
            let engine = sim3::RapierEngine::new(&pieces, o.bounds(), r, settings.physics)
                .map_err(RunError::Engine)?;
            finish(name, &s, &engine, settings, progress, || {
                Scene::spatial(&s, r)
            })
        }
    }
}

fn finish<const D: usize, O: Sync, F: FreeSpace<D>, E: Engine<D>>(
    name: &str,
    s: &Solution<D, O, F>,
    engine: &E,
    settings: &Settings,
    progress: &(dyn Fn(Progress) + Sync),
    scene: impl FnOnce() -> Scene,
) -> Result<Run, RunError> {
    let validation = validate(name, s, engine, settings, progress)?;
    let selection = settings.trials.record;
    let recorded = (selection != Selection::Off).then(|| {
        let traces = record_traces(s, engine, &validation, selection, progress);
        let mut scene = scene();
        scene.band = validation.tau;
        (scene, traces)
    });
    Ok(Run {
        validation,
        recorded,
    })
}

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
    /// The finger radius simulated and solved for: every δ* in the report
    /// is for fingers of this radius.
    pub finger_radius: f64,
    /// The scenario's own `[fingers].radius` (0: point fingers, simulated
    /// with `finger_radius`), when the caller knows it.
    #[serde(default)]
    pub scenario_finger_radius: Option<f64>,
    /// Set when the predictions are an inner approximation's (polyhedra:
    /// `simplify = K`, or an exact solve over the memory limit).
    #[serde(default)]
    pub simplified: Option<Simplified>,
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

/// The approximation the predictions come from: a clearly caged
/// prediction is still safe, a clearly free one may hold (the real object
/// is larger than the inner approximation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simplified {
    /// The most triangles of each approximation.
    pub budget: usize,
    /// When the mesh was simplified because its exact solve was over the
    /// memory limit: that solve's estimated bytes.
    pub over_memory_bytes: Option<f64>,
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

/// The pushes' guide: the solver's escape path from `x` (none for a
/// shut-in placement); for `GuidedFixed` a fixed-separation one (none when
/// the planner finds none), planned with `seed`.
fn escape_guide<const D: usize, O, F: FreeSpace<D>>(
    solution: &Solution<D, O, F>,
    x: &crate::cage::Placement<D>,
    mode: Mode,
    seed: u64,
) -> Option<crate::cage::EscapePath<D>> {
    if mode == Mode::GuidedFixed {
        let plan = FixedPathOptions {
            seed,
            ..FixedPathOptions::default()
        };
        let path = fixed::guided_escape_path(&solution.map, &solution.stretch, x, &plan).ok()?;
        return Some(crate::cage::EscapePath {
            waypoints: path.waypoints,
            max_separation: path.separation,
        });
    }
    solution.map.escape_path(x).ok()
}

/// Runs the trials of `settings` for a solution and its engine (the
/// solution must be for the engine's finger radius), replays the predicted
/// escapes, and summarises. `progress` hears the trial count once, then each
/// finished trial.
pub fn validate<const D: usize, O: Sync, F: FreeSpace<D>, E: Engine<D>>(
    name: &str,
    solution: &Solution<D, O, F>,
    engine: &E,
    settings: &Settings,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Validation, PlanError> {
    let (physics, options, expect, shard) = (
        &settings.physics,
        &settings.trials,
        &settings.expect,
        settings.shard,
    );
    let stretching: Vec<(usize, f64, crate::cage::Placement<D>)> = solution
        .stretch
        .stretching_sets()
        .iter()
        .map(|t| (t.id, t.critical_distance, t.widest))
        .collect();
    let (placements, trials) = plan(&solution.map, &stretching, options)?;
    let tau = band(solution, physics, engine.size());
    let chosen: Vec<_> = trials
        .iter()
        .filter(|t| shard.is_none_or(|s| s.holds(t.index)))
        .collect();
    progress(Progress::Planned {
        trials: chosen.len(),
    });
    // The fixed-separation path of each placement with `guided_fixed`
    // trials, planned once for all of them.
    let key = |x: &crate::cage::Placement<D>| -> Vec<u64> {
        x.a.iter().chain(&x.b).map(|c| c.to_bits()).collect()
    };
    let mut searched: Vec<usize> = chosen
        .iter()
        .filter(|t| t.spec.mode == Mode::GuidedFixed)
        .map(|t| t.placement)
        .collect();
    searched.dedup();
    let fixed_plans: std::collections::HashMap<Vec<u64>, Option<crate::cage::EscapePath<D>>> =
        searched
            .par_iter()
            .map(|&i| {
                let x = &placements[i].placement;
                let plan = escape_guide(solution, x, Mode::GuidedFixed, options.seed);
                (key(x), plan)
            })
            .collect();
    let guide = |x: &crate::cage::Placement<D>, mode| match fixed_plans.get(&key(x)) {
        Some(plan) if mode == Mode::GuidedFixed => plan.clone(),
        _ => escape_guide(solution, x, mode, options.seed),
    };
    // σ* of each placement's refined node (−∞ for a finger shut in; NaN
    // when the stretching query cannot place it, judged by δ* alone).
    let stretch: Vec<f64> = placements
        .par_iter()
        .map(|p| {
            solution
                .stretch
                .query(solution.map.space(), &p.placement)
                .map_or(f64::NAN, |a| a.node_critical_distance)
        })
        .collect();
    let clock = Instant::now();
    let records: Vec<TrialRecord> = chosen
        .par_iter()
        .map(|t| {
            let result = run_trial(engine, &t.spec, physics, &guide);
            progress(Progress::TrialDone);
            let p = &placements[t.placement];
            let d = p.predicted.node_critical_distance;
            let sigma = stretch[t.placement];
            let squeezing = classify(p.predicted.separation, d, tau);
            let class = if t.spec.mode.fixed() && !sigma.is_nan() {
                classify_fixed(
                    squeezing,
                    classify_stretch(p.predicted.separation, sigma, tau),
                )
            } else {
                squeezing
            };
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
                stretch_swept_from: match p.source {
                    Source::StretchSweep { stretching_set } => Some(stretching_set),
                    _ => None,
                },
                stretch_critical_distance: sigma.is_finite().then_some(sigma),
                class,
                result,
            }
        })
        .collect();
    let trials_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    // Replays belong to the first shard so that merged shards hold each once.
    let replays: Vec<ReplayRecord> = if options.replay && shard.is_none_or(|s| s.index == 1) {
        let fixed_tested = options.modes.iter().any(|m| m.fixed());
        let replayed =
            |i: usize, kind, critical_distance, waypoints: &[crate::cage::Placement<D>]| {
                let pen = replay(engine, waypoints);
                ReplayRecord {
                    placement: i,
                    kind,
                    separation: placements[i].predicted.separation,
                    critical_distance,
                    max_penetration: pen,
                    confirmed: pen <= physics.penetration_tolerance,
                }
            };
        // Per placement: the squeezing escape if clearly free by δ*; with
        // fixed fingers tested, the stretching escape if clearly free by
        // σ*, and a fixed-separation escape if clearly free by both.
        placements
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, p)| {
                let (x, d) = (&p.placement, p.predicted.separation);
                let squeezing = classify(d, p.predicted.node_critical_distance, tau);
                let stretching = classify_stretch(d, stretch[i], tau);
                let mut out = Vec::new();
                if squeezing == Class::ClearlyFree {
                    if let Ok(path) = solution.map.escape_path(x) {
                        let critical = p.predicted.critical_distance;
                        out.push(replayed(
                            i,
                            ReplayKind::Squeezing,
                            critical,
                            &path.waypoints,
                        ));
                    }
                }
                if fixed_tested && stretching == Class::ClearlyFree {
                    if let Ok(path) = solution.stretch.escape_path(solution.map.space(), x) {
                        out.push(replayed(
                            i,
                            ReplayKind::Stretching,
                            stretch[i],
                            &path.waypoints,
                        ));
                    }
                }
                if fixed_tested && classify_fixed(squeezing, stretching) == Class::ClearlyFree {
                    let plan = FixedPathOptions {
                        seed: options.seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
                        ..FixedPathOptions::default()
                    };
                    let path =
                        fixed::guided_escape_path(&solution.map, &solution.stretch, x, &plan);
                    if let Ok(path) = path {
                        out.push(replayed(i, ReplayKind::Fixed, d, &path.waypoints));
                    }
                }
                out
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
    let stretch_sets: Vec<(usize, f64)> = stretching
        .iter()
        .take(options.sweep_sets)
        .map(|&(id, sigma, _)| (id, sigma))
        .collect();
    let summary = summarize(&records, &replays, &sets, &stretch_sets);
    let failures = expect.failures(&summary);
    Ok(Validation {
        scenario: name.to_string(),
        dimension: D,
        finger_radius: engine.radius(),
        scenario_finger_radius: Some(settings.radius),
        simplified: solution.simplification.as_ref().map(|x| Simplified {
            budget: x.budget,
            over_memory_bytes: solution.over_memory.map(|e| e.bytes),
        }),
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
    selection: Selection,
    progress: &(dyn Fn(Progress) + Sync),
) -> Vec<TrialTrace> {
    let guide =
        |x: &crate::cage::Placement<D>, mode| escape_guide(solution, x, mode, v.options.seed);
    let chosen = crate::record::select(&v.records, &v.summary.violations, selection);
    progress(Progress::Recording {
        trials: chosen.len(),
    });
    chosen
        .par_iter()
        .map(|&i| {
            let r = &v.records[i];
            let path = v
                .replays
                .iter()
                .any(|p| p.placement == r.placement && p.kind == ReplayKind::Squeezing)
                .then(|| {
                    let x = crate::cage::Placement {
                        a: std::array::from_fn(|k| r.a[k]),
                        b: std::array::from_fn(|k| r.b[k]),
                    };
                    solution.map.escape_path(&x).ok().map(|p| {
                        p.waypoints
                            .iter()
                            .map(|w| (lift3(w.a), lift3(w.b)))
                            .collect()
                    })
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

/// Why shard reports cannot be merged. `index` is the offending report's
/// place in the list given to [`merge`], from 0.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("no reports to merge")]
    Empty,
    #[error("of scenario {found:?}, not {expected:?} as the first report")]
    Scenario {
        index: usize,
        expected: String,
        found: String,
    },
    #[error("run with other physics or trial options than the first report")]
    Options { index: usize },
    #[error("a whole run, not a shard (`validate --shard K/N`)")]
    NotShard { index: usize },
    #[error("shard {}/{}, not a share of N = {count} as the first report", shard.index, shard.count)]
    ShardCount {
        index: usize,
        shard: Shard,
        count: usize,
    },
    #[error("shard {}/{} again (report #{} is also that shard)", shard.index, shard.count, first + 1)]
    Repeated {
        index: usize,
        shard: Shard,
        first: usize,
    },
    /// `missing` lists the first 20 shards missing, of `absent` in all.
    #[error("missing shards (of {count}): {}", list(missing, *absent))]
    Missing {
        missing: Vec<usize>,
        absent: usize,
        count: usize,
    },
}

impl MergeError {
    /// The report the error is about, if it is about one.
    pub fn index(&self) -> Option<usize> {
        match *self {
            MergeError::Scenario { index, .. }
            | MergeError::Options { index }
            | MergeError::NotShard { index }
            | MergeError::ShardCount { index, .. }
            | MergeError::Repeated { index, .. } => Some(index),
            MergeError::Empty | MergeError::Missing { .. } => None,
        }
    }
}

/// Shard numbers as text: "2, 3", or "2, 3, … (40 in all)".
fn list(missing: &[usize], absent: usize) -> String {
    let mut text = missing
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    if absent > missing.len() {
        text += &format!(", … ({absent} in all)");
    }
    text
}

/// Merges the shard reports of one run: every shard `K/N` of one `N`
/// exactly once, of one scenario, physics and trial options; else a
/// [`MergeError`] naming the report (a shard missing or given twice would
/// make a partial run look whole). Records are pooled (each trial once), so
/// are the recordings' links (as given: the caller makes them relative to
/// the merged report), and the summary and failures recomputed.
pub fn merge(parts: Vec<Validation>) -> Result<Validation, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?;
    let count = match first.shard {
        Some(s) if s.index >= 1 && s.index <= s.count => s.count,
        _ => return Err(MergeError::NotShard { index: 0 }),
    };
    // Shard number → the report holding it.
    let mut seen = std::collections::BTreeMap::new();
    for (index, p) in parts.iter().enumerate() {
        if p.scenario != first.scenario {
            return Err(MergeError::Scenario {
                index,
                expected: first.scenario.clone(),
                found: p.scenario.clone(),
            });
        }
        if p.physics != first.physics || p.options != first.options {
            return Err(MergeError::Options { index });
        }
        let shard = match p.shard {
            Some(s) if s.index >= 1 && s.index <= s.count => s,
            _ => return Err(MergeError::NotShard { index }),
        };
        if shard.count != count {
            return Err(MergeError::ShardCount {
                index,
                shard,
                count,
            });
        }
        if let Some(&first) = seen.get(&shard.index) {
            return Err(MergeError::Repeated {
                index,
                shard,
                first,
            });
        }
        seen.insert(shard.index, index);
    }
    if seen.len() < count {
        let missing = (1..=count)
            .filter(|k| !seen.contains_key(k))
            .take(20)
            .collect();
        return Err(MergeError::Missing {
            missing,
            absent: count - seen.len(),
            count,
        });
    }
    let mut it = parts.into_iter();
    let Some(mut out) = it.next() else {
        return Err(MergeError::Empty);
    };
    for p in it {
        for r in p.recordings {
            if !out.recordings.contains(&r) {
                out.recordings.push(r);
            }
        }
        out.records.extend(p.records);
        out.replays.extend(p.replays);
        out.timings.trials_s += p.timings.trials_s;
        out.timings.replay_s += p.timings.replay_s;
    }
    out.records.sort_by_key(|r| r.trial);
    out.records.dedup_by_key(|r| r.trial);
    out.replays.sort_by_key(|r| (r.placement, r.kind));
    out.replays.dedup_by_key(|r| (r.placement, r.kind));
    let sets: Vec<(usize, f64)> = out
        .predicted_sets
        .iter()
        .map(|&(i, d)| (i, d.unwrap_or(f64::INFINITY)))
        .collect();
    let stretch_sets: Vec<(usize, f64)> = out
        .summary
        .stretching_sets
        .iter()
        .map(|t| (t.id, t.critical_distance.unwrap_or(f64::NEG_INFINITY)))
        .collect();
    out.summary = summarize(&out.records, &out.replays, &sets, &stretch_sets);
    out.failures = out.expect.failures(&out.summary);
    out.shard = None;
    out.timings.trials_per_second = if out.timings.trials_s > 0.0 {
        out.records.len() as f64 / out.timings.trials_s
    } else {
        0.0
    };
    Ok(out)
}
