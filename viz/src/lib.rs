//! icepic-viz: the pictures of a run (force history, concentration, -sigma_xx and velocity at a
//! chosen time: the paper's Figs 2-5), the charts of the report and of the work-precision
//! benchmark, and the self-contained HTML verification report. It only draws: the run files and
//! their field snapshots are read and written by `icepic_harness::record`.

pub mod figures;
pub mod fonts;
pub mod html;
pub mod plot;
pub mod report;
pub mod report_run;
pub mod uncertainty;
pub mod work_precision;
