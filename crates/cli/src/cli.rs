//! Command-line definitions (clap derive). Each subcommand's arguments live in its own
//! module under [`crate::commands`]; this module only lists them.

use clap::{Parser, Subcommand};

use crate::commands::{
    check_params::CheckParamsArgs, diagnose::{BenchArgs, DiagnoseArgs}, eval::EvalArgs, export_ssv::ExportSsvArgs, fit::FitArgs, import::ImportArgs, plot::PlotArgs,
    rig::RigArgs, validate::ValidateArgs,
};

/// QUALITYRAIL tyre-to-rail longitudinal force model: evaluate, plot and check parameters;
/// simulate rig campaigns, fit and validate parameters.
///
/// Sign convention ISO 8855 throughout: slip s = (ω·R − V)/|V| is negative when braking
/// (−1 = locked wheel), the longitudinal force is positive forward.
#[derive(Parser, Debug)]
#[command(name = "qualityrail", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `qualityrail`.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate the model for every row of a CSV table (steady state, or integrated in
    /// time per run when the table has `run` and `time_s` columns).
    #[command(long_about = crate::commands::eval::LONG_ABOUT)]
    Eval(EvalArgs),
    /// Plot traction curves (μ or force against slip) to a PNG file.
    Plot(PlotArgs),
    /// Load and validate a parameter file; print the defining points at reference.
    CheckParams(CheckParamsArgs),
    /// Simulate the braked-wheel rig campaign (18 scenarios and 2 validation tests) to a
    /// campaign CSV file.
    #[command(long_about = crate::commands::rig::LONG_ABOUT)]
    Rig(RigArgs),
    /// Make a campaign CSV file from raw rig channels (wheel speed instead of slip):
    /// rolling radius per run calibrated from free rolling, slip computed as the FMU does.
    #[command(long_about = crate::commands::import::LONG_ABOUT)]
    Import(ImportArgs),
    /// Fit the parameters to a campaign CSV file; report the errors and chosen forms.
    Fit(FitArgs),
    /// Write a parameter file as an SSP 1.0 parameter set (.ssv) under the FMU's variable names.
    ExportSsv(ExportSsvArgs),
    /// Report a parameter file's errors on held-out scenarios and draw PNG figures.
    Validate(ValidateArgs),
    /// Diagnose the sim-to-real gap of a campaign: where it lies, which unmodelled effect
    /// causes it, how far it shrinks on held-out scenarios (JSON, report, augmented file).
    Diagnose(DiagnoseArgs),
    /// Check the diagnosis on rig campaigns whose effect is withheld; print the table.
    BenchDiagnosis(BenchArgs),
}
