//! The report's run page, for a design review (`icepic report --run RUN.mcap`): the scene's
//! inputs with units, the headline design force with its method and numerical uncertainty
//! (`icepic_harness::uncertainty`, from `uncertainty.json` beside the run file or
//! `--uncertainty FILE`), the force history with the peak marked, the fields at the peak, the
//! convergence figure, the model's known limitations that apply to the scene, and provenance.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use icepic_harness::design_force::{design_force, DesignForce};
use icepic_harness::uncertainty::Uncertainty;
use icepic_solver::{ForceSample, Scene, Summary};

use crate::figures::{self, FigureError, Picture};
use crate::html::{escape, figure_html, not_available, table_html};

/// What the run page shows.
#[derive(Debug, Clone)]
pub struct RunPage {
    /// The run file, as given.
    pub file: String,
    pub scene: Scene,
    /// The run file's `icepic.run` metadata (provenance, scene source, overrides, summary).
    pub metadata: BTreeMap<String, String>,
    pub forces: Vec<ForceSample>,
    /// Force history (peak marked), concentration, -sigma_xx, velocity at the peak.
    pub figures: Vec<Picture>,
    /// Where the fields came from (a snapshot, a rerun).
    pub fields_source: String,
    /// The uncertainty study, or why there is none.
    pub uncertainty: Result<Uncertainty, NoUncertainty>,
}

/// A run page without an uncertainty study: there is no `uncertainty.json` beside the run file.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "no uncertainty.json beside {}: run icepic run SCENE --uncertainty --out DIR, or pass --uncertainty FILE",
    .run.display()
)]
pub struct NoUncertainty {
    pub run: PathBuf,
}

