//! The escape search (`Mode::Guided` and `Mode::GuidedFixed`): the object
//! pushed out along the solver's escape path (the squeezing one, or a
//! fixed-separation one for fixed fingers) the way a person would, rather
//! than at random.
//!
//! The search plans once, from the trial's placement, and follows the plan
//! by pure pursuit: its progress is the point of the path (a polyline of
//! placements in the object's frame) nearest the fingers, never moving
//! back, and its target the point a look-ahead further on. The rigid motion
//! that takes the fingers from where they are to the target ([`motion_between`])
//! sets the object's wanted velocity relative to the fingers, whose
//! midpoint the object's pushes carry along; a velocity controller turns it
//! into a force and a torque within the random pushes' bounds. Once the
//! plan is done (its end reached, or the fingers touching each other, or
//! both out of the object's bounding sphere) the object is driven away from
//! the fingers. In `Guided` mode the fingers squeeze as in `Squeeze`,
//! harder ([`CLOSING`]), so that they close in the time a push takes; in
//! `GuidedFixed` mode they stay where they are.

use rand_chacha::ChaCha8Rng;

use super::{clamp_norm, cross, lift3, motion_between, random_unit, Engine, PhysicsParams, World};
use crate::cage::{EscapePath, Placement};
use crate::geometry::{distance, dot, lerp, Point};

/// Steps between updates of the controller.
pub const EVERY: usize = 2;
/// The closing force of the fingers, in units of the object's mass × size /
/// s² (the random-push trials use the scenario's `closing`).
pub const CLOSING: f64 = 0.5;
/// A search trial lasts this many times a random-push trial.
pub const DURATION: usize = 3;
/// The object's speed towards the target (object sizes per s) and its
/// turning rate (rad/s).
const SPEED: f64 = 2.0;
const TURN: f64 = std::f64::consts::PI;
/// The velocity controller's gain, 1/s.
const GAIN: f64 = 20.0;
/// The look-ahead along the plan, in object sizes.
const LOOK_AHEAD: f64 = 0.05;
/// The share of the strongest push added at random (re-drawn at the
/// scenario's interval), so that the trials of one placement differ.
const RANDOM: f64 = 0.1;
/// The smoothing of the fingers' midpoint velocity per update (contacts
/// make the fingers jitter).
const SMOOTHING: f64 = 0.2;

/// The distance between placements: the larger of the fingers' moves.
fn placement_gap<const D: usize>(p: &Placement<D>, q: &Placement<D>) -> f64 {
    distance(p.a, q.a).max(distance(p.b, q.b))
}

/// The arc length of an escape path, measured by [`placement_gap`].
fn path_length<const D: usize>(path: &EscapePath<D>) -> f64 {
    path.waypoints
        .windows(2)
        .map(|w| placement_gap(&w[0], &w[1]))
        .sum()
}

/// The placement at arc length `s` along an escape path, clamped to its
/// ends.
fn path_point<const D: usize>(path: &EscapePath<D>, s: f64) -> Placement<D> {
    let w = &path.waypoints;
    let mut left = s.max(0.0);
    for pair in w.windows(2) {
        let l = placement_gap(&pair[0], &pair[1]);
        if left <= l && l > 0.0 {
            let t = left / l;
            return Placement {
                a: lerp(pair[0].a, pair[1].a, t),
                b: lerp(pair[0].b, pair[1].b, t),
            };
        }
        left -= l;
    }
    w[w.len() - 1]
}

/// The arc length in `[from, from + window]` (sampled) whose point of the
/// path is nearest `x`.
fn path_progress<const D: usize>(
    path: &EscapePath<D>,
    x: &Placement<D>,
    from: f64,
    window: f64,
) -> f64 {
    const SAMPLES: usize = 64;
    let (mut best, mut best_gap) = (from, f64::INFINITY);
    for k in 0..=SAMPLES {
        let s = from + window * k as f64 / SAMPLES as f64;
        let g = placement_gap(&path_point(path, s), x);
        if g < best_gap {
            (best, best_gap) = (s, g);
        }
    }
    best
}

/// One search trial's controller.
pub struct EscapeSearch<const D: usize> {
    plan: Option<EscapePath<D>>,
    /// Arc length followed so far.
    progress: f64,
    done: bool,
    last_midpoint: Point<D>,
    midpoint_velocity: Point<D>,
    jitter: Point<D>,
    size: f64,
    mass: f64,
    radius: f64,
    timestep: f64,
    sphere: (Point<D>, f64),
    force_max: f64,
}

fn midpoint<const D: usize>(w: &impl World<D>) -> Point<D> {
    let [a, b] = w.fingers_world();
    std::array::from_fn(|i| 0.5 * (a[i] + b[i]))
}

impl<const D: usize> EscapeSearch<D> {
    /// A search following `plan` (the solver's escape path from the trial's
    /// placement; `None`: straight away from the fingers) in `world`.
    pub fn new<E: Engine<D>>(
        plan: Option<EscapePath<D>>,
        world: &E::World,
        engine: &E,
        p: &PhysicsParams,
    ) -> Self {
        let (mass, size) = (engine.mass(), engine.size());
        EscapeSearch {
            plan,
            progress: 0.0,
            done: false,
            last_midpoint: midpoint(world),
            midpoint_velocity: [0.0; D],
            jitter: [0.0; D],
            size,
            mass,
            radius: engine.radius(),
            timestep: p.timestep,
            sphere: engine.bounding_sphere(),
            force_max: mass * p.strength * size,
        }
    }

