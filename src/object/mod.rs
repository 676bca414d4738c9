//! The object, validated and grown by the finger radius.
//!
//! [`plane`] holds polygonal objects (rings); [`space`] holds polyhedral
//! objects (closed meshes, or meshes [`repair`]ed into the solid their
//! winding number bounds), read from OBJ, OFF and STL by [`mesh_format`].
//! Both grow by a polygonal (polyhedral) stand-in for the finger's disc
//! (ball) that [`Fit`]s it from inside or outside. [`simplify`] gives a
//! polyhedron's nested inner and outer approximations of few triangles.

mod crossings;
pub mod mesh_format;
pub mod plane;
pub mod repair;
pub mod simplify;
pub mod space;

use plane::PolygonalObject;
use space::PolyhedralObject;

/// A validated object of either dimension.
#[derive(Clone, Debug)]
pub enum Object {
    /// Rings in the plane.
    Planar(PolygonalObject),
    /// A polyhedron, with notes on what was repaired (such as a flipped
    /// orientation, or the repairs of a triangle soup).
    Spatial(Box<PolyhedralObject>, Vec<String>),
}

impl Object {
    /// The dimension, 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            Object::Planar(_) => 2,
            Object::Spatial(..) => 3,
        }
    }

    /// The longest side of the object's bounding box: the size that
    /// relative tolerances and defaults refer to.
    pub fn size(&self) -> f64 {
        match self {
            Object::Planar(o) => o.bounds().longest_side(),
            Object::Spatial(o, _) => o.bounds().longest_side(),
        }
    }
}

/// How the polygon (polyhedron) standing in for the finger's disc (ball)
/// fits it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fit {
    /// Vertices on the circle (sphere): the grown object is slightly too
    /// small.
    Inscribed,
    /// Edges (faces) tangent to the circle (sphere): the grown object is
    /// slightly too large.
    Circumscribed,
}
