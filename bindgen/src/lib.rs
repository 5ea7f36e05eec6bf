//! Bindings of the esail-bus payloads for other languages, generated from the Rust types.
//!
//! One description ([`payloads::model`], built with [`reflect`] from `offset_of!`,
//! `size_of` and `align_of` of the real types) is rendered twice: a C header and a Python
//! module of `ctypes.Structure` types. Both are checked in; regenerate them with
//!
//! ```text
//! cargo run -p esail-bindgen -- --write
//! ```
//!
//! and `cargo test` fails when the checked-in files differ (tests/fresh.rs), when the C
//! compiler lays out the header differently from Rust (tests/c_layout.rs), or when ctypes
//! lays out the module differently (tests/python_layout.rs).
//!
//! ```
//! let model = esail_bindgen::payloads::model();
//! let header = esail_bindgen::render::c_header(&model);
//! assert!(header.contains("typedef struct esail_PlantState {"));
//! let module = esail_bindgen::render::python_module(&model);
//! assert!(module.contains("TYPE_NAME = \"esail.PlantState.v5\""));
//! ```
#![warn(missing_docs)]

pub mod docs;
pub mod payloads;
pub mod reflect;
pub mod render;

use std::path::{Path, PathBuf};

/// One generated file: where it is checked in (relative to the workspace root) and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Output {
    /// Path relative to the workspace root.
    pub path: &'static str,
    /// What the generator writes.
    pub text: String,
}

/// Path of the C header, relative to the workspace root.
pub const C_HEADER: &str = "sdk/c/include/esail_bus.h";
/// Path of the Python module, relative to the workspace root.
pub const PYTHON_MODULE: &str = "sdk/python/esail_bench/bus_types.py";

/// Every generated file, rendered now.
pub fn outputs() -> Vec<Output> {
    let model = payloads::model();
    vec![
        Output {
            path: C_HEADER,
            text: render::c_header(&model),
        },
        Output {
            path: PYTHON_MODULE,
            text: render::python_module(&model),
        },
    ]
}

/// The workspace root (this crate's parent directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bindgen/ has a parent")
        .to_path_buf()
}

/// The generated files whose checked-in copy under `root` differs (or is missing).
pub fn stale(root: &Path) -> Vec<&'static str> {
    outputs()
        .into_iter()
        .filter(|o| std::fs::read_to_string(root.join(o.path)).ok().as_deref() != Some(&o.text))
        .map(|o| o.path)
        .collect()
}
