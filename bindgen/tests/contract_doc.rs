//! docs/contract.md is versioned with the layout and names what the code has: its title
//! carries `LAYOUT_VERSION`, its service table has one row per stream with the payload's
//! type name, buffer depth and overwrite settings as `stream_settings` gives them, and its
//! control table lists every `ControlKind` with its discriminant. A layout bump or a changed
//! setting fails here until the contract says so.

use esail_bindgen::payloads::model;

fn contract() -> String {
    let path = esail_bindgen::workspace_root().join("docs/contract.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn contract_title_carries_the_layout_version() {
    let text = contract();
    let title = text.lines().next().unwrap_or_default();
    let expected = format!("# The bus contract, layout v{}", esail_bus::LAYOUT_VERSION);
    assert_eq!(
        title,
        expected,
        "docs/contract.md must be revised for layout v{}",
        esail_bus::LAYOUT_VERSION
    );
}

#[test]
fn contract_service_table_matches_the_code() {
    let text = contract();
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    for p in &model().payloads {
        let start = format!("| `{}` |", p.stream);
        let row = text
            .lines()
            .find(|l| l.starts_with(&start))
            .unwrap_or_else(|| panic!("docs/contract.md has no service row for {}", p.stream));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        // | stream | payload, type name | publishers | subscribers | buffer | overwrite |
        assert!(
            cells[2].contains(&format!("`{}`", p.type_name)),
            "row {row:?} should name {}",
            p.type_name
        );
        assert_eq!(
            cells[5],
            p.lockstep.subscriber_buffer.to_string(),
            "buffer of {}",
            p.stream
        );
        assert_eq!(
            cells[6],
            format!(
                "{} / {}",
                yes_no(p.lockstep.safe_overflow),
                yes_no(p.realtime.safe_overflow)
            ),
            "overwrite of {}",
            p.stream
        );
    }
}

#[test]
fn contract_lists_every_control_kind() {
    let text = contract();
    let control = &model().enums[0];
    assert_eq!(control.name, "ControlKind");
    for (variant, value) in &control.variants {
        let start = format!("| {variant} | {value} |");
        assert!(
            text.lines().any(|l| l.starts_with(&start)),
            "docs/contract.md has no row {start:?}"
        );
    }
}
