//! The one-dimensional ice jam: an exact solution of the model and its comparison with a run.
//!
//! A strip of broken ice (concentration A0, floe thickness h) drifts with the current V toward
//! -x against a wall that spans the whole channel (a square structure as wide as the channel),
//! so nothing flows around it and the problem is one-dimensional. The ice that reaches the
//! wall stops; a compaction front runs up the strip at U_s, behind it the ice is at rest at a
//! concentration A1 > A0, ahead of it the ice still moves with the water.
//!
//! Jump conditions across the front (in the front's frame; h is unchanged by compaction below
//! A = 1, rho_i h A is the ice mass per unit area, sigma the compressive -sigma_xx):
//! - area: A0 (V + U_s) = A1 U_s, so U_s = A0 V / (A1 - A0);
//! - momentum: sigma_1 - sigma_0 = rho_i h A0 V (V + U_s) (the momentum flux rho_i h A0 (V +
//!   U_s) V destroyed per unit time and width);
//! - behind the front the ice is compressed along x with no strain across the channel (walls),
//!   so Delta = |e_xx| and Eq. 2.4-2.6 with zeta = 0 give sigma_xx = -p - eta |e_xx| = -p (1 +
//!   sin phi): sigma_1 = (1 + sin phi) p(A1), p(A) = P* h exp(-K (1 - A)) (Eq. 2.5).
//!
//! With sigma_0 = 0 (the incoming ice carries no stress) the two give one equation for A1,
//! g(A1) = (1 + sin phi) p(A1) - rho_i h A0 V (V + A0 V / (A1 - A0)) = 0, with g increasing
//! (p rises, the flux falls with A1) and g -> -inf as A1 -> A0, so it has one root, found by
//! bisection on (A0, A_max]. Above A = 1 the ridging correction (App. A) caps A at 1 and raises
//! the thickness instead: a compaction ratio A1 > 1 means A = 1 at thickness h A1, p = P* h A1,
//! the same formula continued (continuous at A1 = 1).
//!
//! The force on the wall per unit width is the stress at the wall. Behind the front the ice
//! is at rest, so x-momentum there is the balance d(sigma)/dx = tau: the water drag on it,
//! tau = c_w rho_w |U_w - u| (U_w - u) at u = 0, i.e. c_w rho_w V^2, acting on the whole area
//! of the arrested zone (the model's drag is on the node's area, not scaled by the
//! concentration: README, "Physics choices"). Integrating from the front (sigma_1) to the
//! wall over the arrested length L(t) = U_s t:
//!   F(t) = sigma_1 + c_w rho_w V^2 U_s t,                      t < t*,
//! where t* = L0 / (V + U_s) is when the front meets the strip's upstream end (which drifts at
//! V toward the wall from L0, the initial strip length). After that no ice arrives and the
//! steady force is the drag on all the ice at rest, F = c_w rho_w V^2 L_f. For rigid arrested
//! ice L_f = L* = U_s t* = A0 L0 / A1 ([`Jam`]). But ice at rest in this rheology (zeta = 0,
//! Eq. 2.4) carries at least the stress (1 - sin phi) p(A): below that it must diverge. At
//! rest, equilibrium gives sigma = tau s at a distance s from the jam's free upstream end, so
//! the ice relaxes (expands toward the upstream end, never compacts further) to
//!   A(s) = min(A_c, A_y(s)),  (1 - sin phi) p(A_y) = tau s,
//! A_c its compacted concentration, with the total ice area fixed: L_f = s at the wall
//! ([`relaxed_length`]; the paper's values: L_f = 347 m against L* = 329 m, F 5.6 % above
//! tau L*). [`ModelJam`] gives that relaxed steady value after the arrival; the relaxation
//! itself (drag-limited, slow) is not modelled.
//! Global check while the front runs: the ice's momentum balance, -F + drag on the arrested
//! ice + rate at which moving ice is stopped (rho_i h A0 V (V + U_s)), gives the same F.
//!
//! What the exact solution leaves out, all small against what it keeps:
//! - Consolidation: the stress behind the front grows toward the wall (by tau L, up to 20 % of
//!   sigma_1 for the paper's values), above the yield stress (1 + sin phi) p(A1) of the ice
//!   compacted at the front, so the ice near the wall creeps to A up to A1 + ln(1 + tau L /
//!   sigma_1) / K (0.010 above A1 for the paper's values). That shortens L by well under 1 %
//!   and does not change sigma_1.
//! - The incoming ice's stress. The model's pressure is not zero at A0 (p(A0) = 275 N/m for
//!   the paper's values): ice in free drift is rigid and may carry any compressive stress up
//!   to its yield stress (1 + sin phi) p(A0) (451 N/m, 22 % of sigma_1) without deforming. So
//!   the front's stress reaches through the incoming ice at once, as the elastic precursor of
//!   an elastic-plastic shock does (here at infinite speed): sigma_0 = (1 + sin phi) p(A0),
//!   and the difference from the stress-free upstream edge decelerates the whole incoming
//!   strip. [`Jam`] is the textbook jam (sigma_0 = [`JamParameters::incoming_stress`], 0 by
//!   default, the ice arriving at V); [`ModelJam`] is the model's, with sigma_0 at yield and
//!   the strip's deceleration integrated in time. For the paper's values its mean wall force
//!   over 10-50 s is 4 % below the textbook jam's and falls in time where the textbook one
//!   rises (the incoming ice slows from 0.50 to 0.43 m/s by t = 30 s).
//! - The structure's nodes: the model's force leaves out the drag on the half cell beside the
//!   face that belongs to the masked nodes (c_w rho_w V^2 dx / 2, 0.3 % of F at 10 m).

