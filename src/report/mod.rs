//! Renderings of a solution: JSON for programs, SVG (2-D) and OBJ (3-D)
//! for people.

pub mod json;
pub mod obj;
pub mod svg;
