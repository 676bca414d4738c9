//! Disjoint sets (union–find) over `0..n`, shared by the decomposition, the
//! mesh checks and repairs, and the stretching search (the squeezing sweep
//! keeps its own in the node entries).
//!
//! Joining keeps the smaller root, so the representative of a set is its
//! least member and every result is independent of the order of unions
//! (for the same final partition). Paths are halved on every `find`.

/// A partition of `0..n` into disjoint sets.
#[derive(Clone, Debug, Default)]
pub struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    /// `n` singletons.
    ///
    /// # Panics
    /// When `n` exceeds `u32::MAX`.
    pub fn new(n: usize) -> Self {
        assert!(n <= u32::MAX as usize, "too many elements for 32-bit sets");
        DisjointSets {
            parent: (0..n as u32).collect(),
        }
    }

    /// Makes `self` `n` singletons again, keeping its allocation.
    ///
    /// # Panics
    /// When `n` exceeds `u32::MAX`.
    pub fn reset(&mut self, n: usize) {
        assert!(n <= u32::MAX as usize, "too many elements for 32-bit sets");
        self.parent.clear();
        self.parent.extend(0..n as u32);
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// The representative (least member) of `x`'s set.
    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let up = self.parent[self.parent[x] as usize];
            self.parent[x] = up;
            x = up as usize;
        }
        x
    }

    /// Joins the sets of `a` and `b`. Returns `(kept, absorbed)` roots when
    /// they were different (`kept < absorbed`), `None` when already one set.
    pub fn union(&mut self, a: usize, b: usize) -> Option<(usize, usize)> {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return None;
        }
        let (keep, gone) = (ra.min(rb), ra.max(rb));
        self.parent[gone] = keep as u32;
        Some((keep, gone))
    }

    /// Every element's representative, compressing all paths.
    pub fn roots(&mut self) -> Vec<usize> {
        (0..self.len()).map(|x| self.find(x)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_member_represents_its_set() {
        let mut s = DisjointSets::new(8);
        assert_eq!(s.union(5, 3), Some((3, 5)));
        assert_eq!(s.union(7, 5), Some((3, 7)));
        assert_eq!(s.union(3, 7), None);
        assert_eq!(s.union(1, 6), Some((1, 6)));
        assert_eq!(s.union(6, 7), Some((1, 3)));
        assert_eq!(s.roots(), vec![0, 1, 2, 1, 4, 1, 1, 1]);
    }

    #[test]
    fn order_of_unions_does_not_change_the_partition() {
        let pairs = [(0, 9), (4, 2), (9, 4), (6, 7), (8, 6), (3, 3)];
        let mut a = DisjointSets::new(10);
        let mut b = DisjointSets::new(10);
        for &(x, y) in &pairs {
            a.union(x, y);
        }
        for &(x, y) in pairs.iter().rev() {
            b.union(y, x);
        }
        assert_eq!(a.roots(), b.roots());
    }
}
