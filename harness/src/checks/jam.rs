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
//! concentration: the book's physics page). Integrating from the front (sigma_1) to the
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
//! itself (drag-limited, slow) is not modelled. Since ice at rest has A(s) <= A_y(s) (and no
//! more than its compacted A_c), the relaxed state is the least-expanded jam at rest: its
//! length, and so the steady force, is a lower bound; a relaxation that overshoots leaves the
//! tail more expanded, the jam longer and the force higher.
//! Global check while the front runs: the ice's momentum balance, -F + drag on the arrested
//! ice + rate at which moving ice is stopped (rho_i h A0 V (V + U_s)), gives the same F.
//!
//! Where the model's jam ([`ModelJam`]) departs from this textbook jam ([`Jam`]):
//! - Consolidation: the stress behind the front grows toward the wall (by tau L, up to 20 % of
//!   sigma_1 for the paper's values). Where it rises above the yield stress (1 + sin phi) p(A)
//!   of the ice there, that ice compacts and draws the ice behind the front toward the wall,
//!   which changes the jump (see [`ModelJam`]). It happens while the stress along the jam
//!   rises, d(sigma_1)/dt + tau dL/dt > 0: at V = 1 m/s it lowers the mean wall force over
//!   10-50 s by 0.9 %, for the loose ice (A0 0.7) by 2.1 %; for the paper's values sigma_1
//!   falls faster than the drag adds and nothing consolidates. The arrested ice is anyway
//!   denser than the current A1 (0.8795 against 0.8744 on average over 10-50 s for the
//!   paper's values): it was compacted earlier, at the higher A1 of the faster incoming ice.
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
//!
//! What both leave out, small against what they keep:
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
    /// The paper's base-case ice and drift (section 3) with the base case's drag constants, on a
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
        if p.incoming_stress.is_nan() || p.incoming_stress < 0.0 {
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
    /// A1 and sigma_1 of the jump at this instant, and dL/dt, the front's speed from the wall
    /// (m/s).
    pub jam_concentration: f64,
    pub front_speed: f64,
    pub front_stress: f64,
    /// Mean concentration of the arrested ice, its area over L (above the current A1: ice
    /// arrested earlier was compacted at the A1 of a faster incoming ice, and consolidated).
    pub mean_concentration: f64,
}

/// The jam as the model has it: the incoming ice carries its yield stress (1 + sin phi) p(A0)
/// into the front (see the module docs: the ice in free drift is rigid below yield, so the
/// front's stress reaches through it at once, as the precursor of an elastic-plastic shock
/// does), which decelerates the whole incoming strip; and the arrested ice consolidates under
/// the drag it holds. The strip is a rigid block of mass rho_i h A0 B per unit width,
/// B = E - L, between the front and its free upstream end (stress 0; the thin spreading zone
/// there is counted in the block):
///   rho_i h A0 B dw/dt = -(1 + sin phi) p(A0) + c_w rho_w |V - w| (V - w) B,   dE/dt = -w.
/// Consolidation. The arrested ice is quasi-static, so its stress rises from sigma_1 at the
/// front to sigma_1 + tau L at the wall (tau = c_w rho_w V^2, the drag on ice at rest). Ice
/// compressed along x with no strain across the channel yields at (1 + sin phi) p(A) (module
/// docs), so wherever the stress exceeds the yield stress of the ice there it compacts until
/// they are equal, A = A_y(sigma) with (1 + sin phi) p(A_y) = sigma, and it never expands
/// while it stays in compression above (1 - sin phi) p: each parcel of the jam keeps the
/// largest A_y of its history. That compaction draws the ice behind the front toward the wall
/// at the creep speed c (the rate at which the jam's length shrinks), so the ice arrives at
/// the front at w - c relative to the ice behind it, the jump conditions hold in that frame
/// (A1, sigma_1 and the front's speed U relative to the ice behind, [`jump`] at w - c), and
/// the front runs at dL/dt = U - c. The creep is solved with the jump in each step (a larger
/// creep lowers the relative speed, so sigma_1, so the consolidation that makes the creep):
/// lagged by a step instead, the two ring with a period of half a second.
/// The wall force is sigma_1 + tau L while the front runs, tau L_relaxed once the block is
/// used up. Integrated at `STEP` s: the block by the midpoint rule (w changes on the scale of
/// tens of seconds), the jam as one parcel per step (area A1 U STEP) whose concentrations are
/// brought to their yield concentration after each step.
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
    /// The arrested ice at the arrival as (area per unit width, concentration) parcels from
    /// the wall outward, the block last if it stopped.
    profile: Vec<(f64, f64)>,
}

impl ModelJam {
    const STEP: f64 = 0.05;

