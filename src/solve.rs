//! The whole pipeline, in either dimension: grow → decompose → graph →
//! critical distances → cage sets, with stage timings and, for round
//! fingers, the bracket from inner and outer approximations of the grown
//! object (docs/NOTES.md, note 8). With `simplify = K` a polyhedron is
//! replaced by nested inner and outer approximations of at most K
//! triangles ([`crate::object::simplify`]), feeding the same bracket
//! (note 12). Before the edge weights, the memory the rest of a solve will
//! take is estimated from the cells and portals ([`MemoryEstimate`]; a
//! polyhedron's decomposition is given up as soon as its merged cells are
//! over); over `memory_limit_gb` a polyhedron is solved on nested
//! approximations instead and a polygon is refused. A progress hook hears each stage start
//! and finish (the library draws nothing).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::cage::{CageMap, Placement};
use crate::critical::CriticalDistances;
use crate::decompose::plane::{DecomposeError, PlanarFreeSpace};
use crate::decompose::space::{SpatialDecomposeError, SpatialFreeSpace};
use crate::free_space::FreeSpace;
use crate::geometry::Aabb;
use crate::graph::Bucketed;
use crate::object::plane::{sides_for_tolerance, PolygonError, PolygonalObject};
use crate::object::simplify::{simplify, Simplification, SimplifyError, BOX_TRIANGLES};
use crate::object::space::{
    subdivisions_for_tolerance, GrownPolyhedron, MeshError, PolyhedralObject,
};
use crate::object::Fit;
use crate::stretch::StretchMap;
use crate::tally::{Count, Tally};

/// Solver options: the `[solver]` table of a scenario.
#[derive(Clone, Copy, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    /// Margin of the box around the object, as a fraction of the object's
    /// longest side. Any positive value gives the same critical distances.
    #[serde(default = "default_margin")]
    pub box_margin: f64,
    /// Chord tolerance of the arcs of the grown object, as a fraction of the
    /// object's longest side.
    #[serde(default = "default_tolerance")]
    pub chord_tolerance: f64,
    /// Polyhedra with round fingers: subdivisions of the icosahedron that
    /// stands in for the finger's ball (0 to 3); by default the least meeting
    /// `chord_tolerance`, at most 1.
    #[serde(default)]
    pub sphere_subdivisions: Option<u32>,
    /// Polyhedra: solve on nested approximations of at most this many
    /// triangles each instead of the object (the answer from the inner
    /// one, each cage set's bracket from the outer one); `None` solves the
    /// object itself.
    #[serde(default)]
    pub simplify: Option<usize>,
    /// The most memory a solve may take, in GB (10⁹ bytes), as
    /// [`MemoryEstimate`] predicts it once the free space is decomposed.
    /// Over it a polyhedron is solved on nested approximations of at most
    /// [`FALLBACK_TRIANGLES`] triangles (halved until the estimate fits), a
    /// polygon is refused.
    #[serde(default = "default_memory_limit")]
    pub memory_limit_gb: f64,
}

fn default_memory_limit() -> f64 {
    4.0
}

/// The triangles of each approximation a polyhedron over the memory limit
/// is first solved on.
pub const FALLBACK_TRIANGLES: usize = 4000;

/// The memory a solve will take after its decomposition, from the cells m
/// and portals P: every one of the P·m edges and m(m+1)/2 nodes costs a
/// fixed number of bytes over the squeezing and stretching passes.
///
/// The figures per edge and node are measured peaks rounded up, so the
/// estimate errs high: 104 bytes an edge and 35 a node fit the peak
/// resident memory of `cage solve` on a 4,000-vertex random star and on
/// the 1,002-triangle torus of the mesh corpus, and `tests/memory.rs`
/// checks that the estimate stays above the peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemoryEstimate {
    pub cells: usize,
    /// The portals counted: for a polyhedron refused during its
    /// decomposition, those between its merged cells before the gap
    /// bridging adds its own (so the estimate is then a lower bound).
    pub portals: usize,
    /// Estimated peak bytes.
    pub bytes: f64,
    /// The limit it was checked against, in bytes.
    pub limit: f64,
}

/// Bytes per edge in [`MemoryEstimate`].
const EDGE_BYTES: f64 = 120.0;
/// Bytes per node in [`MemoryEstimate`].
const NODE_BYTES: f64 = 40.0;
/// Bytes of everything else (the process, the object, the cells).
const BASE_BYTES: f64 = 32e6;

