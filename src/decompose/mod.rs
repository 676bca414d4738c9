//! Convex decomposition of the free space (paper §IV, §V.A).
//!
//! [`plane`] decomposes the plane around a polygonal object (constrained
//! Delaunay triangulation and Hertel–Mehlhorn merging); [`space`] the space
//! around a polyhedral one (the free leaves of an [`partition`] of the box
//! by facet planes, merged while convex), with [`polytope`] the
//! convex-polytope geometry it rests on (its closest pairs bounded by a
//! slab across a GJK direction, `gjk`). Both hand their cells to the
//! dimension-free [`crate::free_space::CellTable`].

mod gjk;
pub mod partition;
pub mod plane;
pub mod polytope;
pub mod space;
