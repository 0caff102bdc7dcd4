//! The staggered B-grid of section 2.3: velocities at cell corners (nodes), scalars
//! (concentration, thickness, pressure, viscosity) at cell centres. Square cells of side `dx`.
//!
//! Cell (i, j) spans [i dx, (i+1) dx] x [j dx, (j+1) dx], i < nx, j < ny; node (i, j) sits at
//! (i dx, j dx), i <= nx, j <= ny. Both are stored with j fastest, so a node's neighbours are
//! at most `ny + 2` apart in the flat index (the half bandwidth of the momentum systems).

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub dx: f64,
}

impl Grid {
    pub fn new(nx: usize, ny: usize, dx: f64) -> Grid {
        Grid { nx, ny, dx }
    }

    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }
    pub fn nodes(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }
    pub fn cell(&self, i: usize, j: usize) -> usize {
        i * self.ny + j
    }
    pub fn node(&self, i: usize, j: usize) -> usize {
        i * (self.ny + 1) + j
    }
    /// (i, j) of a flat node index.
    pub fn node_ij(&self, n: usize) -> (usize, usize) {
        (n / (self.ny + 1), n % (self.ny + 1))
    }
    pub fn cell_ij(&self, c: usize) -> (usize, usize) {
        (c / self.ny, c % self.ny)
    }
    pub fn node_xy(&self, i: usize, j: usize) -> (f64, f64) {
        (i as f64 * self.dx, j as f64 * self.dx)
    }
    pub fn cell_xy(&self, i: usize, j: usize) -> (f64, f64) {
        ((i as f64 + 0.5) * self.dx, (j as f64 + 0.5) * self.dx)
    }
    pub fn cell_area(&self) -> f64 {
        self.dx * self.dx
    }
    pub fn length(&self) -> f64 {
        self.nx as f64 * self.dx
    }
    pub fn width(&self) -> f64 {
        self.ny as f64 * self.dx
    }
    /// The four corner nodes of cell (i, j) in the order (0,0), (1,0), (0,1), (1,1).
    pub fn corners(&self, i: usize, j: usize) -> [usize; 4] {
        let n00 = self.node(i, j);
        let s = self.ny + 1;
        [n00, n00 + s, n00 + 1, n00 + s + 1]
    }
    /// Area of the node's dual cell inside the domain (a quarter of each adjacent cell).
    pub fn node_area(&self, i: usize, j: usize) -> f64 {
        let fx = if i == 0 || i == self.nx { 0.5 } else { 1.0 };
        let fy = if j == 0 || j == self.ny { 0.5 } else { 1.0 };
        fx * fy * self.cell_area()
    }
    /// The in-domain cells around node (i, j).
    pub fn cells_around(&self, i: usize, j: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let is = [i.wrapping_sub(1), i];
        let js = [j.wrapping_sub(1), j];
        is.into_iter()
            .flat_map(move |ci| js.into_iter().map(move |cj| (ci, cj)))
            .filter(move |&(ci, cj)| ci < self.nx && cj < self.ny)
    }
    /// The sum of `f(cell)` over the in-domain cells around node (i, j), in the order of
    /// [`Grid::cells_around`] (the node mass and the carried momentum sum the same way).
    pub fn sum_around(&self, i: usize, j: usize, f: impl Fn(usize) -> f64) -> f64 {
        let mut sum = 0.0;
        for (ci, cj) in self.cells_around(i, j) {
            sum += f(self.cell(ci, cj));
        }
        sum
    }
}

/// Slot of the neighbour at (di, dj) in {-1, 0, 1}^2 in a node's 9-point neighbourhood (the
/// coupling of the Q1 stress divergence: a node and the corners of its four cells).
#[inline]
pub const fn slot(di: i32, dj: i32) -> usize {
    ((di + 1) * 3 + (dj + 1)) as usize
}

/// The node's own slot in its 9-point neighbourhood.
pub const CENTRE: usize = slot(0, 0);
