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

/// The outlines, point by point on either side of the boundary (100 m structures centred at
/// the origin): the circle's radius, the square's sides, the octagon's sides and its diagonal
/// flats (at the inradius 50 m, i.e. |x| + |y| <= 50 sqrt 2), the diamond's half-diagonal 50 m,
/// the rotated square's half-diagonal 100 / sqrt 2. A node on the outline counts as inside (a
/// relative slack of 1e-9 for round-off), a point 1 cm beyond it does not.
#[test]
fn each_outline_holds_exactly_the_points_inside_it() {
    use icepic_solver::structure::contains;
    let at = |shape| Structure { shape, width: 100.0, center: [0.0, 0.0] };
    // (shape, points inside, points outside)
    type Points = &'static [(f64, f64)];
    let cases: [(Shape, Points, Points); 5] = [
        (Shape::Circle, &[(35.0, 35.0), (50.0, 0.0), (0.0, -50.0)], &[(36.0, 36.0), (50.01, 0.0)]),
        (Shape::Square, &[(49.99, 49.99), (50.0, -50.0)], &[(50.01, 0.0), (0.0, 50.01)]),
        (Shape::Octagon, &[(40.0, 30.71), (50.0, 0.0), (-30.71, 40.0)], &[(40.0, 30.73), (50.01, 0.0), (30.0, 41.0)]),
        (Shape::Diamond, &[(25.0, 25.0), (50.0, 0.0)], &[(25.0, 25.01), (40.0, 10.1)]),
        (Shape::RotatedSquare, &[(35.0, 35.71), (70.71, 0.0)], &[(35.0, 35.72), (70.72, 0.0)]),
    ];
    for (shape, inside, outside) in cases {
        for &(x, y) in inside {
            assert!(contains(&at(shape), x, y), "{shape:?}: ({x}, {y}) should be inside");
        }
        for &(x, y) in outside {
            assert!(!contains(&at(shape), x, y), "{shape:?}: ({x}, {y}) should be outside");
        }
    }
}