impl MemoryEstimate {
    /// The estimate for `cells` cells meeting in `portals` portals, against
    /// a limit of `limit` bytes.
    pub fn new(cells: usize, portals: usize, limit: f64) -> Self {
        let (m, p) = (cells as f64, portals as f64);
        MemoryEstimate {
            cells,
            portals,
            bytes: EDGE_BYTES * p * m + NODE_BYTES * m * (m + 1.0) / 2.0 + BASE_BYTES,
            limit,
        }
    }

    /// The estimate for a decomposed free space.
    pub fn of<const D: usize, F: FreeSpace<D>>(space: &F, limit: f64) -> Self {
        Self::new(space.cell_count(), space.portals().len(), limit)
    }

    /// Whether the estimate is over the limit.
    pub fn over(&self) -> bool {
        self.bytes > self.limit
    }
}

impl std::fmt::Display for MemoryEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let size = if self.bytes >= 1e9 {
            format!("{:.1} GB", self.bytes / 1e9)
        } else {
            format!("{:.0} MB", self.bytes / 1e6)
        };
        write!(
            f,
            "about {size} for {} cells and {} portals, over memory_limit_gb = {}",
            self.cells,
            self.portals,
            self.limit / 1e9
        )
    }
}

fn default_margin() -> f64 {
    0.5
}

fn default_tolerance() -> f64 {
    1e-4
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            box_margin: default_margin(),
            chord_tolerance: default_tolerance(),
            sphere_subdivisions: None,
            simplify: None,
            memory_limit_gb: default_memory_limit(),
        }
    }
}

impl SolverOptions {
    /// Checks every option's range.
    pub fn check(&self) -> Result<(), InvalidOption> {
        if !(self.box_margin.is_finite() && self.box_margin > 0.0) {
            return Err(InvalidOption {
                key: "box_margin",
                value: self.box_margin,
                why: "must be finite and greater than 0",
            });
        }
        if !(self.chord_tolerance.is_finite()
            && self.chord_tolerance > 0.0
            && self.chord_tolerance < 0.1)
        {
            return Err(InvalidOption {
                key: "chord_tolerance",
                value: self.chord_tolerance,
                why: "must lie in (0, 0.1)",
            });
        }
        if let Some(l) = self.sphere_subdivisions.filter(|&l| l > 3) {
            return Err(InvalidOption {
                key: "sphere_subdivisions",
                value: l as f64,
                why: "must be 0, 1, 2 or 3",
            });
        }
        if !(self.memory_limit_gb.is_finite() && self.memory_limit_gb > 0.0) {
            return Err(InvalidOption {
                key: "memory_limit_gb",
                value: self.memory_limit_gb,
                why: "must be finite and greater than 0",
            });
        }
        if let Some(k) = self.simplify.filter(|&k| k < BOX_TRIANGLES) {
            return Err(InvalidOption {
                key: "simplify",
                value: k as f64,
                why: "must be at least 12 (the triangles of one box)",
            });
        }
        Ok(())
    }
}

/// An option outside its range: its key, the value given, and why.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {why}")]
pub struct InvalidOption {
    pub key: &'static str,
    pub value: f64,
    pub why: &'static str,
}

