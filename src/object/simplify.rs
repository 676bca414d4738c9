//! Nested simplification of a polyhedral object: an inner approximation
//! contained in it and an outer one containing it, each a union of
//! axis-aligned boxes of at most a given number of triangles.
//!
//! Both come from the dyadic grids over the object's bounding cube: level
//! L cuts the cube into 2^L cells per axis. A cell is a *surface cell* when
//! it meets a triangle (a separating-axis test on the cell grown by
//! [`MARGIN`], see [`triangle_meets_box`]); the other cells fall into
//! connected sets (cells sharing a face), each wholly inside or wholly
//! outside the object, classified by the winding number at one cell centre
//! (a cell in an inside or outside cell of level L − 1 inherits its
//! label, and so does the connected set it belongs to). At level L the
//! inner approximation is the union of the inside cells, the outer one the
//! union of the inside and the surface cells.
//!
//! Why this is guaranteed. The triangles tested are the object's surface
//! closed by its caps ([`PolyhedralObject::closed_surface`]), a 2-cycle:
//! every edge used as often in one direction as in the other. So the
//! winding number, which defines the object, is an integer, constant on
//! every connected set that meets no triangle; two
//! grid cells sharing a face, neither meeting a triangle, form such a set,
//! so each connected set of non-surface cells is wholly inside (winding
//! number at least 1) or wholly outside. Growing a cell by the margin only
//! turns more cells into surface cells, which shrinks the inner
//! approximation and grows the outer one. So inner ⊆ object, and every
//! point of the closed object lies in a closed cell that is either a
//! surface cell or an inside one: object ⊆ outer. A cell of level L + 1 lies
//! in one of level L, and meets a triangle only if its parent does, so the
//! levels nest: inner_L ⊆ inner_{L+1} and outer_{L+1} ⊆ outer_L.
//!
//! A union of grid cells may touch itself along an edge or at a vertex
//! only (two cells sharing just that, the cells between them not in the
//! union), and so may its complement. There the free space is pinched to
//! zero width, and the decomposition's cells on either side would meet
//! without a portal: a finger could pass in the continuum but not in the
//! graph, overstating δ*. So each union is made *well-composed*: in every
//! 2×2×2 block of cells both the union's cells and the others are
//! face-connected (each may be empty), which rules out both kinds of
//! pinch. A block that fails loses cells of the inner union (shrinking it
//! keeps it inside the object) or gains cells for the outer (growing it
//! keeps it around the object): one cell when one mends the block, else
//! all it may, over and over until no block fails (the empty and the full
//! grid are well-composed, so this ends). Cells inherited from the coarser level's union are left alone
//! where that suffices, which keeps the nesting below.
//!
//! Each union of cells is merged greedily into boxes (grown along x, then
//! y, then z while every cell is in the union and unused) and written as
//! 12 triangles per box; [`PolyhedralObject::repaired`] makes the solid
//! (touching boxes are unioned by the winding number). Grid coordinates are
//! `min + side × (i / 2^L)`, one rounding from an exact dyadic fraction, so
//! a grid point has the same coordinates at every level. The margin (1e-9
//! of the cube's side plus the largest coordinate's magnitude) is far
//! above that rounding and that of the test, so a triangle that meets a
//! cell is never missed; the boxes written are the cells tested (the same
//! rounded coordinates), never larger.
//!
//! The level of each approximation is chosen on its own: the finest level
//! such that it and every coarser level fit in the budget. A larger budget
//! therefore never picks a coarser level, and by the nesting the bracket
//! (docs/NOTES.md, note 12) never widens as the budget grows.

use std::collections::HashMap;

use super::mesh_format::RawMesh;
use super::space::{MeshError, PolyhedralObject};
use crate::geometry::{cross, dot, sub, Point};

/// The finest grid level tried: 2^8 = 256 cells per axis.
pub const MAX_LEVEL: u32 = 8;

/// Triangles of one box: the least budget.
pub const BOX_TRIANGLES: usize = 12;

