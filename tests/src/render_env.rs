//! Where no Vulkan driver is installed, render tests pass without checking anything (so
//! that a user without one can run the rest); the test binary then says so in one line
//! as it exits: how many did not run, and why.

use std::process::Command;

const PROBE: &str = "GRASS_WIND_NOT_RUN_PROBE";

#[test]
fn a_run_without_the_renderer_ends_with_one_line_of_what_did_not_run() {
    const NAME: &str =
        "render_env::a_run_without_the_renderer_ends_with_one_line_of_what_did_not_run";
    if std::env::var_os(PROBE).is_some() {
        // The child: three render tests that cannot run, for two reasons.
        use grass_wind_tests::render_env::not_run;
        not_run("probe::one", "no driver");
        not_run("probe::two", "no driver");
        not_run("probe::three", "no adapter");
        return;
    }
    let out = Command::new(std::env::current_exe().expect("this test binary"))
        .args([NAME, "--exact", "--test-threads=1"])
        .env(PROBE, "1")
        .env_remove("GRASS_WIND_REQUIRE_RENDER")
        .output()
        .expect("the test binary runs");
    assert!(out.status.success(), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stderr
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or_default();
    assert!(
        last.starts_with("3 render tests did not run here")
            && last.contains("2: no driver")
            && last.contains("1: no adapter"),
        "the last line: {last:?}\n{stderr}"
    );
    // Printed after the harness's own summary.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("test result: ok"), "{stdout}");
}
