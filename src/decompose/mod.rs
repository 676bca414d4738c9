//! Convex decomposition of the free space (paper §IV, §V.A).
//!
//! [`plane`] decomposes the plane around a polygonal object (constrained
//! Delaunay triangulation and Hertel–Mehlhorn merging); [`space`] the space
//! around a polyhedral one (a binary space partition by the facet planes and
//! greedy convex merging), with [`polytope`] the convex-polytope geometry it
//! rests on.

pub mod plane;
pub mod polytope;
pub mod space;
