//! `boomsim advise` as a user reads it: the goal and the constraints in the user's own words,
//! not Rust's Debug names.

mod cli_support;
use cli_support::boomsim;

#[test]
fn advise_prints_the_goal_and_the_bucket_target_as_typed() {
    let out = boomsim(&[
        "advise",
        "paper-fig4",
        "--goal",
        "max-traction",
        "--bucket-at",
        "1.5,-0.25,3",
        "--bucket-tol-m",
        "10",
        "--step-deg",
        "15",
        "--ext-step-m",
        "1",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("goal: max-traction,"), "{text}");
    assert!(!text.contains("MaxTraction"), "{text}");
    assert!(text.contains("of (1.5, -0.25, 3) m"), "{text}");
    assert!(!text.contains("[1.5"), "no Debug array: {text}");
}
