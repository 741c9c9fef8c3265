//! Cross-checks against CGAL and voro++ on every input family of the
//! stability matrix. Needs the validation programs (`bash validation/build.sh`);
//! without them the test is skipped, unless VOROCAGE_REQUIRE_REFERENCES=1
//! (as in CI) makes that a failure.

use std::path::PathBuf;
use std::time::Duration;
use vorocage::check::crosscheck::{Method, Tools};
use vorocage::check::matrix::{cases, run_matrix, Verdict};

#[test]
fn vorocage_agrees_with_the_exact_reference_on_every_family() {
    let bin = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/bin");
    if !bin.join("cgal_cells").exists() || !bin.join("voro_cells").exists() {
        let required = std::env::var("VOROCAGE_REQUIRE_REFERENCES").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "VOROCAGE_REQUIRE_REFERENCES=1 but validation/bin is not built"
        );
        // Straight to the standard error, past the test harness's capture,
        // so that a skip never reads as a pass.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED the CGAL and voro++ cross-checks: validation/bin is not built (bash validation/build.sh)"
        );
        return;
    }
    let tools = Tools {
        vorocage: PathBuf::from(env!("CARGO_BIN_EXE_vorocage")),
        validation_bin: Some(bin),
    };
    let methods = [
        Method::Vorocage,
        Method::CgalExact,
        Method::CgalInexact,
        Method::VoroPlusPlus,
    ];
    let scratch = std::env::temp_dir().join(format!("vorocage-crosscheck-{}", std::process::id()));
    let rows = run_matrix(
        &tools,
        &cases(100_000),
        &methods,
        Duration::from_secs(300),
        &scratch,
        |_| {},
    )
    .unwrap();
    let _ = std::fs::remove_dir_all(&scratch);
    for row in &rows {
        assert!(row.reference.is_some(), "{}: no reference", row.case.name);
        let verdict = |m: Method| &row.verdicts.iter().find(|(k, _)| *k == m).unwrap().1;
        match verdict(Method::Vorocage) {
            Verdict::Ok { agreement, .. } => assert!(
                agreement.worst_relative_volume <= 1e-12,
                "{}: {}",
                row.case.name,
                verdict(Method::Vorocage).text()
            ),
            v => panic!("{}: {}", row.case.name, v.text()),
        }
        // voro++ agrees within its own tolerances on random input.
        if row.case.name.contains("uniform") {
            let v = verdict(Method::VoroPlusPlus);
            assert!(v.is_ok(), "voro++ on {}: {}", row.case.name, v.text());
        }
    }
}
