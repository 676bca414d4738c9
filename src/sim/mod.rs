//! Simulation: the object perturbed between two round fingers in rapier.
//!
//! One trial is one world: the object a dynamic body whose colliders are a
//! convex decomposition of the object itself, the fingers balls of the
//! finger radius. In `Fixed` mode the fingers are kinematic and never move;
//! in `Squeeze` mode they are dynamic, tied by a rope joint that keeps their
//! separation at or below its start, and pulled together. Random pushes
//! (forces and torques scaled to the object's mass and size, re-drawn at an
//! interval, partly biased along the solver's escape direction) act on the
//! object. In `Guided` mode the fingers squeeze as in `Squeeze`, and a
//! feedback controller drives the object along the solver's escape path
//! instead, the way a person would push it out; in `GuidedFixed` mode the
//! fingers are held as in `Fixed` and the controller follows a
//! fixed-separation escape path. A trial is deterministic in its seed.
//!
//! The trial loop is written once over [`Engine`] and [`World`];
//! [`plane`] and [`space`] implement them with rapier2d and rapier3d.

pub mod plan;
#[cfg(feature = "harness")]
pub mod plane;
#[cfg(feature = "harness")]
mod rapier;
mod search;
#[cfg(feature = "harness")]
pub mod space;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::cage::{EscapePath, Placement};
use crate::geometry::{distance, dot, lerp, Point};

/// How the fingers are held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Both fingers kinematic at the placement: separation fixed.
    Fixed,
    /// Fingers free but for a rope joint (separation at most its start) and
    /// a closing force: the paper's squeezing condition.
    Squeeze,
    /// Fingers as in `Squeeze`; the object driven along the solver's escape
    /// path by a feedback controller with bounded force and torque (the
    /// escape search), rather than by random pushes.
    Guided,
    /// Fingers as in `Fixed`; the object driven by the escape search along
    /// a fixed-separation escape path (`crate::fixed`).
    #[serde(rename = "guided_fixed")]
    GuidedFixed,
}

impl Mode {
    /// True when the fingers squeeze (`Squeeze` and `Guided`).
    pub fn squeezes(self) -> bool {
        matches!(self, Mode::Squeeze | Mode::Guided)
    }

    /// True when the fingers are held at their placement (`Fixed` and
    /// `GuidedFixed`).
    pub fn fixed(self) -> bool {
        matches!(self, Mode::Fixed | Mode::GuidedFixed)
    }

    /// True for the escape search's modes (`Guided` and `GuidedFixed`).
    pub fn searches(self) -> bool {
        matches!(self, Mode::Guided | Mode::GuidedFixed)
    }
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Mode::Fixed => "fixed",
            Mode::Squeeze => "squeeze",
            Mode::Guided => "guided",
            Mode::GuidedFixed => "guided_fixed",
        })
    }
}

/// Physical parameters of every trial (the scenario's `[physics]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsParams {
    /// Time step, s.
    pub timestep: f64,
    /// Simulated time of a trial, s.
    pub duration: f64,
    /// Velocity solver iterations per step.
    pub solver_iterations: usize,
    /// Density of the object (fingers in squeeze mode too).
    pub density: f64,
    /// Gravity, in object sizes per s², along −y (2-D) or −z (3-D).
    pub gravity: f64,
    /// Linear and angular damping of the object.
    pub damping: f64,
    /// Push strength: acceleration in object sizes per s².
    pub strength: f64,
    /// Time between re-drawn pushes, s.
    pub interval: f64,
    /// Share of each push along the escape direction (0: random only).
    pub bias: f64,
    /// Squeeze mode: closing force, in units of the object's mass × size / s²
    /// (each squeezing finger weighs half the object and is damped, as if
    /// held by a hand).
    pub closing: f64,
    /// Penetration (in finger radii) past which a trial is a physics failure.
    pub penetration_tolerance: f64,
    /// The engine's allowed linear error (contact slop), in object sizes.
    pub allowed_error: f64,
    /// The engine's contact prediction distance, in object sizes.
    pub prediction: f64,
    /// Steps between checks of escape and of finger penetration.
    pub check_every: usize,
    /// Finger radius to simulate (and solve with) when the scenario's
    /// fingers are points; by default 1% of the object's size.
    pub finger_radius: Option<f64>,
}

/// The most timesteps one trial may take.
const MAX_STEPS: f64 = 1e6;

impl Default for PhysicsParams {
    fn default() -> Self {
        PhysicsParams {
            timestep: 1.0 / 240.0,
            duration: 3.0,
            solver_iterations: 6,
            density: 1.0,
            gravity: 0.0,
            damping: 0.0,
            strength: 3.0,
            interval: 0.25,
            bias: 0.7,
            closing: 0.05,
            penetration_tolerance: 0.5,
            allowed_error: 2.5e-4,
            prediction: 5e-4,
            check_every: 4,
            finger_radius: None,
        }
    }
}

