//! What each velocity node brings to the momentum equation: its dual area, its ice mass, which
//! components are held at zero, and the lagged momentum advection.

use super::advection::{carried_momentum_advection, momentum_advection};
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
    /// Momentum advection force per unit area at u^n, M (u u_x + v u_y) (N/m^2), in the
    /// semi-Lagrangian form of [`super::advection`].
    pub adv_u: Vec<f64>,
    pub adv_v: Vec<f64>,
    /// With momentum carried by the particles: the mass-weighted particle velocity u_c the
    /// step starts from (m/s; [`super::advection::carried_momentum_advection`]).
    pub start_u: Vec<f64>,
    pub start_v: Vec<f64>,
}

impl NodeData {
    /// The nodes of `grid` with the no-slip structure `mask` (section 2.3) and the full-slip side
    /// walls y = 0 and y = width (v = 0 there; u free). Mass and advection start at zero.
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
        NodeData {
            area,
            mass: vec![0.0; n],
            fixed_u: mask.to_vec(),
            fixed_v,
            adv_u: vec![0.0; n],
            adv_v: vec![0.0; n],
            start_u: vec![0.0; n],
            start_v: vec![0.0; n],
        }
    }

    /// Node mass from the mean thickness h A of the adjacent cells, floored at `min_thickness`
    /// (section 2.3: open-water nodes need "a minimum value of ice thickness"), times rho_i; and,
    /// if `advection`, the advection terms at u^n over a step of `dt` (App. B; see
    /// [`super::advection`]): semi-Lagrangian, or with `carried` (the cells' h A u from
    /// [`crate::particle_momentum::momentum_to_cells`]) the momentum the particles carry.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        g: &Grid,
        fields: &IceFields,
        density: f64,
        min_thickness: f64,
        advection: bool,
        carried: Option<(&[f64], &[f64])>,
        u: &[f64],
        v: &[f64],
        dt: f64,
    ) {
        for i in 0..=g.nx {
            for j in 0..=g.ny {
                let n = g.node(i, j);
                let (mut sum, mut count) = (0.0, 0.0);
                for (ci, cj) in g.cells_around(i, j) {
                    sum += fields.mean_thickness(g.cell(ci, cj));
                    count += 1.0;
                }
                self.mass[n] = density * (sum / count).max(min_thickness);
            }
        }
        if advection {
            match carried {
                Some(c) => carried_momentum_advection(g, self, fields, c, u, v, dt),
                None => momentum_advection(g, self, u, v, dt),
            }
        }
    }
}