use std::ops::ControlFlow;

use icepic_solver::particle_to_grid::IceFields;
use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::{Scene, Simulation};

/// The physical parameters of a jam (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JamParameters {
    /// Concentration A0 of the incoming ice.
    pub concentration: f64,
    /// Current V (m/s); the ice drifts with it.
    pub speed: f64,
    pub friction_angle_deg: f64,
    /// P* (N/m^2) and K of Eq. 2.5.
    pub p_star: f64,
    pub k: f64,
    /// Floe thickness h (m).
    pub thickness: f64,
    pub ice_density: f64,
    pub water_drag: f64,
    pub water_density: f64,
    /// Initial length of the strip along the drift (m).
    pub strip_length: f64,
    /// Channel width (m): the wall force is F times this.
    pub width: f64,
    /// Compressive stress sigma_0 carried by the incoming ice (N/m), 0 in the textbook jam.
    pub incoming_stress: f64,
}

impl JamParameters {
    /// The paper's base-case ice and drift (section 3) with the README's drag constants, on a
    /// strip 360 m long in a 240 m channel.
    pub fn paper() -> JamParameters {
        let s = Scene::default();
        JamParameters {
            concentration: s.ice.concentration,
            speed: s.drift.speed,
            friction_angle_deg: s.rheology.friction_angle_deg,
            p_star: s.rheology.p_star,
            k: s.rheology.k,
            thickness: s.ice.thickness,
            ice_density: s.ice.density,
            water_drag: s.drift.water_drag,
            water_density: s.drift.water_density,
            strip_length: 360.0,
            width: 240.0,
            incoming_stress: 0.0,
        }
    }

    pub fn sin_phi(&self) -> f64 {
        self.friction_angle_deg.to_radians().sin()
    }

    /// Eq. 2.5 with the ridging continuation above A = 1 (see the module docs) (N/m).
    pub fn pressure(&self, a: f64) -> f64 {
        if a <= 1.0 {
            self.p_star * self.thickness * (-self.k * (1.0 - a)).exp()
        } else {
            self.p_star * self.thickness * a
        }
    }

    /// The yield stress of the incoming ice, (1 + sin phi) p(A0): the stress it carries into
    /// the front in the model (see the module docs).
    pub fn incoming_yield_stress(&self) -> f64 {
        (1.0 + self.sin_phi()) * self.pressure(self.concentration)
    }

    /// Water drag per unit area on ice at rest, c_w rho_w V^2 (N/m^2).
    pub fn drag_on_arrested_ice(&self) -> f64 {
        self.water_drag * self.water_density * self.speed * self.speed
    }
}

/// The exact jam of a parameter set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jam {
    pub parameters: JamParameters,
    /// Concentration behind the front, A1 (above 1: the compaction ratio, see the module docs).
    pub jam_concentration: f64,
    /// Front speed U_s (m/s), away from the wall.
    pub front_speed: f64,
    /// Compressive stress just behind the front, sigma_1 = (1 + sin phi) p(A1) (N/m).
    pub front_stress: f64,
    /// Time t* at which the front meets the strip's upstream end (s).
    pub arrival_time: f64,
}

