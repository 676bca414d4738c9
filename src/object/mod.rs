//! The object, validated and grown by the finger radius.
//!
//! [`plane`] holds polygonal objects (rings).

pub mod plane;
