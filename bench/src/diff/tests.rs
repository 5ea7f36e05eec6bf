use super::*;
use serde_json::json;

fn run(sail_deg: [f64; 3], clock_deg: f64, schedule: &str) -> RunInput {
    let mut r = RunRecord::default();
    let states = sail_deg
        .iter()
        .enumerate()
        .map(|(i, a)| {
            json!({"seq": i, "t_s": i as f64 * 0.1, "sail_angle_deg": a,
                   "clock_angle_deg": clock_deg, "spin_rate_rad_s": 0.004,
                   "tension_main_root_n": [0.36, 0.37], "voltage_applied_v": [1000.0, 2000.0]})
        })
        .collect();
    r.messages.insert("/state".into(), states);
    r.messages.insert(
        "/metrics".into(),
        vec![
            json!({"control.sail_angle_deg": sail_deg[2], "timing.deadline_misses": 3.0,
                    "control.settling_time_s": null, "stability.coning_mean_deg": 1.0}),
        ],
    );
    r.attachments
        .insert("schedule.txt".into(), schedule.as_bytes().to_vec());
    r.attachments.insert(
        "scenario.toml".into(),
        b"[[assert]]\nmetric = \"control.sail_angle_deg\"\nmax = 30.5\n".to_vec(),
    );
    RunInput {
        label: "run".into(),
        record: r,
        report: None,
    }
}

#[test]
fn a_changed_state_names_the_tick_signal_metric_and_assertion() {
    let a = run([30.0, 30.0, 30.0], 179.0, "0 0 safe\n1 0 0\n2 0 end\n");
    let b = run([30.0, 30.5, 31.0], -179.0, "0 0 safe\n1 0 0\n2 0 end\n");
    let same = RunDiff::compare(&a, &a, None);
    assert!(same.identical && same.physics_identical);
    assert_eq!(same.changed_metrics().count(), 0);
    let d = RunDiff::compare(&a, &b, None);
    assert!(!d.identical && !d.physics_identical);
    assert_eq!(d.exit_code(), 1);
    let first = d.first_divergence.as_ref().unwrap();
    assert_eq!((first.tick, first.topic), (0, "/state"));
    assert_eq!(first.field, "clock_angle_deg");
    let sail = &d.signals[0];
    assert_eq!(sail.max_abs_difference, Some(1.0));
    assert_eq!(
        (sail.at_tick, sail.a, sail.b),
        (Some(2), Some(30.0), Some(31.0))
    );
    // 179° and -179° are 2° apart, not 358°.
    assert_eq!(d.signals[1].max_abs_difference, Some(2.0));
    let changed: Vec<&str> = d.changed_metrics().map(|m| m.key.as_str()).collect();
    assert_eq!(changed, ["control.sail_angle_deg"]);
    let flipped: Vec<_> = d.assertions.iter().filter(|a| a.changed).collect();
    assert_eq!(flipped.len(), 1);
    assert_eq!(
        (flipped[0].a_passed, flipped[0].b_passed),
        (Some(true), Some(false))
    );
    assert!(d.schedule.as_ref().unwrap().identical);
    let table = d.table();
    assert!(
        table.contains("physics differs from control tick 0"),
        "{table}"
    );
    assert!(table.contains("control.sail_angle_deg"), "{table}");
    let json = serde_json::to_value(&d).unwrap();
    assert_eq!(json["signals"][0]["max_abs_difference"], 1.0);
}

#[test]
fn a_tolerance_accepts_small_metric_differences_only() {
    let a = run([30.0, 30.0, 30.0], 0.0, "0 0 end\n");
    let b = run([30.0, 30.0, 30.000001], 0.0, "0 0 end\n");
    assert!(!RunDiff::compare(&a, &b, None).identical);
    let loose = RunDiff::compare(&a, &b, Some(1e-6));
    assert!(loose.identical && !loose.physics_identical);
    assert!(!RunDiff::compare(&a, &b, Some(1e-9)).identical);
}

#[test]
fn a_different_schedule_names_its_first_tick() {
    let a = run([30.0; 3], 0.0, "0 0 safe\n1 0 0\n2 0 end\n");
    let b = run([30.0; 3], 0.0, "0 0 safe\n1 1 safe\n2 0 end\n");
    let s = RunDiff::compare(&a, &b, None).schedule.unwrap();
    assert!(!s.identical);
    assert_eq!((s.a_safe_ticks, s.b_safe_ticks), (1, 2));
    assert_eq!(
        s.first_difference,
        Some((1, "1 0 0".to_string(), "1 1 safe".to_string()))
    );
}
