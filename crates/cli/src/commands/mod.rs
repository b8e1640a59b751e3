//! One module per subcommand. Each has an `...Args` struct (clap derive) and a `run`
//! function taking it.

pub mod check_params;
pub mod diagnose;
pub mod diagnosis_report;
pub mod eval;
pub mod export_ssv;
pub mod fit;
pub mod import;
pub mod plot;
pub mod rig;
pub mod validate;