    /// Draws the random share of the push anew.
    pub fn redraw(&mut self, rng: &mut ChaCha8Rng) {
        self.jitter = random_unit::<D>(rng).map(|c| c * RANDOM * self.force_max);
    }

    /// The target placement, `None` once the plan is done.
    fn target(&mut self, here: &Placement<D>) -> Option<Placement<D>> {
        let (centre, radius) = self.sphere;
        let outside = [here.a, here.b]
            .iter()
            .all(|&f| distance(f, centre) > radius);
        let path = self.plan.as_ref()?;
        if self.done || outside {
            self.done = true;
            return None;
        }
        let look = LOOK_AHEAD * self.size;
        self.progress = path_progress(path, here, self.progress, 4.0 * look);
        let last = &path.waypoints[path.waypoints.len() - 1];
        // The plan ends with the fingers together: once they touch, only the
        // object's leaving is left, whatever the remaining waypoints say.
        self.done = (self.progress + look >= path_length(path)
            && placement_gap(here, last) <= look)
            || distance(here.a, here.b) <= 2.5 * self.radius;
        (!self.done).then(|| path_point(path, self.progress + look))
    }

    /// The force and torque on the object (world frame) for the next
    /// [`EVERY`] steps; within the random pushes' bounds.
    pub fn push(&mut self, world: &impl World<D>) -> (Point<D>, [f64; 3]) {
        let [a, b] = world.fingers_local();
        let here = Placement { a, b };
        let mid = midpoint(world);
        let dt = EVERY as f64 * self.timestep;
        let raw: Point<D> = std::array::from_fn(|i| (mid[i] - self.last_midpoint[i]) / dt);
        self.midpoint_velocity = std::array::from_fn(|i| {
            self.midpoint_velocity[i] + SMOOTHING * (raw[i] - self.midpoint_velocity[i])
        });
        self.last_midpoint = mid;
        let (com, v, w) = world.object_velocity();
        // Relative to the fingers, which the object carries along.
        let (mut v_want, mut w_want) = (self.midpoint_velocity, [0.0; 3]);
        let speed = SPEED * self.size;
        match self.target(&here).and_then(|q| motion_between(&here, &q)) {
            Some(g) => {
                let angle = dot(g.rotation, g.rotation).sqrt();
                let duration = (g.length / speed).max(angle / TURN).max(self.timestep);
                // The object turns about the fingers' midpoint while it
                // shifts: its centre of mass moves by both.
                let t = world.to_world(g.translation);
                w_want = world.to_world_angular(g.rotation).map(|c| c / duration);
                let arm: Point<D> = std::array::from_fn(|i| com[i] - mid[i]);
                let swing = cross(w_want, lift3(arm));
                v_want = std::array::from_fn(|i| v_want[i] + t[i] * g.length / duration + swing[i]);
            }
            None => {
                let centre = self.sphere.0;
                let away: Point<D> = std::array::from_fn(|i| centre[i] - 0.5 * (a[i] + b[i]));
                let l = dot(away, away).sqrt();
                if l > 0.0 {
                    let t = world.to_world(away.map(|c| c / l));
                    v_want = std::array::from_fn(|i| v_want[i] + t[i] * speed);
                }
            }
        }
        let inertia = self.mass * self.size * self.size / 12.0;
        let force = clamp_norm(
            std::array::from_fn(|i| self.mass * GAIN * (v_want[i] - v[i]) + self.jitter[i]),
            self.force_max,
        );
        let torque = clamp_norm(
            std::array::from_fn(|i| inertia * GAIN * (w_want[i] - w[i])),
            self.force_max * self.size * 0.25,
        );
        (force, torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(points: &[([f64; 2], [f64; 2])]) -> EscapePath<2> {
        EscapePath {
            waypoints: points.iter().map(|&(a, b)| Placement { a, b }).collect(),
            max_separation: 0.0,
        }
    }

    #[test]
    fn arc_length_follows_the_larger_finger_move() {
        // First segment: a moves 3, b moves 4 (arc 4); second: a moves 1.
        let p = path(&[
            ([0.0, 0.0], [0.0, 1.0]),
            ([3.0, 0.0], [0.0, 5.0]),
            ([3.0, 1.0], [0.0, 5.0]),
        ]);
        assert_eq!(path_length(&p), 5.0);
        let half = path_point(&p, 2.0);
        assert_eq!((half.a, half.b), ([1.5, 0.0], [0.0, 3.0]));
        assert_eq!(path_point(&p, 4.5).a, [3.0, 0.5]);
        // Clamped at both ends.
        assert_eq!(path_point(&p, -1.0).a, [0.0, 0.0]);
        assert_eq!(path_point(&p, 9.0).a, [3.0, 1.0]);
    }

    #[test]
    fn progress_never_goes_back_and_finds_the_nearest_point() {
        let p = path(&[([0.0, 0.0], [0.0, 1.0]), ([4.0, 0.0], [4.0, 1.0])]);
        let x = Placement {
            a: [2.0, 0.1],
            b: [2.0, 1.1],
        };
        let s = path_progress(&p, &x, 0.0, 4.0);
        assert!((s - 2.0).abs() < 4.0 / 64.0 + 1e-12, "{s}");
        // From beyond the nearest point, progress stays where it was.
        assert_eq!(path_progress(&p, &x, 3.0, 1.0), 3.0);
    }
}