/// Why the run page cannot be made; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum RunPageError {
    #[error(transparent)]
    Recording(#[from] icepic_harness::record::RecordingError),
    #[error("{}: stored scene: {source}", .path.display())]
    StoredScene { path: PathBuf, source: Box<icepic_solver::SceneError> },
    #[error(transparent)]
    Series(#[from] icepic_harness::record::SeriesError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}: not the uncertainty.json of icepic run --uncertainty: {source}", .path.display())]
    NotUncertainty { path: PathBuf, source: serde_json::Error },
    #[error("{}: no such file", .0.display())]
    NoSuchFile(PathBuf),
}

impl RunPage {
    /// Read a run file (and `uncertainty.json` beside it unless `uncertainty` names one).
    pub fn read(path: &Path, uncertainty: Option<&Path>) -> Result<RunPage, RunPageError> {
        let rec = icepic_harness::record::read(path)?;
        let scene = Scene::from_toml(rec.scene_toml())
            .map_err(|e| RunPageError::StoredScene { path: path.to_path_buf(), source: Box::new(e) })?;
        let forces = rec.forces()?;
        let (figures, source, _) = crate::plot::pictures_of_file(path, None)?;
        let beside = path.with_file_name("uncertainty.json");
        let file = uncertainty.map(Path::to_path_buf).unwrap_or(beside);
        let uncertainty = if file.is_file() {
            let text =
                std::fs::read_to_string(&file).map_err(|source| RunPageError::Io { path: file.clone(), source })?;
            Ok(serde_json::from_str(&text).map_err(|source| RunPageError::NotUncertainty { path: file, source })?)
        } else if uncertainty.is_some() {
            return Err(RunPageError::NoSuchFile(file));
        } else {
            Err(NoUncertainty { run: path.to_path_buf() })
        };
        Ok(RunPage {
            file: path.display().to_string(),
            scene,
            metadata: rec.run,
            forces,
            figures,
            fields_source: source.describe(),
            uncertainty,
        })
    }
}

/// The page as HTML (a section of the report).
pub fn render(h: &mut String, page: &RunPage) -> Result<(), FigureError> {
    let d = design_force(&page.forces);
    let summary: Option<Summary> = page.metadata.get("summary").and_then(|s| serde_json::from_str(s).ok());
    h.push_str("<h2 id=\"run\">The run: design force</h2>\n");
    let _ = writeln!(h, "<p>Run file <code>{}</code>; {}.</p>", escape(&page.file), escape(&page.fields_source));
    headline(h, &d, page.uncertainty.as_ref().ok());
    warnings(h, &d, summary.as_ref());
    h.push_str("<h3>Inputs</h3>\n");
    h.push_str(&table_html(&["key".into(), "value".into(), "unit".into(), "meaning".into()], &inputs(&page.scene)));
    h.push_str("<h3>Force history and fields at the peak</h3>\n");
    let names = [
        "Force history: Fx by both methods and Fy; the circle marks the peak of the design force",
        "Ice concentration at the peak",
        "-sigma_xx (compressive positive) at the peak",
        "Ice velocity at the peak",
    ];
    for (p, n) in page.figures.iter().zip(names) {
        h.push_str(&figure_html(p, n));
    }
    h.push_str("<h3 id=\"run-convergence\">Numerical uncertainty</h3>\n");
    match &page.uncertainty {
        Ok(u) => uncertainty_block(h, u)?,
        Err(why) => h.push_str(&not_available("The uncertainty of this run's force", &why.to_string())),
    }
    h.push_str("<h3>Known limitations that apply to this scene</h3>\n<ul>\n");
    for l in limitations(&page.scene, &d) {
        let _ = writeln!(h, "<li>{}</li>", escape(&l));
    }
    h.push_str("</ul>\n<h3>Provenance</h3>\n");
    let rows: Vec<Vec<String>> = [
        "solver_version",
        "git_commit",
        "build_profile",
        "created_utc",
        "settings_hash",
        "scene_source",
        "overrides",
        "format",
    ]
    .iter()
    .filter_map(|k| page.metadata.get(*k).map(|v| vec![k.to_string(), v.clone()]))
    .collect();
    h.push_str(&table_html(&["what".into(), "value".into()], &rows));
    if let Some(s) = &summary {
        let _ = writeln!(
            h,
            "<p>{} steps, {} unconverged, largest final residual {:.2e} m/s, ice volume drift {:.2e}, {:.1} s wall.</p>",
            s.steps, s.unconverged_solves, s.max_final_residual, s.ice_volume_relative_drift, s.wall_seconds
        );
    }
    Ok(())
}

fn headline(h: &mut String, d: &DesignForce, u: Option<&Uncertainty>) {
    let mn = 1e-6;
    let ladder = |u: &Uncertainty| {
        format!("{} / {} / {} m cells", u.runs[2].cell_size_m, u.runs[1].cell_size_m, u.runs[0].cell_size_m)
    };
    // The uncertainty is that of the finest solution (GCI_fine), so it is shown with that
    // solution, beside this run's own peak.
    let unc = match u {
        Some(u) if u.estimated => {
            let ext = if u.gci.convergence == icepic_harness::check::gci::Convergence::Monotone {
                format!(
                    "; extrapolated {:.4} MN, this run {:+.1} % from it",
                    u.gci.extrapolated * mn,
                    100.0 * (d.peak_newtons - u.gci.extrapolated) / u.gci.extrapolated
                )
            } else {
                String::new()
            };
            format!(
                " on this run's {} m cells; refined: {:.4} MN &plusmn; {:.1} % at {} m ({}, {} over {}{ext})",
                u.scene_cell_size_m,
                u.fine_newtons * mn,
                100.0 * u.relative_uncertainty,
                u.runs[0].cell_size_m,
                escape(&u.rule),
                u.gci.convergence.name(),
                ladder(u)
            )
        }
        Some(u) => format!(" (numerical uncertainty NOT established: {} over {})", u.gci.convergence.name(), ladder(u)),
        None => " (numerical uncertainty not estimated)".into(),
    };
    let _ = writeln!(
        h,
        "<p class=\"headline\" id=\"design-force\">Design force Fx = {:.4} MN at t = {} s{unc}</p>",
        d.peak_newtons * mn,
        d.peak_time_seconds
    );
    let _ = writeln!(
        h,
        "<p>The design force is that of {}. The other method, (b) -sigma_xx along the upstream face \
         (the paper's), gives {:.4} MN at t = {} s, {:+.1} % from (a). Sign convention: {}.</p>",
        escape(&d.why),
        d.other_peak_newtons * mn,
        d.other_peak_time_seconds,
        100.0 * d.other_relative_difference,
        escape(&d.sign_convention)
    );
}

fn warnings(h: &mut String, d: &DesignForce, s: Option<&Summary>) {
    if let Some(w) = d.warning() {
        let _ = writeln!(h, "<p class=\"warn\">Warning: {}.</p>", escape(&w));
    }
    if let Some(s) = s.filter(|s| s.unconverged_solves > 0) {
        let _ = writeln!(
            h,
            "<p class=\"warn\">Warning: {} step(s) of this run ended unconverged (kept with --allow-unconverged): \
             its force is not a solution of the model.</p>",
            s.unconverged_solves
        );
    }
}

fn uncertainty_block(h: &mut String, u: &Uncertainty) -> Result<(), FigureError> {
    let pic = figures::render(&crate::uncertainty::chart(u))?;
    h.push_str(&figure_html(&pic, "Peak Fx against the cell size: the GCI band of the finest peak, the extrapolated value, and the particles' and the step's runs"));
    let rows: Vec<Vec<String>> = u
        .runs
        .iter()
        .map(|r| {
            vec![
                r.factor.name().to_string(),
                format!("{}", r.cell_size_m),
                format!("{}", r.particles_per_cell),
                format!("{}", r.dt_s),
                format!("{:.4}", r.peak_newtons * 1e-6),
                format!("{}", r.peak_time_seconds),
                format!("{}", r.unconverged_solves),
            ]
        })
        .collect();
    h.push_str(&table_html(
        &[
            "run".into(),
            "dx (m)".into(),
            "particles per cell".into(),
            "dt (s)".into(),
            "peak Fx (MN)".into(),
            "at t (s)".into(),
            "unconverged steps".into(),
        ],
        &rows,
    ));
    let effects: Vec<String> =
        u.effects.iter().map(|e| format!("{} {:+.2} %", e.factor.name(), 100.0 * e.relative_change)).collect();
    let _ = writeln!(
        h,
        "<p>{}: ratio R = {:.3}, observed order {:.2}, extrapolated {:.4} MN, GCI_fine {:.2} %. Coarsened by 2 at the \
         scene's {} m cells: {}; dominant: <b>{}</b>.</p>",
        u.gci.convergence.name(),
        u.gci.ratio,
        u.gci.order,
        u.gci.extrapolated * 1e-6,
        100.0 * u.gci.gci_fine,
        u.scene_cell_size_m,
        escape(&effects.join(", ")),
        u.dominant.name()
    );
    if !u.notes.is_empty() {
        h.push_str("<ul>");
        for n in &u.notes {
            let _ = write!(h, "<li>{}</li>", escape(n));
        }
        h.push_str("</ul>\n");
    }
    Ok(())
}

/// The scene's inputs: key, value, unit, meaning.
fn inputs(s: &Scene) -> Vec<Vec<String>> {
    let row = |k: &str, v: String, unit: &str, what: &str| vec![k.to_string(), v, unit.to_string(), what.to_string()];
    let mut rows = vec![
        row("domain.length", format!("{}", s.domain.length), "m", "along the drift"),
        row("domain.width", format!("{}", s.domain.width), "m", "across the drift"),
        row("domain.cell_size", format!("{}", s.domain.cell_size), "m", "grid cell dx"),
    ];
    for (k, st) in s.structures().iter().enumerate() {
        let p = if s.structures().len() > 1 { format!("structure[{k}]") } else { "structure".into() };
        rows.push(row(&format!("{p}.shape"), st.shape.name().into(), "-", "plan shape"));
        rows.push(row(&format!("{p}.width"), format!("{}", st.width), "m", "width across the drift"));
        rows.push(row(&format!("{p}.center"), format!("({}, {})", st.center[0], st.center[1]), "m", "centre x, y"));
    }
    let i = &s.ice;
    rows.extend([
        row("ice.thickness", format!("{}", i.thickness), "m", "h"),
        row("ice.concentration", format!("{}", i.concentration), "-", "initial A"),
        row("ice.x_min .. x_max", format!("{} .. {}", i.x_min, i.x_max), "m", "initial cover along x"),
        row("ice.particles_per_cell", format!("{}", i.particles_per_cell), "1 / cell", "at concentration 1"),
        row("ice.density", format!("{}", i.density), "kg/m^3", ""),
        row("drift.speed", format!("{}", s.drift.speed), "m/s", "current V toward -x"),
        row("drift.wind_speed", format!("{}", s.drift.wind_speed), "m/s", "along the wind's direction"),
        row("drift.wind_direction_deg", format!("{}", s.drift.wind_direction_deg), "deg", "from -x toward +y"),
        row("drift.water_drag", format!("{}", s.drift.water_drag), "-", "c_w"),
        row("rheology.friction_angle_deg", format!("{}", s.rheology.friction_angle_deg), "deg", "phi"),
        row("rheology.p_star", format!("{}", s.rheology.p_star), "N/m^2", "P* of Eq. 2.5"),
        row("rheology.k", format!("{}", s.rheology.k), "-", "k of Eq. 2.5"),
        row("time.dt", format!("{}", s.time.dt), "s", if s.time.adaptive { "first (adaptive)" } else { "fixed" }),
        row("time.duration", format!("{}", s.time.duration), "s", "simulated time"),
    ]);
    rows
}

/// The model's known limitations (README, "Convergence", "Results at the paper's resolution")
/// that apply to this scene.
pub fn limitations(s: &Scene, d: &DesignForce) -> Vec<String> {
    let mut l = vec![
        "The paper's rate-independent Mohr-Coulomb law is not grid-converged in the loaded phase: the mean force \
         after the peak falls 7-12 % with each halving of the cell (a known failure of grid_convergence); the peak \
         converges over 20 / 10 / 5 m only for the circle and diverges on 2.5 m cells."
            .to_string(),
    ];
    let courant = s.drift.speed * s.time.dt / s.domain.cell_size;
    if courant > 0.1 {
        l.push(format!(
            "This scene's step is V dt / dx = {courant:.2}, above the 0.1 that kept the peak within 1 % of a smaller \
             step on the base case and the parametric study (0.2 did not)."
        ));
    }
    if s.ice.particles_per_cell < 30.0 {
        l.push(format!(
            "{} particles per cell, fewer than the paper's ~30: at 8 per cell the loaded-phase mean force was 5-12 % \
             below its 30-per-cell value on 20-5 m cells.",
            s.ice.particles_per_cell
        ));
    }
    if s.domain.cell_size >= 10.0 {
        l.push(format!(
            "{} m cells: on the base case the 10 m peak is 13 % below the paper's and 20 m cells give +3 % over 10 m; \
             the peak at this resolution carries the grid error of the uncertainty study above.",
            s.domain.cell_size
        ));
    }
    if d.peak_not_bracketed() {
        l.push("The peak is at the end of the run: it is a lower bound of the maximum load.".into());
    }
    l.push(
        "Water drag on the structure is not counted as ice force; the model is two-dimensional (depth-averaged), \
         with no ice-structure friction law of its own (the mask is no-slip)."
            .into(),
    );
    l
}