impl PhysicsParams {
    /// Checks ranges; the error names the key.
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let positive = [
            ("timestep", self.timestep),
            ("duration", self.duration),
            ("density", self.density),
            ("interval", self.interval),
            ("penetration_tolerance", self.penetration_tolerance),
            ("allowed_error", self.allowed_error),
            ("prediction", self.prediction),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((k, v, "must be finite and greater than 0"));
            }
        }
        for (k, v) in [
            ("gravity", self.gravity),
            ("damping", self.damping),
            ("strength", self.strength),
            ("closing", self.closing),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k, v, "must be finite and at least 0"));
            }
        }
        if !(0.0..=1.0).contains(&self.bias) {
            return Err(("bias", self.bias, "must lie in [0, 1]"));
        }
        if self.timestep > self.duration {
            return Err(("timestep", self.timestep, "must not exceed the duration"));
        }
        if self.duration / self.timestep > MAX_STEPS {
            return Err((
                "duration",
                self.duration,
                "must be at most 1,000,000 timesteps long",
            ));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 100 {
            return Err((
                "solver_iterations",
                self.solver_iterations as f64,
                "must lie in 1..=100",
            ));
        }
        if let Some(r) = self.finger_radius.filter(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(("finger_radius", r, "must be finite and greater than 0"));
        }
        if self.check_every == 0 {
            return Err(("check_every", 0.0, "must be at least 1"));
        }
        Ok(())
    }

    /// Number of steps of a trial.
    pub fn steps(&self) -> usize {
        (self.duration / self.timestep).round().max(1.0) as usize
    }
}

/// How a trial ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "lowercase")]
pub enum Outcome {
    /// Neither finger can touch the object any more, from `time` on.
    Escaped { time: f64 },
    /// Still held at the end.
    Held,
    /// A physics failure: a finger got inside the object or too deep.
    Invalid { time: f64, reason: String },
}

/// What one trial measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialResult {
    #[serde(flatten)]
    pub outcome: Outcome,
    /// Deepest finger penetration seen, in finger radii.
    pub max_penetration: f64,
    /// Steps simulated.
    pub steps: usize,
}

/// A simulated world for one trial.
pub trait World<const D: usize> {
    /// Sets the push on the object for the next step (world frame).
    fn push(&mut self, force: Point<D>, torque: [f64; 3]);
    /// Squeeze mode: pulls the fingers towards each other with `force`.
    fn close(&mut self, force: f64);
    /// Advances one step.
    fn step(&mut self);
    /// The finger centres in the object's frame.
    fn fingers_local(&self) -> [Point<D>; 2];
    /// A direction in the object's frame, turned into the world frame.
    fn to_world(&self, v: Point<D>) -> Point<D>;
    /// A rotation vector in the object's frame, turned into the world frame.
    fn to_world_angular(&self, w: [f64; 3]) -> [f64; 3];
    /// The object's centre of mass, its velocity and the object's angular
    /// velocity (world frame; 2-D: the angular velocity about z).
    fn object_velocity(&self) -> (Point<D>, Point<D>, [f64; 3]);
    /// Replay: moves the (kinematic) fingers to these object-frame points.
    fn place_fingers(&mut self, a: Point<D>, b: Point<D>);
    /// The object's pose in the world: translation and rotation quaternion
    /// `[x, y, z, w]` (2-D: in the z = 0 plane, about z).
    fn object_pose(&self) -> ([f64; 3], [f64; 4]);
    /// The finger centres in the world (2-D: z = 0).
    fn fingers_world(&self) -> [[f64; 3]; 2];
    /// Active contact points between the fingers and the object (world
    /// frame), with their penetration depth (negative when apart).
    fn contacts(&self) -> Vec<([f64; 3], f64)>;
}

/// A scenario's object in the engine, from which worlds are built.
pub trait Engine<const D: usize>: Sync {
    type World: World<D>;
    /// A world with the object at rest at its own frame and the fingers at
    /// `x`. `fixed_object` holds the object still (for replays).
    fn world(&self, x: &Placement<D>, mode: Mode, fixed_object: bool) -> Self::World;
    /// Mass of the object.
    fn mass(&self) -> f64;
    /// Longest side of the object's bounding box.
    fn size(&self) -> f64;
    /// Finger radius.
    fn radius(&self) -> f64;
    /// The object's bounding sphere (centre, radius) in its frame.
    fn bounding_sphere(&self) -> (Point<D>, f64);
    /// Distance from a point (object frame) to the object; 0 inside.
    fn distance(&self, p: Point<D>) -> f64;
}

