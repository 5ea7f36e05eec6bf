//! Renders the [`Model`] as a C header and as a Python `ctypes` module.

use crate::docs::wrap;
use crate::payloads::{Model, PayloadInfo};
use crate::reflect::{Layout, Ty};
use core::fmt::Write;

/// The command that regenerates the checked-in bindings.
pub const REGENERATE: &str = "cargo run -p esail-bindgen -- --write";

/// An array length by the constant that names it, where one does.
fn length_symbol(len: usize) -> Option<&'static str> {
    if len == esail_bus::MAX_MAIN_TETHERS {
        Some("MAX_MAIN_TETHERS")
    } else if len == esail_bus::MAX_NODES {
        Some("MAX_NODES")
    } else {
        None
    }
}

/// `CamelCase` → `CAMEL_CASE` (how the bindings spell constants of a Rust name).
pub fn screaming(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    out
}

fn c_scalar(ty: &Ty) -> String {
    match ty {
        Ty::U32 => "uint32_t".into(),
        Ty::U64 => "uint64_t".into(),
        Ty::F64 => "double".into(),
        Ty::Struct(name) => format!("esail_{name}"),
        Ty::Array(..) => unreachable!("arrays are split by c_decl"),
    }
}

/// `type name[dims]` for one field.
fn c_decl(ty: &Ty, name: &str) -> String {
    let mut dims = String::new();
    let mut ty = ty;
    loop {
        if ty.is_vec3() {
            return format!("esail_Vec3 {name}{dims}");
        }
        match ty {
            Ty::Array(elem, len) => {
                match length_symbol(*len) {
                    Some(sym) => write!(dims, "[ESAIL_{sym}]").unwrap(),
                    None => write!(dims, "[{len}]").unwrap(),
                }
                ty = elem;
            }
            scalar => return format!("{} {name}{dims}", c_scalar(scalar)),
        }
    }
}

fn c_comment(out: &mut String, indent: &str, text: &str) {
    let lines = wrap(text, 94 - indent.len());
    for (i, line) in lines.iter().enumerate() {
        let open = if i == 0 { "/* " } else { "   " };
        let close = if i + 1 == lines.len() { " */" } else { "" };
        writeln!(out, "{indent}{open}{line}{close}").unwrap();
    }
}

fn c_struct(out: &mut String, model: &Model, layout: &Layout, payload: Option<&PayloadInfo>) {
    let name = layout.name;
    if let Some(doc) = model.docs.of_struct(name) {
        c_comment(out, "", doc);
    }
    match payload {
        Some(p) => writeln!(
            out,
            "/* {name}: iceoryx2 type name \"{}\", service \"{}\".\n   {} bytes, alignment {}. */",
            p.type_name, p.service_pattern, layout.size, layout.align
        ),
        None => writeln!(
            out,
            "/* {name}: {} bytes, alignment {}. */",
            layout.size, layout.align
        ),
    }
    .unwrap();
    writeln!(out, "typedef struct esail_{name} {{").unwrap();
    for f in &layout.fields {
        if let Some(doc) = model.docs.of_field(name, f.name) {
            c_comment(out, "    ", doc);
        }
        writeln!(
            out,
            "    {}; /* offset {} */",
            c_decl(&f.ty, f.name),
            f.offset
        )
        .unwrap();
    }
    writeln!(out, "}} esail_{name};").unwrap();
    writeln!(
        out,
        "ESAIL_STATIC_ASSERT(sizeof(esail_{name}) == {}, \"esail_{name}: size differs from the Rust type\");",
        layout.size
    )
    .unwrap();
    writeln!(
        out,
        "ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_{name}) == {}, \"esail_{name}: alignment differs from the Rust type\");\n",
        layout.align
    )
    .unwrap();
}

