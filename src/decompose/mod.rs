//! Convex decomposition of the free space (paper §IV, §V.A).
//!
//! [`plane`] decomposes the plane around a polygonal object (constrained
//! Delaunay triangulation and Hertel–Mehlhorn merging); [`space`] the space
//! around a polyhedral one (the free leaves of a
//! [`crate::polytope::partition`] of the box by facet planes, merged while
//! convex). Both hand their cells to the dimension-free
//! [`crate::free_space::CellTable`].

pub mod plane;
pub mod space;
