//! The scenario file: a TOML description of the object, the fingers and the
//! solver options.
//!
//! ```toml
//! name = "I-beam"                 # optional, for reports
//! description = "..."             # optional
//!
//! [object]
//! # exactly one of:
//! polygon = [[0, 0], [4, 0], [4, 1], [0, 1]]        # one simple ring
//! # polygons = [[[...], ...], [[...], ...]]         # several rings, even-odd nesting
//! # mesh = "meshes/part.obj"                        # OBJ, STL or OFF, relative to this file
//! # mesh = ["hull-0.obj", "hull-1.stl"]             # several files: one rigid object
//! # vertices = [[x, y, z], ...] with faces = [[0, 1, 2], ...]   # an inline mesh
//! strict = false                  # meshes: true refuses any mesh that needs repair
//!
//! [fingers]
//! radius = 0.0                    # finger radius r >= 0 (0: point fingers)
//!
//! [solver]
//! box_margin = 0.5                # box = object bounds + this × longest side, each way
//! chord_tolerance = 1e-4          # arc approximation error / object size (r > 0)
//! sphere_subdivisions = 1         # polyhedra, r > 0: icosphere level of the ball (0-3)
//! simplify = 2000                 # polyhedra: solve nested approximations of <= this many triangles
//! ```
//!
//! Unknown keys and wrong types are rejected with the key's line and column.

use serde::Deserialize;

use crate::geometry::Point;
use crate::object::mesh_format::{parse_by_extension, FormatError, RawMesh};
use crate::object::plane::{PolygonError, PolygonalObject};
use crate::object::space::{MeshError, PolyhedralObject};
use crate::object::Object;
use crate::solve::{InvalidOption, SolverOptions};

/// What is wrong with a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0}")]
    Toml(String),
    #[error("[object]: give exactly one of `polygon`, `polygons`, `mesh`, or `vertices` with `faces` (found {0})")]
    ObjectKeys(String),
    #[error("[object].{key}: {source}")]
    Polygon {
        key: &'static str,
        source: PolygonError,
    },
    #[error("[object].mesh = {path:?}: cannot read: {why}")]
    MeshFile { path: String, why: String },
    #[error("[object].mesh = {path:?}: {source}")]
    MeshFormat { path: String, source: FormatError },
    #[error("[object].{key}: {source}")]
    Mesh { key: String, source: Box<MeshError> },
    #[error("[object].{key}: {source} (strict; without it: {})", defects.join("; "))]
    Strict {
        key: String,
        source: Box<MeshError>,
        defects: Vec<String>,
    },
    #[error("[fingers].radius = {0}: the radius must be finite and at least 0")]
    Radius(f64),
    #[error("[physics].{key} = {value}: {why}")]
    Physics {
        key: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error(transparent)]
    Trials(#[from] crate::sim::plan::PlanError),
    #[error("[expect].max_invalid_share = {0}: must lie in [0, 1]")]
    InvalidShare(f64),
    #[error("[solver].{0}")]
    Solver(#[from] InvalidOption),
}

/// A parsed scenario.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    pub object: ObjectSpec,
    #[serde(default)]
    pub fingers: Fingers,
    #[serde(default)]
    pub solver: SolverOptions,
    #[serde(default)]
    pub physics: crate::sim::PhysicsParams,
    #[serde(default)]
    pub trials: crate::sim::plan::TrialOptions,
    #[serde(default)]
    pub expect: crate::compare::Expectations,
}

/// The `[object]` table as written.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    pub polygon: Option<Vec<Coords<2>>>,
    pub polygons: Option<Vec<Vec<Coords<2>>>>,
    pub mesh: Option<MeshFiles>,
    pub vertices: Option<Vec<Coords<3>>>,
    pub faces: Option<Vec<Vec<usize>>>,
    /// Meshes: refuse any mesh that needs repair
    /// ([`PolyhedralObject::new`]) instead of repairing it
    /// ([`PolyhedralObject::repaired`]).
    #[serde(default)]
    pub strict: bool,
}

