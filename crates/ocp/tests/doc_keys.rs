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

/// serde's list of expected keys in an "unknown field" error.
fn expected(keys: &[&str]) -> String {
    let quoted: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    match quoted.len() {
        0 => "there are no fields".into(),
        1 => format!("expected {}", quoted[0]),
        2 => format!("expected {} or {}", quoted[0], quoted[1]),
        _ => format!("expected one of {}", quoted.join(", ")),
    }
}

/// The error the TOML parser gives `T` for `text` plus an unknown key.
fn refusal<T: serde::de::DeserializeOwned + std::fmt::Debug>(text: &str) -> String {
    toml::from_str::<T>(&format!("{text}no_such_key = 1\n"))
        .expect_err("an unknown key is refused")
        .to_string()
}

#[test]
fn the_probe_reads_the_keys_the_parser_accepts() {
    // Each list the probe reads is the list serde's own parser gives when it refuses an
    // unknown key: the same keys in the same order.
    fn check<T: serde::de::DeserializeOwned + std::fmt::Debug>(text: &str, keys: &[&str]) {
        let e = refusal::<T>(text);
        assert!(e.contains(&expected(keys)), "{keys:?} against {e}");
    }
    check::<ProblemFile>("", &keys_of::<ProblemFile>());
    check::<ProblemSection>("", &keys_of::<ProblemSection>());
    check::<PlotSpec>("", &keys_of::<PlotSpec>());
    check::<ObstacleSpec>("", &keys_of::<ObstacleSpec>());
    check::<CollisionSpec>("", &keys_of::<CollisionSpec>());
    check::<ExperimentSpec>("", &keys_of::<ExperimentSpec>());
    check::<PaperFigures>("", &keys_of::<PaperFigures>());
    check::<PeerFigures>("", &keys_of::<PeerFigures>());
    check::<CheckSpec>("", &keys_of::<CheckSpec>());
    let kinds = tags_of::<SystemSpec>("kind");
    for kind in &kinds {
        check::<SystemSpec>(
            &format!("kind = \"{kind}\"\n"),
            &tagged_keys_of::<SystemSpec>("kind", kind),
        );
    }
    for kind in tags_of::<IntegratorKind>("kind") {
        check::<IntegratorKind>(
            &format!("kind = \"{kind}\"\n"),
            &tagged_keys_of::<IntegratorKind>("kind", kind),
        );
    }
    // The kinds are ocp's SYSTEM_KINDS and the expression system, as the parser lists them.
    let mut known: Vec<&str> = ocp::SYSTEM_KINDS.to_vec();
    known.push("expression");
    assert_eq!(kinds, known);
    let e = toml::from_str::<SystemSpec>("kind = \"rocket\"")
        .expect_err("an unknown kind")
        .to_string();
    assert!(e.contains(&expected(&kinds)["expected ".len()..]), "{e}");
    // The metrics are the names CheckMetric gives them.
    let metrics = support::values_of::<CheckMetric>();
    for m in &metrics {
        let spec: CheckSpec = toml::from_str(&format!(
            "experiment = \"e\"\nplanner = \"p\"\nmetric = \"{m}\"\nmin = 0.0"
        ))
        .expect("a check");
        assert_eq!(spec.metric.name(), *m);
    }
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

#[test]
fn every_limit_is_named_in_the_chapter() {
    // Each `pub const` of ocp::limits bounds some key: the chapter names it where it applies.
    let md = support::chapter(root());
    let source = include_str!("../src/limits.rs");
    let names: Vec<&str> = source
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("pub const "))
        .filter_map(|rest| rest.split(':').next())
        .collect();
    assert!(!names.is_empty(), "no `pub const` read from limits.rs");
    let missing: Vec<&&str> = names.iter().filter(|n| !md.contains(**n)).collect();
    assert!(
        missing.is_empty(),
        "{}: no mention of the limit(s) {missing:?} of crates/ocp/src/limits.rs",
        support::CHAPTER
    );
}