/// How far each cell is grown before it is tested against the triangles,
/// as a fraction of the cube's side plus the magnitude of its farthest
/// corner's largest coordinate.
pub const MARGIN: f64 = 1e-9;

/// Why an object could not be simplified within a budget.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimplifyError {
    #[error("simplify = {budget}: at least {BOX_TRIANGLES} triangles are needed (one box)")]
    TooFew { budget: usize },
    #[error(
        "simplify = {budget}: the inner approximation is empty at every grid level that fits (up to level {level}, cells of side {side}, every cell inside the object meets its surface); the least budget with a non-empty inner approximation is {least}"
    )]
    EmptyInner {
        budget: usize,
        level: u32,
        side: f64,
        least: usize,
    },
    #[error(
        "simplify = {budget}: even at the finest grid level ({MAX_LEVEL}, cells of side {side}) every cell inside the object meets its surface (the object is too thin): no inner approximation exists"
    )]
    TooThin { budget: usize, side: f64 },
    #[error("simplify applies to polyhedra; polygons are solved exactly")]
    Polygon,
    #[error("simplify: the boxes of level {level} do not form a solid: {source}")]
    Mesh { level: u32, source: MeshError },
}

/// One side of a [`Simplification`]: a union of boxes of one grid level.
#[derive(Clone, Debug)]
pub struct Approximation {
    /// The union of the boxes as a solid.
    pub object: PolyhedralObject,
    /// The grid level (2^level cells per axis of the bounding cube).
    pub level: u32,
    /// The side of a cell at that level.
    pub cell_side: f64,
    /// The boxes the cells were merged into (12 triangles each, before the
    /// repair drops cancelling faces).
    pub boxes: usize,
}

impl Approximation {
    /// Triangles of the solid: at most 12 × [`Self::boxes`].
    pub fn triangles(&self) -> usize {
        self.object.triangles().len()
    }
}

/// An inner and an outer approximation of an object.
#[derive(Clone, Debug)]
pub struct Simplification {
    /// The budget: the most triangles either side may have.
    pub budget: usize,
    /// Contained in the object.
    pub inner: Approximation,
    /// Containing the object.
    pub outer: Approximation,
}

/// A cell of a grid level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cell {
    Outside,
    Inside,
    Surface,
    /// Not yet classified: in a surface cell of the coarser level.
    Unknown,
    /// Met by the flood fill, its label not yet known.
    Pending,
}

/// One grid level over the bounding cube, every cell classified.
struct Grid {
    n: usize,
    cells: Vec<Cell>,
}

/// The bounding cube: its least corner and side.
#[derive(Clone, Copy)]
struct Cube {
    min: Point<3>,
    side: f64,
    /// The margin each cell is grown by.
    margin: f64,
}

impl Cube {
    /// Coordinate `axis` of grid point `i` at a level of `n` cells per axis.
    fn coord(&self, axis: usize, i: usize, n: usize) -> f64 {
        self.min[axis] + self.side * (i as f64 / n as f64)
    }

    /// The closed box of grid cells `lo .. lo + extent` (per axis), grown by
    /// the margin: centre and half sides.
    fn cell_box(&self, lo: [usize; 3], extent: usize, n: usize) -> (Point<3>, [f64; 3]) {
        let m = self.margin;
        let mut centre = [0.0; 3];
        let mut half = [0.0; 3];
        for a in 0..3 {
            let (x0, x1) = (self.coord(a, lo[a], n), self.coord(a, lo[a] + extent, n));
            centre[a] = 0.5 * (x0 + x1);
            half[a] = 0.5 * (x1 - x0) + m;
        }
        (centre, half)
    }
}

