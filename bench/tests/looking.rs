//! Looking at runs. report.html in a real browser: the page of a quickstart run, opened from
//! its file in headless Chromium with no server, shows every plot; the same page with one image
//! broken is caught (so the check can fail). Needs Debian's `chromium` (`.ci/run` installs
//! it); skips loudly without it, and fails under `CI=true`.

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
