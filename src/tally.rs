//! Counts of work done while a long stage runs, for progress displays.
//!
//! The stage's worker threads bump a [`Tally`]; another thread reads it
//! ([`Tally::read`]) without stopping them. A stage may count in phases
//! (the stretching search counts its nodes, its portal faces, then its
//! sweep's edges): each
//! [`Tally::start`] begins a phase from zero, and a reading always pairs a
//! count with the phase it belongs to.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// What a [`Tally`] counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// Leaves of the 3-D partition by facet planes.
    Leaves,
    /// Edge weights δ_E.
    Edges,
    /// Nodes (cell pairs).
    Nodes,
    /// Portal faces (a portal with a cell) of the stretching search.
    Faces,
}

impl Unit {
    /// The unit's name, plural.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Leaves => "leaves",
            Unit::Edges => "edges",
            Unit::Nodes => "nodes",
            Unit::Faces => "faces",
        }
    }
}

/// One reading of a [`Tally`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    pub unit: Unit,
    /// How many of `unit` the phase has handled.
    pub done: usize,
    /// How many it will handle, when known when it started.
    pub of: Option<usize>,
    /// Time since the phase started.
    pub elapsed: Duration,
}

/// Phase number in the top byte, count in the rest.
const PHASE_SHIFT: u32 = 56;

/// A count of work done, safe to bump from any thread.
#[derive(Debug, Default)]
pub struct Tally {
    word: AtomicU64,
    /// Each phase's unit, size and start, in order (phase k at k − 1).
    phases: Mutex<Vec<(Unit, Option<usize>, Instant)>>,
}

impl Tally {
    /// Starts a phase counting `unit` from zero, `of` of them when known.
    /// Counts added before it belong to the phase before.
    ///
    /// # Panics
    /// On a 255th phase.
    pub fn start(&self, unit: Unit, of: Option<usize>) {
        let mut phases = self.phases.lock().unwrap_or_else(|e| e.into_inner());
        phases.push((unit, of, Instant::now()));
        assert!(phases.len() < 256, "at most 255 phases");
        self.word
            .store((phases.len() as u64) << PHASE_SHIFT, Ordering::Release);
    }

    /// Counts `n` more of the current phase's unit (nothing before the
    /// first phase).
    pub fn add(&self, n: usize) {
        self.word.fetch_add(n as u64, Ordering::Relaxed);
    }

    /// The current phase's count; `None` before the first phase.
    /// Guarantees: the count is of the phase it names, and never exceeds
    /// what was added in that phase.
    pub fn read(&self) -> Option<Count> {
        let word = self.word.load(Ordering::Acquire);
        let phase = (word >> PHASE_SHIFT) as usize;
        let done = (word & ((1 << PHASE_SHIFT) - 1)) as usize;
        let phases = self.phases.lock().unwrap_or_else(|e| e.into_inner());
        let &(unit, of, start) = phases.get(phase.checked_sub(1)?)?;
        Some(Count {
            unit,
            done,
            of,
            elapsed: start.elapsed(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reading_is_of_the_phase_it_names() {
        let t = Tally::default();
        t.add(7);
        assert_eq!(t.read(), None);
        t.start(Unit::Nodes, Some(10));
        t.add(4);
        t.add(6);
        let c = t.read().expect("a phase");
        assert_eq!((c.unit, c.done, c.of), (Unit::Nodes, 10, Some(10)));
        t.start(Unit::Faces, None);
        let c = t.read().expect("a phase");
        assert_eq!((c.unit, c.done, c.of), (Unit::Faces, 0, None));
        t.add(3);
        assert_eq!(t.read().map(|c| c.done), Some(3));
    }

    #[test]
    fn counts_from_many_threads_add_up() {
        let t = Tally::default();
        t.start(Unit::Edges, Some(8000));
        std::thread::scope(|s| {
            for _ in 0..8 {
                s.spawn(|| (0..1000).for_each(|_| t.add(1)));
            }
        });
        assert_eq!(t.read().map(|c| c.done), Some(8000));
    }
}
