//! The `qualityrail` command-line tool, as a library so that its pieces can be tested and
//! reused by later commands.
//!
//! - [`cli`]: the clap definitions (one subcommand per module in [`commands`]).
//! - [`commands`]: one module per subcommand (`eval`, `plot`, `check-params`, `rig`,
//!   `import`, `fit`, `validate`, `diagnose`).
//! - [`io`]: shared input/output helpers: CSV tables with located errors, atomic file
//!   writes, loading parameter files and campaigns.
//! - [`figures`]: the validation figures; [`markdown`]: report tables; [`progress`]:
//!   progress bars.
//!
//! The binary (`src/main.rs`) only parses the command line, calls [`run`] and turns an
//! error into a message on standard error and exit status 1.
#![warn(missing_docs)]

/// Draws the mesh of a plotters chart in the house style (DejaVu Sans 14/16, light grey
/// grid) with the axis descriptions `$x` and `$y`; evaluates to `anyhow::Result<()>`.
macro_rules! draw_mesh {
    ($chart:expr, $x:expr, $y:expr) => {
        $chart
            .configure_mesh()
            .x_desc($x)
            .y_desc($y)
            .label_style((crate::commands::plot::FONT, 14))
            .axis_desc_style((crate::commands::plot::FONT, 16))
            .light_line_style(plotters::style::RGBColor(0xee, 0xee, 0xee))
            .draw()
            .map_err(crate::commands::plot::plot_error)
    };
}

pub mod cli;
pub mod commands;
pub mod diagnosis_figures;
pub mod figures;
pub mod io;
pub mod markdown;
pub mod progress;

pub use cli::{Cli, Command};

/// Runs one parsed command line.
pub fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Command::Eval(args) => commands::eval::run(args),
        Command::Plot(args) => commands::plot::run(args),
        Command::CheckParams(args) => commands::check_params::run(args),
        Command::Rig(args) => commands::rig::run(args),
        Command::Import(args) => commands::import::run(args),
        Command::Fit(args) => commands::fit::run(args),
        Command::ExportSsv(args) => commands::export_ssv::run(args),
        Command::Validate(args) => commands::validate::run(args),
        Command::Diagnose(args) => commands::diagnose::run(args),
        Command::BenchDiagnosis(args) => commands::diagnose::run_bench(args),
    }
}