/// The C header (C11: `<stdint.h>`, `_Static_assert`, `_Alignof`; also valid C++11).
pub fn c_header(model: &Model) -> String {
    let v = model.layout_version;
    let mut o = String::new();
    let intro = [
        format!("/* esail_bus.h: the esail-bench bus payloads, layout v{v}."),
        " *".to_string(),
        " * GENERATED from the Rust definitions in esail-bus (bus/src) by".to_string(),
        format!(" *     {REGENERATE}"),
        " * Do not edit: CI fails when this file differs from what the generator writes."
            .to_string(),
        " * What each field means, and the protocol: docs/contract.md.".to_string(),
        " *".to_string(),
        " * Every payload is written in place in iceoryx2 shared memory; the user header is"
            .to_string(),
        " * Rust's () (type name \"()\", size 0, alignment 1). Vectors are esail_Vec3 ="
            .to_string(),
        " * double[3], SI units as each field's name says. C11 (also valid C++11). */".to_string(),
        "#ifndef ESAIL_BUS_H".to_string(),
        "#define ESAIL_BUS_H".to_string(),
        String::new(),
        "#include <stdint.h>".to_string(),
        String::new(),
        "#ifdef __cplusplus".to_string(),
        "#define ESAIL_STATIC_ASSERT(c, m) static_assert(c, m)".to_string(),
        "#define ESAIL_ALIGNOF(t) alignof(t)".to_string(),
        "#else".to_string(),
        "#define ESAIL_STATIC_ASSERT(c, m) _Static_assert(c, m)".to_string(),
        "#define ESAIL_ALIGNOF(t) _Alignof(t)".to_string(),
        "#endif".to_string(),
        String::new(),
    ];
    for line in intro {
        writeln!(o, "{line}").unwrap();
    }
    writeln!(o, "/* Constants. */").unwrap();
    for c in &model.constants {
        let suffix = if c.value > u64::from(u32::MAX) || c.name.ends_with("_NS") {
            "ull"
        } else {
            "u"
        };
        writeln!(
            o,
            "#define ESAIL_{} {}{suffix} /* {} */",
            c.name, c.value, c.doc
        )
        .unwrap();
    }
    writeln!(
        o,
        "\n/* Bits of esail_Command.actuators (a clear bit keeps that actuator safe). */"
    )
    .unwrap();
    for (name, bit) in &model.actuator_bits {
        writeln!(o, "#define ESAIL_ACTUATOR_{name} {bit}u").unwrap();
    }
    for e in &model.enums {
        writeln!(
            o,
            "\n/* {}: carried as uint32_t in {} (reject unknown values). */",
            e.name, e.carried_in
        )
        .unwrap();
        let prefix = screaming(e.name);
        for (variant, value) in &e.variants {
            writeln!(o, "#define ESAIL_{prefix}_{} {value}u", screaming(variant)).unwrap();
        }
    }
    writeln!(
        o,
        "\n/* Names of the five hops of esail_CommandTiming, in loop order:\n   static const char *const hops[ESAIL_HOP_COUNT] = ESAIL_HOP_NAMES_INIT; */"
    )
    .unwrap();
    writeln!(o, "#define ESAIL_HOP_COUNT {}", model.hop_names.len()).unwrap();
    let hops: Vec<String> = model.hop_names.iter().map(|h| format!("\"{h}\"")).collect();
    writeln!(o, "#define ESAIL_HOP_NAMES_INIT {{ {} }}", hops.join(", ")).unwrap();

    writeln!(
        o,
        "\n/* Services: \"esail/<prefix>/<stream>\", prefix 1-64 of [A-Za-z0-9_-]; each has a\n   publish-subscribe service and an event service of the same name. */"
    )
    .unwrap();
    for p in &model.payloads {
        let s = screaming(p.layout.name);
        writeln!(o, "#define ESAIL_{s}_STREAM \"{}\"", p.stream).unwrap();
        writeln!(
            o,
            "#define ESAIL_{s}_SERVICE_FORMAT \"{}\" /* printf with the prefix */",
            p.service_pattern.replace("{prefix}", "%s")
        )
        .unwrap();
        writeln!(o, "#define ESAIL_{s}_TYPE_NAME \"{}\"", p.type_name).unwrap();
        writeln!(
            o,
            "#define ESAIL_{s}_SUBSCRIBER_BUFFER {}u",
            p.lockstep.subscriber_buffer
        )
        .unwrap();
        writeln!(
            o,
            "#define ESAIL_{s}_MAX_PUBLISHERS {}u",
            p.lockstep.max_publishers
        )
        .unwrap();
        writeln!(
            o,
            "#define ESAIL_{s}_MAX_SUBSCRIBERS {}u",
            p.lockstep.max_subscribers
        )
        .unwrap();
        writeln!(
            o,
            "#define ESAIL_{s}_OVERWRITE_LOCKSTEP {}u\n#define ESAIL_{s}_OVERWRITE_REALTIME {}u",
            u32::from(p.lockstep.safe_overflow),
            u32::from(p.realtime.safe_overflow)
        )
        .unwrap();
    }

    writeln!(o, "\n/* Types. */\ntypedef double esail_Vec3[3];\n").unwrap();
    for layout in &model.structs {
        c_struct(&mut o, model, layout, None);
    }
    for p in &model.payloads {
        c_struct(&mut o, model, &p.layout, Some(p));
    }
    writeln!(o, "#endif /* ESAIL_BUS_H */").unwrap();
    o
}

