//! A scene says what is there: domain, structure(s), ice, drift, rheology, time span, and what
//! to record. How we compute it lives in [`crate::settings::SolverSettings`] (the `[solver]`
//! table of the same file).
//!
//! Units are SI throughout. Stresses are vertically integrated (N/m), as in Eq. 2.5 where
//! p = P* h exp(-K(1-A)) with P* in N/m^2 and h in m; for h = 1 m the paper's "kPa" and our
//! kN/m coincide. The drift is along -x (the paper's Fig. 1): speeds are measured along the
//! drift, so a negative `wind_speed` is wind opposing the current, and the wind's direction is
//! an angle from the drift direction (-x) toward +y.
//!
//! Defaults are the paper's base case (section 3) and, where the paper is silent, values from
//! the literature and peer sea-ice codes, with their sources given on each field. The structure
//! types ([`Shape`], [`Structure`], [`Structures`]) live with their geometry in
//! [`crate::structure`].

use serde::{Deserialize, Serialize};

use crate::error::SceneError;
use crate::settings::SolverSettings;
pub use crate::structure::{Shape, Structure, Structures};

pub mod keys;
mod overrides;

/// A whole scene file. Unknown keys are rejected (`deny_unknown_fields`) so that a typo never
/// silently falls back to a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    pub domain: Domain,
    /// One structure (`[structure]`) or several (`[[structure]]`).
    pub structure: Structures,
    pub ice: Ice,
    pub drift: Drift,
    pub rheology: Rheology,
    pub time: Time,
    pub record: Record,
    pub solver: SolverSettings,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            domain: Domain::default(),
            structure: Structures::One(Structure::default()),
            ice: Ice::default(),
            drift: Drift::default(),
            rheology: Rheology::default(),
            time: Time::default(),
            record: Record::default(),
            solver: SolverSettings::default(),
        }
    }
}

/// The rectangular channel: x along the drift axis, y across it. Walls at y = 0 and y = width
/// (full slip); open edges at x = 0 and x = length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Domain {
    /// Extent along x (m). Paper: 130 cells of 10 m.
    pub length: f64,
    /// Extent along y (m). Paper: 50 cells of 10 m.
    pub width: f64,
    /// Square cell size (m). Paper: 10 m.
    pub cell_size: f64,
}

impl Default for Domain {
    fn default() -> Self {
        Domain { length: 1300.0, width: 500.0, cell_size: 10.0 }
    }
}

/// The broken-ice cover at t = 0: a rectangle of uniform thickness and concentration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ice {
    /// Floe thickness h (m). Paper base case: 1 m.
    pub thickness: f64,
    /// Initial concentration A (area fraction, 0 < A <= 1). Paper: 0.8.
    pub concentration: f64,
    /// Smallest and largest x of the initial cover (m): with the drift toward -x, x_min is its
    /// downstream edge and x_max its upstream edge. Paper: node 30 to node 130.
    pub x_min: f64,
    pub x_max: f64,
    /// Extent across the channel (m); defaults to the full width (`null` = wall to wall).
    pub y_min: Option<f64>,
    pub y_max: Option<f64>,
    /// Particles per cell at concentration 1 (section 3: "approximately 30").
    pub particles_per_cell: f64,
    /// Ice density (kg/m^3). Not in the paper; MITgcm's 910 (peer codes use 900-917: neXtSIM 900, CICE 917).
    pub density: f64,
}

impl Default for Ice {
    fn default() -> Self {
        Ice {
            thickness: 1.0,
            concentration: 0.8,
            x_min: 300.0,
            x_max: 1300.0,
            y_min: None,
            y_max: None,
            particles_per_cell: 30.0,
            density: 910.0,
        }
    }
}

