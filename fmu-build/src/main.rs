//! `fmu-build`: builds `qualityrail-fmu` in release (natively, or portably for
//! each platform of `--platforms`), checks and packs it as `QualityRail.fmu`
//! (FMI 2.0 Co-Simulation) and loads the result back.
//! See the library documentation (`fmu_build`) for the pieces.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Parser;
use fmi2_export::ModelInterface;
use fmu_build::platform::Platform;
use fmu_build::portable::{self, PlatformBuild};
use fmu_build::{binary, cargo_build, docs, loader, pack, symbols};

/// Build, check and pack the QUALITYRAIL FMU (FMI 2.0 Co-Simulation).
///
/// Default paths are relative to the workspace root; paths given on the command
/// line are relative to the current directory.
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
struct Args {
    /// Build portable binaries for these FMI platforms and pack them all, e.g.
    /// `linux64,win64`: linux64 with cargo-zigbuild for glibc 2.17, win64 with
    /// mingw-w64 (or natively on Windows), each checked for its glibc versions or
    /// DLL imports. Without it, this machine's platform is built natively with
    /// plain `cargo build --release` [default: this machine's platform].
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        conflicts_with_all = ["print_variables_markdown", "write_model_description"]
    )]
    platforms: Option<Vec<Platform>>,

    /// Directory with the `cargo` and `rustc` to build win64 with when this is
    /// not Windows (e.g. /usr/bin for Debian's cargo-web and rustc-web)
    /// [default: the toolchain running fmu-build].
    #[arg(long, value_name = "DIR", env = "FMU_BUILD_WIN64_TOOLCHAIN")]
    win64_toolchain: Option<PathBuf>,

    /// Parameter file to validate and pack as resources/parameters.toml
    /// [default: <workspace>/data/default.toml].
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,

    /// Where to write the FMU [default: <workspace>/target/fmu/QualityRail.fmu].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,

    /// Print the variable table as Markdown (for the README) and exit; builds nothing.
    #[arg(long, conflicts_with_all = ["out", "write_model_description"])]
    print_variables_markdown: bool,

    /// Only regenerate the checked-in modelDescription/modelDescription.xml (for
    /// the default parameters) and exit; builds nothing.
    #[arg(long, conflicts_with_all = ["out", "params"])]
    write_model_description: bool,
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<()> {
    let root = fmu_build::workspace_root();
    let params_path = args.params.clone().unwrap_or_else(|| root.join(fmu_build::DEFAULT_PARAMS));
    let source = params_path.display().to_string();
    let params =
        std::fs::read(&params_path).with_context(|| format!("reading parameter file {}", params_path.display()))?;
    // 3. Validate the parameter file first: it is cheap, the build is not.
    let starts = fmu_build::qualityrail_start_values(&params, &source)?;
    let interface = qualityrail_fmu::interface();

    if args.print_variables_markdown {
        print!("{}", docs::variables_markdown(interface, &starts)?);
        return Ok(());
    }

    if args.write_model_description {
        let xml = fmu_build::qualityrail_model_description(&params, &source)?;
        let dest = root.join(fmu_build::CHECKED_IN_MODEL_DESCRIPTION);
        pack::write_atomic(&dest, |f| {
            use std::io::Write;
            f.write_all(xml.as_bytes()).map_err(|e| fmu_build::Error::io(format!("writing {}", dest.display()), e))
        })?;
        println!("wrote {} (GUID {})", dest.display(), fmu_build::qualityrail_metadata(&params).guid);
        return Ok(());
    }

    let out = args.out.clone().unwrap_or_else(|| root.join("target/fmu").join(format!("{}.fmu", interface.model_identifier)));

    // 1. Plan every build first, so a missing tool is reported before anything is built.
    let manifest = root.join("Cargo.toml");
    let layout = cargo_build::metadata(&manifest)?;
    let krate = portable::Crate {
        manifest,
        package: "qualityrail-fmu".into(),
        lib_name: "qualityrail_fmu".into(),
        target_directory: layout.target_directory,
    };
    let toolchains = portable::Toolchains::current(args.win64_toolchain.clone());
    let builds: Vec<PlatformBuild> = match &args.platforms {
        None => vec![portable::native(&krate, &toolchains)],
        Some(list) => {
            let mut platforms = list.clone();
            let mut seen = std::collections::HashSet::new();
            platforms.retain(|p| seen.insert(*p));
            platforms.iter().map(|p| portable::plan(*p, &krate, &toolchains)).collect::<fmu_build::Result<_>>()?
        }
    };

    // 2. Build each library, check its exported symbols and its portability.
    let mut binaries = Vec::new();
    for build in &builds {
        eprintln!("building qualityrail-fmu for {} ({}) in {}", build.platform, build.how, krate.target_directory.display());
        eprintln!("  {}", build.command);
        build.command.run()?;
        if !build.output.is_file() {
            bail!("the build succeeded but {} does not exist", build.output.display());
        }
        let info = check_library(build)?;
        binaries.push((build.platform, build.output.clone(), info));
    }

    // 4.-6. modelDescription.xml, documentation, atomic packing.
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    // 7. The packed archive is loaded back and run before it is renamed into place,
    //    so a broken FMU (e.g. a GUID that does not match the binary) is never left.
    //    Only this machine's platform can be loaded; the others were checked in 2.
    let to_pack: Vec<(Platform, PathBuf)> = binaries.iter().map(|(p, path, _)| (*p, path.clone())).collect();
    let loadable = to_pack.iter().any(|(p, _)| *p == Platform::host());
    let packed = fmu_build::pack_qualityrail_fmu_binaries(&to_pack, &params, &source, &out, |tmp, metadata| {
        if loadable {
            forces_from_packed(tmp, interface, &metadata.guid).map(Some)
        } else {
            Ok(None)
        }
    })
    .context(
        "checking the packed FMU (nothing was written); if the FMU's sources changed while \
         fmu-build was running, the binary and modelDescription.xml disagree: run it again",
    )?;
    print_summary(&out, packed.size, &packed.metadata.guid, &params_path, interface);
    print_binaries(&binaries, interface);
    match &packed.checked {
        Some(rows) => print_forces(rows),
        None => println!("Not loaded back: the FMU has no binary for this machine ({}).", Platform::host()),
    }
    Ok(())
}