fn py_type(ty: &Ty) -> String {
    if ty.is_vec3() {
        return "Vec3".into();
    }
    match ty {
        Ty::U32 => "ctypes.c_uint32".into(),
        Ty::U64 => "ctypes.c_uint64".into(),
        Ty::F64 => "ctypes.c_double".into(),
        Ty::Struct(name) => (*name).into(),
        Ty::Array(elem, len) => {
            let len = length_symbol(*len).map_or_else(|| len.to_string(), str::to_string);
            format!("({} * {len})", py_type(elem))
        }
    }
}

fn py_struct(o: &mut String, model: &Model, layout: &Layout, payload: Option<&PayloadInfo>) {
    let name = layout.name;
    writeln!(o, "\nclass {name}(ctypes.Structure):").unwrap();
    let summary = match payload {
        Some(p) => format!(
            "iceoryx2 type name {:?}, service {:?}; {} bytes, alignment {}.",
            p.type_name, p.service_pattern, layout.size, layout.align
        ),
        None => format!("{} bytes, alignment {}.", layout.size, layout.align),
    };
    let doc = model.docs.of_struct(name).unwrap_or(name);
    writeln!(o, "    \"\"\"").unwrap();
    for line in wrap(doc, 88) {
        writeln!(o, "    {line}").unwrap();
    }
    writeln!(o, "\n    {summary}\n    \"\"\"\n").unwrap();
    writeln!(o, "    _fields_ = [").unwrap();
    for f in &layout.fields {
        if let Some(doc) = model.docs.of_field(name, f.name) {
            for line in wrap(doc, 82) {
                writeln!(o, "        # {line}").unwrap();
            }
        }
        writeln!(o, "        ({:?}, {}),", f.name, py_type(&f.ty)).unwrap();
    }
    writeln!(o, "    ]").unwrap();
    writeln!(
        o,
        "    SIZE = {}\n    ALIGNMENT = {}",
        layout.size, layout.align
    )
    .unwrap();
    if let Some(p) = payload {
        writeln!(
            o,
            "    TYPE_NAME = {:?}\n    STREAM = {:?}",
            p.type_name, p.stream
        )
        .unwrap();
        writeln!(
            o,
            "\n    @staticmethod\n    def type_name() -> str:\n        \"\"\"The iceoryx2 type name (what the iceoryx2 Python binding matches).\"\"\"\n        return {:?}",
            p.type_name
        )
        .unwrap();
    }
    writeln!(o).unwrap();
}

