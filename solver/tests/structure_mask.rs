//! Claims about the structure shapes and their no-slip masks (section 3).

use icepic_solver::grid::Grid;
use icepic_solver::scene::{Shape, Structure};
use icepic_solver::structure::node_mask;

fn widths(shape: Shape) -> (usize, bool) {
    let grid = Grid::new(130, 50, 10.0);
    let s = Structure { shape, width: 100.0, center: [460.0, 250.0] };
    let mask = node_mask(&grid, &[s]);
    // Widest run of masked nodes across the drift, and symmetry about y = 250 m (node 25).
    let mut widest = 0;
    let mut symmetric = true;
    for i in 0..=grid.nx {
        let count = (0..=grid.ny).filter(|&j| mask[grid.node(i, j)]).count();
        widest = widest.max(count);
        for j in 0..=grid.ny {
            symmetric &= mask[grid.node(i, j)] == mask[grid.node(i, grid.ny - j)];
        }
    }
    (widest, symmetric)
}

#[test]
fn each_shape_mask_has_the_right_width_in_nodes_and_is_symmetric() {
    // 100 m on a 10 m grid: 11 nodes (section 3); the rotated square presents 141 m: 15 nodes.
    for (shape, nodes) in [
        (Shape::Circle, 11),
        (Shape::Square, 11),
        (Shape::Octagon, 11),
        (Shape::Diamond, 11),
        (Shape::RotatedSquare, 15),
    ] {
        let (w, sym) = widths(shape);
        assert_eq!(w, nodes, "{shape:?}");
        assert!(sym, "{shape:?} mask not symmetric about the centre line");
    }
}

#[test]
fn base_case_circle_upstream_face_is_node_51() {
    let grid = Grid::new(130, 50, 10.0);
    let mask = node_mask(&grid, &[Structure::default()]);
    let face = (0..=grid.nx).filter(|&i| mask[grid.node(i, 25)]).max().unwrap();
    assert_eq!(face, 51);
}