/// Why a parameter set has no jam.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JamError {
    #[error("jam parameter {0} = {1} is out of range ({2})")]
    Range(&'static str, f64, &'static str),
}

/// The largest compaction ratio searched: a jam denser than this (A = 1 at 100 times the
/// thickness) is outside anything the model is meant for.
const MAX_COMPACTION: f64 = 100.0;

impl Jam {
    /// Solve the jump conditions for A1 with the incoming ice at the current's speed and
    /// carrying `incoming_stress` (see the module docs).
    pub fn solve(p: &JamParameters) -> Result<Jam, JamError> {
        let positive =
            |name, v: f64| if v > 0.0 && v.is_finite() { Ok(()) } else { Err(JamError::Range(name, v, "> 0")) };
        positive("speed", p.speed)?;
        positive("thickness", p.thickness)?;
        positive("p_star", p.p_star)?;
        positive("ice_density", p.ice_density)?;
        positive("strip_length", p.strip_length)?;
        if !(p.concentration > 0.0 && p.concentration <= 1.0) {
            return Err(JamError::Range("concentration", p.concentration, "0 < A0 <= 1"));
        }
        if !(p.incoming_stress >= 0.0) {
            return Err(JamError::Range("incoming_stress", p.incoming_stress, ">= 0"));
        }
        let (a1, front_speed) = jump(p, p.speed, p.incoming_stress)?;
        Ok(Jam {
            parameters: *p,
            jam_concentration: a1,
            front_speed,
            front_stress: (1.0 + p.sin_phi()) * p.pressure(a1),
            arrival_time: p.strip_length / (p.speed + front_speed),
        })
    }

    /// Length of the arrested zone, the front's distance from the wall (m).
    pub fn front_distance(&self, t: f64) -> f64 {
        self.front_speed * t.clamp(0.0, self.arrival_time)
    }

    /// Force on the wall per unit width (N/m): sigma_1 plus the drag on the arrested zone
    /// while the front runs, the drag on all the arrested ice after it has arrived.
    pub fn wall_force_per_width(&self, t: f64) -> f64 {
        let drag = self.parameters.drag_on_arrested_ice() * self.front_distance(t);
        if t < self.arrival_time {
            self.front_stress + drag
        } else {
            drag
        }
    }

    /// Force on the wall (N): per unit width times the channel width.
    pub fn wall_force(&self, t: f64) -> f64 {
        self.wall_force_per_width(t) * self.parameters.width
    }
}

/// The jump conditions for ice arriving at speed `w` and carrying `s0` (N/m): A1 and U_s,
/// from g(A1) = (1 + sin phi) p(A1) - s0 - rho_i h A0 w (w + A0 w / (A1 - A0)) = 0 by
/// bisection on (A0, MAX_COMPACTION] to the last bit (g is increasing, -inf at A0).
pub fn jump(p: &JamParameters, w: f64, s0: f64) -> Result<(f64, f64), JamError> {
    let a0 = p.concentration;
    let flux = p.ice_density * p.thickness * a0 * w;
    let g = |a1: f64| (1.0 + p.sin_phi()) * p.pressure(a1) - s0 - flux * (w + a0 * w / (a1 - a0));
    let (mut lo, mut hi) = (a0, MAX_COMPACTION);
    if g(hi) < 0.0 {
        return Err(JamError::Range("concentration", a0, "a jam denser than the largest compaction searched"));
    }
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let a1 = 0.5 * (lo + hi);
    Ok((a1, a0 * w / (a1 - a0)))
}

/// One instant of the model's jam ([`ModelJam`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelJamState {
    pub t: f64,
    /// Front distance from the wall L (m) and the strip's upstream end E (m).
    pub front: f64,
    pub edge: f64,
    /// Speed w of the incoming ice toward the wall (m/s).
    pub speed: f64,
    /// A1, U_s and sigma_1 of the jump at this instant.
    pub jam_concentration: f64,
    pub front_speed: f64,
    pub front_stress: f64,
}

