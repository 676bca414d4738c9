//! The planar engine: rapier2d, the object as convex polygons.

use crate::sim::rapier::rapier_engine;

fn vector(p: [f64; 2]) -> rapier2d_f64::math::Vector {
    rapier2d_f64::math::Vector::new(p[0], p[1])
}

fn array(v: rapier2d_f64::math::Vector) -> [f64; 2] {
    [v.x, v.y]
}

/// A torque about the plane's normal.
fn angular(t: [f64; 3]) -> f64 {
    t[2]
}

/// An angular velocity about the plane's normal as a rotation vector.
fn angular_velocity(w: f64) -> [f64; 3] {
    [0.0, 0.0, w]
}

/// Rotation vectors about the plane's normal are the same in every frame.
fn angular_to_world(_: &rapier2d_f64::math::Pose, w: [f64; 3]) -> [f64; 3] {
    w
}

/// A planar pose as a translation and a quaternion about z.
fn pose_parts(pose: &rapier2d_f64::math::Pose) -> ([f64; 3], [f64; 4]) {
    let half = pose.rotation.angle() / 2.0;
    (
        [pose.translation.x, pose.translation.y, 0.0],
        [0.0, 0.0, half.sin(), half.cos()],
    )
}

/// Gravity of magnitude `g` along −y.
fn down(g: f64) -> rapier2d_f64::math::Vector {
    rapier2d_f64::math::Vector::new(0.0, -g)
}

/// A convex polygon (counter-clockwise) as a rapier shape.
fn piece_shape(points: &[[f64; 2]]) -> Option<rapier2d_f64::prelude::SharedShape> {
    rapier2d_f64::prelude::SharedShape::convex_polyline(points.iter().map(|&p| vector(p)).collect())
}

rapier_engine!(rapier2d_f64, 2);
