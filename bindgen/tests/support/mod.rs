//! What the layout tests expect: the Rust compiler's layout of every type, as lines
//! `S <struct> <size> <align>`, `F <struct>.<field> <offset> <size>`, `K <constant> <value>`
//! and `T <payload> <type name>`.

use esail_bindgen::payloads::Model;
use esail_bindgen::render::screaming;
use std::path::Path;

/// The expected lines, in a fixed order.
pub fn expected_lines(model: &Model) -> Vec<String> {
    let mut lines = Vec::new();
    for c in &model.constants {
        lines.push(format!("K {} {}", c.name, c.value));
    }
    for (name, bit) in &model.actuator_bits {
        lines.push(format!("K ACTUATOR_{name} {bit}"));
    }
    for e in &model.enums {
        for (variant, value) in &e.variants {
            lines.push(format!(
                "K {}_{} {value}",
                screaming(e.name),
                screaming(variant)
            ));
        }
    }
    for layout in model.all_layouts() {
        lines.push(format!(
            "S {} {} {}",
            layout.name, layout.size, layout.align
        ));
        for f in &layout.fields {
            lines.push(format!(
                "F {}.{} {} {}",
                layout.name, f.name, f.offset, f.size
            ));
        }
    }
    for p in &model.payloads {
        lines.push(format!("T {} {}", p.layout.name, p.type_name));
    }
    lines
}

/// Compares what a binding reported with the Rust lines; panics listing every difference.
pub fn assert_same(what: &str, expected: &[String], actual: &[String]) {
    let missing: Vec<&String> = expected.iter().filter(|l| !actual.contains(l)).collect();
    let extra: Vec<&String> = actual.iter().filter(|l| !expected.contains(l)).collect();
    assert!(
        missing.is_empty() && extra.is_empty() && expected.len() == actual.len(),
        "{what} differs from the Rust layout.\nRust says (missing from {what}):\n  {}\n{what} says (not in Rust):\n  {}\n\
         If the Rust payloads changed, regenerate: {}",
        missing
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n  "),
        extra
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n  "),
        esail_bindgen::render::REGENERATE
    );
}

/// True when `program --version` runs.
pub fn have(program: &str) -> bool {
    std::process::Command::new(program)
        .arg("--version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The checked-in file `rel` under the workspace root.
pub fn checked_in(rel: &str) -> std::path::PathBuf {
    let path = esail_bindgen::workspace_root().join(rel);
    assert!(Path::new(&path).exists(), "{} is missing", path.display());
    path
}