/// The jam as the model has it: the incoming ice carries its yield stress (1 + sin phi) p(A0)
/// into the front (see the module docs: the ice in free drift is rigid below yield, so the
/// front's stress reaches through it at once, as the precursor of an elastic-plastic shock
/// does), which decelerates the whole incoming strip. The strip is a rigid block of mass
/// rho_i h A0 B per unit width, B = E - L, between the front and its free upstream end (stress
/// 0; the thin spreading zone there is counted in the block):
///   rho_i h A0 B dw/dt = -(1 + sin phi) p(A0) + c_w rho_w |V - w| (V - w) B,
///   dE/dt = -w,  dL/dt = U_s(w),
/// with A1(w), U_s(w) from the jump conditions at w and sigma_0 = (1 + sin phi) p(A0). The
/// wall force is sigma_1(w) + c_w rho_w V^2 L while the front runs (the arrested ice is at
/// rest, whatever A1 it was compacted to), c_w rho_w V^2 L* once the block is used up.
/// Integrated by classical Runge-Kutta at `STEP` s (w changes on the scale of tens of seconds).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelJam {
    pub parameters: JamParameters,
    pub history: Vec<ModelJamState>,
    /// Time at which the block is used up or stopped (s); `INFINITY` if not within the
    /// duration.
    pub arrival_time: f64,
    /// Length of ice at rest at the arrival (m): the jam, plus the block if it stopped.
    pub final_length: f64,
    /// Its length in the relaxed steady state ([`relaxed_length`]) (m).
    pub relaxed_length: f64,
}

impl ModelJam {
    const STEP: f64 = 0.01;

    pub fn solve(p: &JamParameters, duration: f64) -> Result<ModelJam, JamError> {
        Jam::solve(p)?;
        let s0 = p.incoming_yield_stress();
        let mass = p.ice_density * p.thickness * p.concentration;
        let cr = p.water_drag * p.water_density;
        let state = |t: f64, [l, e, w]: [f64; 3]| -> Result<ModelJamState, JamError> {
            let (a1, us) = jump(p, w.max(0.0), s0)?;
            let front_stress = (1.0 + p.sin_phi()) * p.pressure(a1);
            Ok(ModelJamState { t, front: l, edge: e, speed: w, jam_concentration: a1, front_speed: us, front_stress })
        };
        let rate = |y: [f64; 3]| -> Result<[f64; 3], JamError> {
            let (l, e, w) = (y[0], y[1], y[2].max(0.0));
            let (_, us) = jump(p, w, s0)?;
            let b = (e - l).max(1e-9);
            let dw = (-s0 + cr * (p.speed - w).abs() * (p.speed - w) * b) / (mass * b);
            Ok([us, -w, dw])
        };
        let mut y = [0.0, p.strip_length, p.speed];
        let mut t = 0.0;
        let mut history = vec![state(0.0, y)?];
        let mut arrival_time = f64::INFINITY;
        let steps = (duration / Self::STEP).ceil() as usize;
        for k in 1..=steps {
            let h = Self::STEP;
            let add = |y: [f64; 3], d: [f64; 3], f: f64| [y[0] + f * d[0], y[1] + f * d[1], y[2] + f * d[2]];
            let k1 = rate(y)?;
            let k2 = rate(add(y, k1, 0.5 * h))?;
            let k3 = rate(add(y, k2, 0.5 * h))?;
            let k4 = rate(add(y, k3, h))?;
            let next: [f64; 3] = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
            t = k as f64 * h;
            // The block is used up (the front has reached its upstream end) or stopped by the
            // stress it carries (dense ice: its yield stress exceeds what the drag and its
            // momentum can push through); either way all the ice is at rest from then on.
            if next[1] - next[0] <= 0.0 || next[2] <= 0.0 {
                arrival_time = t;
                break;
            }
            y = next;
            history.push(state(t, y)?);
        }
        let _ = t;
        let final_length = y[1].max(y[0]);
        let mut jam = ModelJam { parameters: *p, history, arrival_time, final_length, relaxed_length: final_length };
        jam.relaxed_length = relaxed_length(p, &jam.compacted_profile());
        Ok(jam)
    }

    /// The state at time t, linearly interpolated (the last state after the arrival).
    pub fn at(&self, t: f64) -> ModelJamState {
        let k = (t / Self::STEP).floor().max(0.0) as usize;
        if k + 1 >= self.history.len() {
            return *self.history.last().expect("at least the initial state");
        }
        let (a, b) = (self.history[k], self.history[k + 1]);
        let f = (t - a.t) / (b.t - a.t);
        let mix = |x: f64, y: f64| x + f * (y - x);
        ModelJamState {
            t,
            front: mix(a.front, b.front),
            edge: mix(a.edge, b.edge),
            speed: mix(a.speed, b.speed),
            jam_concentration: mix(a.jam_concentration, b.jam_concentration),
            front_speed: mix(a.front_speed, b.front_speed),
            front_stress: mix(a.front_stress, b.front_stress),
        }
    }