/// True when the closed triangle `t` meets the closed box of `centre` and
/// half sides `half`, by the separating-axis theorem (Akenine-Möller): the
/// box's three axes, the triangle's normal and the nine cross products of
/// edges. The test is in f64 on coordinates relative to the centre, with
/// rounding of the order of 1e-15 of the coordinates' magnitude; the
/// caller grows the box by a margin far above that, so a triangle that
/// meets the box before growing is never missed.
pub fn triangle_meets_box(t: [Point<3>; 3], centre: Point<3>, half: [f64; 3]) -> bool {
    let v = [sub(t[0], centre), sub(t[1], centre), sub(t[2], centre)];
    for a in 0..3 {
        let lo = v[0][a].min(v[1][a]).min(v[2][a]);
        let hi = v[0][a].max(v[1][a]).max(v[2][a]);
        if lo > half[a] || hi < -half[a] {
            return false;
        }
    }
    let e = [sub(v[1], v[0]), sub(v[2], v[1]), sub(v[0], v[2])];
    let separates = |axis: Point<3>| {
        let p = [dot(axis, v[0]), dot(axis, v[1]), dot(axis, v[2])];
        let r: f64 = (0..3).map(|k| half[k] * axis[k].abs()).sum();
        p[0].min(p[1]).min(p[2]) > r || p[0].max(p[1]).max(p[2]) < -r
    };
    if separates(cross(e[0], e[1])) {
        return false;
    }
    for edge in e {
        for a in 0..3 {
            let mut unit = [0.0; 3];
            unit[a] = 1.0;
            if separates(cross(unit, edge)) {
                return false;
            }
        }
    }
    true
}

impl Grid {
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n + j) * self.n + i
    }

    /// Classifies every cell of `level`, given the level above: a cell in
    /// an inside or outside cell of it is inside or outside too, the
    /// others are tested.
    fn new(o: &PolyhedralObject, cube: Cube, level: u32, above: Option<&Grid>) -> Grid {
        let n = 1usize << level;
        let mut grid = Grid {
            n,
            cells: vec![Cell::Unknown; n * n * n],
        };
        if let Some(up) = above {
            for k in 0..n {
                for j in 0..n {
                    for i in 0..n {
                        let c = up.cells[up.index(i / 2, j / 2, k / 2)];
                        if matches!(c, Cell::Inside | Cell::Outside) {
                            let here = grid.index(i, j, k);
                            grid.cells[here] = c;
                        }
                    }
                }
            }
        }
        for tri in o.closed_surface() {
            grid.mark(cube, tri, [0, 0, 0], n);
        }
        grid.fill(o, cube);
        grid
    }

    /// Marks the cells of the node `lo .. lo + extent` that `tri` meets.
    fn mark(&mut self, cube: Cube, tri: [Point<3>; 3], lo: [usize; 3], extent: usize) {
        let (centre, half) = cube.cell_box(lo, extent, self.n);
        if !triangle_meets_box(tri, centre, half) {
            return;
        }
        if extent == 1 {
            let i = self.index(lo[0], lo[1], lo[2]);
            self.cells[i] = Cell::Surface;
            return;
        }
        let h = extent / 2;
        for c in 0..8 {
            let child = [
                lo[0] + h * (c & 1),
                lo[1] + h * ((c >> 1) & 1),
                lo[2] + h * (c >> 2),
            ];
            self.mark(cube, tri, child, h);
        }
    }

    /// Labels each face-connected set of unknown cells (none meets a
    /// triangle) inside or outside: as a labelled neighbour (the set and
    /// it lie in one connected set of non-surface cells), else by the
    /// winding number at its first cell's centre.
    fn fill(&mut self, o: &PolyhedralObject, cube: Cube) {
        let n = self.n;
        let mut stack = Vec::new();
        let mut members = Vec::new();
        for start in 0..self.cells.len() {
            if self.cells[start] != Cell::Unknown {
                continue;
            }
            self.cells[start] = Cell::Pending;
            stack.push(start);
            members.clear();
            let mut label = None;
            while let Some(c) = stack.pop() {
                members.push(c);
                let (i, j, k) = (c % n, (c / n) % n, c / (n * n));
                let mut visit = |d: usize| match self.cells[d] {
                    Cell::Unknown => {
                        self.cells[d] = Cell::Pending;
                        stack.push(d);
                    }
                    Cell::Inside | Cell::Outside => label = Some(self.cells[d]),
                    Cell::Surface | Cell::Pending => {}
                };
                if i > 0 {
                    visit(c - 1);
                }
                if i + 1 < n {
                    visit(c + 1);
                }
                if j > 0 {
                    visit(c - n);
                }
                if j + 1 < n {
                    visit(c + n);
                }
                if k > 0 {
                    visit(c - n * n);
                }
                if k + 1 < n {
                    visit(c + n * n);
                }
            }
            let label = label.unwrap_or_else(|| {
                let (i, j, k) = (start % n, (start / n) % n, start / (n * n));
                let (centre, _) = cube.cell_box([i, j, k], 1, n);
                if o.winding_number(centre) > 0.5 {
                    Cell::Inside
                } else {
                    Cell::Outside
                }
            });
            for &c in &members {
                self.cells[c] = label;
            }
        }
    }
}

