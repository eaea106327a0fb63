//! Without the `serve` feature, `locomech serve` says how to get the explorer, and the
//! explorer's tests (serve.rs) are left out: loudly, and as a failure under
//! `LOCOMECH_FULL_TESTS=1` (scripts/test builds with the feature).

#[cfg(not(feature = "serve"))]
#[test]
fn serve_without_the_feature_names_it() {
    let out = crate::common::locomech(&["serve", "--port", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("built without the explorer") && err.contains("--features"),
        "{err}"
    );
    if crate::common::full_tests("the explorer's API tests (tests/cli/serve.rs, --features locomech-cli/serve)") {
        panic!("LOCOMECH_FULL_TESTS=1 needs the explorer's tests: test with --features locomech-cli/serve");
    }
}

#[cfg(feature = "serve")]
#[test]
fn serve_with_the_feature_starts() {
    // the explorer's tests are in serve.rs; here only that the command exists in this build
    let out = crate::common::locomech(&["serve", "--help"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("--port"));
}