/// One trial to run.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSpec<const D: usize> {
    pub placement: Placement<D>,
    pub mode: Mode,
    pub seed: u64,
}

/// How the object should move (in its own frame) for the fingers to follow
/// an escape path: a unit translation direction, the translation's length
/// and a rotation vector (the z component in 2-D), either possibly zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<const D: usize> {
    pub translation: Point<D>,
    pub length: f64,
    pub rotation: [f64; 3],
}

/// The solver's escape path from a placement of the fingers (object
/// frame) for a trial of a mode: the squeezing one, or a fixed-separation
/// one for `GuidedFixed`; `None` when there is none.
pub type Guide<'a, const D: usize> =
    &'a (dyn Fn(&Placement<D>, Mode) -> Option<EscapePath<D>> + Sync);

/// The cross product of 3-vectors.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `v` shortened to length at most `max`.
pub(crate) fn clamp_norm<const N: usize>(v: [f64; N], max: f64) -> [f64; N] {
    let l = dot(v, v).sqrt();
    if l > max && l > 0.0 {
        v.map(|c| c * max / l)
    } else {
        v
    }
}

pub(crate) fn random_unit<const D: usize>(rng: &mut ChaCha8Rng) -> Point<D> {
    loop {
        let v: Point<D> = std::array::from_fn(|_| rng.random::<f64>() * 2.0 - 1.0);
        let l = dot(v, v).sqrt();
        if l > 1e-3 && l <= 1.0 {
            return v.map(|c| c / l);
        }
    }
}

/// Runs one trial. Each push is re-drawn at the interval, a share `bias` of
/// it along the direction `guide` gives for the fingers' current placement
/// (the solver's escape path from there). Escape: both fingers outside the
/// object's bounding sphere grown by the finger radius and a margin of 2% of
/// the size. Invalid: a finger centre inside the object, or deeper than the
/// penetration tolerance.
pub fn run_trial<const D: usize, E: Engine<D>>(
    engine: &E,
    spec: &TrialSpec<D>,
    p: &PhysicsParams,
    guide: Guide<'_, D>,
) -> TrialResult {
    run_observed(engine, spec, p, guide, &mut |_, _, _| {})
}

/// [`run_trial`], calling `observe(time, world, push)` after every step
/// with the push (world frame) that acted during it: the same trial, step
/// for step, for recording.
pub fn run_observed<const D: usize, E: Engine<D>>(
    engine: &E,
    spec: &TrialSpec<D>,
    p: &PhysicsParams,
    guide: Guide<'_, D>,
    observe: &mut dyn FnMut(f64, &E::World, Point<D>),
) -> TrialResult {
    let mut world = engine.world(&spec.placement, spec.mode, false);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    // The escape search may take longer than a random-push trial: it ends
    // when the plan is done or the object is out.
    let steps = if spec.mode.searches() {
        search::DURATION * p.steps()
    } else {
        p.steps()
    };
    let redraw = ((p.interval / p.timestep).round() as usize).max(1);
    let (centre_local, sphere) = engine.bounding_sphere();
    let r = engine.radius();
    let out = sphere + r + 0.02 * engine.size();
    let (m, size) = (engine.mass(), engine.size());
    let mut force = [0.0; D];
    let mut torque = [0.0; 3];
    let mut deepest: f64 = 0.0;
    let mut search = spec
        .mode
        .searches()
        .then(|| search::EscapeSearch::new(guide(&spec.placement, spec.mode), &world, engine, p));
    for k in 0..steps {
        if let Some(search) = search.as_mut() {
            if k % redraw == 0 {
                search.redraw(&mut rng);
            }
            if k % search::EVERY == 0 {
                (force, torque) = search.push(&world);
            }
        } else if k % redraw == 0 {
            let random: Point<D> = random_unit(&mut rng);
            let [a, b] = world.fingers_local();
            let guided = (p.bias > 0.0)
                .then(|| {
                    guide(&Placement { a, b }, spec.mode).and_then(|path| escape_motion(&path))
                })
                .flatten();
            let scale = m * p.strength * size * (0.5 + 0.5 * rng.random::<f64>());
            let spin: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>() * 2.0 - 1.0);
            let (mut dir, mut turn) = (random, spin);
            if let Some(g) = guided {
                let t = world.to_world(g.translation);
                let w = world.to_world_angular(g.rotation);
                dir = std::array::from_fn(|i| (1.0 - p.bias) * random[i] + p.bias * t[i]);
                turn = std::array::from_fn(|i| (1.0 - p.bias) * spin[i] + p.bias * w[i]);
            }
            force = dir.map(|c| c * scale);
            torque = turn.map(|c| c * scale * size * 0.25);
        }
        world.push(force, torque);
        if spec.mode.squeezes() {
            let closing = if spec.mode == Mode::Guided {
                search::CLOSING
            } else {
                p.closing
            };
            world.close(closing * m * size);
        }
        world.step();
        observe((k + 1) as f64 * p.timestep, &world, force);
        if k % p.check_every == 0 || k + 1 == steps {
            let time = (k + 1) as f64 * p.timestep;
            let fingers = world.fingers_local();
            let mut outside = 0;
            for f in fingers {
                let d = engine.distance(f);
                if d == 0.0 {
                    return TrialResult {
                        outcome: Outcome::Invalid {
                            time,
                            reason: "a finger centre got inside the object".into(),
                        },
                        max_penetration: deepest.max(1.0),
                        steps: k + 1,
                    };
                }
                let pen = (r - d).max(0.0) / r;
                deepest = deepest.max(pen);
                if pen > p.penetration_tolerance {
                    return TrialResult {
                        outcome: Outcome::Invalid {
                            time,
                            reason: format!("a finger penetrated {pen:.3} radii"),
                        },
                        max_penetration: deepest,
                        steps: k + 1,
                    };
                }
                if distance(f, centre_local) > out {
                    outside += 1;
                }
            }
            if outside == 2 {
                return TrialResult {
                    outcome: Outcome::Escaped { time },
                    max_penetration: deepest,
                    steps: k + 1,
                };
            }
        }
    }
    TrialResult {
        outcome: Outcome::Held,
        max_penetration: deepest,
        steps,
    }
}