/// The Python module (`ctypes.Structure` classes, constants, enums, service names).
pub fn python_module(model: &Model) -> String {
    let v = model.layout_version;
    let mut o = String::new();
    writeln!(
        o,
        "\"\"\"The esail-bench bus payloads, layout v{v}, as ctypes structures.\n\n\
         GENERATED from the Rust definitions in esail-bus (bus/src) by\n    {REGENERATE}\n\
         Do not edit: CI fails when this file differs from what the generator writes.\n\
         What each field means, and the protocol: docs/contract.md.\n\
         \"\"\"\n\n# fmt: off\n# ruff: noqa\n\nimport ctypes\nimport enum\n"
    )
    .unwrap();
    for c in &model.constants {
        writeln!(o, "{} = {}\n\"\"\"{}\"\"\"", c.name, c.value, c.doc).unwrap();
    }
    writeln!(o, "\n\nclass Actuator(enum.IntFlag):\n    \"\"\"Bits of Command.actuators (a clear bit keeps that actuator safe).\"\"\"\n").unwrap();
    for (name, bit) in &model.actuator_bits {
        writeln!(o, "    {name} = {bit}").unwrap();
    }
    for e in &model.enums {
        writeln!(
            o,
            "\n\nclass {}(enum.IntEnum):\n    \"\"\"Carried as uint32 in {} (reject unknown values).\"\"\"\n",
            e.name, e.carried_in
        )
        .unwrap();
        for (variant, value) in &e.variants {
            writeln!(o, "    {} = {value}", screaming(variant)).unwrap();
        }
    }
    let hops: Vec<String> = model.hop_names.iter().map(|h| format!("{h:?}")).collect();
    writeln!(
        o,
        "\n\nHOP_NAMES = ({},)\n\"\"\"Names of the five hops of CommandTiming, in loop order.\"\"\"",
        hops.join(", ")
    )
    .unwrap();
    writeln!(o, "\n\nSERVICE_PATTERNS = {{").unwrap();
    for p in &model.payloads {
        writeln!(o, "    {:?}: {:?},", p.stream, p.service_pattern).unwrap();
    }
    writeln!(
        o,
        "}}\n\"\"\"Service name of each stream; `{{prefix}}` is the run prefix (1-64 of A-Za-z0-9_-).\"\"\"\n\n\n\
         def service_name(prefix: str, stream: str) -> str:\n    \
         \"\"\"Full service name of `stream` (state, estimate, ...) in the run `prefix`.\"\"\"\n    \
         return SERVICE_PATTERNS[stream].format(prefix=prefix)\n"
    )
    .unwrap();
    writeln!(
        o,
        "\n# Service settings: (subscriber buffer, max publishers, max subscribers,\n# overwrite in lockstep, overwrite in realtime); history 0 everywhere.\nSERVICE_SETTINGS = {{"
    )
    .unwrap();
    for p in &model.payloads {
        writeln!(
            o,
            "    {:?}: ({}, {}, {}, {}, {}),",
            p.stream,
            p.lockstep.subscriber_buffer,
            p.lockstep.max_publishers,
            p.lockstep.max_subscribers,
            if p.lockstep.safe_overflow {
                "True"
            } else {
                "False"
            },
            if p.realtime.safe_overflow {
                "True"
            } else {
                "False"
            },
        )
        .unwrap();
    }
    writeln!(
        o,
        "}}\n\n# Processes that open a run's services (plant, estimator, controller, bench); an\n\
         # event service has as many notifiers as its stream has publishers, as many listeners\n\
         # as it has subscribers.\nRUN_NODES = {}",
        esail_bus::connect::RUN_NODES
    )
    .unwrap();
    writeln!(o, "\nVec3 = ctypes.c_double * 3\n\"\"\"Three components, in the frame and unit the field name says.\"\"\"\n").unwrap();
    for layout in &model.structs {
        py_struct(&mut o, model, layout, None);
    }
    for p in &model.payloads {
        py_struct(&mut o, model, &p.layout, Some(p));
    }
    let names: Vec<String> = model
        .payloads
        .iter()
        .map(|p| p.layout.name.to_string())
        .collect();
    writeln!(
        o,
        "\nPAYLOADS = ({},)\n\"\"\"The five stream payloads.\"\"\"",
        names.join(", ")
    )
    .unwrap();
    o
}
