//! `qualityrail export-ssv`: write a parameter file as an SSP 1.0 parameter set (`.ssv`)
//! under the FMU's own variable names and units (see [`crate::io::ssv`]).

use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};

use crate::io::{atomic::write_atomically, params::load_params, ssv::ssv_document};

/// Arguments of `qualityrail export-ssv`.
#[derive(Args, Debug, Clone)]
pub struct ExportSsvArgs {
    /// Parameter file (TOML), validated before it is written.
    #[arg(value_name = "P.toml")]
    pub params: PathBuf,
    /// Output parameter set (SSP 1.0 `.ssv`, written atomically).
    #[arg(long, value_name = "P.ssv")]
    pub out: PathBuf,
    /// Name of the parameter set (default: the file stem of --out).
    #[arg(long)]
    pub name: Option<String>,
}

/// The set's name for an output path: its file stem.
pub fn set_name(out: &Path) -> String {
    out.file_stem().map_or_else(|| "parameters".to_string(), |s| s.to_string_lossy().into_owned())
}

/// Runs `qualityrail export-ssv`.
pub fn run(args: &ExportSsvArgs) -> Result<()> {
    let params = load_params(&args.params)?;
    let name = args.name.clone().unwrap_or_else(|| set_name(&args.out));
    let doc = ssv_document(
        &params,
        &name,
        &format!("QUALITYRAIL parameters from {} (FMU variable names)", args.params.display()),
    )?;
    write_atomically(&args.out, |w| Ok(w.write_all(doc.as_bytes())?))?;
    println!("wrote {} ({} parameters)", args.out.display(), doc.matches("<ssv:Parameter name=").count());
    Ok(())
}
