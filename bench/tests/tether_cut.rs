//! The `tether-cut` event through the plant process: after the cut the severed element carries
//! no tension in every recorded state, and the auxiliary ring holds the cut tether's remote
//! unit, which flies free without it (configs/scenarios/fault-tether-cut.toml).

mod support;

use support::*;

#[test]
fn a_severed_tether_is_held_by_the_ring_and_flies_free_without_it() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let shipped = repo().join("configs/scenarios/fault-tether-cut.toml");
    let text_of = std::fs::read_to_string(&shipped).unwrap();
    let no_ring = write(
        tmp.path(),
        "no-ring.toml",
        &text_of.replace(
            "sail = { propulsion = { model = \"none\" } }",
            "sail = { propulsion = { model = \"none\" }, mesh = { aux-tethers = false } }",
        ),
    );
    let mut spread = Vec::new();
    for (tag, scenario) in [("ring", shipped), ("free", no_ring)] {
        let out = tmp.path().join(tag);
        let run = run_scenario(&scenario, &out, &prefix(tag));
        assert_eq!(run.status.code(), Some(0), "{tag}\n{}", text(&run));
        let states = topic_records(&out.join("run.mcap"), "/state");
        let mut after = 0;
        for s in &states {
            let t = s["t_s"].as_f64().unwrap();
            let root = s["tension_main_root_n"][0].as_f64().unwrap();
            if t >= 10.0 {
                assert_eq!(root, 0.0, "{tag}: tension of the severed element at {t} s");
                after += 1;
            } else {
                assert!(
                    root > 0.0,
                    "{tag}: the tether is taut before the cut ({t} s)"
                );
            }
        }
        assert!(after > 500, "{tag}: {after} states after the cut");
        let r = report(&out);
        spread.push(r["stability"]["adjacent_dev_max_deg"].as_f64().unwrap());
    }
    // Measured: 13.0° with the ring, 67.5° without.
    assert!(spread[0] < 20.0, "with the ring: {}°", spread[0]);
    assert!(spread[1] > 45.0, "without the ring: {}°", spread[1]);

    // The cut is refused where the model cannot make it.
    let reduced = write(
        tmp.path(),
        "reduced.toml",
        &text_of.replace(
            "sail = { propulsion = { model = \"none\" } }",
            "sail = { model = \"reduced\", propulsion = { model = \"none\" }, integrator = { dt-s = 0.1 } }",
        ),
    );
    let check = run_bench(&["check", reduced.to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(2), "{}", text(&check));
    assert!(
        text(&check).contains("tether-cut needs model = \"npfem\""),
        "{}",
        text(&check)
    );
}
