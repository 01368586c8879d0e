//! Every key of the problem-file spec that `ocp` reads has a row in the problem-file chapter
//! of the book (`docs/src/problem-files.md`), under the heading of its TOML table.
//!
//! The keys come from the spec types themselves (see `support/doc_keys.rs`), so a key added
//! to a spec struct, a built-in system's parameter table, an integrator or a check metric
//! fails this test until the chapter documents it. The planner tables' keys are checked by
//! `crates/planners/tests/doc_keys.rs`.

#[path = "support/doc_keys.rs"]
mod support;

use std::path::Path;

use ocp::IntegratorKind;
use ocp::spec::{
    CheckMetric, CheckSpec, CollisionSpec, ExperimentSpec, ObstacleSpec, PaperFigures, PeerFigures,
    PlotSpec, ProblemFile, ProblemSection, StartsSpec, SystemSpec,
};
use support::{TableKeys, assert_documented, keys_of, problems, tagged_keys_of, tags_of};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The label of a built-in or expression system's heading.
fn system_heading(kind: &str) -> String {
    format!("[system] kind = \"{kind}\"")
}

/// Every table of the problem file that `ocp` reads, with the keys its spec type accepts.
fn ocp_tables() -> Vec<TableKeys> {
    let kinds = tags_of::<SystemSpec>("kind");
    let mut tables = vec![
        TableKeys::new("Top-level keys", &keys_of::<ProblemFile>()),
        TableKeys::new("[system]", &["kind"]).with_values(&kinds),
    ];
    for kind in &kinds {
        tables.push(TableKeys::new(
            system_heading(kind),
            &tagged_keys_of::<SystemSpec>("kind", kind),
        ));
    }
    let integrators = tags_of::<IntegratorKind>("kind");
    let mut integrator_keys = vec!["kind"];
    for kind in &integrators {
        for key in tagged_keys_of::<IntegratorKind>("kind", kind) {
            if !integrator_keys.contains(&key) {
                integrator_keys.push(key);
            }
        }
    }
    tables.extend([
        TableKeys::new("[problem]", &keys_of::<ProblemSection>()),
        TableKeys::new("[integrator]", &integrator_keys).with_values(&integrators),
        TableKeys::new("[plot]", &keys_of::<PlotSpec>()),
        TableKeys::new("[[obstacles]]", &keys_of::<ObstacleSpec>()),
        TableKeys::new("[collision]", &keys_of::<CollisionSpec>()),
        TableKeys::new("[experiments.NAME]", &keys_of::<ExperimentSpec>())
            .with_values(&support::values_of::<StartsSpec>()),
        TableKeys::new("[experiments.NAME.paper]", &keys_of::<PaperFigures>()),
        TableKeys::new("[[experiments.NAME.peers]]", &keys_of::<PeerFigures>()),
        TableKeys::new("[[checks]]", &keys_of::<CheckSpec>())
            .with_values(&support::values_of::<CheckMetric>()),
    ]);
    tables
}

#[test]
fn every_ocp_key_has_a_row_in_the_chapter() {
    assert_documented(&support::chapter(root()), &ocp_tables());
}

#[test]
fn the_probe_reads_the_keys_the_parser_accepts() {
    // The probe's list against what the TOML parser refuses: serde's own error for an
    // unknown key of [problem] lists the same keys in the same order.
    let keys = keys_of::<ProblemSection>();
    assert_eq!(keys.len(), 11, "{keys:?}");
    let e = toml::from_str::<ProblemSection>("no_such_key = 1")
        .unwrap_err()
        .to_string();
    let listed: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    assert!(e.contains(&listed.join(", ")), "{e}");
    assert_eq!(
        keys_of::<CollisionSpec>(),
        ["checks_per_step", "best_horizon_max_steps"]
    );
    // The built-in kinds are ocp's SYSTEM_KINDS, plus the expression system.
    let kinds = tags_of::<SystemSpec>("kind");
    for kind in ocp::SYSTEM_KINDS {
        assert!(kinds.contains(kind), "{kind} not in {kinds:?}");
    }
    assert_eq!(kinds.len(), ocp::SYSTEM_KINDS.len() + 1);
    assert!(kinds.contains(&"expression"));
    assert_eq!(
        tagged_keys_of::<SystemSpec>("kind", "cart-pole"),
        ["cart_mass", "pole_mass", "pole_half_length", "g"]
    );
    assert!(tagged_keys_of::<SystemSpec>("kind", "unicycle").is_empty());
    assert_eq!(
        tagged_keys_of::<IntegratorKind>("kind", "dopri5"),
        ["rtol", "atol"]
    );
    let metrics = support::values_of::<CheckMetric>();
    assert!(
        metrics.contains(&CheckMetric::MaxBracket.name()),
        "{metrics:?}"
    );
}

#[test]
fn an_undocumented_key_is_reported_with_its_table() {
    let md = support::chapter(root());
    // A key the code would accept that the chapter lacks.
    let mut tables = ocp_tables();
    let collision = tables
        .iter_mut()
        .find(|t| t.heading == "[collision]")
        .expect("the [collision] table");
    collision.keys.push("made_up_key".into());
    let found = problems(&md, &tables);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(
        found[0].contains("key `made_up_key` of the table `[collision]` has no row"),
        "{}",
        found[0]
    );
    // The chapter with one row removed.
    let cut = support::without_row(&md, "[system] kind = \"cart-pole\"", "pole_mass");
    let found = problems(&cut, &ocp_tables());
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(
        found[0].contains("key `pole_mass` of the table `[system] kind = \"cart-pole\"`"),
        "{}",
        found[0]
    );
    // A metric the chapter does not name, and a documented key the code does not accept.
    let cut = md.replace("`max_bracket`", "`max-bracket`");
    let found = problems(&cut, &ocp_tables());
    assert!(
        found
            .iter()
            .any(|m| m.contains("value `max_bracket` of the table `[[checks]]`")),
        "{found:#?}"
    );
    let mut fewer = ocp_tables();
    fewer
        .iter_mut()
        .find(|t| t.heading == "[problem]")
        .expect("the [problem] table")
        .keys
        .retain(|k| k != "time_weight");
    let found = problems(&md, &fewer);
    assert!(
        found
            .iter()
            .any(|m| m.contains("documents a key `time_weight`")),
        "{found:#?}"
    );
}