/// Why a problem could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error(transparent)]
    Polygon(#[from] PolygonError),
    #[error(transparent)]
    Decompose(#[from] DecomposeError),
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    SpatialDecompose(#[from] SpatialDecomposeError),
    #[error(transparent)]
    Simplify(#[from] SimplifyError),
    /// The solve would take more memory than allowed (a polygon; a
    /// polyhedron falls back to simplification first).
    #[error("the exact solve would need {0}; raise memory_limit_gb if the machine has the memory")]
    OverMemory(MemoryEstimate),
    /// A polyhedron over the memory limit whose nested approximations
    /// could not be solved either.
    #[error("the exact solve would need {estimate}, and solving nested approximations instead failed: {source}; raise memory_limit_gb if the machine has the memory")]
    FallbackFailed {
        estimate: MemoryEstimate,
        source: Box<SolveError>,
    },
}

/// Wall-clock time of each stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Building the inner and outer approximations (`simplify`).
    pub simplify: Duration,
    /// Growing the object by the finger radius (both approximations).
    pub grow: Duration,
    /// The convex decomposition of the free space (with, when a polyhedron
    /// fell back to simplification for memory, the exact attempt).
    pub decompose: Duration,
    /// All edge weights δ_E, scattered into buckets of ascending weight.
    pub preprocess: Duration,
    /// The bottleneck search, with the buckets' sort that feeds it.
    pub search: Duration,
    /// Grouping nodes into cage sets.
    pub report: Duration,
    /// The stretching search and its sets.
    pub stretch: Duration,
}

impl Timings {
    /// Sum of the stages.
    pub fn total(&self) -> Duration {
        self.simplify
            + self.grow
            + self.decompose
            + self.preprocess
            + self.search
            + self.report
            + self.stretch
    }

    fn add(&mut self, o: &Timings) {
        self.simplify += o.simplify;
        self.grow += o.grow;
        self.decompose += o.decompose;
        self.preprocess += o.preprocess;
        self.search += o.search;
        self.report += o.report;
        self.stretch += o.stretch;
    }
}

/// A stage of the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Building the inner and outer approximations (`simplify`).
    Simplify,
    /// Growing the object by the finger radius.
    Grow,
    /// The convex decomposition of the free space; counts cells.
    Decompose,
    /// Every edge weight δ_E; counts edges.
    Graph,
    /// The bottleneck search, with the edges' sort beside it; counts edges.
    Search,
    /// Grouping nodes into cage sets; counts nodes.
    CageSets,
    /// The stretching search: σ* and the stretching sets (of the answer's
    /// free space only); counts nodes.
    Stretch,
}

impl Stage {
    /// The stage's name in words.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Simplify => "simplify",
            Stage::Grow => "grow",
            Stage::Decompose => "decompose",
            Stage::Graph => "edge weights",
            Stage::Search => "search",
            Stage::CageSets => "cage sets",
            Stage::Stretch => "stretching",
        }
    }

    /// What the stage's counts count (`None` for simplification and
    /// growth).
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Stage::Simplify | Stage::Grow => None,
            Stage::Decompose => Some("cells"),
            Stage::Graph | Stage::Search => Some("edges"),
            Stage::CageSets | Stage::Stretch => Some("nodes"),
        }
    }
}

/// Which grown object a stage works on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// The inner approximation: the answer (the only pass for point
    /// fingers on an object solved as it is).
    Answer,
    /// The outer approximation, for the bracket.
    Bracket,
}

/// A stage starting, running or finishing, as a progress hook hears it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// `work`: how many of the stage's unit it will handle, when known
    /// before it starts (edges for the graph and the search, nodes for the
    /// cage sets).
    Started {
        pass: Pass,
        stage: Stage,
        work: Option<usize>,
    },
    /// The work a stage has done so far, heard about four times a second
    /// while the decomposition (3-D partition leaves), the edge weights or
    /// the stretching search (nodes, then portal faces, then its sweep's
    /// edges) runs, after a first
    /// quarter second; never after the stage's `Finished`.
    Running {
        pass: Pass,
        stage: Stage,
        count: Count,
    },
    /// `count`: how many of its unit the stage handled (none for growth).
    Finished {
        pass: Pass,
        stage: Stage,
        elapsed: Duration,
        count: Option<usize>,
    },
}

/// A progress hook: called with one event at a time, in order (a stage's
/// `Running` events from a thread of their own, between its `Started` and
/// `Finished`).
pub type Hook<'a> = &'a (dyn Fn(Progress) + Sync);

/// How often a running stage's [`Tally`] is read.
const TALLY_PERIOD: Duration = Duration::from_millis(250);

/// Runs one stage between its two events.
fn stage<T>(
    hook: Hook,
    pass: Pass,
    stage: Stage,
    work: Option<usize>,
    run: impl FnOnce() -> T,
    count: impl FnOnce(&T) -> Option<usize>,
) -> (T, Duration) {
    counted_stage(hook, pass, stage, work, |_| run(), count, false)
}

