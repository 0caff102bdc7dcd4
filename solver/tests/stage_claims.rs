//! The solver's stage claims, each against a reference computed here, and the proof that they
//! can fail. Two kinds of defect are planted, both from outside the physics files:
//! - a wrong input (a constant or a coefficient off): the stage is given the perturbed value
//!   while the claim keeps the nominal one, and the claim must fail (the `*_fails_*` tests);
//! - a slip in the code (a sign, an operator, a dropped term): the mutants that must be caught
//!   are listed in `ci/mutants-required.txt`, and `ci/mutants-required.sh` runs exactly those
//!   against the solver's tests and fails if any survives.

use icepic_solver::grid::Grid;
use icepic_solver::momentum::NodeData;
use icepic_solver::momentum_advection::{Carried, MomentumAdvection};
use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::particles::Particles;
use icepic_solver::pressure::pressure;
use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::scene::{Rheology, Shape, Structure};
use icepic_solver::strain::Gradients;
use icepic_solver::{particle_advection, structure, Scene, Simulation, Transport};

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(what())
    }
}

/// Eq. 2.5 evaluated here from the nominal P* = 15 kN/m^2 and K = 20, against the pressure
/// stage given `r`, at concentrations 0.5-1 and thicknesses 0.5-3 m. Tolerance 1e-14 relative:
/// the same formula, one exp and three products.
fn pressure_follows_eq_2_5(r: &Rheology) -> Result<(), String> {
    let grid = Grid::new(4, 3, 10.0);
    let mut f = IceFields::zeros(&grid);
    for c in 0..grid.cells() {
        f.concentration[c] = 0.5 + 0.5 * c as f64 / (grid.cells() - 1) as f64;
        f.thickness[c] = 0.5 + 2.5 * ((c * 7) % grid.cells()) as f64 / grid.cells() as f64;
    }
    let mut p = vec![0.0; grid.cells()];
    pressure(r, &f, &mut p);
    for c in 0..grid.cells() {
        let expected = 15e3 * f.thickness[c] * (-20.0 * (1.0 - f.concentration[c])).exp();
        check((p[c] - expected).abs() <= 1e-14 * expected, || {
            format!("cell {c}: p = {} N/m, Eq. 2.5 {expected}", p[c])
        })?;
    }
    Ok(())
}

/// With eta = p sin(phi)/Delta, the principal stresses of a deforming cell stand in the ratio
/// (1 + sin phi)/(1 - sin phi) of the nominal phi = 40 deg (4.60), the rheology stage given
/// `r`. Tolerance 1e-9 relative (round-off of a few operations on O(p) numbers).
fn plastic_stress_ratio(r: &Rheology) -> Result<(), String> {
    let mc = MohrCoulomb::new(r, 0.0);
    let g = Gradients { ux: -2e-3, uy: 5e-4, vx: 1e-4, vy: 7e-4, hu: 0.0, hv: 0.0 };
    let p = 1.2e4;
    let (big, small) = mc.stress(p, mc.eta(p, g.delta()), &g).principal();
    let s = 40f64.to_radians().sin();
    let kp = (1.0 + s) / (1.0 - s);
    check((small / big - kp).abs() <= 1e-9 * kp, || format!("ratio {} against Kp {kp}", small / big))
}

/// The cut-off of section 2.2 lowers eta only where -p + eta Delta would be tensile: a lagged
/// eta ten times the plastic one is cut to a zero largest principal stress; the plastic eta
/// (compressive) is left as it is. Tolerances: 1e-9 p (round-off).
fn tension_cut_off() -> Result<(), String> {
    let mc = MohrCoulomb::new(&Rheology::default(), 0.0);
    let g = Gradients { ux: 1e-3, ..Default::default() };
    let p = 1000.0;
    let plastic = mc.eta(p, g.delta());
    let (big, _) = mc.stress(p, 10.0 * plastic, &g).principal();
    check(big.abs() < 1e-9 * p, || format!("tensile eta: largest principal stress {big} N/m, not 0"))?;
    let (big, small) = mc.stress(p, plastic, &g).principal();
    let s = mc.sin_phi;
    check((big + p * (1.0 - s)).abs() < 1e-9 * p && (small + p * (1.0 + s)).abs() < 1e-9 * p, || {
        format!("compressive eta changed: principal stresses {big}, {small} N/m")
    })
}