    /// Force on the wall per unit width (N/m): sigma_1 plus the drag on the arrested zone while
    /// the front runs; after the arrival, the drag on all the ice at rest in its relaxed steady
    /// state (module docs; the relaxation transient is not modelled).
    pub fn wall_force_per_width(&self, t: f64) -> f64 {
        let tau = self.parameters.drag_on_arrested_ice();
        if t < self.arrival_time {
            let s = self.at(t);
            s.front_stress + tau * s.front
        } else {
            tau * self.relaxed_length
        }
    }

    /// The ice at rest after the arrival as (ice area per unit width from the wall, compacted
    /// concentration) segments: the jam in the order it was arrested (A1 at the time), then
    /// the block at A0 if it was stopped before being used up.
    fn compacted_profile(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(self.history.len() + 1);
        for w in self.history.windows(2) {
            let area = 0.5 * (w[0].jam_concentration + w[1].jam_concentration) * (w[1].front - w[0].front);
            out.push((area, w[1].jam_concentration));
        }
        if let Some(last) = self.history.last() {
            let block = self.parameters.concentration * (last.edge - last.front).max(0.0);
            if block > 0.0 {
                out.push((block, self.parameters.concentration));
            }
        }
        out
    }

    pub fn wall_force(&self, t: f64) -> f64 {
        self.wall_force_per_width(t) * self.parameters.width
    }
}

/// Length (m) of ice at rest against the wall once it has relaxed to the least stress the
/// rheology allows (module docs): `profile` lists (area per unit width, compacted
/// concentration) from the wall outward. Integrated from the free upstream end toward the
/// wall in the material coordinate m (area from the wall): ds/dm = 1/A, A = min(A_c(m),
/// A_y(s)). The tail where A_y < 1/2 (the first tenths of a metre) is left out: it spreads
/// ever thinner (p > 0 for any A > 0) and holds a negligible area.
pub fn relaxed_length(p: &JamParameters, profile: &[(f64, f64)]) -> f64 {
    let tau = p.drag_on_arrested_ice();
    let lower = (1.0 - p.sin_phi()) * p.p_star * p.thickness;
    let yield_concentration = |s: f64| 1.0 + (tau * s / lower).ln() / p.k;
    let mut s = lower * (-p.k * 0.5).exp() / tau;
    const STEPS_PER_SEGMENT: usize = 64;
    for &(area, compacted) in profile.iter().rev() {
        let dm = area / STEPS_PER_SEGMENT as f64;
        for _ in 0..STEPS_PER_SEGMENT {
            // Midpoint in s for the step's concentration.
            let a = compacted.min(yield_concentration(s));
            let mid = s + 0.5 * dm / a;
            s += dm / compacted.min(yield_concentration(mid));
        }
    }
    s
}

/// Grid, particles and time step of a jam run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JamResolution {
    pub cell_size: f64,
    pub particles_per_cell: f64,
    pub dt: f64,
    pub duration: f64,
}

/// The scene of a jam: a square as wide as the channel from x = 0 to `width` (its upstream
/// face the wall), the strip from the face to the channel's upstream end.
pub fn scene(p: &JamParameters, r: &JamResolution) -> Scene {
    let mut s = Scene::default();
    let wall = p.width;
    s.domain.length = wall + p.strip_length;
    s.domain.width = p.width;
    s.domain.cell_size = r.cell_size;
    s.structure =
        Structures::One(Structure { shape: Shape::Square, width: p.width, center: [0.5 * p.width, 0.5 * p.width] });
    s.ice.x_min = wall;
    s.ice.x_max = wall + p.strip_length;
    s.ice.y_min = None;
    s.ice.y_max = None;
    s.ice.concentration = p.concentration;
    s.ice.thickness = p.thickness;
    s.ice.density = p.ice_density;
    s.ice.particles_per_cell = r.particles_per_cell;
    s.drift.speed = p.speed;
    s.drift.wind_speed = 0.0;
    s.drift.water_drag = p.water_drag;
    s.drift.water_density = p.water_density;
    s.rheology.friction_angle_deg = p.friction_angle_deg;
    s.rheology.p_star = p.p_star;
    s.rheology.k = p.k;
    s.time.dt = r.dt;
    s.time.duration = r.duration;
    s.record.diagnostics = false;
    s
}

