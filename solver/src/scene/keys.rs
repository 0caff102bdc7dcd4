//! Every scene key's unit, allowed range and meaning, written once. `icepic scene` prints them
//! as the comments of its TOML and the book's scene reference is generated from them (a test
//! compares the committed page with the generator's output), so the two cannot drift apart.
//! Tests also hold the table to the code: it lists exactly the keys a scene serializes, and
//! each range given as a bound ([`Range`] but `Text`) is the one [`Scene::validate`] enforces.

use super::Scene;

/// The allowed values of a key. The bounds are checked against `Scene::validate` by a test;
/// `Text` states a rule that involves other keys in words.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A number > 0.
    Positive,
    /// A number >= 0.
    NonNegative,
    /// lo < x < hi.
    Open(f64, f64),
    /// lo < x <= hi.
    OpenClosed(f64, f64),
    /// lo <= x <= hi.
    Closed(f64, f64),
    /// An integer >= 1.
    AtLeastOne,
    /// true or false.
    Bool,
    /// Any finite number.
    Finite,
    /// One of the listed words.
    OneOf(&'static [&'static str]),
    /// A rule in words (it involves other keys).
    Text(&'static str),
}

impl Range {
    /// The range in words, `name` standing for the value.
    pub fn describe(&self, name: &str) -> String {
        match self {
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::Open(lo, hi) => format!("{lo} < {name} < {hi}"),
            Range::OpenClosed(lo, hi) => format!("{lo} < {name} <= {hi}"),
            Range::Closed(lo, hi) => format!("{lo} <= {name} <= {hi}"),
            Range::AtLeastOne => "an integer >= 1".into(),
            Range::Bool => "true or false".into(),
            Range::Finite => "any number".into(),
            Range::OneOf(words) => words.iter().map(|w| format!("\"{w}\"")).collect::<Vec<_>>().join(", "),
            Range::Text(t) => (*t).into(),
        }
    }
}

/// One key of a table.
#[derive(Debug, Clone, Copy)]
pub struct KeyDoc {
    /// The key inside its table (`cell_size`).
    pub name: &'static str,
    /// SI unit, or "-" for a number without one, a word or a flag.
    pub unit: &'static str,
    pub range: Range,
    /// What the key means, and where the paper is silent, the source of its default.
    pub meaning: &'static str,
    /// What an optional key (unset by default) means when it is left out.
    pub unset: Option<&'static str>,
}

/// One table of the scene file.
#[derive(Debug, Clone, Copy)]
pub struct TableDoc {
    /// `domain`, `structure`, ...
    pub name: &'static str,
    /// A title of a few words.
    pub title: &'static str,
    /// What the table describes, a sentence or two.
    pub about: &'static str,
    pub keys: &'static [KeyDoc],
}

impl TableDoc {
    pub fn key(&self, name: &str) -> Option<&KeyDoc> {
        self.keys.iter().find(|k| k.name == name)
    }
}

const fn key(name: &'static str, unit: &'static str, range: Range, meaning: &'static str) -> KeyDoc {
    KeyDoc { name, unit, range, meaning, unset: None }
}

const fn optional(
    name: &'static str,
    unit: &'static str,
    range: Range,
    meaning: &'static str,
    unset: &'static str,
) -> KeyDoc {
    KeyDoc { name, unit, range, meaning, unset: Some(unset) }
}