/// Delta of Eq. 2.7 is the root mean square of |e1 - e2| over the cell with bilinear velocities:
/// here by a 4 x 4 Gauss rule, exact for the quadratic integrand. Tolerance 1e-12 relative.
fn delta_is_cell_rms() -> Result<(), String> {
    let grid = Grid::new(1, 1, 10.0);
    // Corner velocities (0,0), (1,0), (0,1), (1,1), with a checkerboard part.
    let u = [0.10, -0.05, 0.02, 0.30];
    let v = [-0.20, 0.04, 0.11, -0.07];
    let (mut uf, mut vf) = ([0.0; 4], [0.0; 4]);
    for (k, &n) in grid.corners(0, 0).iter().enumerate() {
        (uf[n], vf[n]) = (u[k], v[k]);
    }
    let g = Gradients::of_cell(&grid, 0, 0, &uf, &vf);
    let (gx, gw) = gauss4();
    let dx = grid.dx;
    let mut mean = 0.0;
    for (a, wa) in gx.iter().zip(&gw) {
        for (b, wb) in gx.iter().zip(&gw) {
            let (s, t) = (0.5 * (a + 1.0), 0.5 * (b + 1.0));
            let grad = |f: &[f64; 4]| {
                let fx = ((1.0 - t) * (f[1] - f[0]) + t * (f[3] - f[2])) / dx;
                let fy = ((1.0 - s) * (f[2] - f[0]) + s * (f[3] - f[1])) / dx;
                (fx, fy)
            };
            let ((ux, uy), (vx, vy)) = (grad(&u), grad(&v));
            let d2 = (ux - vy).powi(2) + (uy + vx).powi(2);
            mean += 0.25 * wa * wb * d2;
        }
    }
    let rms = mean.sqrt();
    check((g.delta() - rms).abs() <= 1e-12 * rms, || format!("Delta {} against the cell rms {rms}", g.delta()))
}