    pub fn solve(p: &JamParameters, duration: f64) -> Result<ModelJam, JamError> {
        Jam::solve(p)?;
        let s0 = p.incoming_yield_stress();
        let mass = p.ice_density * p.thickness * p.concentration;
        let cr = p.water_drag * p.water_density;
        let tau = p.drag_on_arrested_ice();
        let yield_stress = |a: f64| (1.0 + p.sin_phi()) * p.pressure(a);
        let dw = |w: f64, b: f64| (-s0 + cr * (p.speed - w).abs() * (p.speed - w) * b) / (mass * b.max(1e-9));
        let h = Self::STEP;
        let (mut length, mut edge, mut w) = (0.0, p.strip_length, p.speed);
        let mut parcels: Vec<(f64, f64)> = Vec::new();
        let (a1, us) = jump(p, w, s0)?;
        let mut history = vec![ModelJamState {
            t: 0.0,
            front: 0.0,
            edge,
            speed: w,
            jam_concentration: a1,
            front_speed: us,
            front_stress: yield_stress(a1),
            mean_concentration: a1,
        }];
        let mut arrival_time = f64::INFINITY;
        let steps = (duration / h).ceil() as usize;
        for k in 1..=steps {
            // The creep over the step and the jump it shapes, solved together: a larger creep
            // lowers the relative speed, so sigma_1, so the consolidation that makes the creep
            // (the map is decreasing, so the fixed point is unique).
            let consolidated =
                |creep: f64, commit: Option<&mut Vec<(f64, f64)>>| -> Result<(f64, f64, f64, f64), JamError> {
                    let (a1, u_rel) = jump(p, (w - creep).max(0.0), s0)?;
                    let sigma1 = yield_stress(a1);
                    let fresh = (a1 * u_rel * h, a1);
                    let before: f64 = parcels.iter().map(|&(m, a)| m / a).sum::<f64>() + fresh.0 / fresh.1;
                    let mut x = 0.0;
                    let mut out = commit;
                    for (i, &(m, a)) in parcels.iter().chain(std::iter::once(&fresh)).enumerate() {
                        let centre = x + 0.5 * m / a;
                        let a_new = a.max(yield_concentration(p, sigma1 + tau * (before - centre)));
                        x += m / a_new;
                        if let Some(o) = out.as_deref_mut() {
                            if i < o.len() {
                                o[i].1 = a_new;
                            } else {
                                o.push((m, a_new));
                            }
                        }
                    }
                    Ok(((before - x) / h, a1, u_rel, x))
                };
            // f(c) = creep(c) - c is decreasing, f(0) >= 0, f(w) <= 0: the Illinois variant of
            // regula falsi to 1e-9 m/s.
            let f = |c: f64| consolidated(c, None).map(|r| r.0 - c);
            let (mut lo, mut hi, mut f_lo) = (0.0, 0.1 * w, f(0.0)?);
            let mut creep = 0.0;
            if f_lo > 0.0 {
                let mut f_hi = f(hi)?;
                if f_hi > 0.0 {
                    hi = 0.999 * w;
                    f_hi = f(hi)?;
                }
                let mut side = 0;
                for _ in 0..100 {
                    creep = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
                    let fc = f(creep)?;
                    if fc > 0.0 {
                        (lo, f_lo) = (creep, fc);
                        if side == 1 {
                            f_hi *= 0.5
                        }
                        side = 1;
                    } else {
                        (hi, f_hi) = (creep, fc);
                        if side == -1 {
                            f_lo *= 0.5
                        }
                        side = -1;
                    }
                    if hi - lo < 1e-9 || fc.abs() < 1e-12 {
                        break;
                    }
                }
            }
            let mut next = parcels.clone();
            let (_, a1, u_rel, x) = consolidated(creep, Some(&mut next))?;
            parcels = next;
            let front_speed = u_rel - creep;
            let front_stress = yield_stress(a1);
            let (w_mid, e_mid, l_mid) =
                (w + 0.5 * h * dw(w, edge - length), edge - 0.5 * h * w, length + 0.5 * h * front_speed);
            let (w_new, e_new) = (w + h * dw(w_mid, e_mid - l_mid), edge - h * w_mid);
            let t = k as f64 * h;
            // The block is used up (the front has reached its upstream end) or stopped by the
            // stress it carries (dense ice: its yield stress exceeds what the drag and its
            // momentum can push through); either way all the ice is at rest from then on.
            (length, edge, w) = (x, e_new, w_new);
            if edge - length <= 0.0 || w <= 0.0 {
                arrival_time = t;
                break;
            }
            let area: f64 = parcels.iter().map(|&(m, _)| m).sum();
            history.push(ModelJamState {
                t,
                front: length,
                edge,
                speed: w,
                jam_concentration: a1,
                front_speed,
                front_stress,
                mean_concentration: area / length,
            });
        }
        let block = p.concentration * (edge - length).max(0.0);
        if block > 0.0 {
            parcels.push((block, p.concentration));
        }
        let final_length = edge.max(length);
        let relaxed = relaxed_length(p, &parcels);
        Ok(ModelJam { parameters: *p, history, arrival_time, final_length, relaxed_length: relaxed, profile: parcels })
    }