/// The scene file's tables in the order `icepic scene` prints them.
pub const TABLES: &[TableDoc] = &[
    TableDoc {
        name: "domain",
        title: "the channel",
        about: "x along the drift, y across it. Walls (full slip) at y = 0 and y = width; open edges at x = 0 \
                and x = length, where ice leaves. At most 4,000,000 velocity nodes \
                ((length/cell_size + 1) (width/cell_size + 1)), checked before anything is allocated.",
        keys: &[
            key(
                "length",
                "m",
                Range::Text("a whole multiple (>= 2) of cell_size"),
                "extent along x (paper: 130 cells of 10 m)",
            ),
            key(
                "width",
                "m",
                Range::Text("a whole multiple (>= 2) of cell_size"),
                "extent along y (paper: 50 cells of 10 m)",
            ),
            key("cell_size", "m", Range::Positive, "square cell size (paper: 10 m)"),
        ],
    },
    TableDoc {
        name: "structure",
        title: "the structure(s)",
        about: "One `[structure]` table, or an array of `[[structure]]` tables for several structures \
                (`--set structure[1].center=[400,150]` addresses the second). Each must lie wholly inside the \
                domain (touching a wall is allowed) and cover at least one grid node.",
        keys: &[
            key(
                "shape",
                "-",
                Range::OneOf(&["circle", "square", "octagon", "diamond", "rotated_square"]),
                "circle: diameter = width; square: side = width, a face normal to the drift; octagon: flat to \
                 flat = width, a flat normal to the drift; diamond: a square rotated 45 degrees whose diagonal is \
                 the width; rotated_square: a square of side width rotated 45 degrees, presenting sqrt(2) width \
                 (the paper's 141 m)",
            ),
            key("width", "m", Range::Positive, "width across the drift (for rotated_square, the side before rotation)"),
            key(
                "center",
                "m",
                Range::Text("[x, y], the whole structure inside the domain"),
                "centre (x, y); the default puts the upstream face at the paper's node 51 (x = 510 m)",
            ),
        ],
    },
    TableDoc {
        name: "ice",
        title: "the broken-ice cover at t = 0",
        about: "A rectangle of uniform thickness and concentration, drifting with the current. Each cell it \
                covers gets round(particles_per_cell A f) particles (f the part of the cell inside the rectangle), \
                in rows at equal intervals, so the initial concentration is exactly A away from the edges \
                (section 3). Particles that would start inside a structure are left out; x_min = x_max is a \
                valid scene with no ice.",
        keys: &[
            key("thickness", "m", Range::Positive, "floe thickness h (paper base case: 1 m)"),
            key("concentration", "-", Range::OpenClosed(0.0, 1.0), "initial concentration A (paper: 0.8)"),
            key(
                "x_min",
                "m",
                Range::Text("0 <= x_min <= x_max"),
                "smallest x of the cover, its downstream edge (the paper's node 30)",
            ),
            key(
                "x_max",
                "m",
                Range::Text("x_min <= x_max <= domain.length"),
                "largest x of the cover, its upstream edge (node 130)",
            ),
            optional(
                "y_min",
                "m",
                Range::Text("0 <= y_min <= y_max"),
                "smallest y of the cover",
                "0: the cover reaches the wall at y = 0",
            ),
            optional(
                "y_max",
                "m",
                Range::Text("y_min <= y_max <= domain.width"),
                "largest y of the cover",
                "domain.width: the cover reaches the wall at y = width",
            ),
            key(
                "particles_per_cell",
                "-",
                Range::Positive,
                "particles per cell at concentration 1 (paper: \"approximately 30\"); at most 2e7 particles in all",
            ),
            key("density", "kg/m^3", Range::Positive, "ice density rho_i (not in the paper: MITgcm's 910)"),
        ],
    },
    TableDoc {
        name: "drift",
        title: "what drives the ice",
        about: "A uniform water current toward -x, the ice starting at the same velocity, and an optional \
                uniform wind; quadratic drag (Eq. 2.2, 2.3). Speeds are measured along the drift, toward -x; the \
                wind may blow at an angle to it.",
        keys: &[
            key(
                "speed",
                "m/s",
                Range::NonNegative,
                "water current speed V toward -x; the ice starts at this velocity (paper: 0.5)",
            ),
            key(
                "wind_speed",
                "m/s",
                Range::Finite,
                "wind speed along wind_direction_deg (toward -x by default); negative blows the other way; \
                 0 = no wind term",
            ),
            key(
                "wind_direction_deg",
                "degree",
                Range::Closed(-180.0, 180.0),
                "the wind's direction, the angle from the drift direction (-x) toward +y: 0 along the drift, \
                 90 across the channel toward y = width; the wind is wind_speed (-cos, sin) of it and the air \
                 stress c_a rho_a |U_a| U_a (Eq. 2.2)",
            ),
            key(
                "water_drag",
                "-",
                Range::NonNegative,
                "water drag coefficient c_w (not in the paper: MITgcm, ClimaSeaIce, neXtSIM)",
            ),
            key("water_density", "kg/m^3", Range::Positive, "water density rho_w (MITgcm, CICE)"),
            key("air_drag", "-", Range::NonNegative, "air drag coefficient c_a (neXtSIM, CICE's box test)"),
            key("air_density", "kg/m^3", Range::Positive, "air density rho_a (peer sea-ice codes)"),
        ],
    },
    TableDoc {
        name: "rheology",
        title: "viscous-plastic Mohr-Coulomb (Eq. 2.4-2.7)",
        about: "Stresses and pressure are vertically integrated (N/m): p = P* h exp(-K (1 - A)) with P* in N/m^2 \
                and h in m (Eq. 2.5).",
        keys: &[
            key(
                "friction_angle_deg",
                "degree",
                Range::Open(0.0, 90.0),
                "angle of internal friction phi (paper base case: 40)",
            ),
            key("p_star", "N/m^2", Range::Positive, "reference strength P* in Eq. 2.5 (paper: 15 kPa)"),
            key(
                "k",
                "-",
                Range::NonNegative,
                "concentration exponent K in Eq. 2.5 (not in the paper: Hibler's 1979 C = 20, as MITgcm and CICE)",
            ),
            key("e0", "1/s", Range::Positive, "threshold strain rate e0 in Eq. 2.7 (paper: 1e-20)"),
            key(
                "tension_cutoff",
                "-",
                Range::Bool,
                "section 2.2: eta reduced so that the largest principal stress is zero",
            ),
            key(
                "relaxation_time",
                "s",
                Range::NonNegative,
                "viscoplastic regularisation tau: eta = p sin(phi)/Delta + p tau (Needleman 1988); 0 is the \
                 paper's rate-independent law; not applied to the tension cut-off",
            ),
            key(
                "floe_length",
                "m",
                Range::NonNegative,
                "floe length l of the nonlocal law (the strain rate that sets eta smoothed over about l; \
                 l ~ floe size); 0 is the paper's local law, bit for bit; needs solver.nonlinear = \"newton\"",
            ),
        ],
    },
    TableDoc {
        name: "time",
        title: "the time span and the step",
        about: "An adaptive run records every accepted step at its own time, with its dt and the attempts \
                rejected before it. cfl, dt_max, dt_min and max_pressure_change are allowed only with \
                adaptive = true and are written out only when set.",
        keys: &[
            key(
                "dt",
                "s",
                Range::Positive,
                "time step (not in the paper; 1 s before 3 s became the default); with adaptive, the first step. The force \
                 needs about 0.15 cell_size / speed at most (3 s on the base case; see the book's \
                 performance and convergence pages)",
            ),
            key(
                "duration",
                "s",
                Range::Text(">= dt, at most 1e6 steps"),
                "simulated time: long enough for the peak (~120 s in the paper) and the plateau",
            ),
            key(
                "adaptive",
                "-",
                Range::Bool,
                "a step whose momentum solve fails is retried from the saved state with dt halved, and dt grows \
                 back by 1.5 after 5 accepted steps; false: every step is dt and a failed step stops the run",
            ),
            optional(
                "cfl",
                "-",
                Range::Positive,
                "with adaptive: the largest Courant number max |u| dt / dx of a step, |u| the largest node \
                 speed at its start",
                "1: a particle crosses at most one cell a step",
            ),
            optional("dt_max", "s", Range::Text(">= dt"), "with adaptive: the largest step", "dt"),
            optional(
                "dt_min",
                "s",
                Range::Text("0 < dt_min <= dt, duration / dt_min at most 1e6"),
                "with adaptive: the smallest step; a step that fails at it stops the run",
                "dt / 1024, or duration / 1e6 if larger",
            ),
            optional(
                "max_pressure_change",
                "-",
                Range::Positive,
                "with adaptive: the largest splitting error of a step, the pressure-weighted mean relative \
                 change of the pressure over the step; a step above it is retried with dt halved and the next \
                 is sized to 0.6 of it",
                "no such bound",
            ),
        ],
    },
    TableDoc {
        name: "record",
        title: "what to keep",
        about: "The force history is always kept.",
        keys: &[
            key(
                "diagnostics",
                "-",
                Range::Bool,
                "write the per-step solver diagnostics (iterations, residuals, volumes) into run.mcap as its \
                 /diagnostics channel; the summary and force.csv are computed from them either way",
            ),
            key(
                "fields_every",
                "steps",
                Range::Text("an integer >= 0"),
                "keep a snapshot of the grid fields every this many steps in run.mcap (0 = never)",
            ),
        ],
    },
    TableDoc {
        name: "solver",
        title: "how the scene is computed",
        about: "None of these is physics: each is a numerical choice the paper leaves open.",
        keys: &[
            key(
                "nonlinear",
                "-",
                Range::OneOf(&["newton", "zhang_hibler"]),
                "the nonlinear iteration of a step: Newton's method with a line search on the step's convex \
                 potential, or the paper's App. B (two decoupled levels a pseudo-time iteration, viscosities \
                 lagged)",
            ),
            key(
                "linear",
                "-",
                Range::OneOf(&["sparse_cholesky", "direct", "sor"]),
                "linear solver: sparse Cholesky with a nested-dissection ordering, banded Cholesky (the same \
                 solution, the same bits on every x86-64 machine) or the paper's point SOR (zhang_hibler only)",
            ),
            key("max_pseudo_iterations", "-", Range::AtLeastOne, "nonlinear iterations at most a step"),
            key(
                "pseudo_tolerance",
                "m/s",
                Range::Positive,
                "the loop stops when the residual of Eq. 2.1, scaled to a velocity by the node's inertia and \
                 drag (|R| / (A (M/dt + D))), is below this at every node",
            ),
            key("sor_omega", "-", Range::Open(0.0, 2.0), "point SOR relaxation factor"),
            key("max_sor_sweeps", "-", Range::AtLeastOne, "point SOR sweeps at most a linear solve"),
            key(
                "linear_tolerance",
                "m/s",
                Range::Positive,
                "point SOR stops when the linear residual, scaled the same way, is below this",
            ),
            key(
                "min_thickness",
                "m",
                Range::Positive,
                "mean-thickness floor for the mass of open-water nodes (section 2.3; MITgcm's HICE_reg)",
            ),
            key(
                "delta_min",
                "1/s",
                Range::NonNegative,
                "numerical floor on Delta beside e0, Delta = max(|e1 - e2|, e0, delta_min), so that the \
                 systems stay solvable in double precision; 0 turns it off",
            ),
            key(
                "momentum_advection",
                "-",
                Range::Bool,
                "keep the momentum advection terms of App. B (u du/dx + v du/dy at u^n)",
            ),
            key(
                "momentum_transport",
                "-",
                Range::OneOf(&["semi_lagrangian", "particles"]),
                "how the advection terms carry momentum: the node's velocity at its departure point, or a \
                 velocity carried on each particle (FLIP: momentum is conserved)",
            ),
            key(
                "flip",
                "-",
                Range::Closed(0.0, 1.0),
                "with momentum_transport = \"particles\": the FLIP fraction of the particles' velocity update \
                 (1 pure FLIP, 0 pure PIC)",
            ),
            key(
                "shock_viscosity",
                "-",
                Range::NonNegative,
                "coefficient c_q of the shock viscosity q = c_q rho_i h A c dx max(-div u, 0) added to the \
                 pressure in compressing cells (von Neumann & Richtmyer 1950); 0 is the paper's scheme",
            ),
            key(
                "factorisation",
                "-",
                Range::OneOf(&["tiled", "row_dot"]),
                "how the banded Cholesky of linear = \"direct\" is computed: 4 x 2 register tiles or one dot \
                 product an entry; the same factor to round-off, each bit-reproducible",
            ),
        ],
    },
];