/// `mesh = "file"` or `mesh = ["file", ...]`: the files of one rigid object
/// (a convex decomposition written part by part, say).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "a mesh file name, or a list of file names")]
pub enum MeshFiles {
    One(String),
    Many(Vec<String>),
}

impl MeshFiles {
    /// The file names, in order.
    pub fn paths(&self) -> Vec<&str> {
        match self {
            MeshFiles::One(p) => vec![p.as_str()],
            MeshFiles::Many(ps) => ps.iter().map(String::as_str).collect(),
        }
    }
}

/// A point written as an array of exactly `D` numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coords<const D: usize>(pub Point<D>);

impl<'de, const D: usize> Deserialize<'de> for Coords<D> {
    fn deserialize<De: serde::Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        struct Visit<const D: usize>;
        impl<'de, const D: usize> serde::de::Visitor<'de> for Visit<D> {
            type Value = Coords<D>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a point of {D} numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Coords<D>, A::Error> {
                let mut p = [0.0; D];
                for (i, c) in p.iter_mut().enumerate() {
                    *c = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                let mut extra = 0;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    extra += 1;
                }
                if extra > 0 {
                    return Err(serde::de::Error::invalid_length(D + extra, &self));
                }
                Ok(Coords(p))
            }
        }
        de.deserialize_seq(Visit::<D>)
    }
}

fn points<const D: usize>(c: &[Coords<D>]) -> Vec<Point<D>> {
    c.iter().map(|c| c.0).collect()
}

/// The `[fingers]` table.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fingers {
    #[serde(default)]
    pub radius: f64,
}