/// What drives the ice: a uniform water current toward -x (the ice starts at the same speed)
/// and an optional uniform wind. Quadratic drag, Eq. 2.2 and 2.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Drift {
    /// Water current speed V toward -x (m/s); the ice starts at this velocity. Paper: 0.5.
    pub speed: f64,
    /// Wind speed (m/s) along `wind_direction_deg`; negative blows the other way; 0 = no wind
    /// term at all.
    pub wind_speed: f64,
    /// The wind's direction (degrees, -180..180): the angle from the drift direction (-x)
    /// toward +y, so 0 is along the drift (the air stress toward -x only), 90 across the channel
    /// toward the wall at y = width. The wind vector is
    /// U_a = wind_speed (-cos theta, sin theta).
    pub wind_direction_deg: f64,
    /// Water drag coefficient c_w. Not in the paper; 0.0055 (MITgcm, ClimaSeaIce, neXtSIM; CICE 0.00536).
    pub water_drag: f64,
    /// Water density rho_w (kg/m^3); 1026 (MITgcm, CICE).
    pub water_density: f64,
    /// Air drag coefficient c_a; 0.0012 (neXtSIM, CICE's box test; MITgcm 0.001).
    pub air_drag: f64,
    /// Air density rho_a (kg/m^3); 1.3 (peer sea-ice codes).
    pub air_density: f64,
}

impl Default for Drift {
    fn default() -> Self {
        Drift {
            speed: 0.5,
            wind_speed: 0.0,
            wind_direction_deg: 0.0,
            water_drag: 0.0055,
            water_density: 1026.0,
            air_drag: 0.0012,
            air_density: 1.3,
        }
    }
}

/// Viscous-plastic Mohr-Coulomb rheology (Eq. 2.4-2.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rheology {
    /// Angle of internal friction phi (degrees, 0 < phi < 90). Paper base case: 40.
    pub friction_angle_deg: f64,
    /// Reference strength P* (N/m^2) in Eq. 2.5. Paper: 15 kPa.
    pub p_star: f64,
    /// Concentration exponent K in Eq. 2.5. Not in the paper; Hibler's (1979) C = 20, as MITgcm and CICE.
    pub k: f64,
    /// Threshold strain rate e0 in Eq. 2.7 (1/s). Paper: 1e-20.
    pub e0: f64,
    /// Tension cut-off (section 2.2): eta reduced so that the largest principal stress is zero.
    pub tension_cutoff: bool,
    /// Viscoplastic relaxation time tau (s): eta = p sin(phi)/Delta + p tau, so the Mohr radius
    /// grows with the strain rate, p (sin(phi) + tau Delta) (see [`crate::rheology`]). 0, the
    /// default, is the paper's rate-independent law.
    pub relaxation_time: f64,
    /// Floe length l (m) of the nonlocal law ([`crate::momentum::floe_length`]): the strain
    /// rate that sets eta is smoothed over about l, so a shear band has a width set by l, not
    /// by the cell. Of the order of the floe size (see the module). 0, the default, is the
    /// paper's local law,
    /// bit for bit. Needs `solver.nonlinear = "newton"`.
    pub floe_length: f64,
}

impl Default for Rheology {
    fn default() -> Self {
        Rheology {
            friction_angle_deg: 40.0,
            p_star: 15_000.0,
            k: 20.0,
            e0: 1e-20,
            tension_cutoff: true,
            relaxation_time: 0.0,
            floe_length: 0.0,
        }
    }
}

