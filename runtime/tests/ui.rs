//! Compile-fail tests: one per diagnostic of `#[kane_model]`, with the expected compiler output
//! committed next to each case (`tests/ui/*.stderr`). Regenerate with
//! `TRYBUILD=overwrite cargo test -p kane-runtime --test ui`.

#[test]
fn diagnostics() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