/// Checks a built library: the FMI 2.0 CS functions in its export table (and, for
/// this machine's platform, by loading it), then its platform's requirements.
fn check_library(build: &PlatformBuild) -> Result<binary::LibraryInfo> {
    let info = binary::inspect(&build.output)?;
    symbols::check_fmi2_cs_exports(&info)?;
    if build.platform == Platform::host() {
        symbols::check_fmi2_cs_symbols(&build.output)?;
    }
    binary::check(&info, &build.requirements)?;
    Ok(info)
}

fn print_binaries(binaries: &[(Platform, PathBuf, binary::LibraryInfo)], interface: &ModelInterface) {
    println!("Binaries:");
    for (platform, path, info) in binaries {
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        let glibc = match info.max_glibc() {
            Some((v, symbol)) => format!("; needs glibc {v} ({symbol})"),
            None => String::new(),
        };
        let entry = pack::binary_entry_name_for(*platform, &interface.model_identifier);
        println!("  {entry} ({size} bytes, from {}){glibc}", path.display());
        println!("    links to: {}", info.libraries.join(", "));
    }
}

fn print_summary(out: &Path, size: u64, guid: &str, params: &Path, interface: &ModelInterface) {
    println!("FMU:        {} ({size} bytes)", out.display());
    println!("GUID:       {guid}");
    println!("Parameters: {}", params.display());
    println!("Variables ({}):", interface.variables.len());
    let width = interface.variables.iter().map(|v| v.name.len()).max().unwrap_or(4).max(4);
    println!("  {:<width$}  {:>5}  {:<19}  unit", "name", "vr", "causality");
    for v in &interface.variables {
        println!(
            "  {:<width$}  {:>5}  {:<19}  {}",
            v.name,
            v.value_reference,
            v.causality.as_str(),
            v.unit.as_deref().unwrap_or("1")
        );
    }
}

fn vr(interface: &ModelInterface, name: &str) -> fmu_build::Result<u32> {
    interface
        .variables
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.value_reference)
        .ok_or_else(|| fmu_build::Error::InvalidInterface(format!("the interface has no variable named {name:?}")))
}

/// Operating point of the summary table.
const LOAD_N: f64 = 25_500.0;
/// Operating point of the summary table.
const SPEED_MPS: f64 = 2.33;
/// Slips of the summary table (braking).
const SLIPS: [f64; 4] = [-0.05, -0.15, -0.5, -1.0];

/// Loads the FMU at `path` and computes, per slip of [`SLIPS`], the dry and wet force.
fn forces_from_packed(path: &Path, interface: &ModelInterface, guid: &str) -> fmu_build::Result<Vec<(f64, f64, f64)>> {
    let fmu = loader::Fmu::open(path)?;
    let problem = |m: String| fmu_build::Error::InvalidInterface(m);
    if fmu.guid() != guid || fmu.model_identifier() != interface.model_identifier {
        return Err(problem(format!(
            "the packed modelDescription.xml has GUID {} / modelIdentifier {}",
            fmu.guid(),
            fmu.model_identifier()
        )));
    }
    if fmu.version() != "2.0" || fmu.types_platform() != "default" {
        return Err(problem(format!(
            "fmi2GetVersion = {:?}, fmi2GetTypesPlatform = {:?}",
            fmu.version(),
            fmu.types_platform()
        )));
    }
    let (slip, load, speed, wetness, force) =
        (vr(interface, "slip")?, vr(interface, "load")?, vr(interface, "speed")?, vr(interface, "wetness")?, vr(interface, "force")?);
    let mut rows = Vec::new();
    for s in SLIPS {
        let mut f = [0.0; 2];
        for (k, w) in [0.0, 1.0].into_iter().enumerate() {
            let inputs = [(slip, s), (load, LOAD_N), (speed, SPEED_MPS), (wetness, w)];
            f[k] = loader::run_one_step(&fmu, &inputs, &[force], interface.default_step_size)?[0];
        }
        rows.push((s, f[0], f[1]));
    }
    Ok(rows)
}

fn print_forces(rows: &[(f64, f64, f64)]) {
    println!("Forces from the packed FMU (load {LOAD_N} N, speed {SPEED_MPS} m/s, one fmi2DoStep):");
    println!("  {:>6}  {:>14}  {:>14}", "slip", "dry force [N]", "wet force [N]");
    for (s, dry, wet) in rows {
        println!("  {s:>6}  {dry:>14.1}  {wet:>14.1}");
    }
}
