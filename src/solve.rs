//! The whole planar pipeline: grow → decompose → graph → critical distances
//! → cage sets, with stage timings and, for round fingers, the bracket from
//! inscribed and circumscribed arcs (NOTES 8).

use std::time::{Duration, Instant};

use crate::cage::{CageMap, Placement};
use crate::critical::CriticalDistances;
use crate::decompose::plane::{DecomposeError, PlanarFreeSpace};
use crate::graph::Graph;
use crate::object::plane::{sides_for_tolerance, Arcs, PolygonError, PolygonalObject};
use crate::scenario::SolverOptions;

/// Why a problem could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error(transparent)]
    Polygon(#[from] PolygonError),
    #[error(transparent)]
    Decompose(#[from] DecomposeError),
}

/// Wall-clock time of each stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Growing the object by the finger radius (both approximations).
    pub grow: Duration,
    /// Triangulation and convex merging.
    pub decompose: Duration,
    /// All edge weights δ_E.
    pub preprocess: Duration,
    /// The bottleneck search.
    pub search: Duration,
    /// Grouping nodes into cage sets.
    pub report: Duration,
}

impl Timings {
    /// Sum of the stages.
    pub fn total(&self) -> Duration {
        self.grow + self.decompose + self.preprocess + self.search + self.report
    }

    fn add(&mut self, o: &Timings) {
        self.grow += o.grow;
        self.decompose += o.decompose;
        self.preprocess += o.preprocess;
        self.search += o.search;
        self.report += o.report;
    }
}

/// Bounds on the exact critical distance of a cage set for round fingers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    /// The set's critical distance on the inscribed (smaller) object: the
    /// exact value is at least this.
    pub lower: f64,
    /// The largest critical distance, on the circumscribed (larger) object,
    /// of the cage sets there whose tightest placement falls in this set; the
    /// exact value at those placements is at most this. `None` when no such
    /// set exists (the cage may close up in the larger object).
    pub upper: Option<f64>,
}

/// A solved planar problem.
pub struct PlanarSolution {
    /// The object as given.
    pub object: PolygonalObject,
    /// The object the fingers' centres avoid: grown by the radius with
    /// inscribed arcs (equal to `object` for point fingers).
    pub grown: PolygonalObject,
    pub radius: f64,
    /// The answer on `grown`.
    pub map: CageMap<2, PlanarFreeSpace>,
    /// Per cage set of `map`, when the radius is positive.
    pub brackets: Option<Vec<Bracket>>,
    pub timings: Timings,
}

fn solve_grown(
    grown: &PolygonalObject,
    bounds: crate::geometry::Aabb<2>,
) -> Result<(CageMap<2, PlanarFreeSpace>, Timings), SolveError> {
    let mut t = Timings::default();
    let clock = Instant::now();
    let space = PlanarFreeSpace::new(grown, bounds)?;
    t.decompose = clock.elapsed();
    let clock = Instant::now();
    let graph = Graph::build(&space);
    t.preprocess = clock.elapsed();
    let clock = Instant::now();
    let critical = CriticalDistances::search(&space, &graph);
    t.search = clock.elapsed();
    let clock = Instant::now();
    let map = CageMap::new(space, graph, critical);
    t.report = clock.elapsed();
    Ok((map, t))
}

/// Solves a polygonal object for fingers of `radius`.
///
/// For `radius > 0` the object is grown twice, with arcs inscribed in and
/// circumscribed about the finger's disc (chord error at most
/// `options.chord_tolerance` × object size); the answer is the inscribed one
/// and the circumscribed one supplies each cage set's [`Bracket`].
pub fn solve_planar(
    object: &PolygonalObject,
    radius: f64,
    options: &SolverOptions,
) -> Result<PlanarSolution, SolveError> {
    let size = object.bounds().longest_side();
    let sides = sides_for_tolerance(radius, options.chord_tolerance * size);
    let clock = Instant::now();
    let grown = object.grown(radius, sides, Arcs::Inscribed)?;
    let outer = (radius > 0.0)
        .then(|| object.grown(radius, sides, Arcs::Circumscribed))
        .transpose()?;
    let grow = clock.elapsed();
    let reach = outer.as_ref().unwrap_or(&grown).bounds();
    let bounds = reach.expanded(options.box_margin * reach.longest_side());
    let (map, mut timings) = solve_grown(&grown, bounds)?;
    timings.grow = grow;
    let brackets = match outer {
        None => None,
        Some(outer) => {
            let (outer_map, t) = solve_grown(&outer, bounds)?;
            timings.add(&t);
            Some(brackets(&map, &outer_map))
        }
    };
    Ok(PlanarSolution {
        object: object.clone(),
        grown,
        radius,
        map,
        brackets,
        timings,
    })
}

/// Matches each outer cage set to the inner set holding its tightest
/// placement (free in both objects, so both critical distances bound the
/// exact one there).
fn brackets(
    inner: &CageMap<2, PlanarFreeSpace>,
    outer: &CageMap<2, PlanarFreeSpace>,
) -> Vec<Bracket> {
    let mut out: Vec<Bracket> = inner
        .cage_sets()
        .iter()
        .map(|s| Bracket {
            lower: s.critical_distance,
            upper: None,
        })
        .collect();
    for set in outer.cage_sets() {
        let x: Placement<2> = set.tightest;
        if let Ok(answer) = inner.query(&x) {
            if let Some(id) = answer.cage_set {
                let b = &mut out[id];
                b.upper = Some(
                    b.upper
                        .map_or(set.critical_distance, |u: f64| u.max(set.critical_distance)),
                );
            }
        }
    }
    out
}
