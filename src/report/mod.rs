//! Renderings of a solution: JSON for programs, SVG (2-D) and OBJ (3-D)
//! for people.

pub mod json;
pub mod obj;
pub mod svg;

use crate::cage::{CageOrder, Ranked};

/// How the renderings list cage sets and stretching sets: in which order,
/// and which shallow sets the pictures and summaries leave out (the JSON
/// keeps every set and marks those).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Listing {
    pub order: CageOrder,
    /// Sets shallower than this fraction of the object's size are hidden.
    pub min_depth: Option<f64>,
}

/// A listing option outside its range.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("must be a finite number at least 0 (a fraction of the object's size)")]
pub struct InvalidMinDepth(pub f64);

impl Listing {
    /// Checks `min_depth`: finite and at least 0.
    pub fn check(&self) -> Result<(), InvalidMinDepth> {
        match self.min_depth {
            Some(f) if !(f.is_finite() && f >= 0.0) => Err(InvalidMinDepth(f)),
            _ => Ok(()),
        }
    }

    /// The least depth shown, in the object's units, for an object of
    /// `size` (its longest side): 0 without `min_depth`.
    pub fn threshold(&self, size: f64) -> f64 {
        self.min_depth.map_or(0.0, |f| f * size)
    }

    /// Whether `set` (a cage set or a stretching set) is shallower than
    /// the threshold (never for infinite depth).
    pub fn is_shallow<T: Ranked>(&self, set: &T, size: f64) -> bool {
        self.min_depth.is_some() && set.depth() < self.threshold(size)
    }

    /// Every set, in the listing's order.
    pub fn all<'a, T: Ranked>(&self, sets: &'a [T]) -> Vec<&'a T> {
        self.order.sorted(sets)
    }

    /// The sets shown, in the listing's order: every set at least as deep
    /// as the threshold.
    pub fn shown<'a, T: Ranked>(&self, sets: &'a [T], size: f64) -> Vec<&'a T> {
        let mut out = self.all(sets);
        out.retain(|c| !self.is_shallow(*c, size));
        out
    }
}

/// Decimals that write a length of the order of `size` to at least six
/// significant digits: 6 for a size of 1 or more, one more for every
/// factor of ten below, so a micrometre-sized object's figures read as a
/// metre-sized one's.
pub fn decimals(size: f64) -> usize {
    if size.is_finite() && size > 0.0 && size < 1.0 {
        // At most 6 + 324: f64's least positive value is about 4.9e-324.
        6 + (-size.log10()).ceil() as usize
    } else {
        6
    }
}
