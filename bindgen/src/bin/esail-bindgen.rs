//! esail-bindgen: writes (`--write`) or checks (default, `--check`) the C header and the
//! Python module generated from the esail-bus payloads.

use std::process::ExitCode;

const USAGE: &str = "usage: esail-bindgen [--check | --write]\n\n\
  --check  exit 1 if a checked-in binding differs from what the Rust types give (default)\n  \
  --write  regenerate sdk/c/include/esail_bus.h and sdk/python/esail_bench/bus_types.py\n\n\
  Run from anywhere: the files are found from the workspace root.\n  \
  Example: cargo run -p esail-bindgen -- --write";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let write = match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        [] | ["--check"] => false,
        ["--write"] => true,
        ["-h" | "--help"] => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let root = esail_bindgen::workspace_root();
    if write {
        for output in esail_bindgen::outputs() {
            let path = root.join(output.path);
            let result = path
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|()| std::fs::write(&path, &output.text));
            if let Err(e) = result {
                eprintln!("esail-bindgen: error: writing {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
            println!("wrote {}", output.path);
        }
        return ExitCode::SUCCESS;
    }
    let stale = esail_bindgen::stale(&root);
    if stale.is_empty() {
        println!("bindings are up to date");
        ExitCode::SUCCESS
    } else {
        for path in stale {
            eprintln!("esail-bindgen: {path} is stale");
        }
        eprintln!("regenerate with: {}", esail_bindgen::render::REGENERATE);
        ExitCode::FAILURE
    }
}
