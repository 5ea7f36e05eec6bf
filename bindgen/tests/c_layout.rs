//! The checked-in C header, compiled by the system C compiler, lays out every type as Rust
//! does: a C program that includes it prints `sizeof`, `_Alignof` and every field's
//! `offsetof` and size, plus the constants and type names, and the test compares them with
//! `size_of`, `align_of` and `offset_of!` of the Rust types. A field added or moved in Rust
//! without regenerating fails here (a missing member does not compile, a moved one reports
//! another offset). Skipped, saying so, only when no C compiler is found (`$CC`, else `cc`).

mod support;

use esail_bindgen::payloads::model;
use esail_bindgen::render::screaming;
use std::fmt::Write;
use std::process::Command;

fn c_program(model: &esail_bindgen::payloads::Model) -> String {
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdio.h>\n#include \"esail_bus.h\"\n\
         #define K(name, value) printf(\"K %s %llu\\n\", name, (unsigned long long)(value))\n\
         int main(void) {\n",
    );
    for k in &model.constants {
        writeln!(c, "    K(\"{0}\", ESAIL_{0});", k.name).unwrap();
    }
    for (name, _) in &model.actuator_bits {
        writeln!(c, "    K(\"ACTUATOR_{name}\", ESAIL_ACTUATOR_{name});").unwrap();
    }
    for e in &model.enums {
        for (variant, _) in &e.variants {
            let n = format!("{}_{}", screaming(e.name), screaming(variant));
            writeln!(c, "    K(\"{n}\", ESAIL_{n});").unwrap();
        }
    }
    for layout in model.all_layouts() {
        let (name, ty) = (layout.name, format!("esail_{}", layout.name));
        writeln!(
            c,
            "    printf(\"S {name} %zu %zu\\n\", sizeof({ty}), (size_t)ESAIL_ALIGNOF({ty}));"
        )
        .unwrap();
        for f in &layout.fields {
            writeln!(
                c,
                "    printf(\"F {name}.{0} %zu %zu\\n\", offsetof({ty}, {0}), sizeof((({ty} *)0)->{0}));",
                f.name
            )
            .unwrap();
        }
    }
    for p in &model.payloads {
        writeln!(
            c,
            "    printf(\"T {} %s\\n\", ESAIL_{}_TYPE_NAME);",
            p.layout.name,
            screaming(p.layout.name)
        )
        .unwrap();
    }
    c.push_str("    return 0;\n}\n");
    c
}

#[test]
fn c_header_layout_matches_rust() {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    if !support::have(&cc) {
        eprintln!("SKIPPED c_header_layout_matches_rust: no C compiler ({cc}) found");
        return;
    }
    let header = support::checked_in(esail_bindgen::C_HEADER);
    let model = model();
    let dir = tempfile::tempdir().expect("temp dir");
    let source = dir.path().join("layout.c");
    let binary = dir.path().join("layout");
    std::fs::write(&source, c_program(&model)).expect("write layout.c");
    let out = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Wextra", "-pedantic", "-Werror", "-I"])
        .arg(header.parent().expect("include dir"))
        .arg(&source)
        .arg("-o")
        .arg(&binary)
        .output()
        .expect("run the C compiler");
    assert!(
        out.status.success(),
        "{} does not compile against the Rust layout (a field missing from the header, or a \
         static assertion on a size failed); regenerate with {}\n{}",
        header.display(),
        esail_bindgen::render::REGENERATE,
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&binary)
        .output()
        .expect("run the layout program");
    assert!(run.status.success(), "the layout program failed");
    let actual: Vec<String> = String::from_utf8(run.stdout)
        .expect("utf-8")
        .lines()
        .map(str::to_string)
        .collect();
    support::assert_same("the C header", &support::expected_lines(&model), &actual);
    eprintln!(
        "checked {} layout facts against the C compiler",
        actual.len()
    );
}

/// The header says it is also valid C++11: a translation unit that includes it compiles
/// warning-free with the system C++ compiler (`$CXX`, else `c++`), static assertions included.
#[test]
fn c_header_compiles_as_cpp11() {
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".to_string());
    if !support::have(&cxx) {
        eprintln!("SKIPPED c_header_compiles_as_cpp11: no C++ compiler ({cxx}) found");
        return;
    }
    let header = support::checked_in(esail_bindgen::C_HEADER);
    let dir = tempfile::tempdir().expect("temp dir");
    let source = dir.path().join("include.cpp");
    std::fs::write(
        &source,
        "#include \"esail_bus.h\"\nint main() { esail_Command c = {}; return (int)c.n_main; }\n",
    )
    .expect("write include.cpp");
    let out = Command::new(&cxx)
        .args([
            "-std=c++11",
            "-Wall",
            "-Wextra",
            "-pedantic",
            "-Werror",
            "-I",
        ])
        .arg(header.parent().expect("include dir"))
        .arg(&source)
        .arg("-o")
        .arg(dir.path().join("include"))
        .output()
        .expect("run the C++ compiler");
    assert!(
        out.status.success(),
        "{} does not compile as C++11:\n{}",
        header.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}
