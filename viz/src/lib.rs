//! icepic-viz: the pictures of a run (force history, concentration, -sigma_xx and velocity at a
//! chosen time: the paper's Figs 2-5), the field snapshots stored in run files as
//! `foxglove.Grid` messages, and the self-contained HTML verification report.

pub mod figures;
pub mod fonts;
pub mod plot;
pub mod report;
pub mod snapshot;