/// [`stage`] for a stage that counts its work in a [`Tally`]: when
/// `watched`, a thread reads the tally every [`TALLY_PERIOD`] while `run`
/// works and tells `hook` of each new count above zero, and stops before
/// `Finished`.
fn counted_stage<T>(
    hook: Hook,
    pass: Pass,
    stage: Stage,
    work: Option<usize>,
    run: impl FnOnce(&Tally) -> T,
    count: impl FnOnce(&T) -> Option<usize>,
    watched: bool,
) -> (T, Duration) {
    hook(Progress::Started { pass, stage, work });
    let clock = Instant::now();
    let tally = Tally::default();
    let finished = AtomicBool::new(false);
    let out = std::thread::scope(|s| {
        let watch = || {
            let mut heard = None;
            loop {
                std::thread::park_timeout(TALLY_PERIOD);
                if finished.load(Ordering::Acquire) {
                    return;
                }
                if let Some(count) = tally.read() {
                    if count.done > 0 && heard != Some((count.unit, count.done)) {
                        heard = Some((count.unit, count.done));
                        hook(Progress::Running { pass, stage, count });
                    }
                }
            }
        };
        // Without a thread to spare, the stage runs unwatched.
        let watcher = watched
            .then(|| {
                std::thread::Builder::new()
                    .name("cagecheck-progress".into())
                    .spawn_scoped(s, watch)
                    .ok()
            })
            .flatten();
        let out = run(&tally);
        finished.store(true, Ordering::Release);
        if let Some(w) = watcher {
            w.thread().unpark();
            // A panic in the hook resurfaces here.
            if let Err(panic) = w.join() {
                std::panic::resume_unwind(panic);
            }
        }
        out
    });
    let elapsed = clock.elapsed();
    hook(Progress::Finished {
        pass,
        stage,
        elapsed,
        count: count(&out),
    });
    (out, elapsed)
}

/// Bounds on the exact critical distance of a cage set, for round fingers
/// or a simplified object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    /// The set's critical distance on the inner (smaller) object: the
    /// exact value is at least this.
    pub lower: f64,
    /// The largest critical distance, on the outer (larger) object, of the
    /// cage sets there whose tightest placement falls in this set; the exact
    /// value at those placements is at most this. `None` when no such set
    /// exists (the cage may close up in the larger object).
    pub upper: Option<f64>,
}

/// A solved problem in `D` dimensions.
pub struct Solution<const D: usize, O, F: FreeSpace<D>> {
    /// The object as given.
    pub object: O,
    /// The object the fingers' centres avoid: grown by the radius, inner
    /// approximation (the object itself for point fingers).
    pub grown: F::Obstacle,
    pub radius: f64,
    /// The answer on `grown`.
    pub map: CageMap<D, F>,
    /// The stretching answer on `grown`.
    pub stretch: StretchMap<D>,
    /// Per cage set of `map`, when the radius is positive or the object
    /// was simplified.
    pub brackets: Option<Vec<Bracket>>,
    /// Set when the object was simplified without being asked because its
    /// exact solve was over the memory limit: that solve's estimate.
    pub over_memory: Option<MemoryEstimate>,
    /// The inner and outer approximations the problem was solved on
    /// (`simplify = K`): `grown` and `map` are then on the inner one.
    pub simplification: Option<Simplification>,
    pub timings: Timings,
}

/// A solved polygon.
pub type PlanarSolution = Solution<2, PolygonalObject, PlanarFreeSpace>;

/// A solved polyhedron.
pub type SpatialSolution = Solution<3, PolyhedralObject, SpatialFreeSpace>;