/// The documentation of a table by name.
pub fn table(name: &str) -> Option<&'static TableDoc> {
    TABLES.iter().find(|t| t.name == name)
}

/// A value as a scene file would give it, numbers in the shortest form that reads back to the
/// same bits (1e-20, not 0.00000000000000000001).
pub fn format_value(value: &toml::Value) -> String {
    match value {
        toml::Value::Float(x) => format_float(*x),
        toml::Value::Array(items) => {
            format!("[{}]", items.iter().map(format_value).collect::<Vec<_>>().join(", "))
        }
        other => other.to_string(),
    }
}

fn format_float(x: f64) -> String {
    // Debug prints 1e-20 as 1e-20, 1300.0 as 1300.0 and 0.0055 as 0.0055: all valid TOML floats.
    format!("{x:?}")
}

fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars.next().map(|c| c.to_uppercase().chain(chars).collect()).unwrap_or_default()
}

fn wrap_comment(out: &mut String, text: &str, indent: &str) {
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && indent.len() + 2 + line.len() + 1 + word.len() > 98 {
            out.push_str(&format!("{indent}# {line}\n"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&format!("{indent}# {line}\n"));
    }
}

impl Scene {
    /// The scene as TOML with every key commented (unit, range, meaning), optional keys that are
    /// unset shown commented out with what unset means. Reads back to the same scene.
    pub fn commented_toml(&self) -> String {
        let root = toml::Value::try_from(self).expect("a scene always converts to TOML");
        let mut out = String::from(
            "# An icepic scene. Units are SI; stresses are vertically integrated (N/m). The drift is along -x.\n\
             # A scene file may give any subset of these keys; the others take the values shown (the paper's\n\
             # base case). Unknown keys are errors.\n",
        );
        for t in TABLES {
            let value = &root[t.name];
            let tables: Vec<&toml::Table> = match value {
                toml::Value::Table(one) => vec![one],
                toml::Value::Array(many) => many.iter().filter_map(|v| v.as_table()).collect(),
                _ => unreachable!("every scene table is a table or an array of tables"),
            };
            for (n, table) in tables.iter().enumerate() {
                out.push('\n');
                if n == 0 {
                    wrap_comment(&mut out, &format!("[{}]: {}. {}", t.name, t.title, t.about.replace('`', "")), "");
                }
                let header = if matches!(value, toml::Value::Array(_)) { "[[" } else { "[" };
                let close = if header == "[[" { "]]" } else { "]" };
                out.push_str(&format!("{header}{}{close}\n", t.name));
                for k in t.keys {
                    let range = k.range.describe(k.name);
                    let unit = if k.unit == "-" { String::new() } else { format!("{}; ", k.unit) };
                    wrap_comment(&mut out, &format!("{}. [{unit}{range}]", capitalised(k.meaning)), "");
                    match (table.get(k.name), k.unset) {
                        (Some(v), _) => out.push_str(&format!("{} = {}\n", k.name, format_value(v))),
                        (None, Some(unset)) => out.push_str(&format!("# {} =   (when unset, {unset})\n", k.name)),
                        (None, None) => unreachable!("a required key is always serialized"),
                    }
                }
            }
        }
        out
    }

    /// The scene reference of the book (markdown): a section per table, a row per key with its
    /// unit, the default (this scene's value), the allowed range and the meaning.
    pub fn reference_markdown() -> String {
        let scene = Scene::default();
        let root = toml::Value::try_from(&scene).expect("a scene always converts to TOML");
        let mut out = String::from(
            "<!-- Generated by `icepic scene --reference` from solver/src/scene/keys.rs; do not edit:\n     \
             tests/docs_reference.rs fails when this page and the generator differ. -->\n\n\
             # Scene reference\n\n\
             Units are SI. Stresses and pressure are vertically integrated (N/m): p = P* h exp(-K (1 - A)) with\n\
             P* in N/m^2 and h in m. The drift is along -x: speeds are measured along the drift, so a negative\n\
             wind speed is a wind opposing the current. A scene file may give any subset of the keys; the\n\
             others take the defaults below, the paper's base case (section 3) and, where the paper is silent,\n\
             the values of [the physics choices](../physics.md#choices-the-paper-leaves-open). Unknown keys are\n\
             errors, and a value out of its range is an error naming the key and the range.\n\n\
             `icepic scene` prints the same keys as commented TOML.\n",
        );
        for t in TABLES {
            out.push_str(&format!("\n## `[{}]`: {}\n\n{}\n\n", t.name, t.title, t.about));
            out.push_str("| key | unit | default | range | meaning |\n| --- | --- | --- | --- | --- |\n");
            let table = match &root[t.name] {
                toml::Value::Array(many) => many[0].as_table().cloned().unwrap_or_default(),
                v => v.as_table().cloned().unwrap_or_default(),
            };
            for k in t.keys {
                let default = match (table.get(k.name), k.unset) {
                    (Some(v), _) => format!("`{}`", format_value(v)),
                    (None, Some(unset)) => format!("unset ({unset})"),
                    (None, None) => unreachable!("a required key is always serialized"),
                };
                let cell = |s: &str| s.replace('|', "\\|");
                out.push_str(&format!(
                    "| `{}` | {} | {} | {} | {} |\n",
                    k.name,
                    k.unit,
                    cell(&default),
                    cell(&k.range.describe(k.name)),
                    cell(k.meaning)
                ));
            }
        }
        out
    }
}