/// The observations of one step of a jam run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JamSample {
    pub t: f64,
    /// Fx by the mask reaction (N).
    pub fx: f64,
    /// Front distance from the wall, from the concentration field (m).
    pub front: f64,
    /// Mean concentration of the arrested zone (see [`arrested_concentration`]).
    pub jam_concentration: f64,
    /// Speed of the incoming ice toward the wall (m/s): -u at the node on the channel's centre
    /// line half way between the front and the strip's upstream end (the last column above
    /// A0 / 2).
    pub incoming_speed: f64,
}

/// The column means of the concentration, from the wall's column on.
fn column_means(fields: &IceFields, nx: usize, ny: usize) -> Vec<f64> {
    (0..nx).map(|i| (0..ny).map(|j| fields.concentration[i * ny + j]).sum::<f64>() / ny as f64).collect()
}

/// Front distance from the wall (m): where the column-mean concentration first falls below
/// (A0 + A1)/2 going upstream from the wall, interpolated linearly between cell centres.
pub fn front_from_field(columns: &[f64], dx: f64, wall: f64, a_mid: f64) -> f64 {
    let first = (wall / dx).round() as usize;
    for i in first..columns.len() {
        if columns[i] < a_mid {
            if i == first {
                return 0.0;
            }
            let (a, b) = (columns[i - 1], columns[i]);
            let xc = (i as f64 - 0.5 + (a - a_mid) / (a - b)) * dx;
            return (xc - wall).max(0.0);
        }
    }
    columns.len() as f64 * dx - wall
}

/// Mean concentration of the arrested zone: the columns from the wall to two cells short of
/// the front (the front is smeared over about two cells), or `NaN` if there are none.
pub fn arrested_concentration(columns: &[f64], dx: f64, wall: f64, front: f64) -> f64 {
    let first = (wall / dx).round() as usize;
    let last = ((wall + front) / dx - 2.0).floor();
    if last < first as f64 {
        return f64::NAN;
    }
    let cols = &columns[first..=last as usize];
    cols.iter().sum::<f64>() / cols.len() as f64
}

/// A jam run beside the exact solutions.
#[derive(Debug, Clone, PartialEq)]
pub struct JamComparison {
    /// The textbook jam (incoming ice without stress) and the model's jam.
    pub exact: Jam,
    pub model: ModelJam,
    pub samples: Vec<JamSample>,
    /// Window over which the force is compared (s).
    pub window: (f64, f64),
    /// Mean wall force over the window's steps (N): computed, textbook, model.
    pub mean_force: f64,
    pub mean_exact_force: f64,
    pub mean_model_force: f64,
    /// Standard deviation of computed minus model force over the window, relative to the mean
    /// model force: the step-to-step ringing.
    pub ringing: f64,
    /// Front speed by a least-squares line through the front positions of the window (m/s):
    /// computed, and the model's at the same times.
    pub front_speed: f64,
    pub model_front_speed: f64,
    /// Mean over the window of the arrested zone's concentration, and of the model's A1.
    pub jam_concentration: f64,
    pub model_jam_concentration: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
}

impl JamComparison {
    /// Relative error of the mean force against the model's jam.
    pub fn force_error(&self) -> f64 {
        self.mean_force / self.mean_model_force - 1.0
    }
}

