//! Looking at runs. report.html in a real browser: the page of a quickstart run, opened from
//! its file in headless Chromium with no server, shows every plot; the same page with one image
//! broken is caught (so the check can fail). Needs Debian's `chromium` (`.ci/run` installs
//! it); skips loudly without it, and fails under `CI=true`. The Foxglove layout
//! (docs/foxglove/esail.json) names only message paths a recorded run has.

mod support;

use support::*;

#[test]
fn report_html_opens_alone_in_chromium_with_every_plot_shown() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let p = prefix("html");
    let result = run_scenario(&repo().join("configs/scenarios/quickstart.toml"), &out, &p);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result));
    let html = std::fs::read_to_string(out.join("report.html")).expect("report.html written");
    let report = report(&out);
    // Self-contained: nothing to fetch (the SVG's own xmlns is percent-encoded in its URI).
    for outside in ["src=\"http", "href=", "<link", "@import", "url("] {
        assert!(
            !html.contains(outside),
            "report.html refers outside: {outside}"
        );
    }
    let plots = std::fs::read_dir(out.join("plots")).unwrap().count();
    assert!(plots >= 9, "{plots} plots");
    assert_eq!(html.matches("<img ").count(), plots, "one image per plot");
    assert!(html.contains("class=\"verdict pass\">PASS<"));
    for a in report["assertions"].as_array().unwrap() {
        let metric = a["metric"].as_str().unwrap();
        assert!(html.contains(&format!("<td>{metric}</td>")), "{metric}");
    }
    let Some(mark) = images_in_browser(&html, dir.path()) else {
        return;
    };
    assert_eq!(mark, "ok", "report.html in Chromium");
    // One plot made unreadable (its root element renamed: the SVG no longer parses).
    let broken = html.replacen("%3Csvg", "%3Cnot-svg", 1);
    let mark = images_in_browser(&broken, dir.path()).unwrap();
    assert_eq!(
        mark,
        format!("broken 1 of {plots}"),
        "a broken plot is caught"
    );
    assert_nothing_left(&p);
}

/// A Foxglove message path (`/topic.field[index].field`) split into its topic and steps.
fn parse_path(path: &str) -> (String, Vec<Step>) {
    let (topic, rest) = path.split_once('.').unwrap_or((path, ""));
    let mut steps = Vec::new();
    for part in rest.split('.').filter(|p| !p.is_empty()) {
        let (name, index) = match part.split_once('[') {
            Some((name, index)) => (name, Some(index.trim_end_matches(']').parse().unwrap())),
            None => (part, None),
        };
        steps.push(Step::Field(name.to_string()));
        steps.extend(index.map(Step::Index));
    }
    (topic.to_string(), steps)
}

#[derive(Debug)]
enum Step {
    Field(String),
    Index(usize),
}

fn walk<'a>(value: &'a serde_json::Value, steps: &[Step]) -> Option<&'a serde_json::Value> {
    steps.iter().try_fold(value, |v, step| match step {
        Step::Field(name) => v.get(name),
        Step::Index(i) => v.get(*i),
    })
}

#[test]
fn the_foxglove_layout_names_only_paths_a_recorded_run_has() {
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("docs/foxglove/esail.json")).unwrap(),
    )
    .expect("docs/foxglove/esail.json is JSON");
    let panels = layout["configById"].as_object().expect("configById");
    let mut paths: Vec<(String, String)> = Vec::new();
    for (id, config) in panels {
        for p in config["paths"].as_array().into_iter().flatten() {
            paths.push((id.clone(), p["value"].as_str().unwrap().to_string()));
        }
        if let Some(topic) = config["topicPath"].as_str() {
            paths.push((id.clone(), topic.to_string()));
        }
    }
    // Every panel of the layout tree is configured, and every configured panel is shown.
    fn leaves(node: &serde_json::Value, into: &mut Vec<String>) {
        match node {
            serde_json::Value::String(id) => into.push(id.clone()),
            node => {
                leaves(&node["first"], into);
                leaves(&node["second"], into);
            }
        }
    }
    let mut shown = Vec::new();
    leaves(&layout["layout"], &mut shown);
    shown.sort();
    let mut configured: Vec<String> = panels.keys().cloned().collect();
    configured.sort();
    assert_eq!(shown, configured, "layout tree against configById");
    for want in [
        "/state.sail_angle_deg",
        "/state.clock_angle_deg",
        "/state.spin_rate_rad_s",
        "/state.coning_deg[0]",
        "/state.tension_main_root_n[0]",
        "/state.voltage_applied_v[0]",
        "/timing.loop_latency_us",
    ] {
        assert!(
            paths.iter().any(|(_, p)| p == want),
            "the layout lacks {want}"
        );
    }

    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let p = prefix("fox");
    let result = run_scenario(&repo().join("configs/scenarios/quickstart.toml"), &out, &p);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result));
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut schemas = std::collections::BTreeMap::new();
    let mut messages: std::collections::BTreeMap<String, Vec<serde_json::Value>> =
        Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        schemas.insert(m.channel.topic.clone(), schema);
        let message = serde_json::from_slice(&m.data).unwrap();
        messages
            .entry(m.channel.topic.clone())
            .or_default()
            .push(message);
    }
    // The check can fail: a renamed field or an index past the tethers is not found.
    for stale in ["/state.sail_angle", "/state.coning_deg[99]"] {
        let (topic, steps) = parse_path(stale);
        assert!(walk(&messages[&topic][0], &steps).is_none(), "{stale}");
    }
    for (panel, path) in &paths {
        let (topic, steps) = parse_path(path);
        let schema = schemas
            .get(&topic)
            .unwrap_or_else(|| panic!("{panel}: {path}: the record has no topic {topic}"));
        if let Some(Step::Field(field)) = steps.first() {
            assert!(
                schema["properties"].get(field).is_some(),
                "{panel}: {path}: the {topic} schema has no field {field}"
            );
        }
        // In the messages: some message holds a number there (a lockstep run has no tick
        // lateness: its field is there, null).
        let records = &messages[&topic];
        assert!(!records.is_empty(), "{panel}: {path}: no {topic} message");
        let values: Vec<_> = records.iter().map(|r| walk(r, &steps)).collect();
        assert!(
            values.iter().all(Option::is_some),
            "{panel}: {path}: missing in some {topic} messages"
        );
        if !steps.is_empty() && path != "/timing.tick_lateness_us" {
            assert!(
                values
                    .iter()
                    .any(|v| v.is_some_and(serde_json::Value::is_number)),
                "{panel}: {path}: never a number"
            );
        }
    }
    assert_nothing_left(&p);
}
