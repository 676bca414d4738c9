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
//!
//! [fingers]
//! radius = 0.0                    # finger radius r >= 0 (0: point fingers)
//!
//! [solver]
//! box_margin = 0.5                # box = object bounds + this × longest side, each way
//! chord_tolerance = 1e-4          # arc approximation error / object size (r > 0)
//! ```
//!
//! Unknown keys and wrong types are rejected with the key's line and column.

use serde::Deserialize;

use crate::geometry::Point;
use crate::object::plane::{PolygonError, PolygonalObject};

/// What is wrong with a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0}")]
    Toml(String),
    #[error("[object]: give exactly one of `polygon` or `polygons` (found {0})")]
    ObjectKeys(String),
    #[error("[object].{key}: {source}")]
    Polygon {
        key: &'static str,
        source: PolygonError,
    },
    #[error("[fingers].radius = {0}: the radius must be finite and at least 0")]
    Radius(f64),
    #[error("[solver].{key} = {value}: {why}")]
    Solver {
        key: &'static str,
        value: f64,
        why: &'static str,
    },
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
}

/// The `[object]` table as written.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    pub polygon: Option<Vec<Coords<2>>>,
    pub polygons: Option<Vec<Vec<Coords<2>>>>,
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

/// The `[solver]` table.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    /// Margin of the box around the object, as a fraction of the object's
    /// longest side. Any positive value gives the same critical distances.
    #[serde(default = "default_margin")]
    pub box_margin: f64,
    /// Chord tolerance of the arcs of the grown object, as a fraction of the
    /// object's longest side.
    #[serde(default = "default_tolerance")]
    pub chord_tolerance: f64,
}

fn default_margin() -> f64 {
    0.5
}

fn default_tolerance() -> f64 {
    1e-4
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            box_margin: default_margin(),
            chord_tolerance: default_tolerance(),
        }
    }
}

impl SolverOptions {
    fn check(&self) -> Result<(), ScenarioError> {
        if !(self.box_margin.is_finite() && self.box_margin > 0.0) {
            return Err(ScenarioError::Solver {
                key: "box_margin",
                value: self.box_margin,
                why: "must be finite and greater than 0",
            });
        }
        if !(self.chord_tolerance.is_finite()
            && self.chord_tolerance > 0.0
            && self.chord_tolerance < 0.1)
        {
            return Err(ScenarioError::Solver {
                key: "chord_tolerance",
                value: self.chord_tolerance,
                why: "must lie in (0, 0.1)",
            });
        }
        Ok(())
    }
}

impl Scenario {
    /// Parses and checks a scenario. Errors name the key (and for syntax and
    /// type errors the line) at fault.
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
        s.polygonal_object()?;
        Ok(s)
    }

    /// The validated polygonal object.
    pub fn polygonal_object(&self) -> Result<PolygonalObject, ScenarioError> {
        match (&self.object.polygon, &self.object.polygons) {
            (Some(ring), None) => {
                PolygonalObject::new(&[points(ring)]).map_err(|source| ScenarioError::Polygon {
                    key: "polygon",
                    source,
                })
            }
            (None, Some(rings)) => {
                let rings: Vec<Vec<Point<2>>> = rings.iter().map(|r| points(r)).collect();
                PolygonalObject::new(&rings).map_err(|source| ScenarioError::Polygon {
                    key: "polygons",
                    source,
                })
            }
            (None, None) => Err(ScenarioError::ObjectKeys("neither".into())),
            (Some(_), Some(_)) => Err(ScenarioError::ObjectKeys("both".into())),
        }
    }
}