fn gauss4() -> ([f64; 4], [f64; 4]) {
    let (a, b) = (
        (3.0 / 7.0 - 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt(),
        (3.0 / 7.0 + 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt(),
    );
    let (wa, wb) = ((18.0 + 30f64.sqrt()) / 36.0, (18.0 - 30f64.sqrt()) / 36.0);
    ([-b, -a, a, b], [wb, wa, wa, wb])
}

/// The advection terms of App. B for a linear velocity u = u0 + a x, v = v0 + b y at the
/// interior nodes: M (u u_x + v u_y) = M u a and M (u v_x + v v_y) = M v b to first order in
/// dt. In the semi-Lagrangian form (bilinear interpolation is exact for a linear field, and the
/// midpoint trace gives u(x_d) = u - a dt u (1 - a dt / 2)) they are exactly M u a (1 - a dt / 2)
/// and M v b (1 - b dt / 2); tolerance 1e-12 relative.
fn advection_terms() -> Result<(), String> {
    let grid = Grid::new(6, 5, 10.0);
    let mask = vec![false; grid.nodes()];
    let mut nodes = NodeData::new(&grid, &mask);
    let mut fields = IceFields::zeros(&grid);
    fields.concentration.iter_mut().for_each(|a| *a = 0.9);
    fields.thickness.iter_mut().for_each(|h| *h = 1.5);
    let (a, b) = (1e-3, -2e-3);
    let (mut u, mut v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    for n in 0..grid.nodes() {
        let (i, j) = grid.node_ij(n);
        let (x, y) = grid.node_xy(i, j);
        u[n] = -0.5 + a * x;
        v[n] = 0.1 + b * y;
    }
    let dt = 1.0;
    nodes.update_mass(&grid, &fields, 910.0, 0.05);
    let mut advection = MomentumAdvection::zeros(grid.nodes());
    let no_carried = Carried { fields: &fields, mu: &[], mv: &[] };
    advection.update(Transport::SemiLagrangian, &grid, &nodes, no_carried, (&u, &v), dt);
    for i in 1..grid.nx {
        for j in 1..grid.ny {
            let n = grid.node(i, j);
            let m = 910.0 * 1.35;
            let (eu, ev) = (m * u[n] * a * (1.0 - 0.5 * a * dt), m * v[n] * b * (1.0 - 0.5 * b * dt));
            check(
                (advection.adv_u[n] - eu).abs() <= 1e-12 * eu.abs()
                    && (advection.adv_v[n] - ev).abs() <= 1e-12 * ev.abs(),
                || {
                    format!(
                        "node ({i}, {j}): advection ({}, {}) N/m^2, expected ({eu}, {ev})",
                        advection.adv_u[n], advection.adv_v[n]
                    )
                },
            )?;
        }
    }
    Ok(())
}

/// The no-slip mask of every shape centred on the channel's centre line is symmetric about it
/// (the paper's structures are; an asymmetric mask gives a spurious Fy).
fn mask_is_symmetric() -> Result<(), String> {
    let grid = Grid::new(40, 20, 10.0);
    for shape in Shape::ALL {
        let s = Structure { shape, width: 100.0, center: [200.0, 100.0] };
        let mask = structure::node_mask(&grid, std::slice::from_ref(&s));
        for i in 0..=grid.nx {
            for j in 0..=grid.ny {
                let (a, b) = (mask[grid.node(i, j)], mask[grid.node(i, grid.ny - j)]);
                check(a == b, || format!("{shape:?}: node ({i}, {j}) masked {a}, its mirror {b}"))?;
            }
        }
    }
    Ok(())
}

/// Particles on a regular lattice that puts many of them on cell edges and grid lines: the grid
/// holds their whole area and volume (Eq. A.6-A.7 with weights summing to one). 1e-12 relative.
fn particles_reach_the_grid() -> Result<(), String> {
    let grid = Grid::new(10, 6, 10.0);
    let mut p = Particles::default();
    for a in 0..=40 {
        for b in 0..=24 {
            p.x.push(2.5 * a as f64);
            p.y.push(2.5 * b as f64);
            p.area.push(2.0);
            p.volume.push(2.0 * (1.0 + 0.01 * (a % 7) as f64));
        }
    }
    let mut f = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut f);
    let area: f64 = f.concentration.iter().sum::<f64>() * grid.cell_area();
    check((area - p.total_area()).abs() <= 1e-12 * p.total_area(), || {
        format!("grid area {area} m^2 against the particles' {}", p.total_area())
    })?;
    check((f.volume(&grid) - p.total_volume()).abs() <= 1e-12 * p.total_volume(), || {
        format!("grid volume {} m^3 against the particles' {}", f.volume(&grid), p.total_volume())
    })
}

/// In a uniform velocity field the midpoint rule (Eq. A.5) moves every particle by (u, v) dt.
/// Tolerance 1e-12 m (round-off of positions of O(100 m)).
fn uniform_flow_moves_particles() -> Result<(), String> {
    let grid = Grid::new(20, 10, 10.0);
    let (u, v) = (vec![-0.5; grid.nodes()], vec![0.2; grid.nodes()]);
    let mut p = Particles::default();
    for k in 0..50 {
        p.x.push(60.0 + 2.7 * k as f64);
        p.y.push(30.0 + 0.9 * k as f64);
        p.area.push(1.0);
        p.volume.push(1.0);
    }
    let before = p.clone();
    let dt = 3.0;
    particle_advection::advect(&grid, &u, &v, dt, &mut p);
    for k in 0..before.len() {
        let (ex, ey) = (before.x[k] - 0.5 * dt, before.y[k] + 0.2 * dt);
        check((p.x[k] - ex).abs() < 1e-12 && (p.y[k] - ey).abs() < 1e-12, || {
            format!("particle {k} at ({}, {}), expected ({ex}, {ey})", p.x[k], p.y[k])
        })?;
    }
    Ok(())
}

/// Free drift under wind and water drag (Eq. 2.1-2.3 without stress gradients): the interior of
/// a uniform ice patch relaxes to the speed where the drags balance,
/// c_w rho_w (u - V)^2 = c_a rho_a W^2, u = V + W sqrt(c_a rho_a / (c_w rho_w)) along the drift.
/// Thin ice (0.1 m, A = 0.8: relaxation time M / (2 c_w rho_w |u - V|) ~ 39 s) over 400 s
/// (ten relaxation times), with P* = 1 N/m^2 so that the patch's spreading at its edges (a
/// pressure of ~2e-3 N/m against a drag of ~3 N per node) does not reach its middle:
/// tolerance 1e-3 relative covers the e^-10 transient and the solver's 1e-5 m/s tolerance.
fn free_drift_balance(perturb: impl Fn(&mut Scene)) -> Result<(), String> {
    let nominal = free_drift_scene()?;
    let mut scene = nominal.clone();
    perturb(&mut scene);
    let (mut sim, mut state) = Simulation::new(&scene).map_err(|e| e.to_string())?;
    for _ in 0..scene.steps() {
        sim.step(&mut state).map_err(|e| e.to_string())?;
    }
    let d = &nominal.drift;
    let expected = d.speed + d.wind_speed * (d.air_drag * d.air_density / (d.water_drag * d.water_density)).sqrt();
    // The patch has drifted about 270 m toward -x; its middle is near x = 310 m.
    let g = *sim.grid();
    let n = g.node((310.0 / g.dx) as usize, g.ny / 2);
    let speed = -state.u[n];
    check((speed - expected).abs() <= 1e-3 * expected, || format!("drift speed {speed} m/s, balance {expected} m/s"))
}

fn free_drift_scene() -> Result<Scene, String> {
    Scene::default()
        .with_overrides(&[
            "domain.length=800",
            "domain.width=100",
            "domain.cell_size=20",
            "structure.shape=\"square\"",
            "structure.width=40",
            "structure.center=[60,50]",
            "ice.x_min=400",
            "ice.x_max=760",
            "ice.thickness=0.1",
            "rheology.p_star=1",
            "ice.particles_per_cell=9",
            "drift.wind_speed=10",
            "time.dt=10",
            "time.duration=400",
        ])
        .map_err(|e| e.to_string())
}

fn holds(name: &str, r: Result<(), String>) {
    if let Err(e) = r {
        panic!("{name}: {e}");
    }
}

fn fails(name: &str, r: Result<(), String>) {
    match r {
        Err(found) => eprintln!("{name} caught: {found}"),
        Ok(()) => panic!("{name}: the claim holds with the defect planted"),
    }
}

#[test]
fn pressure_follows_eq_2_5_of_the_scenes_p_star_and_k() {
    holds("pressure", pressure_follows_eq_2_5(&Rheology::default()));
}

/// P* 1 % too large, or K one too large, given to the stage: Eq. 2.5 of the nominal values fails.
#[test]
fn pressure_claim_fails_for_p_star_one_percent_off_or_k_off_by_one() {
    let r = Rheology::default();
    fails("P* x 1.01", pressure_follows_eq_2_5(&Rheology { p_star: 1.01 * r.p_star, ..r.clone() }));
    fails("K + 1", pressure_follows_eq_2_5(&Rheology { k: r.k + 1.0, ..r }));
}

#[test]
fn plastic_stress_stands_in_the_passive_ratio_of_the_scene_phi() {
    holds("ratio", plastic_stress_ratio(&Rheology { friction_angle_deg: 40.0, ..Rheology::default() }));
}

/// sin(phi) 1 % too large given to the rheology stage: the ratio is no longer Kp of 40 deg.
#[test]
fn stress_ratio_claim_fails_for_sin_phi_one_percent_off() {
    let phi = (1.01 * 40f64.to_radians().sin()).asin().to_degrees();
    fails("sin(phi) x 1.01", plastic_stress_ratio(&Rheology { friction_angle_deg: phi, ..Rheology::default() }));
}

#[test]
fn tension_cut_off_acts_only_on_tensile_stress() {
    holds("cut-off", tension_cut_off());
}

#[test]
fn delta_is_the_cell_rms_of_the_bilinear_strain_rate() {
    holds("Delta", delta_is_cell_rms());
}

#[test]
fn advection_terms_are_mass_times_u_grad_u() {
    holds("advection terms", advection_terms());
}

#[test]
fn structure_mask_is_symmetric_about_the_centre_line() {
    holds("mask", mask_is_symmetric());
}

#[test]
fn every_particle_reaches_the_grid() {
    holds("particle to grid", particles_reach_the_grid());
}

#[test]
fn uniform_flow_moves_particles_by_u_dt() {
    holds("advection", uniform_flow_moves_particles());
}

#[test]
fn free_drift_reaches_the_wind_and_water_balance() {
    holds("free drift", free_drift_balance(|_| ()));
}

/// The water drag 10 % too large or too small given to the solver: the drift speed moves by
/// about 5 % of the slip W sqrt(c_a rho_a / (c_w rho_w)) = 0.166 m/s (measured 0.6585 and
/// 0.6752 m/s against the balance 0.6663 m/s), against the tolerance of 6.7e-4 m/s.
#[test]
fn free_drift_claim_fails_for_a_water_drag_ten_percent_off() {
    fails("c_w x 1.1", free_drift_balance(|s| s.drift.water_drag *= 1.1));
    fails("c_w x 0.9", free_drift_balance(|s| s.drift.water_drag *= 0.9));
}