/// A union of the cells of a level of `n` cells per axis.
#[derive(Clone)]
struct Mask {
    n: usize,
    cells: Vec<bool>,
}

/// Face-connected (or empty) subsets of a 2×2×2 block, by the bit mask of
/// their cells (bit `x + 2y + 4z`).
const fn connected_in_block(bits: u8) -> bool {
    if bits == 0 {
        return true;
    }
    // Grow the set reached from the lowest cell by face neighbours (cells
    // differing in one bit of their index) until it stops growing.
    let mut seen = 1u8 << bits.trailing_zeros();
    loop {
        let mut next = seen;
        let mut c = 0;
        while c < 8 {
            if seen & (1 << c) != 0 {
                next |= (1 << (c ^ 1)) | (1 << (c ^ 2)) | (1 << (c ^ 4));
            }
            c += 1;
        }
        next &= bits;
        if next == seen {
            return seen == bits;
        }
        seen = next;
    }
}

/// [`composed`] of every block, worked out once.
const COMPOSED: [bool; 256] = {
    let mut table = [false; 256];
    let mut bits = 0;
    while bits < 256 {
        table[bits] = connected_in_block(bits as u8) && connected_in_block(!(bits as u8));
        bits += 1;
    }
    table
};

/// True when a block's union cells (`bits`) and its other cells are both
/// face-connected.
fn composed(bits: u8) -> bool {
    COMPOSED[bits as usize]
}

