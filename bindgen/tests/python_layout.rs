//! The checked-in Python module, imported by `python3`, lays out every `ctypes.Structure` as
//! Rust does: `ctypes.sizeof`, `ctypes.alignment`, each field's `.offset` and `.size`, the
//! `_fields_` names in order, the `TYPE_NAME` / `type_name()` of each payload and the
//! constants are compared with the Rust values. A field added or moved in Rust without
//! regenerating fails here. Skipped, saying so, only when no `python3` is found.

mod support;

use esail_bindgen::payloads::model;
use esail_bindgen::render::screaming;
use std::fmt::Write;
use std::io::Write as _;
use std::process::{Command, Stdio};

/// Prints the same lines as the Rust side, read from the module. Every struct name comes
/// from the Rust model; the fields come from the module's own `_fields_`, so a field the
/// module has and Rust lacks shows as an extra line.
fn python_script(model: &esail_bindgen::payloads::Model) -> String {
    let mut py = String::from(
        "import ctypes, sys\nsys.path.insert(0, sys.argv[1])\nimport esail_bench.bus_types as m\n\
         def K(name, value): print(f'K {name} {int(value)}')\n",
    );
    for k in &model.constants {
        writeln!(py, "K({0:?}, m.{0})", k.name).unwrap();
    }
    for (name, _) in &model.actuator_bits {
        writeln!(py, "K('ACTUATOR_{name}', m.Actuator.{name})").unwrap();
    }
    for e in &model.enums {
        for (variant, _) in &e.variants {
            writeln!(
                py,
                "K('{}_{1}', m.{2}.{1})",
                screaming(e.name),
                screaming(variant),
                e.name
            )
            .unwrap();
        }
    }
    for layout in model.all_layouts() {
        writeln!(
            py,
            "t = m.{0}\nprint(f'S {0} {{ctypes.sizeof(t)}} {{ctypes.alignment(t)}}')\n\
             for name, _ in t._fields_:\n    d = getattr(t, name)\n    print(f'F {0}.{{name}} {{d.offset}} {{d.size}}')\n\
             assert t.SIZE == ctypes.sizeof(t) and t.ALIGNMENT == ctypes.alignment(t), '{0}: SIZE/ALIGNMENT attributes'",
            layout.name
        )
        .unwrap();
    }
    for p in &model.payloads {
        writeln!(
            py,
            "assert m.{0}.TYPE_NAME == m.{0}.type_name(), '{0}: TYPE_NAME and type_name() differ'\n\
             print(f'T {0} {{m.{0}.TYPE_NAME}}')\n\
             assert m.service_name('run42', m.{0}.STREAM) == {1:?}, '{0}: service name'",
            p.layout.name,
            p.service_pattern.replace("{prefix}", "run42")
        )
        .unwrap();
    }
    writeln!(
        py,
        "assert list(m.HOP_NAMES) == {:?}, 'HOP_NAMES'",
        model.hop_names
    )
    .unwrap();
    py
}

#[test]
fn python_module_layout_matches_rust() {
    if !support::have("python3") {
        eprintln!("SKIPPED python_module_layout_matches_rust: no python3 found");
        return;
    }
    let module = support::checked_in(esail_bindgen::PYTHON_MODULE);
    let package_root = module
        .parent()
        .and_then(|p| p.parent())
        .expect("sdk/python");
    let model = model();
    let mut child = Command::new("python3")
        .args(["-I", "-B", "-", &package_root.display().to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start python3");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(python_script(&model).as_bytes())
        .expect("write the script");
    let out = child.wait_with_output().expect("python3 output");
    assert!(
        out.status.success(),
        "{} failed its checks (stale? regenerate with {}):\n{}",
        module.display(),
        esail_bindgen::render::REGENERATE,
        String::from_utf8_lossy(&out.stderr)
    );
    let actual: Vec<String> = String::from_utf8(out.stdout)
        .expect("utf-8")
        .lines()
        .map(str::to_string)
        .collect();
    support::assert_same(
        "the Python module",
        &support::expected_lines(&model),
        &actual,
    );
    eprintln!("checked {} layout facts against ctypes", actual.len());
}
