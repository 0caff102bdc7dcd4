//! icepic-solver: broken-ice forces on offshore structures by the model of Sayed, Frederking &
//! Barker (ISOPE 2000): Particle-In-Cell advection of ice area and volume, a viscous-plastic
//! Mohr-Coulomb rheology, and an implicit momentum solve (Newton's method on the step's convex
//! potential by default, or the paper's Zhang-Hibler pseudo-time scheme).
//!
//! The step is in [`simulation`]; each stage has its own module, named for the paper's terms:
//! [`particle_advection`], [`particle_to_grid`], [`ridging`], [`pressure`], [`momentum_advection`], [`momentum`] (with its
//! linear solvers in [`linear`]) and [`force`]. The discrete strain rates are in [`strain`],
//! the rheology in [`rheology`], the stress divergence in [`stress_divergence`]. No I/O:
//! callers read scenes and write results.

pub mod diagnostics;
pub mod error;
pub mod force;
pub mod grid;
pub mod linear;
pub mod momentum;
pub mod momentum_advection;
pub mod particle_advection;
pub mod particle_momentum;
pub mod particle_to_grid;
pub mod particles;
pub mod pressure;
pub mod rheology;
pub mod ridging;
pub mod run;
pub mod scene;
pub mod settings;
pub mod shock_viscosity;
pub mod simulation;
pub mod step_control;
pub mod strain;
pub mod stress_divergence;
pub mod structure;
pub mod weights;

pub use diagnostics::{StepDiagnostics, StepRecord};
pub use error::{RunError, SceneError, Stage};
pub use force::ForceSample;
pub use run::{RunOutput, RunStopped, Summary};
pub use scene::Scene;
pub use settings::{LinearMethod, MomentumTransport, NonlinearMethod, SolverSettings, Transport};
pub use simulation::{Simulation, State};

/// The solver's version, recorded with every result.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