impl Mask {
    fn of(grid: &Grid, member: impl Fn(Cell) -> bool) -> Mask {
        Mask {
            n: grid.n,
            cells: grid.cells.iter().map(|&c| member(c)).collect(),
        }
    }

    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n + j) * self.n + i
    }

    /// Membership of a cell given by signed indices: cells beyond the
    /// cube are not in the union.
    fn at(&self, i: isize, j: isize, k: isize) -> bool {
        let n = self.n as isize;
        (0..n).contains(&i)
            && (0..n).contains(&j)
            && (0..n).contains(&k)
            && self.cells[self.index(i as usize, j as usize, k as usize)]
    }

    /// The union's cells in the block of the 8 cells with least corner
    /// `(i, j, k)`, as bits.
    #[cfg(test)]
    fn block(&self, i: isize, j: isize, k: isize) -> u8 {
        self.column(i, j, k) | self.column(i + 1, j, k) << 1
    }

    /// The block bits of the cells at `x = i` (bits `2y + 4z`) of the
    /// block at (i, j, k).
    fn column(&self, i: isize, j: isize, k: isize) -> u8 {
        let mut bits = 0u8;
        for (c, y, z) in [(0, 0, 0), (2, 1, 0), (4, 0, 1), (6, 1, 1)] {
            if self.at(i, j + y, k + z) {
                bits |= 1 << c;
            }
        }
        bits
    }

    /// Makes the union well-composed (module docs). A failing block loses
    /// one union cell (`grow` false) or gains one other cell (`grow` true)
    /// when one change mends it, else all it may; cells `keep` marks are
    /// left as they are while that suffices. Until no block fails.
    fn well_composed(mut self, grow: bool, keep: impl Fn(usize) -> bool) -> Mask {
        let n = self.n as isize;
        let inside = |x: isize, y: isize, z: isize| {
            (0..n).contains(&x) && (0..n).contains(&y) && (0..n).contains(&z)
        };
        for strict in [true, false] {
            loop {
                let mut changed = false;
                let mut failing = false;
                for k in -1..n {
                    for j in -1..n {
                        // Each block's lower column is the one before's upper.
                        let mut lower = self.column(-1, j, k);
                        for i in -1..n {
                            let upper = self.column(i + 1, j, k);
                            let bits = lower | upper << 1;
                            lower = upper;
                            if composed(bits) {
                                continue;
                            }
                            failing = true;
                            // The block's cells this pass may change.
                            let mut free = Vec::new();
                            for c in 0..8u8 {
                                let (x, y, z) = (
                                    i + (c & 1) as isize,
                                    j + ((c >> 1) & 1) as isize,
                                    k + (c >> 2) as isize,
                                );
                                if !inside(x, y, z) {
                                    continue;
                                }
                                let at = self.index(x as usize, y as usize, z as usize);
                                if self.cells[at] != grow && !(strict && keep(at)) {
                                    free.push((c, at));
                                }
                            }
                            let mended = free.iter().find(|&&(c, _)| composed(bits ^ (1 << c)));
                            let change: Vec<usize> = match mended {
                                Some(&(_, at)) => vec![at],
                                None => free.iter().map(|&(_, at)| at).collect(),
                            };
                            for at in change {
                                self.cells[at] = grow;
                                changed = true;
                            }
                            lower = self.column(i + 1, j, k);
                        }
                    }
                }
                if !failing {
                    return self;
                }
                if !changed {
                    break;
                }
            }
        }
        self
    }

    /// The mask's cells whose parent at the coarser level is in `up`.
    fn inherits(&self, up: &Mask, at: usize) -> bool {
        let n = self.n;
        let (i, j, k) = (at % n, (at / n) % n, at / (n * n));
        up.cells[up.index(i / 2, j / 2, k / 2)]
    }

    /// The union's cells, merged greedily into boxes `[lo, hi)` of cell
    /// indices.
    fn boxes(&self) -> Vec<[[usize; 3]; 2]> {
        let n = self.n;
        let mut used = vec![false; self.cells.len()];
        let free = |used: &[bool], i, j, k| {
            let c = self.index(i, j, k);
            !used[c] && self.cells[c]
        };
        let mut out = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    if !free(&used, i, j, k) {
                        continue;
                    }
                    let mut i1 = i + 1;
                    while i1 < n && free(&used, i1, j, k) {
                        i1 += 1;
                    }
                    let mut j1 = j + 1;
                    while j1 < n && (i..i1).all(|x| free(&used, x, j1, k)) {
                        j1 += 1;
                    }
                    let mut k1 = k + 1;
                    while k1 < n && (j..j1).all(|y| (i..i1).all(|x| free(&used, x, y, k1))) {
                        k1 += 1;
                    }
                    for z in k..k1 {
                        for y in j..j1 {
                            for x in i..i1 {
                                used[self.index(x, y, z)] = true;
                            }
                        }
                    }
                    out.push([[i, j, k], [i1, j1, k1]]);
                }
            }
        }
        out
    }
}

