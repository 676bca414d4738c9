//! Recordings of validation runs, for the rerun viewer ([`rerun`]) and for
//! Foxglove ([`mcap`]).
//!
//! A recording holds a [`Scene`] (the object, the free-space cells and
//! portals, the cage sets with their critical distances) and a
//! [`TrialTrace`] per recorded trial: the object's pose and the fingers over
//! simulated time, in the world and in the object's frame, the contacts,
//! the outcome and the prediction, and for replayed placements the solver's
//! escape path. Recorded trials are run again from their seeds, step for
//! step the same as in the validation, so recording costs nothing while it
//! is off. Both writers return bytes; the caller writes the files.

pub mod mcap;
pub mod rerun;

use crate::compare::TrialRecord;
use crate::sim::plan::Selection;
use crate::sim::{
    lift3, run_observed, Engine, Guide, Mode, Outcome, PhysicsParams, TrialSpec, World,
};
use crate::solve::{PlanarSolution, SpatialSolution};

/// A point in 3-D (planar scenes lie in z = 0).
pub type P3 = [f64; 3];

/// One cage set as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct SetView {
    pub id: usize,
    /// ∞ for a shut-in set.
    pub critical_distance: f64,
    pub tightest: (P3, P3),
    /// Cells that appear in the set's nodes.
    pub cells: Vec<usize>,
}

/// What does not change during a run, in the object's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub dimension: usize,
    pub finger_radius: f64,
    /// The object's outline (2-D rings, closed) or its edges (3-D).
    pub object_lines: Vec<Vec<P3>>,
    /// The object's surface, for polyhedra.
    pub object_mesh: Option<(Vec<P3>, Vec<[u32; 3]>)>,
    /// Each cell's boundary loops.
    pub cells: Vec<Vec<Vec<P3>>>,
    /// Each portal's boundary loop.
    pub portals: Vec<Vec<P3>>,
    pub cage_sets: Vec<SetView>,
    /// The classification band τ of the run (0 when unknown): a placement
    /// is borderline within τ of its δ*.
    pub band: f64,
}

fn closed(mut v: Vec<P3>) -> Vec<P3> {
    if let Some(&first) = v.first() {
        v.push(first);
    }
    v
}

fn set_views<const D: usize, O, F: crate::free_space::FreeSpace<D>>(
    s: &crate::solve::Solution<D, O, F>,
) -> Vec<SetView> {
    s.map
        .cage_sets()
        .iter()
        .map(|c| {
            let mut cells: Vec<usize> = c.nodes.iter().flat_map(|&(i, j)| [i, j]).collect();
            cells.sort_unstable();
            cells.dedup();
            SetView {
                id: c.id,
                critical_distance: c.critical_distance,
                tightest: (lift3(c.tightest.a), lift3(c.tightest.b)),
                cells,
            }
        })
        .collect()
}

impl Scene {
    /// The longest side of the object's bounding box (of its outline).
    pub fn size(&self) -> f64 {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in self.object_lines.iter().flatten() {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max)
    }

    /// The scene of a solved polygon.
    pub fn planar(s: &PlanarSolution, finger_radius: f64) -> Self {
        let space = s.map.space();
        Scene {
            dimension: 2,
            finger_radius,
            object_lines: s
                .object
                .rings()
                .iter()
                .map(|r| closed(r.iter().copied().map(lift3).collect()))
                .collect(),
            object_mesh: None,
            cells: space
                .cells()
                .iter()
                .map(|c| vec![closed(c.iter().copied().map(lift3).collect())])
                .collect(),
            portals: space
                .portal_segments()
                .iter()
                .map(|[p, q]| vec![lift3(*p), lift3(*q)])
                .collect(),
            cage_sets: set_views(s),
            band: 0.0,
        }
    }

    /// The scene of a solved polyhedron.
    pub fn spatial(s: &SpatialSolution, finger_radius: f64) -> Self {
        let space = s.map.space();
        let v = s.object.vertices();
        let mut edges: Vec<(usize, usize)> = s
            .object
            .triangles()
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        Scene {
            dimension: 3,
            finger_radius,
            object_lines: edges.iter().map(|&(a, b)| vec![v[a], v[b]]).collect(),
            object_mesh: Some((
                v.to_vec(),
                s.object
                    .triangles()
                    .iter()
                    .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
                    .collect(),
            )),
            cells: space
                .cells()
                .iter()
                .map(|c| c.faces.iter().map(|f| closed(f.points.clone())).collect())
                .collect(),
            portals: space
                .portal_polygons()
                .iter()
                .map(|p| closed(p.clone()))
                .collect(),
            cage_sets: set_views(s),
            band: 0.0,
        }
    }
}

