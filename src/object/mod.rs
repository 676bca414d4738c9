//! The object, validated and grown by the finger radius.
//!
//! [`plane`] holds polygonal objects (rings); [`space`] holds polyhedral
//! objects (closed meshes), read from OBJ, OFF and STL by [`mesh_format`].
//! Both grow by a polygonal (polyhedral) stand-in for the finger's disc
//! (ball) that [`Fit`]s it from inside or outside.

pub mod mesh_format;
pub mod plane;
pub mod space;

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