/// Runs the stages from decomposition on, on a free space built by
/// `decompose`, telling `hook`; refuses (before the edge weights) a free
/// space whose solve [`MemoryEstimate`] puts over `limit` bytes with
/// `reserved` bytes already taken (by the answer, for the bracket's pass).
/// `decompose` is handed that test as a function of cells and portals, to
/// stop early where it can; a refusal by it is the refusal. Returns the
/// estimate too.
fn solve_space<const D: usize, F: FreeSpace<D>>(
    decompose: impl FnOnce(&dyn Fn(usize, usize) -> bool, &Tally) -> Result<F, SolveError>,
    pass: Pass,
    (reserved, limit): (f64, f64),
    hook: Hook,
) -> Result<(CageMap<D, F>, Timings, MemoryEstimate), SolveError> {
    let mut t = Timings::default();
    // A decomposition may stop early once its size is known to be over.
    let refused = std::cell::Cell::new(None);
    let fits = |cells, portals| {
        let mut estimate = MemoryEstimate::new(cells, portals, limit);
        estimate.bytes += reserved;
        let over = estimate.over();
        if over {
            refused.set(Some(estimate));
        }
        !over
    };
    let (space, elapsed) = counted_stage(
        hook,
        pass,
        Stage::Decompose,
        None,
        |tally| decompose(&fits, tally),
        |r| r.as_ref().ok().map(F::cell_count),
        D == 3,
    );
    t.decompose = elapsed;
    if let Some(estimate) = refused.get() {
        return Err(SolveError::OverMemory(estimate));
    }
    let space = space?;
    let mut estimate = MemoryEstimate::of(&space, limit);
    estimate.bytes += reserved;
    if estimate.over() {
        return Err(SolveError::OverMemory(estimate));
    }
    let edges = space.portals().len() * space.cell_count();
    let (graph, elapsed) = counted_stage(
        hook,
        pass,
        Stage::Graph,
        Some(edges),
        |tally| Bucketed::build_counted(&space, tally),
        |g| Some(g.edge_count()),
        true,
    );
    t.preprocess = elapsed;
    let edges = graph.edge_count();
    let ((graph, critical), elapsed) = stage(
        hook,
        pass,
        Stage::Search,
        Some(edges),
        || CriticalDistances::sort_and_search(&space, graph),
        |_| Some(edges),
    );
    t.search = elapsed;
    let nodes = graph.node_count();
    let (map, elapsed) = stage(
        hook,
        pass,
        Stage::CageSets,
        Some(nodes),
        || CageMap::new(space, graph, critical),
        |_| Some(nodes),
    );
    t.report = elapsed;
    Ok((map, t, estimate))
}

/// The pipeline from growth on, the same in both dimensions: grows the
/// object with the stand-in fitting the finger from inside (and, when
/// `bracketed`, from outside: `grow` then gives the outer approximation),
/// boxes the larger with `options.box_margin`, and solves both, matching
/// cage sets into brackets, telling `hook`.
#[allow(clippy::too_many_arguments)]
fn solve_grown<const D: usize, O: Clone, F: FreeSpace<D>>(
    object: &O,
    radius: f64,
    bracketed: bool,
    options: &SolverOptions,
    hook: Hook,
    grow: impl Fn(Fit) -> Result<F::Obstacle, SolveError>,
    bounds_of: impl Fn(&F::Obstacle) -> Aabb<D>,
    decompose: impl Fn(
        &F::Obstacle,
        Aabb<D>,
        &dyn Fn(usize, usize) -> bool,
        &Tally,
    ) -> Result<F, SolveError>,
) -> Result<Solution<D, O, F>, SolveError> {
    let (grown, mut grow_time) = stage(
        hook,
        Pass::Answer,
        Stage::Grow,
        None,
        || grow(Fit::Inscribed),
        |_| None,
    );
    let grown = grown?;
    let outer = if bracketed {
        let (outer, elapsed) = stage(
            hook,
            Pass::Bracket,
            Stage::Grow,
            None,
            || grow(Fit::Circumscribed),
            |_| None,
        );
        grow_time += elapsed;
        Some(outer?)
    } else {
        None
    };
    let reach = bounds_of(outer.as_ref().unwrap_or(&grown));
    let bounds = reach.expanded(options.box_margin * reach.longest_side());
    let limit = options.memory_limit_gb * 1e9;
    let (map, mut timings, answer) = solve_space(
        |fits, tally| decompose(&grown, bounds, fits, tally),
        Pass::Answer,
        (0.0, limit),
        hook,
    )?;
    timings.grow = grow_time;
    let nodes = map.graph().node_count();
    let (stretch, elapsed) = counted_stage(
        hook,
        Pass::Answer,
        Stage::Stretch,
        Some(nodes),
        |tally| StretchMap::new_counted(map.space(), tally),
        |_| Some(nodes),
        true,
    );
    timings.stretch = elapsed;
    let brackets = match outer {
        None => None,
        Some(outer) => {
            let (outer_map, t, _) = solve_space(
                |fits, tally| decompose(&outer, bounds, fits, tally),
                Pass::Bracket,
                (answer.bytes, limit),
                hook,
            )?;
            timings.add(&t);
            Some(brackets(&map, &outer_map))
        }
    };
    Ok(Solution {
        object: object.clone(),
        grown,
        radius,
        map,
        stretch,
        brackets,
        over_memory: None,
        simplification: None,
        timings,
    })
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
    solve_planar_with_progress(object, radius, options, &|_| {})
}

