pub mod golden;
pub mod recording;
