//! The spatial engine: rapier3d, the object as convex polyhedra.

use crate::sim::rapier::rapier_engine;

fn vector(p: [f64; 3]) -> rapier3d_f64::math::Vector {
    rapier3d_f64::math::Vector::new(p[0], p[1], p[2])
}

fn array(v: rapier3d_f64::math::Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A torque vector.
fn angular(t: [f64; 3]) -> rapier3d_f64::math::Vector {
    vector(t)
}

/// An angular velocity as a rotation vector.
fn angular_velocity(w: rapier3d_f64::math::Vector) -> [f64; 3] {
    array(w)
}

/// A rotation vector in the object's frame, in the world frame.
fn angular_to_world(pose: &rapier3d_f64::math::Pose, w: [f64; 3]) -> [f64; 3] {
    array(pose.rotation * vector(w))
}

/// A pose as a translation and a quaternion.
fn pose_parts(pose: &rapier3d_f64::math::Pose) -> ([f64; 3], [f64; 4]) {
    let (t, q) = (pose.translation, pose.rotation);
    ([t.x, t.y, t.z], [q.x, q.y, q.z, q.w])
}

/// Gravity of magnitude `g` along −z.
fn down(g: f64) -> rapier3d_f64::math::Vector {
    rapier3d_f64::math::Vector::new(0.0, 0.0, -g)
}

/// A convex polytope (its vertices) as a rapier shape.
fn piece_shape(points: &[[f64; 3]]) -> Option<rapier3d_f64::prelude::SharedShape> {
    let pts: Vec<rapier3d_f64::math::Vector> = points.iter().map(|&p| vector(p)).collect();
    rapier3d_f64::prelude::SharedShape::convex_hull(&pts)
}

rapier_engine!(rapier3d_f64, 3);