impl Scenario {
    /// Parses and checks a scenario. Errors name the key (and for syntax and
    /// type errors the line) at fault. The object itself is checked by
    /// [`Scenario::object`].
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        let mut s: Scenario =
            toml::from_str(text).map_err(|e| ScenarioError::Toml(e.to_string()))?;
        if s.fingers.radius == 0.0 {
            s.fingers.radius = 0.0; // -0 is 0
        }
        if !(s.fingers.radius.is_finite() && s.fingers.radius >= 0.0) {
            return Err(ScenarioError::Radius(s.fingers.radius));
        }
        s.solver.check()?;
        s.physics
            .check()
            .map_err(|(key, value, why)| ScenarioError::Physics { key, value, why })?;
        s.trials.check()?;
        s.trials
            .check_explicit(if s.is_spatial() { 3 } else { 2 })?;
        if !(0.0..=1.0).contains(&s.expect.max_invalid_share) {
            return Err(ScenarioError::InvalidShare(s.expect.max_invalid_share));
        }
        s.object_keys()?;
        Ok(s)
    }

    fn object_keys(&self) -> Result<(), ScenarioError> {
        let o = &self.object;
        let given: Vec<&str> = [
            ("polygon", o.polygon.is_some()),
            ("polygons", o.polygons.is_some()),
            ("mesh", o.mesh.is_some()),
            ("vertices", o.vertices.is_some()),
            ("faces", o.faces.is_some()),
        ]
        .iter()
        .filter(|k| k.1)
        .map(|k| k.0)
        .collect();
        let ok = matches!(
            given.as_slice(),
            ["polygon"] | ["polygons"] | ["mesh"] | ["vertices", "faces"]
        );
        if ok {
            Ok(())
        } else if given.is_empty() {
            Err(ScenarioError::ObjectKeys("none".into()))
        } else {
            Err(ScenarioError::ObjectKeys(given.join(", ")))
        }
    }

    /// The validation settings this scenario asks for (all shards).
    #[cfg(feature = "harness")]
    pub fn validation_settings(&self) -> crate::validation::Settings {
        crate::validation::Settings {
            radius: self.fingers.radius,
            solver: self.solver,
            physics: self.physics,
            trials: self.trials.clone(),
            expect: self.expect,
            shard: None,
        }
    }

    /// True when the object is a polyhedron.
    pub fn is_spatial(&self) -> bool {
        self.object.mesh.is_some() || self.object.vertices.is_some()
    }

    /// The validated object. `read` loads each file named by `mesh` (the
    /// caller resolves it against the scenario's folder), so the library
    /// does no I/O. Several files are read in order into one mesh: faces
    /// and vertices are numbered through them, as if in one file. A mesh is
    /// repaired ([`PolyhedralObject::repaired`]) unless `[object].strict`
    /// is set, when any defect refuses it ([`PolyhedralObject::new`]).
    pub fn object(
        &self,
        mut read: impl FnMut(&str) -> Result<Vec<u8>, String>,
    ) -> Result<Object, ScenarioError> {
        let o = &self.object;
        if let Some(ring) = &o.polygon {
            return PolygonalObject::new(&[points(ring)])
                .map(Object::Planar)
                .map_err(|source| ScenarioError::Polygon {
                    key: "polygon",
                    source,
                });
        }
        if let Some(rings) = &o.polygons {
            let rings: Vec<Vec<Point<2>>> = rings.iter().map(|r| points(r)).collect();
            return PolygonalObject::new(&rings)
                .map(Object::Planar)
                .map_err(|source| ScenarioError::Polygon {
                    key: "polygons",
                    source,
                });
        }
        let (raw, key) = if let Some(files) = &o.mesh {
            let mut raw = RawMesh::default();
            for path in files.paths() {
                let bytes = read(path).map_err(|why| ScenarioError::MeshFile {
                    path: path.to_string(),
                    why,
                })?;
                let part = parse_by_extension(path, &bytes).map_err(|source| {
                    ScenarioError::MeshFormat {
                        path: path.to_string(),
                        source,
                    }
                })?;
                let base = raw.vertices.len();
                raw.vertices.extend(part.vertices);
                raw.faces.extend(
                    part.faces
                        .into_iter()
                        .map(|f| f.into_iter().map(|v| v + base).collect()),
                );
            }
            let key = match files {
                MeshFiles::One(p) => format!("mesh = {p:?}"),
                MeshFiles::Many(ps) => format!("mesh = {ps:?}"),
            };
            (raw, key)
        } else {
            let vertices = o.vertices.as_ref().map(|v| points(v)).unwrap_or_default();
            (
                RawMesh {
                    vertices,
                    faces: o.faces.clone().unwrap_or_default(),
                },
                "vertices/faces".to_string(),
            )
        };
        if !o.strict {
            return PolyhedralObject::repaired(&raw)
                .map(|(obj, notes)| Object::Spatial(Box::new(obj), notes))
                .map_err(|source| ScenarioError::Mesh {
                    key,
                    source: Box::new(source),
                });
        }
        // Strict: the first defect refuses the mesh; the message also says
        // what repairing would do, so every defect is named at once.
        PolyhedralObject::new(&raw)
            .map(|(obj, notes)| Object::Spatial(Box::new(obj), notes))
            .map_err(|e| {
                let source = Box::new(e);
                match PolyhedralObject::repaired(&raw) {
                    Ok((fixed, _)) => {
                        let defects = fixed.repairs().changes();
                        if defects.is_empty() {
                            ScenarioError::Mesh { key, source }
                        } else {
                            ScenarioError::Strict {
                                key,
                                source,
                                defects,
                            }
                        }
                    }
                    Err(_) => ScenarioError::Mesh { key, source },
                }
            })
    }

    /// The validated polygonal object; an error for a polyhedral scenario.
    pub fn polygonal_object(&self) -> Result<PolygonalObject, ScenarioError> {
        match self.object(|_| Err("not a planar scenario".into()))? {
            Object::Planar(p) => Ok(p),
            Object::Spatial(..) => Err(ScenarioError::ObjectKeys(
                "a mesh where a polygon was expected".into(),
            )),
        }
    }
}