impl Rheology {
    pub fn sin_phi(&self) -> f64 {
        self.friction_angle_deg.to_radians().sin()
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Time {
    /// Time step (s). Not in the paper. 3 s (1 s before): on the base case at 10 m cells the
    /// fastest step within 1 % of the peak and 2 % L2 of the force history against a fixed
    /// 0.5 s, 60-particle, 1e-7 m/s reference (-0.83 %, 1.71 %; 4 s: 5.3 % L2; the book's
    /// Performance page). The force's limit is the transport Courant number V dt / dx (0.15
    /// here), not a fixed time: a faster drift or finer cells need a smaller step
    /// (measurements: the book's Convergence page).
    /// With `adaptive`, the first step and, unless `dt_max` is given, the largest.
    pub dt: f64,
    /// Simulated time (s). Long enough for the peak (~120 s in the paper) and the plateau.
    pub duration: f64,
    /// Adaptive time step ([`crate::step_control`]): a step whose momentum solve fails is
    /// retried from the saved state with dt halved, and dt grows back by 1.5 after 5 accepted
    /// steps, bounded by `cfl` and `dt_max`. Default true: a run does not stop where a smaller
    /// step would have converged (examples: the book's Convergence page). A run in which no
    /// step fails and the CFL bound never binds is bit-identical to the fixed-step run. false:
    /// every step is `dt`.
    pub adaptive: bool,
    /// With `adaptive`: the largest Courant number max |u| dt / dx of a step, |u| the largest
    /// node speed at its start (the speed the particles are advected with). Unset: 1, a
    /// particle crosses at most one cell per step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cfl: Option<f64>,
    /// With `adaptive`: the largest step (s), >= `dt`. Unset: `dt`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_max: Option<f64>,
    /// With `adaptive`: the smallest step (s), 0 < dt_min <= dt; a step that fails at it stops
    /// the run. Unset: dt / 1024 (ten halvings), raised to duration / 1e6 where that is larger,
    /// so that an unset dt_min never exceeds the step limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_min: Option<f64>,
    /// With `adaptive`: the largest splitting error a step may make, measured as the relative
    /// change of the pressure that its momentum solve holds fixed
    /// ([`crate::pressure::relative_change`], dimensionless). A step above it is retried with
    /// dt halved, and the next step is sized to `PRESSURE_CHANGE_TARGET` of it from the rate
    /// just measured, so with a `dt_max` above `dt` the step grows only as far as the
    /// pressure's rate of change allows. Unset: no such bound (the step is then limited by
    /// `dt_max` and `cfl` alone, and grows only where no solve fails).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_pressure_change: Option<f64>,
}

impl Default for Time {
    fn default() -> Self {
        Time {
            dt: 3.0,
            duration: 300.0,
            adaptive: true,
            cfl: None,
            dt_max: None,
            dt_min: None,
            max_pressure_change: None,
        }
    }
}

/// Default `time.cfl` of an adaptive run.
pub const DEFAULT_CFL: f64 = 1.0;
/// Default `time.dt_min` of an adaptive run, as a fraction of `time.dt`: ten halvings.
pub const DEFAULT_DT_MIN_FRACTION: f64 = 1.0 / 1024.0;

impl Time {
    /// The Courant number bound of an adaptive run.
    pub fn cfl(&self) -> f64 {
        self.cfl.unwrap_or(DEFAULT_CFL)
    }
    /// The largest step of an adaptive run (s).
    pub fn dt_max(&self) -> f64 {
        self.dt_max.unwrap_or(self.dt)
    }
    /// The smallest step of an adaptive run (s).
    pub fn dt_min(&self) -> f64 {
        self.dt_min.unwrap_or_else(|| (self.dt * DEFAULT_DT_MIN_FRACTION).max(self.duration / MAX_STEPS).min(self.dt))
    }
}

/// What to record. The force history is always kept (it is the product); the rest costs only
/// when asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Record {
    /// Write the per-step solver diagnostics (iterations, residuals, volumes) into the run file
    /// as its `/diagnostics` channel (`icepic_harness::record`); the run's summary is computed from
    /// them either way.
    pub diagnostics: bool,
    /// Keep a snapshot of the grid fields every this many steps (0 = never).
    pub fields_every: u32,
}

impl Default for Record {
    fn default() -> Self {
        Record { diagnostics: true, fields_every: 0 }
    }
}

/// Largest grid we agree to allocate, in velocity nodes (about 100 MB of solver state).
pub const MAX_NODES: usize = 4_000_000;
/// Largest particle count we agree to allocate.
pub const MAX_PARTICLES: f64 = 2.0e7;
/// Most time steps we agree to run: the force history and diagnostics are kept per step
/// (a few hundred bytes each), and the base case needs 300.
pub const MAX_STEPS: f64 = 1.0e6;

impl Scene {
    /// Parse a TOML scene. Syntax errors carry line and column; unknown keys and wrong types
    /// also name the dotted key (`domain.length`, `structure[1].width`).
    pub fn from_toml(text: &str) -> Result<Scene, SceneError> {
        let de = toml::Deserializer::parse(text).map_err(|e| SceneError::from_toml_in(e, text))?;
        let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            SceneError::from_toml_at(e.into_inner(), text, Some(&path))
        })?;
        scene.validate()?;
        Ok(scene)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serializes")
    }

    pub fn structures(&self) -> &[Structure] {
        self.structure.as_slice()
    }

    /// Number of cells along x and y.
    pub fn cells(&self) -> (usize, usize) {
        let d = &self.domain;
        ((d.length / d.cell_size).round() as usize, (d.width / d.cell_size).round() as usize)
    }

    /// Steps of a fixed-step run, duration / dt. An adaptive run's count is known only at its end
    /// (this is its count if every step were `time.dt`).
    pub fn steps(&self) -> usize {
        (self.time.duration / self.time.dt).round() as usize
    }

    /// Check every value against its allowed range, table by table; the error names the key.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.validate_domain()?;
        self.validate_structures()?;
        self.validate_ice()?;
        self.validate_drift()?;
        self.validate_rheology()?;
        self.validate_time()?;
        self.solver.validate()?;
        Ok(())
    }

    /// `[domain]`: positive sizes, whole multiples of the cell size, the node limit.
    fn validate_domain(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let d = &self.domain;
        positive("domain.cell_size", d.cell_size)?;
        positive("domain.length", d.length)?;
        positive("domain.width", d.width)?;
        for (key, len) in [("domain.length", d.length), ("domain.width", d.width)] {
            let n = len / d.cell_size;
            if n < 2.0 - 1e-9 || (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                return Err(SceneError::range(
                    key,
                    len,
                    format!("a whole multiple (>= 2) of domain.cell_size = {}", d.cell_size),
                ));
            }
        }
        // Estimated in f64 before anything is allocated (or an integer could overflow).
        let (cells_x, cells_y) = ((d.length / d.cell_size).round(), (d.width / d.cell_size).round());
        let nodes = (cells_x + 1.0) * (cells_y + 1.0);
        // A NaN count (from an infinite length, say) is refused too.
        if nodes.is_nan() || nodes > MAX_NODES as f64 {
            return Err(SceneError::TooLarge {
                what: format!("{cells_x:.4e} x {cells_y:.4e} cells ({nodes:.3e} velocity nodes)"),
                limit: format!("at most {MAX_NODES} nodes: raise domain.cell_size or shrink the domain"),
            });
        }
        Ok(())
    }

    /// `[structure]` (each of `[[structure]]`): a positive width, wholly inside the domain, covering a node.
    fn validate_structures(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let d = &self.domain;
        let shapes = self.structures();
        for (n, s) in shapes.iter().enumerate() {
            let key = |f: &str| {
                if shapes.len() == 1 {
                    format!("structure.{f}")
                } else {
                    format!("structure[{n}].{f}")
                }
            };
            positive(&key("width"), s.width)?;
            let half = crate::structure::half_extent(s);
            let [cx, cy] = s.center;
            finite(&key("center"), cx)?;
            finite(&key("center"), cy)?;
            if cx - half[0] < 0.0 || cx + half[0] > d.length || cy - half[1] < 0.0 || cy + half[1] > d.width {
                return Err(SceneError::range(
                    &key("center"),
                    format!("[{cx}, {cy}] with half-extent [{:.1}, {:.1}]", half[0], half[1]),
                    format!(
                        "the whole structure inside the domain: x in [{:.1}, {:.1}], y in [{:.1}, {:.1}]",
                        half[0],
                        d.length - half[0],
                        half[1],
                        d.width - half[1]
                    ),
                ));
            }
            if !covers_a_node(s, d.cell_size) {
                return Err(SceneError::range(
                    &key("width"),
                    s.width,
                    format!(
                        "a size that covers at least one grid node (domain.cell_size = {}); \
                         a structure between nodes would not be seen by the ice",
                        d.cell_size
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `[ice]`: the cover inside the domain, the particle limit.
    fn validate_ice(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let d = &self.domain;
        let i = &self.ice;
        positive("ice.thickness", i.thickness)?;
        in_range_open_closed("ice.concentration", i.concentration, 0.0, 1.0)?;
        positive("ice.particles_per_cell", i.particles_per_cell)?;
        positive("ice.density", i.density)?;
        within("ice.x_min", i.x_min, 0.0, d.length)?;
        within("ice.x_max", i.x_max, 0.0, d.length)?;
        if i.x_max < i.x_min {
            return Err(SceneError::range("ice.x_max", i.x_max, format!(">= ice.x_min = {}", i.x_min)));
        }
        let (y0, y1) = self.ice_y_range();
        within("ice.y_min", y0, 0.0, d.width)?;
        within("ice.y_max", y1, 0.0, d.width)?;
        if y1 < y0 {
            return Err(SceneError::range("ice.y_max", y1, format!(">= ice.y_min = {y0}")));
        }
        let particles =
            (i.x_max - i.x_min) * (y1 - y0) / (d.cell_size * d.cell_size) * i.particles_per_cell * i.concentration;
        if particles > MAX_PARTICLES {
            return Err(SceneError::TooLarge {
                what: format!("about {particles:.3e} particles"),
                limit: format!("at most {MAX_PARTICLES:.0e}: lower ice.particles_per_cell or raise domain.cell_size"),
            });
        }
        Ok(())
    }

    /// `[drift]`: speeds, drag coefficients and densities.
    fn validate_drift(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let r = &self.drift;
        non_negative("drift.speed", r.speed)?;
        finite("drift.wind_speed", r.wind_speed)?;
        within("drift.wind_direction_deg", r.wind_direction_deg, -180.0, 180.0)?;
        non_negative("drift.water_drag", r.water_drag)?;
        positive("drift.water_density", r.water_density)?;
        non_negative("drift.air_drag", r.air_drag)?;
        positive("drift.air_density", r.air_density)?;
        Ok(())
    }

    /// `[rheology]`: the law's constants; the floe length needs Newton's method.
    fn validate_rheology(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let h = &self.rheology;
        in_range_open("rheology.friction_angle_deg", h.friction_angle_deg, 0.0, 90.0)?;
        positive("rheology.p_star", h.p_star)?;
        non_negative("rheology.k", h.k)?;
        positive("rheology.e0", h.e0)?;
        non_negative("rheology.relaxation_time", h.relaxation_time)?;
        non_negative("rheology.floe_length", h.floe_length)?;
        if h.floe_length > 0.0 && self.solver.nonlinear != crate::settings::NonlinearMethod::Newton {
            return Err(SceneError::range(
                "rheology.floe_length",
                h.floe_length,
                "0 with solver.nonlinear = \"zhang_hibler\" (the floe-length law is solved by Newton's method only)",
            ));
        }
        Ok(())
    }

    /// `[time]`: the step, the duration, the step limit and the adaptive controller's keys.
    fn validate_time(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        let t = &self.time;
        positive("time.dt", t.dt)?;
        positive("time.duration", t.duration)?;
        if t.duration < t.dt {
            return Err(SceneError::range("time.duration", t.duration, format!(">= time.dt = {}", t.dt)));
        }
        let steps = (t.duration / t.dt).round();
        if steps.is_nan() || steps > MAX_STEPS {
            return Err(SceneError::TooLarge {
                what: format!("{steps:.3e} time steps (time.duration / time.dt)"),
                limit: format!("at most {MAX_STEPS:.0e}: raise time.dt or shorten time.duration"),
            });
        }
        if !t.adaptive {
            for (key, value) in [
                ("time.cfl", t.cfl),
                ("time.dt_max", t.dt_max),
                ("time.dt_min", t.dt_min),
                ("time.max_pressure_change", t.max_pressure_change),
            ] {
                if let Some(x) = value {
                    return Err(SceneError::range(key, x, "only with time.adaptive = true (unset otherwise)"));
                }
            }
        }
        if let Some(c) = t.cfl {
            positive("time.cfl", c)?;
        }
        if let Some(e) = t.max_pressure_change {
            positive("time.max_pressure_change", e)?;
        }
        if let Some(m) = t.dt_max {
            if !(m.is_finite() && m >= t.dt) {
                return Err(SceneError::range("time.dt_max", m, format!("a finite number >= time.dt = {}", t.dt)));
            }
        }
        if let Some(m) = t.dt_min {
            if !(m.is_finite() && m > 0.0 && m <= t.dt) {
                return Err(SceneError::range("time.dt_min", m, format!("(0, time.dt = {}]", t.dt)));
            }
        }
        if t.adaptive && t.dt_min.is_some() {
            // The most steps an adaptive run can take, every one at dt_min (the default dt_min
            // is chosen within the limit).
            let worst = (t.duration / t.dt_min()).ceil();
            if worst.is_nan() || worst > MAX_STEPS {
                return Err(SceneError::TooLarge {
                    what: format!("up to {worst:.3e} time steps (time.duration / time.dt_min = {})", t.dt_min()),
                    limit: format!("at most {MAX_STEPS:.0e}: raise time.dt_min or shorten time.duration"),
                });
            }
        }
        Ok(())
    }

    /// The air stress tau_a = c_a rho_a |U_a| U_a on the ice (N/m^2, Eq. 2.2), U_a the wind
    /// vector of [`Drift::wind_direction_deg`]; `None` without wind (no air term at all). Along
    /// the drift (direction 0) its y component is +0.0 whatever the wind's sign, and its x
    /// component is c_a rho_a |U| U with U = -wind_speed, as before the direction existed.
    pub fn air_stress(&self) -> Option<[f64; 2]> {
        let d = &self.drift;
        (d.wind_speed != 0.0 && d.air_drag > 0.0).then(|| {
            let ua = -d.wind_speed;
            let along = d.air_drag * d.air_density * ua.abs() * ua;
            if d.wind_direction_deg == 0.0 {
                return [along, 0.0];
            }
            let (sin, cos) = d.wind_direction_deg.to_radians().sin_cos();
            [along * cos, -along * sin]
        })
    }

    /// The ice cover's extent across the channel (m).
    pub fn ice_y_range(&self) -> (f64, f64) {
        (self.ice.y_min.unwrap_or(0.0), self.ice.y_max.unwrap_or(self.domain.width))
    }
}

/// Whether any grid node (multiples of `cell_size`) lies inside the structure. Only the nodes
/// in its bounding box are tried; the caller has checked that the box is inside the domain.
fn covers_a_node(s: &Structure, cell_size: f64) -> bool {
    let half = crate::structure::half_extent(s);
    let [cx, cy] = s.center;
    let range = |c: f64, h: f64| ((c - h) / cell_size).floor() as i64..=((c + h) / cell_size).ceil() as i64;
    range(cx, half[0])
        .any(|i| range(cy, half[1]).any(|j| crate::structure::contains(s, i as f64 * cell_size, j as f64 * cell_size)))
}
