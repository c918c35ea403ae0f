//! Where the packaged FMUs are, and the one adaptation rust-fmi needs: the tests in `tests/` load
//! `fmu/*.fmu` (built by `examples/build_fmus.sh`) with rust-fmi and compare them with the
//! chargedgas library.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The path of the packaged `fmu/<name>`; panics with the command that builds it if it is missing
/// (these tests exist to check the shipped files, so a missing one is a failure, not a skip).
pub fn packaged_fmu(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("fmu")
        .join(name);
    assert!(
        path.is_file(),
        "{} is missing: run ./examples/build_fmus.sh first (tests/run.sh does)",
        path.display()
    );
    path
}

/// The FMI 3.0 description as fmi-schema 0.8.0 (rust-fmi's XML reader, strict about unknown
/// attributes) can read it. It falls short of fmi3ModelDescription.xsd in two places our XML
/// meets: `<BaseUnit>` spells the ampere and kelvin exponents `a` and `k` (the standard: `A`,
/// `K`; ours uses `A` for the coulomb, A·s), and `<Float64>` variables lack the standard's
/// `quantity`, `unit`, `displayUnit`, `relativeQuantity`, `unbounded` and `nominal` (ours carry
/// quantity and unit; the declared type repeats both). So: those two BaseUnit names lowered and
/// those Float64 attributes dropped; nothing else changes.
pub fn fmi3_xml_for_fmi_schema_0_8(xml: &str) -> String {
    const FLOAT64_EXTRAS: [&str; 6] = [
        "quantity",
        "unit",
        "displayUnit",
        "relativeQuantity",
        "unbounded",
        "nominal",
    ];
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(at) = rest.find('<') {
        let (before, element) = rest.split_at(at);
        out.push_str(before);
        let end = element.find('>').map_or(element.len(), |e| e + 1);
        let tag = &element[..end];
        if tag.starts_with("<BaseUnit") {
            out.push_str(&tag.replace(" A=\"", " a=\"").replace(" K=\"", " k=\""));
        } else if tag.starts_with("<Float64 ") {
            out.push_str(&without_attributes(tag, &FLOAT64_EXTRAS));
        } else {
            out.push_str(tag);
        }
        rest = &element[end..];
    }
    out.push_str(rest);
    out
}

/// A start tag without the attributes `names` (values in double quotes, as ours are written).
fn without_attributes(tag: &str, names: &[&str]) -> String {
    let mut out = tag.to_string();
    for name in names {
        let key = format!(" {name}=\"");
        if let Some(at) = out.find(&key) {
            let value_end = out[at + key.len()..]
                .find('"')
                .map_or(out.len(), |e| at + key.len() + e + 1);
            out.replace_range(at..value_end, "");
        }
    }
    out
}

/// A copy of the packaged FMI 3.0 `fmu/<name>` in `dir` that rust-fmi can read: every archive
/// entry byte for byte the packaged one (the binaries above all) except modelDescription.xml,
/// passed through [`fmi3_xml_for_fmi_schema_0_8`].
pub fn fmi3_fmu_for_rust_fmi(name: &str, dir: &Path) -> PathBuf {
    let source = std::fs::File::open(packaged_fmu(name)).expect("open the packaged FMU");
    let mut archive = zip::ZipArchive::new(source).expect("a zip archive");
    let path = dir.join(name);
    let mut out =
        zip::ZipWriter::new(std::fs::File::create(&path).expect("create the rust-fmi copy"));
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).expect("archive entry");
        let entry_name = entry.name().to_string();
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(entry.unix_mode().unwrap_or(0o644));
        if entry.is_dir() {
            out.add_directory(entry_name, options).expect("directory");
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).expect("read entry");
        if entry_name == "modelDescription.xml" {
            let xml = String::from_utf8(bytes).expect("UTF-8 XML");
            bytes = fmi3_xml_for_fmi_schema_0_8(&xml).into_bytes();
        }
        out.start_file(entry_name, options).expect("entry");
        out.write_all(&bytes).expect("write entry");
    }
    out.finish().expect("finish the archive");
    path
}

#[cfg(test)]
mod tests {
    use super::fmi3_xml_for_fmi_schema_0_8;

    #[test]
    fn only_what_fmi_schema_lacks_is_changed() {
        let xml = concat!(
            r#"<Unit name="C"><BaseUnit s="1" A="1"/></Unit><BaseUnit K="1" m="2"/>"#,
            r#"<Float64 name="A" K="2" quantity="Length" unit="m" min="0" nominal="2"/>"#,
            r#"<Int32 name="N" quantity="Count"/>"#
        );
        assert_eq!(
            fmi3_xml_for_fmi_schema_0_8(xml),
            concat!(
                r#"<Unit name="C"><BaseUnit s="1" a="1"/></Unit><BaseUnit k="1" m="2"/>"#,
                r#"<Float64 name="A" K="2" min="0"/>"#,
                r#"<Int32 name="N" quantity="Count"/>"#
            )
        );
    }
}
