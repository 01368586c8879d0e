//! Every key of a `[planners.NAME]` table has a row in the problem-file chapter of the book
//! (`docs/src/problem-files.md`), under the heading of its table.
//!
//! The settings' keys come from the serde types of `planners::settings` (the probe of
//! `crates/ocp/tests/support/doc_keys.rs`); the keys every planner has (`algorithm`,
//! `polish`, the termination keys) are read by hand in `PlannerEntry::parse`, so they are
//! taken from the keys that function removes from the table (its source), and each is checked
//! to be consumed by it.

#[path = "../../ocp/tests/support/doc_keys.rs"]
mod support;

use std::path::Path;

use planners::registry::PlannerEntry;
use planners::settings::{
    AoRrtParams, NearestKind, PlannerAlgorithm, PlannerSettings, RankingHeuristic,
    ScheduleSettings, SstParams, SteeringParams,
};
use support::{TableKeys, assert_documented, keys_of, problems, values_of};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The string literals `PlannerEntry::parse` takes out of a planner table: the arguments of
/// `settings.remove("..")`, `take_bool(&mut settings, "..")` and `take_count(&mut settings,
/// "..", ..)` in `src/registry.rs`.
fn entry_keys() -> Vec<String> {
    let source = include_str!("../src/registry.rs");
    let mut keys = Vec::new();
    for call in [
        "settings.remove(\"",
        "take_bool(&mut settings, \"",
        "take_count(&mut settings, \"",
    ] {
        for (at, _) in source.match_indices(call) {
            let rest = &source[at + call.len()..];
            let key = &rest[..rest.find('"').expect("a closing quote")];
            if !keys.iter().any(|k| k == key) {
                keys.push(key.to_string());
            }
        }
    }
    keys
}

/// Every table of a planner, with the keys the code accepts.
fn planner_tables() -> Vec<TableKeys> {
    let mut keys: Vec<String> = entry_keys();
    keys.extend(keys_of::<PlannerSettings>().iter().map(|k| k.to_string()));
    let algorithms: Vec<&str> = PlannerAlgorithm::ALL.iter().map(|a| a.name()).collect();
    let mut planner = TableKeys::new("[planners.NAME]", &[])
        .with_values(&algorithms)
        .with_values(&values_of::<NearestKind>())
        .with_values(&values_of::<RankingHeuristic>());
    planner.keys = keys;
    vec![
        planner,
        TableKeys::new("[planners.NAME.schedule]", &keys_of::<ScheduleSettings>()),
        TableKeys::new("[planners.NAME.ao_rrt]", &keys_of::<AoRrtParams>()),
        TableKeys::new("[planners.NAME.sst]", &keys_of::<SstParams>()),
        TableKeys::new("[planners.NAME.steering]", &keys_of::<SteeringParams>()),
    ]
}

#[test]
fn every_planner_key_has_a_row_in_the_chapter() {
    assert_documented(&support::chapter(root()), &planner_tables());
}

#[test]
fn the_entry_keys_are_the_ones_parse_takes() {
    let keys = entry_keys();
    for k in [
        "algorithm",
        "polish",
        "stop_at_first",
        "max_iter",
        "max_nodes",
        "time_limit",
    ] {
        assert!(keys.iter().any(|key| key == k), "{k} not in {keys:?}");
    }
    // Each is consumed by parse (none is left for the algorithm's settings) with a value of
    // some type; a key parse does not know is left.
    for key in &keys {
        let consumed = ["true", "5", "2.5", "\"paper\""].iter().any(|v| {
            let text = if key == "algorithm" {
                format!("algorithm = {v}")
            } else {
                format!("algorithm = \"paper\"\n{key} = {v}")
            };
            let table: toml::Table = text.parse().expect("TOML");
            PlannerEntry::parse(&table, 100).is_ok_and(|e| e.settings.is_empty())
        });
        assert!(consumed, "PlannerEntry::parse does not take `{key}`");
    }
    let table: toml::Table = "algorithm = \"paper\"\nprob_contr = 0.5"
        .parse()
        .expect("TOML");
    let entry = PlannerEntry::parse(&table, 100).expect("a planner table");
    assert_eq!(entry.settings.keys().collect::<Vec<_>>(), ["prob_contr"]);
}

#[test]
fn an_undocumented_planner_key_is_reported_with_its_table() {
    let md = support::chapter(root());
    let mut tables = planner_tables();
    tables
        .iter_mut()
        .find(|t| t.heading == "[planners.NAME.steering]")
        .expect("the steering table")
        .keys
        .push("made_up_key".into());
    let found = problems(&md, &tables);
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(
        found[0].contains("key `made_up_key` of the table `[planners.NAME.steering]` has no row"),
        "{}",
        found[0]
    );
    let cut = support::without_row(&md, "[planners.NAME]", "stop_at_first");
    let found = problems(&cut, &planner_tables());
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(
        found[0].contains("key `stop_at_first` of the table `[planners.NAME]`"),
        "{}",
        found[0]
    );
}
