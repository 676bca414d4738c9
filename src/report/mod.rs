//! Renderings of a solution: JSON for programs, SVG for people.

pub mod json;
pub mod svg;
