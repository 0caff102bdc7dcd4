//! Structures: their shapes (section 3), geometry, and the no-slip mask (section 2.3: "setting
//! velocities to zero for all nodes within the structure").

use serde::{Deserialize, Serialize};

use crate::grid::Grid;

/// Structure plan shapes (section 3). Each is sized by its width across the drift, except the
/// rotated square, whose `width` is the side of the square before rotation (the paper's 100 m
/// square rotated 45 degrees presents 141 m to the ice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Diameter = width.
    Circle,
    /// Side = width, one face normal to the drift.
    Square,
    /// Regular octagon, flat to flat = width, one flat normal to the drift.
    Octagon,
    /// A square rotated 45 degrees whose diagonal is the width.
    Diamond,
    /// A square of side `width` rotated 45 degrees (presents sqrt(2) * width).
    RotatedSquare,
}

impl Shape {
    pub const ALL: [Shape; 5] = [Shape::Square, Shape::Octagon, Shape::Circle, Shape::Diamond, Shape::RotatedSquare];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Circle => "circle",
            Shape::Square => "square",
            Shape::Octagon => "octagon",
            Shape::Diamond => "diamond",
            Shape::RotatedSquare => "rotated_square",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Structure {
    pub shape: Shape,
    /// Width across the drift (m); see [`Shape`] for the rotated square.
    pub width: f64,
    /// Centre (x, y) in m. Paper: the upstream face of the 100 m circle at node 51 (x = 510 m).
    pub center: [f64; 2],
}

impl Default for Structure {
    fn default() -> Self {
        Structure { shape: Shape::Circle, width: 100.0, center: [460.0, 250.0] }
    }
}

/// `[structure]` (one table) or `[[structure]]` (an array of tables).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Structures {
    One(Structure),
    Many(Vec<Structure>),
}

/// Hand-written so that an error inside `[structure]` (an unknown key, a wrong type) is
/// reported as such, not as "did not match any variant".
impl<'de> Deserialize<'de> for Structures {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Structures;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a [structure] table or an array of [[structure]] tables")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Structures, A::Error> {
                Structure::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(Structures::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Structures, A::Error> {
                Vec::<Structure>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq)).map(Structures::Many)
            }
        }
        d.deserialize_any(V)
    }
}

impl Structures {
    pub fn as_slice(&self) -> &[Structure] {
        match self {
            Structures::One(s) => std::slice::from_ref(s),
            Structures::Many(v) => v,
        }
    }
}

/// A node on the outline counts as inside: relative slack for round-off in node coordinates.
const OUTLINE_SLACK: f64 = 1e-9;

/// Half of the structure's extent along x and y (m).
pub fn half_extent(s: &Structure) -> [f64; 2] {
    let a = 0.5 * s.width;
    match s.shape {
        Shape::Circle | Shape::Square | Shape::Octagon | Shape::Diamond => [a, a],
        Shape::RotatedSquare => [s.width / std::f64::consts::SQRT_2; 2],
    }
}

/// The width the structure presents across the drift (m): 141 m for the paper's rotated square.
pub fn presented_width(s: &Structure) -> f64 {
    2.0 * half_extent(s)[1]
}

/// Whether the point (x, y) lies inside or on the outline of the structure.
pub fn contains(s: &Structure, x: f64, y: f64) -> bool {
    let a = 0.5 * s.width * (1.0 + OUTLINE_SLACK);
    let (dx, dy) = ((x - s.center[0]).abs(), (y - s.center[1]).abs());
    match s.shape {
        Shape::Circle => dx * dx + dy * dy <= a * a,
        Shape::Square => dx <= a && dy <= a,
        // Regular octagon with inradius a: the diagonal flats are also at distance a.
        Shape::Octagon => dx <= a && dy <= a && dx + dy <= a * std::f64::consts::SQRT_2,
        // Diagonal = width: a square rotated 45 degrees with half-diagonal a.
        Shape::Diamond => dx + dy <= a,
        // Side = width rotated 45 degrees: half-diagonal = width / sqrt 2.
        Shape::RotatedSquare => dx + dy <= 2.0 * a / std::f64::consts::SQRT_2,
    }
}

/// The no-slip mask: `true` at every velocity node inside any structure.
pub fn node_mask(grid: &Grid, structures: &[Structure]) -> Vec<bool> {
    let mut mask = vec![false; grid.nodes()];
    for i in 0..=grid.nx {
        for j in 0..=grid.ny {
            let (x, y) = grid.node_xy(i, j);
            mask[grid.node(i, j)] = structures.iter().any(|s| contains(s, x, y));
        }
    }
    mask
}