/// The state of a recorded trial at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub time: f64,
    /// The object's pose in the world: translation, quaternion `[x, y, z, w]`.
    pub object: (P3, [f64; 4]),
    /// Finger centres in the world.
    pub fingers: [P3; 2],
    /// Finger centres in the object's frame.
    pub fingers_local: [P3; 2],
    /// Active finger–object contacts (world frame) and their depth.
    pub contacts: Vec<(P3, f64)>,
    /// The push on the object during the step (world frame), as a share of
    /// the strongest push the trial can draw (its length is at most 1).
    pub push: P3,
}

impl Frame {
    /// The deepest finger–object penetration at this instant: the largest
    /// contact depth, 0 when no contact penetrates.
    pub fn penetration(&self) -> f64 {
        self.contacts.iter().map(|c| c.1).fold(0.0, f64::max)
    }
}

/// A recorded trial.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialTrace {
    pub trial: usize,
    pub mode: Mode,
    pub seed: u64,
    pub outcome: Outcome,
    pub separation: f64,
    /// δ*_ν of the placement's node; `None` stands for ∞.
    pub critical_distance: Option<f64>,
    pub cage_set: Option<usize>,
    /// The solver's class of the placement (clearly caged, borderline,
    /// clearly free): an escape of a clearly caged one is a violation.
    pub class: crate::compare::Class,
    pub frames: Vec<Frame>,
    /// The solver's escape path from the placement (object frame), when it
    /// was replayed.
    pub escape_path: Option<Vec<(P3, P3)>>,
}

/// The trials to record: every violation, then up to two held and two
/// escaped trials per cage set (by the set they were swept from or fall
/// in), in trial order; or all of them.
pub fn select(
    records: &[TrialRecord],
    violations: &[TrialRecord],
    selection: Selection,
) -> Vec<usize> {
    match selection {
        Selection::Off => Vec::new(),
        Selection::All => (0..records.len()).collect(),
        Selection::Default => {
            let mut out: Vec<usize> = records
                .iter()
                .enumerate()
                .filter(|(_, r)| violations.iter().any(|v| v.trial == r.trial))
                .map(|(i, _)| i)
                .collect();
            let mut taken: std::collections::BTreeMap<(usize, bool), usize> = Default::default();
            for (i, r) in records.iter().enumerate() {
                let Some(set) = r.swept_from.or(r.cage_set) else {
                    continue;
                };
                let escaped = match r.result.outcome {
                    Outcome::Escaped { .. } => true,
                    Outcome::Held => false,
                    Outcome::Invalid { .. } => continue,
                };
                let n = taken.entry((set, escaped)).or_insert(0);
                if *n < 2 && !out.contains(&i) {
                    *n += 1;
                    out.push(i);
                }
            }
            out.sort_unstable();
            out
        }
    }
}

/// Runs a trial again, step for step as the validation did, keeping a frame
/// every `every` steps (and the last).
pub fn trace<const D: usize, E: Engine<D>>(
    engine: &E,
    record: &TrialRecord,
    p: &PhysicsParams,
    guide: Guide<'_, D>,
    every: usize,
    escape_path: Option<Vec<(P3, P3)>>,
) -> TrialTrace {
    let spec = TrialSpec {
        placement: crate::cage::Placement {
            a: std::array::from_fn(|i| record.a[i]),
            b: std::array::from_fn(|i| record.b[i]),
        },
        mode: record.mode,
        seed: record.seed,
    };
    let mut frames = Vec::new();
    let mut k = 0usize;
    let up = |q: [f64; D]| -> P3 { std::array::from_fn(|i| if i < D { q[i] } else { 0.0 }) };
    // The strongest push: the full scale along a unit direction (see
    // `run_observed`).
    let strongest = engine.mass() * p.strength * engine.size();
    let mut observe = |time: f64, w: &E::World, force: [f64; D]| {
        if k % every.max(1) == 0 {
            frames.push(Frame {
                time,
                object: w.object_pose(),
                fingers: w.fingers_world(),
                fingers_local: w.fingers_local().map(up),
                contacts: w.contacts(),
                push: up(force).map(|c| if strongest > 0.0 { c / strongest } else { 0.0 }),
            });
        }
        k += 1;
    };
    let result = run_observed(engine, &spec, p, guide, &mut observe);
    TrialTrace {
        trial: record.trial,
        mode: record.mode,
        seed: record.seed,
        outcome: result.outcome,
        separation: record.separation,
        critical_distance: record.critical_distance,
        cage_set: record.cage_set,
        class: record.class,
        frames,
        escape_path,
    }
}

/// Why a recording could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("rerun: {0}")]
    Rerun(String),
    #[error("mcap: {0}")]
    Mcap(String),
}