/// Run the jam at a resolution (and `overrides`, e.g. solver settings) and compare it with the
/// exact solutions over `window`.
pub fn compare(
    p: &JamParameters,
    r: &JamResolution,
    overrides: &[&str],
    window: (f64, f64),
) -> Result<JamComparison, JamError> {
    let exact = Jam::solve(p)?;
    let model = ModelJam::solve(p, r.duration)?;
    let mut s = scene(p, r);
    for o in overrides {
        s = s.with_override(o).map_err(|_| JamError::Range("override", f64::NAN, "a valid scene override"))?;
    }
    let (nx, ny) = s.cells();
    let a_mid = 0.5 * (p.concentration + model.at(0.0).jam_concentration.min(1.0));
    let mut samples = Vec::new();
    let run = Simulation::run_with(&s, |sim, state, rec| {
        let cols = column_means(&sim.fields, nx, ny);
        let front = front_from_field(&cols, r.cell_size, p.width, a_mid);
        let edge = (0..nx).rev().find(|&i| cols[i] > 0.5 * p.concentration).unwrap_or(0);
        let at_front = ((p.width + front) / r.cell_size).round() as usize;
        let ahead = ((at_front + edge.max(at_front)) / 2).min(nx);
        samples.push(JamSample {
            t: rec.force.t,
            fx: rec.force.fx,
            front,
            jam_concentration: arrested_concentration(&cols, r.cell_size, p.width, front),
            incoming_speed: -state.u[sim.grid.node(ahead, ny / 2)],
        });
        ControlFlow::Continue(())
    });
    let error = run.err().map(|stopped| stopped.error.to_string());
    // Means over the window weighted by each step's length (steps differ with time.adaptive):
    // sample k stands for the step that ended at its time.
    let step_ends: Vec<(f64, &JamSample)> =
        samples.iter().scan(0.0, |start, q| Some((q.t - std::mem::replace(start, q.t), q))).collect();
    let inside: Vec<(f64, &JamSample)> =
        step_ends.into_iter().filter(|(_, q)| q.t >= window.0 && q.t <= window.1).collect();
    let total = inside.iter().map(|(w, _)| w).sum::<f64>();
    let mean = |f: &dyn Fn(&JamSample) -> f64| inside.iter().map(|(w, q)| w * f(q)).sum::<f64>() / total;
    let inside: Vec<&JamSample> = inside.iter().map(|(_, q)| *q).collect();
    let mean_force = mean(&|q| q.fx);
    let mean_exact_force = mean(&|q| exact.wall_force(q.t));
    let mean_model_force = mean(&|q| model.wall_force(q.t));
    let misfit = mean(&|q| q.fx - model.wall_force(q.t));
    let ringing = mean(&|q| (q.fx - model.wall_force(q.t) - misfit).powi(2)).sqrt() / mean_model_force;
    let front_speed = slope(&inside.iter().map(|q| (q.t, q.front)).collect::<Vec<_>>());
    let model_front_speed = slope(&inside.iter().map(|q| (q.t, model.at(q.t).front)).collect::<Vec<_>>());
    let jams: Vec<f64> = inside.iter().map(|q| q.jam_concentration).filter(|a| a.is_finite()).collect();
    let jam_concentration = jams.iter().sum::<f64>() / jams.len().max(1) as f64;
    Ok(JamComparison {
        exact,
        model_jam_concentration: mean(&|q| model.at(q.t).jam_concentration),
        model,
        samples,
        window,
        mean_force,
        mean_exact_force,
        mean_model_force,
        ringing,
        front_speed,
        model_front_speed,
        jam_concentration,
        error,
    })
}