/// [`solve_planar`], telling `hook` as each stage starts and finishes.
pub fn solve_planar_with_progress(
    object: &PolygonalObject,
    radius: f64,
    options: &SolverOptions,
    hook: Hook,
) -> Result<PlanarSolution, SolveError> {
    if options.simplify.is_some() {
        return Err(SimplifyError::Polygon.into());
    }
    let size = object.bounds().longest_side();
    let sides = sides_for_tolerance(radius, options.chord_tolerance * size);
    solve_grown(
        object,
        radius,
        radius > 0.0,
        options,
        hook,
        |fit| Ok(object.grown(radius, sides, fit)?),
        PolygonalObject::bounds,
        |grown, bounds, _, _| Ok(PlanarFreeSpace::new(grown, bounds)?),
    )
}

/// Solves a polyhedral object for fingers of `radius`.
///
/// For `radius > 0` the finger's ball is replaced by a subdivided
/// icosahedron, once inscribed in the ball (the grown object is slightly too
/// small) and once circumscribed about it (slightly too large); the answer
/// is the inscribed one and the circumscribed one supplies each cage set's
/// [`Bracket`]. The subdivision level is `options.sphere_subdivisions`, or
/// else the least meeting the chord tolerance, at most 1.
///
/// With `options.simplify = Some(K)` the object is first replaced by its
/// inner and outer approximations of at most K triangles
/// ([`simplify`]): the answer is solved
/// on the inner one (grown by the inscribed ball), each cage set's bracket
/// comes from the outer one (grown by the circumscribed ball). Since inner
/// ⊆ object ⊆ outer, a placement free in the object that the answer calls
/// caged is caged (its δ* is at most the exact one), and the stretching
/// answer on the inner object is safe the same way: there σ* is at least
/// the exact one (note 12), so a placement it calls stretch-caged is.
/// A placement between the inner approximation and the object is not a
/// placement at all; the answer says nothing about it.
///
/// When the solve (without `simplify`) would take more than
/// `options.memory_limit_gb` ([`MemoryEstimate`]), the object is solved as
/// with `simplify = FALLBACK_TRIANGLES` instead, the budget halved until
/// the estimate fits, and [`Solution::over_memory`] holds the exact solve's
/// estimate.
pub fn solve_spatial(
    object: &PolyhedralObject,
    radius: f64,
    options: &SolverOptions,
) -> Result<SpatialSolution, SolveError> {
    solve_spatial_with_progress(object, radius, options, &|_| {})
}

/// [`solve_spatial`], telling `hook` as each stage starts and finishes.
pub fn solve_spatial_with_progress(
    object: &PolyhedralObject,
    radius: f64,
    options: &SolverOptions,
    hook: Hook,
) -> Result<SpatialSolution, SolveError> {
    let size = object.bounds().longest_side();
    let level = options
        .sphere_subdivisions
        .unwrap_or_else(|| subdivisions_for_tolerance(radius, options.chord_tolerance * size));
    let Some(budget) = options.simplify else {
        let clock = Instant::now();
        let exact = solve_grown(
            object,
            radius,
            radius > 0.0,
            options,
            hook,
            |fit| Ok(object.grown(radius, level, fit)?),
            GrownPolyhedron::bounds,
            |grown, bounds, fits, tally| {
                Ok(SpatialFreeSpace::within_counted(
                    grown, bounds, fits, tally,
                )?)
            },
        );
        let estimate = match exact {
            Err(SolveError::OverMemory(estimate)) => estimate,
            other => return other,
        };
        let attempt = clock.elapsed();
        let mut budget = FALLBACK_TRIANGLES;
        loop {
            match solve_simplified(object, radius, level, budget, options, hook) {
                Err(SolveError::OverMemory(_)) if budget / 2 >= BOX_TRIANGLES => budget /= 2,
                // Thin parts, on the first try: the least budget that has
                // an inside.
                Err(SolveError::Simplify(SimplifyError::EmptyInner { least, .. }))
                    if budget == FALLBACK_TRIANGLES && least > budget =>
                {
                    budget = least
                }
                Err(e) => {
                    return Err(SolveError::FallbackFailed {
                        estimate,
                        source: Box::new(e),
                    })
                }
                Ok(mut solution) => {
                    solution.over_memory = Some(estimate);
                    // The exact attempt's growth and decomposition.
                    solution.timings.decompose += attempt;
                    return Ok(solution);
                }
            }
        }
    };
    solve_simplified(object, radius, level, budget, options, hook)
}