/// How the object must move (object frame) for the fingers to go from
/// placement `p` to `q`: the fingers' midpoint moving by Δ and their axis
/// turning by φ means the object moving by −Δ and turning by −φ. `None`
/// when `q` is `p`.
pub(crate) fn motion_between<const D: usize>(
    p: &Placement<D>,
    q: &Placement<D>,
) -> Option<Motion<D>> {
    let shift: Point<D> = std::array::from_fn(|i| -0.5 * ((q.a[i] - p.a[i]) + (q.b[i] - p.b[i])));
    let (u, v): (Point<D>, Point<D>) = (
        std::array::from_fn(|i| p.b[i] - p.a[i]),
        std::array::from_fn(|i| q.b[i] - q.a[i]),
    );
    let (lu, lv) = (dot(u, u).sqrt(), dot(v, v).sqrt());
    let mut rotation = [0.0; 3];
    if lu > 0.0 && lv > 0.0 {
        let (u3, v3) = (lift3(u.map(|c| c / lu)), lift3(v.map(|c| c / lv)));
        let c = cross(u3, v3);
        let sin = dot(c, c).sqrt();
        let angle = sin.atan2(dot(u3, v3));
        if sin > 1e-12 {
            rotation = c.map(|x| -x / sin * angle);
        }
    }
    let l = dot(shift, shift).sqrt();
    let translation = if l > 0.0 { shift.map(|c| c / l) } else { shift };
    (l > 1e-12 || rotation.iter().any(|c| c.abs() > 1e-12)).then_some(Motion {
        translation,
        length: l,
        rotation,
    })
}

/// How the object must move (object frame) for the fingers to follow the
/// first move of an escape path; `None` when the path does not move.
pub fn escape_motion<const D: usize>(path: &EscapePath<D>) -> Option<Motion<D>> {
    path.waypoints
        .windows(2)
        .find_map(|w| motion_between(&w[0], &w[1]))
}

/// A point of `D <= 3` dimensions in 3-D: planar points lie in z = 0.
pub fn lift3<const D: usize>(p: Point<D>) -> [f64; 3] {
    std::array::from_fn(|i| if i < D { p[i] } else { 0.0 })
}

/// Replays an escape path (a squeezing or a stretching one: its
/// waypoints): the object held still, the fingers driven along the
/// waypoints in steps of at most 5% of the finger radius. Returns the
/// deepest penetration into the object (in finger radii; 0 when the path
/// keeps clear, or has no waypoint).
pub fn replay<const D: usize, E: Engine<D>>(engine: &E, waypoints: &[Placement<D>]) -> f64 {
    let Some(&first) = waypoints.first() else {
        return 0.0;
    };
    let mut world = engine.world(&first, Mode::Fixed, true);
    let r = engine.radius();
    let mut deepest: f64 = 0.0;
    for w in waypoints.windows(2) {
        let len = distance(w[0].a, w[1].a).max(distance(w[0].b, w[1].b));
        let n = ((len / (0.05 * r)).ceil() as usize).clamp(1, 2_000);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let (a, b) = (lerp(w[0].a, w[1].a, t), lerp(w[0].b, w[1].b, t));
            world.place_fingers(a, b);
            world.step();
            for f in world.fingers_local() {
                deepest = deepest.max((r - engine.distance(f)).max(0.0) / r);
            }
        }
    }
    deepest
}
