//! The figure of a scene's uncertainty study (`icepic run --uncertainty`,
//! `icepic_harness::uncertainty`): the design force's peak against the cell size, with the GCI
//! band of the finest peak, the Richardson-extrapolated value, and the runs that coarsen the
//! particles and the step alone at the scene's grid.

use icepic_harness::uncertainty::{Factor, Uncertainty};

use crate::figures::{Series, XyChart};

pub fn chart(u: &Uncertainty) -> XyChart {
    let mn = 1e-6;
    let ladder: Vec<(f64, f64)> =
        u.runs.iter().filter(|r| r.factor == Factor::Cell).map(|r| (r.cell_size_m, r.peak_newtons * mn)).collect();
    let mut grid = Series::points(
        format!(
            "peak Fx, 2 dx / dx / dx/2 ({}; {} = {:.1} %)",
            u.gci.convergence.name(),
            u.rule,
            100.0 * u.relative_uncertainty
        ),
        ladder.clone(),
    );
    if u.relative_uncertainty.is_finite() {
        let half = u.relative_uncertainty * u.fine_newtons.abs() * mn;
        grid.band = Some((u.fine_newtons * mn - half, u.fine_newtons * mn + half));
    }
    grid.color = Some(0);
    let mut series = vec![grid];
    if u.gci.extrapolated.is_finite() {
        let (lo, hi) = ladder.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let mut ext = Series::curve(
            format!("Richardson extrapolation {:.4} MN (order {:.2})", u.gci.extrapolated * mn, u.gci.order),
            vec![(lo, u.gci.extrapolated * mn), (hi, u.gci.extrapolated * mn)],
        );
        ext.color = Some(0);
        series.push(ext);
    }
    for (factor, label, color) in [(Factor::Particles, "particles per cell / 4", 1), (Factor::Step, "time step x 2", 2)]
    {
        if let Some(r) = u.runs.iter().find(|r| r.factor == factor) {
            let mut s = Series::scatter(format!("at dx, {label}"), vec![(r.cell_size_m, r.peak_newtons * mn)]);
            s.color = Some(color);
            series.push(s);
        }
    }
    XyChart {
        title: format!("Numerical uncertainty of the design force (dominant: {})", u.dominant.name()),
        x_label: "cell size dx (m)".into(),
        y_label: "peak Fx, mask reaction (MN)".into(),
        log_x: true,
        log_y: false,
        y_from_zero: false,
        series,
        size: None,
    }
}
