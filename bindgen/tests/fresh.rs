//! The checked-in bindings are what the generator writes from the current Rust types
//! (this is how CI fails when they are stale).

#[test]
fn checked_in_bindings_are_up_to_date() {
    let root = esail_bindgen::workspace_root();
    let stale = esail_bindgen::stale(&root);
    assert!(
        stale.is_empty(),
        "stale generated bindings: {}\nthe Rust payloads in esail-bus changed; regenerate with\n    {}\nand commit the result",
        stale.join(", "),
        esail_bindgen::render::REGENERATE
    );
}
