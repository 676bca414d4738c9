//! Convex decomposition of the free space (paper §IV, §V.A).
//!
//! [`plane`] decomposes the plane around a polygonal object.

pub mod plane;