    /// The arrested ice at the arrival (or at the end of the duration), as (area per unit
    /// width, concentration) parcels from the wall outward.
    pub fn profile(&self) -> &[(f64, f64)] {
        &self.profile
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
            mean_concentration: mix(a.mean_concentration, b.mean_concentration),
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

    pub fn wall_force(&self, t: f64) -> f64 {
        self.wall_force_per_width(t) * self.parameters.width
    }
}

/// The concentration at which compressed ice yields at the stress `sigma` (N/m), the inverse of
/// (1 + sin phi) p(A) with p of [`JamParameters::pressure`] (0 for no stress).
pub fn yield_concentration(p: &JamParameters, sigma: f64) -> f64 {
    let full = (1.0 + p.sin_phi()) * p.p_star * p.thickness;
    if sigma <= 0.0 {
        0.0
    } else if sigma <= full {
        1.0 + (sigma / full).ln() / p.k
    } else {
        sigma / full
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
        let cols = column_means(sim.ice(), nx, ny);
        let front = front_from_field(&cols, r.cell_size, p.width, a_mid);
        let edge = (0..nx).rev().find(|&i| cols[i] > 0.5 * p.concentration).unwrap_or(0);
        let at_front = ((p.width + front) / r.cell_size).round() as usize;
        let ahead = ((at_front + edge.max(at_front)) / 2).min(nx);
        samples.push(JamSample {
            t: rec.force.t,
            fx: rec.force.fx,
            front,
            jam_concentration: arrested_concentration(&cols, r.cell_size, p.width, front),
            incoming_speed: -state.u[sim.grid().node(ahead, ny / 2)],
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
        model_jam_concentration: mean(&|q| model.at(q.t).mean_concentration),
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
    fn model_jam_is_the_textbook_jam_when_the_incoming_ice_has_no_strength_and_no_drag() {
        // K = 200: p(A0) = P* h exp(-40), some 1e-14 of sigma_1, so sigma_0 and the strip's
        // deceleration vanish; without drag the arrested ice holds sigma_1 everywhere, so
        // nothing consolidates. Then the model's jam is the textbook one: the same jump at the
        // same speed every step, so the two agree to the bisection's last bits (1e-9).
        let p = JamParameters { k: 200.0, water_drag: 0.0, ..JamParameters::paper() };
        let (j, m) = (Jam::solve(&p).unwrap(), ModelJam::solve(&p, 40.0).unwrap());
        for t in [0.0, 10.0, 25.0, 40.0] {
            let (a, b) = (j.wall_force(t), m.wall_force(t));
            assert!((a - b).abs() <= 1e-9 * a, "t {t}: textbook {a} vs model {b}");
            let (l, lm) = (j.front_distance(t), m.at(t).front);
            assert!((l - lm).abs() <= 1e-9 * l.max(1.0), "t {t}: front {l} vs {lm}");
        }
    }

    #[test]
    fn the_consolidating_jam_keeps_all_the_ice_it_started_with() {
        // Jam and block together hold the strip's area A0 L0. The block's end moves by the
        // midpoint rule and the jam grows by A1 U dt a step with A1, U taken at the step's start,
        // so the two balances differ by O(dt^2) a step: 1e-4 relative over 40 s (measured
        // 7.1e-6 for the paper's set, 9.3e-6 for the fast one).
        for p in [JamParameters::paper(), JamParameters { speed: 1.0, ..JamParameters::paper() }] {
            let m = ModelJam::solve(&p, 40.0).unwrap();
            let area: f64 = m.profile().iter().map(|&(a, _)| a).sum();
            let start = p.concentration * p.strip_length;
            assert!((area / start - 1.0).abs() <= 1e-4, "V {}: area {area} vs {start}", p.speed);
        }
    }

    #[test]
    fn no_arrested_ice_carries_more_than_its_yield_stress() {
        // The consolidation rule: wherever the quasi-static stress sigma_1 + tau (L - x)
        // exceeds (1 + sin phi) p(A), the ice compacts until it does not. At V = 1 m/s the drag
        // over the first 20 s raises the stress along the jam faster than sigma_1 falls, so all
        // of it is at yield. The solve evaluates each step's stress on the layout before that
        // step's compaction (a shift of the creep times the step), so "at yield" holds to 1e-6
        // (measured: every parcel within 5.8e-7 below); "not above" to 1e-9.
        let p = JamParameters { speed: 1.0, ..JamParameters::paper() };
        let m = ModelJam::solve(&p, 20.0).unwrap();
        let last = m.history.last().unwrap();
        let tau = p.drag_on_arrested_ice();
        let jam = &m.profile()[..m.profile().len() - 1]; // the block is last
        let mut x = 0.0;
        let mut compacted = 0;
        for &(area, a) in jam {
            let centre = x + 0.5 * area / a;
            x += area / a;
            let stress = last.front_stress + tau * (last.front - centre);
            let strength = (1.0 + p.sin_phi()) * p.pressure(a);
            assert!(stress <= strength * (1.0 + 1e-9), "x {centre}: stress {stress} above {strength}");
            compacted += usize::from(stress >= strength * (1.0 - 1e-6));
        }
        assert!((x - last.front).abs() <= 1e-9 * x, "length {x} vs front {}", last.front);
        assert_eq!(compacted, jam.len(), "parcels below yield: the consolidation was not exercised");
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
