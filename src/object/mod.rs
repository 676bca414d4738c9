//! The object, validated and grown by the finger radius.
//!
//! [`plane`] holds polygonal objects (rings); [`space`] holds polyhedral
//! objects (closed meshes), read from OBJ, OFF and STL by [`mesh_format`].

pub mod mesh_format;
pub mod plane;
pub mod space;
