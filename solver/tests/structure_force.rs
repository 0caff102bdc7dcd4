//! Claims about the force on the structure (section 2.3): method (a), the reaction of the masked
//! nodes, and method (b), the stress on the cell column just upstream of the face times the
//! presented width, with the largest compressive stress next to the structure. Each is checked
//! on fields whose answer is known in closed form: a linear velocity field has exact constant
//! gradients on the bilinear cells (no hourglass part), so every cell's stress is
//! -p + eta (u_x - v_y), eta (u_y + v_x) and the shock viscosity's q = zeta max(-div u, 0).

use approx::assert_relative_eq;
use icepic_solver::force::{face_line, line_force_and_max_stress, mask_reaction, CellStress};
use icepic_solver::grid::Grid;
use icepic_solver::momentum::StressForces;
use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::scene::{Rheology, Shape, Structure};
use icepic_solver::structure::node_mask;

fn circle(center: [f64; 2], width: f64) -> Structure {
    Structure { shape: Shape::Circle, width, center }
}

#[test]
fn the_face_line_is_the_cell_column_upstream_of_the_face_across_the_presented_width() {
    let grid = Grid::new(130, 50, 10.0);
    // The paper's circle: face at x = 510 m, so column 51 (510-520 m); y 200-300 m, rows 20..30.
    assert_eq!(face_line(&grid, &circle([460.0, 250.0], 100.0)), (51, 20..30));
    // Off the nodes by half a cell: the face at 505 m cuts column 50, so the line is the first
    // whole column upstream, 51 (510-520 m); y 195-295 m cuts rows 19 to 29.
    assert_eq!(face_line(&grid, &circle([455.0, 245.0], 100.0)), (51, 19..30));
    // A face that lies on a cell edge up to round-off stays in the column that starts there.
    assert_eq!(face_line(&grid, &circle([460.0 - 1e-12, 250.0], 100.0)).0, 51);
    // Clamped to the domain: a structure past the wall y = 0 and past the downstream end.
    assert_eq!(face_line(&grid, &circle([460.0, 30.0], 100.0)), (51, 0..8));
    assert_eq!(face_line(&grid, &circle([1290.0, 490.0], 100.0)), (129, 44..50));
    // The rotated square presents its diagonal, 141 m: face at 530.7 m, y 179.3-320.7 m.
    let rotated = Structure { shape: Shape::RotatedSquare, width: 100.0, center: [460.0, 250.0] };
    assert_eq!(face_line(&grid, &rotated), (54, 17..33));
    // A structure thinner than a cell still has a line of one row.
    assert_eq!(face_line(&grid, &circle([460.0, 250.0], 1e-10)).1, 25..26);
}

#[test]
fn the_mask_reaction_is_minus_the_stress_force_on_the_masked_nodes() {
    let mask = [true, false, true, false];
    let fu = [-3.0, 100.0, -5.0, 7.0];
    let fv = [2.0, 100.0, -0.5, 7.0];
    // The ice pushes the structure against the stress force it feels: Fx = -sum fu; Fy is
    // counted +y, the sign convention of the nodal v-forces (section 2.3, method (a)).
    assert_eq!(mask_reaction(&mask, &StressForces { fu: fu.to_vec(), fv: fv.to_vec() }), (8.0, 1.5));
}

/// Fields for method (b): velocity u = a x + b y, v = c x + d y; pressure rising downstream
/// (cells touching the structure are not the strongest); uniform eta and zeta.
struct Fields {
    grid: Grid,
    structure: Structure,
    mask: Vec<bool>,
    p: Vec<f64>,
    eta: Vec<f64>,
    zeta: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
}

const A: f64 = -2e-4;
const B: f64 = 3e-5;
const C: f64 = 1e-5;
const D: f64 = -1e-4;
const ETA: f64 = 2e6;
const ZETA: f64 = 5e5;

fn pressure_at_column(i: usize) -> f64 {
    1000.0 + 10.0 * i as f64
}

fn fields() -> Fields {
    let grid = Grid::new(40, 20, 10.0);
    let structure = circle([150.0, 100.0], 60.0);
    let mask = node_mask(&grid, std::slice::from_ref(&structure));
    let mut p = vec![0.0; grid.cells()];
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            p[grid.cell(i, j)] = pressure_at_column(i);
        }
    }
    let (mut u, mut v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    for i in 0..=grid.nx {
        for j in 0..=grid.ny {
            let (x, y) = grid.node_xy(i, j);
            u[grid.node(i, j)] = A * x + B * y;
            v[grid.node(i, j)] = C * x + D * y;
        }
    }
    Fields { grid, structure, mask, p, eta: vec![ETA; grid.cells()], zeta: vec![ZETA; grid.cells()], u, v }
}

impl Fields {
    /// Method (b) and the largest stress, (Fx, Fy, max -sigma_xx), for the paper's rheology.
    fn method_b(&self) -> (f64, f64, f64) {
        let mc = MohrCoulomb::new(&Rheology::default(), 1e-10);
        let s = std::slice::from_ref(&self.structure);
        let cells = CellStress { pressure: &self.p, eta: &self.eta, zeta: &self.zeta };
        line_force_and_max_stress(&self.grid, &mc, s, &self.mask, cells, (&self.u, &self.v))
    }
}

/// -sigma_xx (N/m) of a cell of column i, q included (compressive positive).
fn compression_at_column(i: usize) -> f64 {
    pressure_at_column(i) - ETA * (A - D) + ZETA * (-(A + D)).max(0.0)
}

#[test]
fn the_face_line_force_is_the_compression_times_the_presented_width_and_the_shear_gives_fy() {
    let f = fields();
    // No cell is tensile: eta Delta = 2e6 * 1e-4 < p, so the cut-off does not act.
    let (fx, fy, _) = f.method_b();
    let (col, _) = face_line(&f.grid, &f.structure);
    assert_eq!(col, 18, "face at x = 180 m");
    let width = 60.0;
    assert_relative_eq!(fx, compression_at_column(col) * width, max_relative = 1e-12);
    assert_relative_eq!(fy, ETA * (B + C) * width, max_relative = 1e-12);
}

#[test]
fn the_largest_stress_is_taken_over_the_stressed_cells_that_touch_the_structure() {
    let mut f = fields();
    // The circle of 60 m at x = 150 m covers nodes 12..18; the touching cells run from column
    // 11 to 18, and the most compressed of them is column 18 (pressure rises with x).
    let touching_max = (0..f.grid.nx)
        .filter(|&i| (0..f.grid.ny).any(|j| f.grid.corners(i, j).iter().any(|&n| f.mask[n])))
        .max()
        .unwrap();
    assert_eq!(touching_max, 18);
    let (_, _, max_stress) = f.method_b();
    assert_relative_eq!(max_stress, compression_at_column(18), max_relative = 1e-12);

    // Cells without pressure (open water) do not count, whatever their viscous stress.
    for j in 0..f.grid.ny {
        f.p[f.grid.cell(18, j)] = 0.0;
    }
    let (_, _, max_stress) = f.method_b();
    assert_relative_eq!(max_stress, compression_at_column(17), max_relative = 1e-12);
}
