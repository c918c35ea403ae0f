//! The packager: writes each FMU's modelDescription.xml (from its variable table) and zips
//! `fmu/<modelIdentifier>.fmu` around the built shared library.
//!
//! ```text
//! cargo build --release && cargo run --release --bin package_fmus
//! package_fmus [--lib PATH] [--out DIR] [--write-xml] [--check-xml]
//! ```
//! `--write-xml` refreshes the checked-in `modelDescription/<id>.xml`; `--check-xml` fails when
//! it differs from what the table generates.

use chargedgas::fmus::{FMU_TYPES, GENERATION_TOOL};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// FMI 2.0 platform folder and library file extension of this build target.
fn platform() -> Result<(&'static str, &'static str), String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        // FMI 2.0 names only x86 platforms: linux64/darwin64/win64 mean x86_64.
        ("linux", "x86_64") => Ok(("linux64", "so")),
        ("macos", "x86_64") => Ok(("darwin64", "dylib")),
        ("windows", "x86_64") => Ok(("win64", "dll")),
        (os, arch) => Err(format!("no FMI 2.0 platform name for {os}/{arch}")),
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
    xml: &str,
    html: &str,
    identifier: &str,
    lib: &Path,
    out: &Path,
) -> Result<PathBuf, String> {
    let (platform, ext) = platform()?;
    let binary = fs::read(lib).map_err(|e| {
        format!(
            "cannot read the FMU library {}: {e} (run `cargo build --release` first)",
            lib.display()
        )
    })?;
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{identifier}.fmu"));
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
    let (_, ext) = platform()?;
    let lib = o.lib.clone().unwrap_or_else(|| default_library(ext));
    let mut drift = Vec::new();
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        let xml = d.to_xml(GENERATION_TOOL);
        let checked_in = Path::new("modelDescription").join(format!("{}.xml", d.model_identifier));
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
        let path = package(&xml, &d.to_html(), d.model_identifier, &lib, &o.out)?;
        println!("packaged {}", path.display());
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
