//! cagecheck: every two-finger squeezing cage of a polygon or a polyhedron,
//! exactly, held against rigid-body physics.
//!
//! Two point (or round) fingers hold a rigid object; with their separation
//! kept at or below δ, can the object escape? Working in the object's frame,
//! the fingers move in the free space 𝕎 (the plane or space outside the
//! object) and a placement x = (a, b) is caged when no motion with
//! separation never above \[x\] = ‖a − b‖ brings the fingers together
//! (Pipattanasomporn & Sudsang's squeezing caging).
//!
//! The solver follows the paper's stages, the same in 2-D and 3-D:
//! [`scenario`] (TOML) → [`object`] (validated rings or a closed mesh,
//! grown by the finger radius) → [`decompose`] (the free space as convex
//! *cells* meeting in *portals*, behind the [`free_space::FreeSpace`] trait:
//! a triangulation in the plane, a partition by facet planes in space) →
//! [`graph`] (*nodes* are cell pairs, edges are portal crossings weighted by
//! their least separation) → [`critical`] (the bottleneck search from the
//! escapable diagonal nodes: every node's *critical distance*) → [`cage`]
//! (*cage sets*, logarithmic-time placement queries, *escape paths*).
//! [`solve`] runs it all and [`report`] renders the answer as JSON, SVG
//! (2-D) and OBJ (3-D). [`stretch`] answers the mirror problem on the same
//! free space: stretching cages (separation kept at least d), their
//! critical distances σ*, sets, queries and escape paths; with both, a
//! fixed formation of two fingers is caged exactly when it is a squeezing
//! or a stretching cage, and [`fixed`] finds a motion at the fixed
//! separation that frees an uncaged one.
//!
//! The graph, search, cage sets and queries never mention a dimension: they
//! are generic over [`free_space::FreeSpace`], which only geometry implements.
//!
//! With the `harness` feature (on by default) the answer is held against
//! physics: [`sim`] runs the object perturbed between two round fingers in
//! rapier (2-D or 3-D), [`compare`] classifies each trial against its
//! prediction, `validation` runs a whole scenario and writes it up, and
//! `record` makes recordings for the rerun viewer and Foxglove. Without it
//! the crate is the solver alone, with no physics or recording dependency:
//! the trial plan, the trial loop over [`sim::Engine`] and [`compare`] stay
//! (plain code, so a scenario's validation tables are checked in either
//! build), the engines go. The library does no I/O.

pub mod cage;
pub mod compare;
pub mod critical;
pub mod decompose;
pub mod fixed;
pub mod free_space;
pub mod geometry;
pub mod graph;
pub mod object;
pub mod polytope;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod solve;
pub mod stretch;
pub mod tally;
pub mod union_find;

#[cfg(feature = "harness")]
pub mod record;
#[cfg(feature = "harness")]
pub mod validation;