/// The mesh of `boxes` (cell indices at a level of `n` cells per axis):
/// 12 triangles each, facing out, vertices shared by grid index.
fn box_mesh(boxes: &[[[usize; 3]; 2]], cube: Cube, n: usize) -> RawMesh {
    let mut ids: HashMap<[usize; 3], usize> = HashMap::new();
    let mut vertices = Vec::new();
    let mut faces = Vec::with_capacity(12 * boxes.len());
    for &[lo, hi] in boxes {
        let mut id = |x: usize, y: usize, z: usize| {
            let g = [[lo[0], hi[0]][x], [lo[1], hi[1]][y], [lo[2], hi[2]][z]];
            *ids.entry(g).or_insert_with(|| {
                vertices.push([
                    cube.coord(0, g[0], n),
                    cube.coord(1, g[1], n),
                    cube.coord(2, g[2], n),
                ]);
                vertices.len() - 1
            })
        };
        // Corners of each face, counter-clockwise seen from outside.
        let quads = [
            [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],
            [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],
            [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],
            [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
            [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],
            [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
        ];
        for q in quads {
            let v: Vec<usize> = q.iter().map(|&(x, y, z)| id(x, y, z)).collect();
            faces.push(vec![v[0], v[1], v[2]]);
            faces.push(vec![v[0], v[2], v[3]]);
        }
    }
    RawMesh { vertices, faces }
}

/// What one side's search keeps: the level chosen so far and its boxes.
#[derive(Default)]
struct Choice {
    best: Option<(u32, Vec<[[usize; 3]; 2]>)>,
    /// False once a level exceeded the budget.
    open: bool,
    /// The finest level that fitted.
    fitted: u32,
}

/// An inner and an outer approximation of `object` of at most `budget`
/// triangles each (see the [module docs](self) for the construction and
/// why inner ⊆ object ⊆ outer holds).
///
/// Errors: a budget below [`BOX_TRIANGLES`]; an inner approximation empty
/// at every level that fits, naming the least budget that gives a
/// non-empty one, or at every level up to [`MAX_LEVEL`].
pub fn simplify(object: &PolyhedralObject, budget: usize) -> Result<Simplification, SimplifyError> {
    if budget < BOX_TRIANGLES {
        return Err(SimplifyError::TooFew { budget });
    }
    let b = object.bounds();
    let side = b.longest_side();
    let reach = (0..3)
        .map(|a| b.min[a].abs().max((b.min[a] + side).abs()))
        .fold(0.0, f64::max);
    let cube = Cube {
        min: b.min,
        side,
        margin: MARGIN * (side + reach),
    };
    let mut inner = Choice {
        open: true,
        ..Choice::default()
    };
    let mut outer = Choice {
        open: true,
        ..Choice::default()
    };
    // The triangles of the first non-empty inner approximation.
    let mut first_inner: Option<usize> = None;
    // Level 0 (the cube, 12 triangles) always fits a valid budget.
    let mut above: Option<Grid> = None;
    // The previous level's well-composed unions, inner and outer.
    let mut masks: Option<(Mask, Mask)> = None;
    for level in 0..=MAX_LEVEL {
        let grid = Grid::new(object, cube, level, above.as_ref());
        let outer_mask = Mask::of(&grid, |c| matches!(c, Cell::Inside | Cell::Surface));
        let inner_mask = Mask::of(&grid, |c| c == Cell::Inside);
        let (inner_mask, outer_mask) = match &masks {
            None => (
                inner_mask.well_composed(false, |_| false),
                outer_mask.well_composed(true, |_| false),
            ),
            Some((up_in, up_out)) => {
                let (a, b) = (inner_mask.clone(), outer_mask.clone());
                (
                    inner_mask.well_composed(false, |at| a.inherits(up_in, at)),
                    // Growth only inside the coarser outer union.
                    outer_mask.well_composed(true, |at| !b.inherits(up_out, at)),
                )
            }
        };
        if outer.open {
            let boxes = outer_mask.boxes();
            if BOX_TRIANGLES * boxes.len() <= budget {
                outer.best = Some((level, boxes));
            } else {
                outer.open = false;
            }
        }
        let boxes = inner_mask.boxes();
        let count = BOX_TRIANGLES * boxes.len();
        if first_inner.is_none() && !boxes.is_empty() {
            first_inner = Some(count);
        }
        if inner.open {
            if count <= budget {
                inner.fitted = level;
                if !boxes.is_empty() {
                    inner.best = Some((level, boxes));
                }
            } else {
                inner.open = false;
            }
        }
        if !outer.open && !inner.open && first_inner.is_some() {
            break;
        }
        above = Some(grid);
        masks = Some((inner_mask, outer_mask));
    }
    let side_at = |level: u32| cube.side / (1u64 << level) as f64;
    let Some((inner_level, inner_boxes)) = inner.best else {
        return Err(match first_inner {
            Some(count) => SimplifyError::EmptyInner {
                budget,
                level: inner.fitted,
                side: side_at(inner.fitted),
                least: count.max(BOX_TRIANGLES),
            },
            None => SimplifyError::TooThin {
                budget,
                side: side_at(MAX_LEVEL),
            },
        });
    };
    let (outer_level, outer_boxes) = outer.best.unwrap_or_default();
    let solid = |level: u32, boxes: Vec<[[usize; 3]; 2]>| {
        let mesh = box_mesh(&boxes, cube, 1usize << level);
        let (object, _) = PolyhedralObject::repaired(&mesh)
            .map_err(|source| SimplifyError::Mesh { level, source })?;
        Ok(Approximation {
            object,
            level,
            cell_side: side_at(level),
            boxes: boxes.len(),
        })
    };
    Ok(Simplification {
        budget,
        inner: solid(inner_level, inner_boxes)?,
        outer: solid(outer_level, outer_boxes)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The triangle clipped to the box's six half-spaces (Sutherland–
    /// Hodgman): the two meet when anything is left.
    fn clipped_meets(t: [Point<3>; 3], centre: Point<3>, half: [f64; 3]) -> bool {
        let mut poly: Vec<Point<3>> = t.to_vec();
        for a in 0..3 {
            for side in [-1.0, 1.0] {
                let limit = centre[a] + side * half[a];
                let outside = |p: &Point<3>| side * (p[a] - limit) > 0.0;
                let mut next = Vec::new();
                for k in 0..poly.len() {
                    let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
                    if !outside(&p) {
                        next.push(p);
                    }
                    if outside(&p) != outside(&q) {
                        let s = (limit - p[a]) / (q[a] - p[a]);
                        next.push(std::array::from_fn(|i| p[i] + s * (q[i] - p[i])));
                    }
                }
                poly = next;
                if poly.is_empty() {
                    return false;
                }
            }
        }
        true
    }

    #[test]
    fn separating_axes_agree_with_clipping() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..20_000 {
            let mut p = || -> Point<3> { std::array::from_fn(|_| rng.random::<f64>() * 4.0 - 2.0) };
            let t = [p(), p(), p()];
            let centre = p();
            let half: [f64; 3] = std::array::from_fn(|_| 0.05 + rng.random::<f64>());
            let meets = triangle_meets_box(t, centre, half);
            assert_eq!(
                meets,
                clipped_meets(t, centre, half),
                "{t:?} {centre:?} {half:?}"
            );
            if meets {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        assert!(hits > 1000 && misses > 1000, "{hits} {misses}");
    }

    #[test]
    fn a_triangle_grazing_a_box_face_meets_it() {
        // The triangle lies in the plane x = 1, the box's face.
        let t = [[1.0, 0.0, 0.0], [1.0, 0.5, 0.0], [1.0, 0.0, 0.5]];
        assert!(triangle_meets_box(t, [0.0; 3], [1.0; 3]));
        // Just beyond it: only the grown box meets it.
        let t = t.map(|p| [p[0] + 1e-12, p[1], p[2]]);
        assert!(!triangle_meets_box(t, [0.0; 3], [1.0; 3]));
        assert!(triangle_meets_box(t, [0.0; 3], [1.0 + 1e-9, 1.0, 1.0]));
    }

    /// A cube mesh `[0, s]³` (12 triangles, facing out).
    fn cube_mesh(s: f64) -> RawMesh {
        let boxes = [[[0, 0, 0], [1, 1, 1]]];
        box_mesh(
            &boxes,
            Cube {
                min: [0.0; 3],
                side: s,
                margin: 0.0,
            },
            1,
        )
    }

    #[test]
    fn boxes_cover_the_union_exactly_once() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let n = 8;
        let cells: Vec<Cell> = (0..n * n * n)
            .map(|_| {
                if rng.random::<f64>() < 0.6 {
                    Cell::Inside
                } else {
                    Cell::Outside
                }
            })
            .collect();
        let grid = Grid { n, cells };
        let boxes = Mask::of(&grid, |c| c == Cell::Inside).boxes();
        let mut cover = vec![0; n * n * n];
        for [lo, hi] in &boxes {
            for k in lo[2]..hi[2] {
                for j in lo[1]..hi[1] {
                    for i in lo[0]..hi[0] {
                        cover[grid.index(i, j, k)] += 1;
                    }
                }
            }
        }
        for (c, &count) in grid.cells.iter().zip(&cover) {
            assert_eq!(count, usize::from(*c == Cell::Inside));
        }
        assert!(boxes.len() < grid.cells.iter().filter(|&&c| c == Cell::Inside).count());
    }

    #[test]
    fn block_connectivity_by_hand() {
        // Bits x + 2y + 4z. Two cells sharing a face, an edge, a vertex.
        assert!(connected_in_block(0b0000_0011));
        assert!(!connected_in_block(0b0000_1001));
        assert!(!connected_in_block(0b1000_0001));
        // An L of three, the full block, the empty set.
        assert!(connected_in_block(0b0000_1011));
        assert!(connected_in_block(0xff));
        assert!(connected_in_block(0));
        // Six cells missing two antipodal ones: still connected; those two
        // alone are not.
        assert!(connected_in_block(!0b1000_0001));
    }

    /// Every block of `m` (including those reaching past the cube) has its
    /// union and complement face-connected.
    fn assert_well_composed(m: &Mask) {
        let n = m.n as isize;
        for k in -1..n {
            for j in -1..n {
                for i in -1..n {
                    assert!(composed(m.block(i, j, k)), "block at {i} {j} {k}");
                }
            }
        }
    }

    #[test]
    fn random_unions_are_made_well_composed_by_shrinking_or_growing_only() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for round in 0..40 {
            let n = 4 + round % 5;
            let density = rng.random_range(0.2..0.8);
            let m = Mask {
                n,
                cells: (0..n * n * n)
                    .map(|_| rng.random::<f64>() < density)
                    .collect(),
            };
            let inner = m.clone().well_composed(false, |_| false);
            let outer = m.clone().well_composed(true, |_| false);
            assert_well_composed(&inner);
            assert_well_composed(&outer);
            for c in 0..m.cells.len() {
                assert!(
                    !inner.cells[c] || m.cells[c],
                    "the inner union only shrinks"
                );
                assert!(!m.cells[c] || outer.cells[c], "the outer union only grows");
            }
        }
    }

    #[test]
    fn two_cells_touching_along_an_edge_are_parted_or_joined() {
        // Cells (0, 0, 0) and (1, 1, 0) of a 2-cell grid share only the
        // edge x = y = 1: the free space is pinched along it.
        let mut m = Mask {
            n: 2,
            cells: vec![false; 8],
        };
        m.cells[0] = true;
        m.cells[3] = true;
        assert!(!composed(m.block(0, 0, 0)));
        let inner = m.clone().well_composed(false, |_| false);
        assert_well_composed(&inner);
        let outer = m.well_composed(true, |_| false);
        assert_well_composed(&outer);
        assert!(outer.cells[1] || outer.cells[2]);
    }

    #[test]
    fn a_box_mesh_is_a_closed_cube() {
        let (o, _) = PolyhedralObject::new(&cube_mesh(2.0)).expect("a clean cube");
        assert_eq!(o.triangles().len(), 12);
        assert!((o.volume() - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_cube_is_its_own_outer_and_a_cell_thinner_inside() {
        // The cube [0, 2]³ is its own bounding cube. At level L the cells
        // touching its faces are surface cells, so the inner approximation
        // is [s, 2 − s]³ and the outer one the whole cube, s = 2 / 2^L; the
        // finest level fits (one box each), so s = 2 / 256.
        let (o, _) = PolyhedralObject::new(&cube_mesh(2.0)).expect("a clean cube");
        let s = simplify(&o, 12).expect("one box each");
        assert_eq!((s.inner.level, s.outer.level), (MAX_LEVEL, MAX_LEVEL));
        let side: f64 = 2.0 / 256.0;
        assert!((s.inner.object.volume() - (2.0 - 2.0 * side).powi(3)).abs() < 1e-9);
        assert!((s.outer.object.volume() - 8.0).abs() < 1e-9);
        assert_eq!((s.inner.boxes, s.outer.boxes), (1, 1));
    }
}
