//! The packager: writes each FMU's modelDescription.xml (from its variable table) and zips
//! `fmu/<modelIdentifier>.fmu` (FMI 2.0) and `fmu/<modelIdentifier>3.fmu` (FMI 3.0
//! co-simulation, docs/fmi.md "FMI 3.0") around the same built shared library, which exports
//! both APIs.
//!
//! ```text
//! cargo build --release && cargo run --release --bin package_fmus
//! package_fmus [--lib PATH] [--out DIR] [--write-xml] [--check-xml]
//! ```
//! `--write-xml` refreshes the checked-in `modelDescription/<id>.xml` and `<id>3.xml`;
//! `--check-xml` fails when they differ from what the table generates.

use chargedgas::fmus::{FMU_TYPES, GENERATION_TOOL};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The FMI version of a package: its platform folder names and its file name suffix.
#[derive(Clone, Copy)]
enum Version {
    Fmi2,
    Fmi3,
}

impl Version {
    /// `<id><suffix>.fmu` and `modelDescription/<id><suffix>.xml`.
    fn suffix(self) -> &'static str {
        match self {
            Version::Fmi2 => "",
            Version::Fmi3 => "3",
        }
    }
}

/// The platform folder of `version` and the library file extension of this build target.
fn platform(version: Version) -> Result<(&'static str, &'static str), String> {
    match (version, std::env::consts::OS, std::env::consts::ARCH) {
        // FMI 2.0 names only x86 platforms: linux64/darwin64/win64 mean x86_64.
        (Version::Fmi2, "linux", "x86_64") => Ok(("linux64", "so")),
        (Version::Fmi2, "macos", "x86_64") => Ok(("darwin64", "dylib")),
        (Version::Fmi2, "windows", "x86_64") => Ok(("win64", "dll")),
        // FMI 3.0 platform tuples: <arch>-<os>.
        (Version::Fmi3, "linux", "x86_64") => Ok(("x86_64-linux", "so")),
        (Version::Fmi3, "linux", "aarch64") => Ok(("aarch64-linux", "so")),
        (Version::Fmi3, "macos", "x86_64") => Ok(("x86_64-darwin", "dylib")),
        (Version::Fmi3, "macos", "aarch64") => Ok(("aarch64-darwin", "dylib")),
        (Version::Fmi3, "windows", "x86_64") => Ok(("x86_64-windows", "dll")),
        (v, os, arch) => Err(format!(
            "no FMI {} platform name for {os}/{arch}",
            match v {
                Version::Fmi2 => "2.0",
                Version::Fmi3 => "3.0",
            }
        )),
    }
}

struct Options {
    lib: Option<PathBuf>,
    out: PathBuf,
    write_xml: bool,
    check_xml: bool,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        lib: None,
        out: PathBuf::from("fmu"),
        write_xml: false,
        check_xml: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--lib" => o.lib = Some(args.next().ok_or("--lib needs a path")?.into()),
            "--out" => o.out = args.next().ok_or("--out needs a directory")?.into(),
            "--write-xml" => o.write_xml = true,
            "--check-xml" => o.check_xml = true,
            "-h" | "--help" => {
                println!("package_fmus [--lib PATH] [--out DIR] [--write-xml] [--check-xml]");
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(o)
}

fn default_library(ext: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    let name = if ext == "dll" {
        "chargedgas.dll".to_string()
    } else {
        format!("libchargedgas.{ext}")
    };
    target.join("release").join(name)
}

fn package(
    version: Version,
    xml: &str,
    html: &str,
    identifier: &str,
    lib: &Path,
    out: &Path,
) -> Result<PathBuf, String> {
    let (platform, ext) = platform(version)?;
    let binary = fs::read(lib).map_err(|e| {
        format!(
            "cannot read the FMU library {}: {e} (run `cargo build --release` first)",
            lib.display()
        )
    })?;
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{identifier}{}.fmu", version.suffix()));
    let file =
        fs::File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (
            format!("binaries/{platform}/{identifier}.{ext}"),
            binary.as_slice(),
        ),
        ("documentation/index.html".into(), html.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("zip: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("zip: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    Ok(path)
}

fn run() -> Result<(), String> {
    let o = parse_args()?;
    let (_, ext) = platform(Version::Fmi2)?;
    let lib = o.lib.clone().unwrap_or_else(|| default_library(ext));
    let mut drift = Vec::new();
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        for version in [Version::Fmi2, Version::Fmi3] {
            let xml = match version {
                Version::Fmi2 => d.to_xml(GENERATION_TOOL),
                Version::Fmi3 => d.to_xml3(GENERATION_TOOL),
            };
            let checked_in = Path::new("modelDescription").join(format!(
                "{}{}.xml",
                d.model_identifier,
                version.suffix()
            ));
            if o.write_xml {
                fs::create_dir_all("modelDescription").map_err(|e| e.to_string())?;
                fs::write(&checked_in, &xml).map_err(|e| e.to_string())?;
                println!("wrote {}", checked_in.display());
            }
            if o.check_xml {
                let current = fs::read_to_string(&checked_in).unwrap_or_default();
                if current != xml {
                    drift.push(checked_in.display().to_string());
                }
                continue;
            }
            let path = package(
                version,
                &xml,
                &d.to_html(chargedgas::fmus::documentation(d)),
                d.model_identifier,
                &lib,
                &o.out,
            )?;
            println!("packaged {}", path.display());
        }
    }
    if !drift.is_empty() {
        return Err(format!(
            "checked-in model descriptions differ from the tables: {} \
             (run `cargo run --release --bin package_fmus -- --write-xml`)",
            drift.join(", ")
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package_fmus: {e}");
            ExitCode::FAILURE
        }
    }
}