/// Solves on the inner and outer approximations of at most `budget`
/// triangles each, the finger's ball subdivided `level` times.
fn solve_simplified(
    object: &PolyhedralObject,
    radius: f64,
    level: u32,
    budget: usize,
    options: &SolverOptions,
    hook: Hook,
) -> Result<SpatialSolution, SolveError> {
    let (simplified, elapsed) = stage(
        hook,
        Pass::Answer,
        Stage::Simplify,
        None,
        || simplify(object, budget),
        |_| None,
    );
    let simplified = simplified?;
    let (inner, outer) = (&simplified.inner.object, &simplified.outer.object);
    let mut solution = solve_grown(
        object,
        radius,
        true,
        options,
        hook,
        |fit| match fit {
            Fit::Inscribed => Ok(inner.grown(radius, level, fit)?),
            Fit::Circumscribed => Ok(outer.grown(radius, level, fit)?),
        },
        GrownPolyhedron::bounds,
        |grown, bounds, fits, tally| {
            Ok(SpatialFreeSpace::within_counted(
                grown, bounds, fits, tally,
            )?)
        },
    )?;
    solution.timings.simplify = elapsed;
    solution.simplification = Some(simplified);
    Ok(solution)
}

/// Matches each outer cage set to the inner set holding its tightest
/// placement (free in both objects, so both critical distances bound the
/// exact one there).
fn brackets<const D: usize, F: FreeSpace<D>>(
    inner: &CageMap<D, F>,
    outer: &CageMap<D, F>,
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
        let x: Placement<D> = set.tightest;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tally::Unit;
    use std::sync::Mutex;

    fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
        m.lock().unwrap_or_else(|e| e.into_inner())
    }

    #[test]
    fn a_running_stage_is_heard_between_its_start_and_finish() {
        let events = Mutex::new(Vec::new());
        let hook = |p: Progress| lock(&events).push(p);
        let heard = |done: usize| {
            lock(&events)
                .iter()
                .any(|p| matches!(p, Progress::Running { count, .. } if count.done == done))
        };
        let (out, _) = counted_stage(
            &hook,
            Pass::Bracket,
            Stage::Stretch,
            Some(10),
            |tally| {
                tally.start(Unit::Nodes, Some(10));
                // The watcher reads every quarter second: wait until it has.
                for done in [4, 10] {
                    tally.add(if done == 4 { 4 } else { 6 });
                    let deadline = Instant::now() + Duration::from_secs(60);
                    while !heard(done) {
                        assert!(Instant::now() < deadline, "count {done} never heard");
                        std::thread::sleep(Duration::from_millis(5));
                    }
                }
                "answer"
            },
            |_| Some(10),
            true,
        );
        assert_eq!(out, "answer");
        // Nothing is heard once the stage has finished.
        std::thread::sleep(3 * TALLY_PERIOD);
        let events = lock(&events).clone();
        assert!(matches!(
            events[0],
            Progress::Started {
                pass: Pass::Bracket,
                stage: Stage::Stretch,
                work: Some(10)
            }
        ));
        assert!(matches!(
            events.last(),
            Some(Progress::Finished {
                pass: Pass::Bracket,
                stage: Stage::Stretch,
                count: Some(10),
                ..
            })
        ));
        let running: Vec<(usize, Option<usize>, Unit)> = events[1..events.len() - 1]
            .iter()
            .map(|p| match *p {
                Progress::Running {
                    pass: Pass::Bracket,
                    stage: Stage::Stretch,
                    count,
                } => (count.done, count.of, count.unit),
                other => panic!("not a running event of the stage: {other:?}"),
            })
            .collect();
        // Each count once, in order.
        assert_eq!(
            running,
            vec![(4, Some(10), Unit::Nodes), (10, Some(10), Unit::Nodes)]
        );
    }

    #[test]
    fn an_unwatched_stage_is_heard_only_starting_and_finishing() {
        let events = Mutex::new(Vec::new());
        let hook = |p: Progress| lock(&events).push(p);
        counted_stage(
            &hook,
            Pass::Answer,
            Stage::Graph,
            None,
            |tally| {
                tally.start(Unit::Edges, None);
                tally.add(3);
                std::thread::sleep(3 * TALLY_PERIOD);
            },
            |_| None,
            false,
        );
        let events = lock(&events).clone();
        assert_eq!(events.len(), 2, "{events:?}");
    }
}