/// Least-squares slope of y on x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points.iter().fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) =
        points.iter().fold((0.0, 0.0), |(a, b), &(x, y)| (a + (x - mx) * (y - my), b + (x - mx) * (x - mx)));
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_values_give_the_published_jam() {
        // The values quoted for A0 0.8, V 0.5 m/s, phi 40, P* 15 kPa, K 20, h 1 m: A1 = 0.8765,
        // U_s = 5.23 m/s, front stress 2.085 kN/m, each to the digits quoted (half a unit in
        // the last).
        let j = Jam::solve(&JamParameters::paper()).unwrap();
        assert!((j.jam_concentration - 0.8765).abs() <= 0.5e-4, "A1 = {}", j.jam_concentration);
        assert!((j.front_speed - 5.23).abs() <= 0.5e-2, "U_s = {}", j.front_speed);
        assert!((j.front_stress - 2085.0).abs() <= 0.5, "sigma_1 = {}", j.front_stress);
    }

    #[test]
    fn jump_conditions_hold_at_the_root() {
        // Area and momentum balances to round-off of their terms (a few eps of each).
        for incoming_stress in [0.0, 100.0] {
            let p = JamParameters { incoming_stress, ..JamParameters::paper() };
            let j = Jam::solve(&p).unwrap();
            let (a0, a1, v, us) = (p.concentration, j.jam_concentration, p.speed, j.front_speed);
            assert!((a0 * (v + us) - a1 * us).abs() <= 1e-12 * a1 * us);
            let flux = p.ice_density * p.thickness * a0 * v * (v + us);
            assert!((j.front_stress - incoming_stress - flux).abs() <= 1e-9 * j.front_stress);
        }
    }

    #[test]
    fn wall_force_is_front_stress_plus_drag_then_drag_on_the_whole_jam() {
        let p = JamParameters::paper();
        let j = Jam::solve(&p).unwrap();
        let tau = 0.0055 * 1026.0 * 0.25;
        // 1e-12 relative: one product and one sum.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(j.wall_force_per_width(30.0), j.front_stress + tau * j.front_speed * 30.0));
        // Front meets the upstream end at t* = 360 / (V + U_s) = 62.85 s; the jam is then
        // A0 L0 / A1 long.
        assert!((j.arrival_time - 360.0 / (0.5 + j.front_speed)).abs() <= 1e-12 * j.arrival_time);
        assert!((j.arrival_time - 62.85).abs() < 0.005, "t* = {}", j.arrival_time);
        let length = 0.8 * 360.0 / j.jam_concentration;
        assert!(
            close(j.wall_force_per_width(100.0), tau * length),
            "{} vs {}",
            j.wall_force_per_width(100.0),
            tau * length
        );
        assert!(close(j.wall_force(30.0), 240.0 * j.wall_force_per_width(30.0)));
    }

    #[test]
    fn a_jam_denser_than_one_ridges_and_is_still_found() {
        // A fast thick drift: the momentum flux exceeds (1 + sin phi) P* h at A = 1.
        let p = JamParameters { speed: 3.0, ..JamParameters::paper() };
        let j = Jam::solve(&p).unwrap();
        assert!(j.jam_concentration > 1.0, "A1 = {}", j.jam_concentration);
        let flux = p.ice_density * p.thickness * 0.8 * 3.0 * (3.0 + j.front_speed);
        assert!((j.front_stress - flux).abs() <= 1e-9 * flux);
    }

    #[test]
    fn model_jam_is_the_textbook_jam_when_the_incoming_ice_has_no_strength() {
        // K = 200: p(A0) = P* h exp(-40), some 1e-14 of sigma_1, so sigma_0 and the strip's
        // deceleration vanish; the two must agree to the integration's accuracy (RK4 at 0.01 s
        // on a smooth problem: far below 1e-9 relative).
        let p = JamParameters { k: 200.0, ..JamParameters::paper() };
        let (j, m) = (Jam::solve(&p).unwrap(), ModelJam::solve(&p, 40.0).unwrap());
        for t in [0.0, 10.0, 25.0, 40.0] {
            let (a, b) = (j.wall_force(t), m.wall_force(t));
            assert!((a - b).abs() <= 1e-9 * a, "t {t}: textbook {a} vs model {b}");
        }
    }

    #[test]
    fn model_jam_decelerates_the_incoming_ice_and_its_force_falls() {
        // Paper values: the yield stress of the incoming ice (451 N/m) slows the 360 m strip to
        // 0.4325 m/s by t = 30 s (the value the module docs quote, to its digits) and the wall
        // force falls over 10-50 s where the textbook jam's rises.
        let p = JamParameters::paper();
        assert!((p.incoming_yield_stress() - 451.3).abs() < 0.05);
        let m = ModelJam::solve(&p, 60.0).unwrap();
        assert!((m.at(30.0).speed - 0.4325).abs() < 0.5e-4, "w(30) = {}", m.at(30.0).speed);
        assert!(m.wall_force(50.0) < m.wall_force(10.0));
        let j = Jam::solve(&p).unwrap();
        assert!(j.wall_force(50.0) > j.wall_force(10.0));
    }

    #[test]
    fn relaxed_jam_is_longer_than_the_compacted_one() {
        // Paper values, A_c = A1 = 0.8765 over the 288 m^2 per metre of ice: the relaxed length
        // is 347.0 m (an independent fine Euler integration gave 346.99 m) against A0 L0 / A1 =
        // 328.6 m; half a metre covers the discretisation of either.
        let p = JamParameters::paper();
        let l = relaxed_length(&p, &[(288.0, 0.8765)]);
        assert!((l - 347.0).abs() < 0.5, "L_f = {l}");
        // Ice that would carry less than its lower yield stress only where it is: a short
        // jam (tau L small) relaxes everywhere and is much longer.
        assert!(relaxed_length(&p, &[(10.0, 0.8765)]) > 10.0 / 0.8765);
    }

    #[test]
    fn front_from_field_interpolates_the_midpoint_crossing() {
        // Wall at 20 m, 10 m cells: columns 2, 3 at 0.9, column 4 at 0.8, midpoint 0.85 is
        // crossed half way between the centres of columns 3 (35 m) and 4 (45 m): 40 m, 20 m
        // from the wall.
        let cols = [0.0, 0.0, 0.9, 0.9, 0.8, 0.8];
        assert!((front_from_field(&cols, 10.0, 20.0, 0.85) - 20.0).abs() < 1e-12);
    }
}
