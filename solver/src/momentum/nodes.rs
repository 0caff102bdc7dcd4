//! What each velocity node brings to the momentum equation: its dual area, its ice mass and
//! which components are held at zero (the lagged momentum advection is its own stage,
//! [`crate::momentum_advection`]).

use crate::grid::Grid;
use crate::particle_to_grid::IceFields;

/// Per-node quantities that are fixed during one step's momentum solve.
#[derive(Debug, Clone)]
pub struct NodeData {
    /// Dual-cell area inside the domain (m^2).
    pub area: Vec<f64>,
    /// Ice mass per unit area rho_i max(mean thickness, min_thickness) (kg/m^2).
    pub mass: Vec<f64>,
    /// Dirichlet nodes for u (structure) and v (structure and walls).
    pub fixed_u: Vec<bool>,
    pub fixed_v: Vec<bool>,
}

impl NodeData {
    /// The nodes of `grid` with the no-slip structure `mask` (section 2.3) and the full-slip side
    /// walls y = 0 and y = width (v = 0 there; u free). The mass starts at zero.
    pub fn new(grid: &Grid, mask: &[bool]) -> NodeData {
        let mut fixed_v = mask.to_vec();
        for i in 0..=grid.nx {
            fixed_v[grid.node(i, 0)] = true;
            fixed_v[grid.node(i, grid.ny)] = true;
        }
        let n = grid.nodes();
        let area = (0..n)
            .map(|k| {
                let (i, j) = grid.node_ij(k);
                grid.node_area(i, j)
            })
            .collect();
        NodeData { area, mass: vec![0.0; n], fixed_u: mask.to_vec(), fixed_v }
    }

    /// Node mass from the mean thickness h A of the adjacent cells, floored at `min_thickness`
    /// (section 2.3: open-water nodes need "a minimum value of ice thickness"), times rho_i.
    pub fn update_mass(&mut self, g: &Grid, fields: &IceFields, density: f64, min_thickness: f64) {
        for i in 0..=g.nx {
            for j in 0..=g.ny {
                let n = g.node(i, j);
                let sum = g.sum_around(i, j, |c| fields.mean_thickness(c));
                let count = g.cells_around(i, j).count() as f64;
                self.mass[n] = density * (sum / count).max(min_thickness);
            }
        }
    }
}
