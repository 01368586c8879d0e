//! Which planners a comparison runs, changed without editing the problem file: keep only some
//! of the file's planners ([`keep_planners`]), or add a planner the file does not declare
//! ([`add_planner`]: one registered at run time, e.g. written in Python, or a Rust plug-in as
//! in `examples/custom_planner.rs`). Both act on the loaded [`ProblemDefinition`]; the
//! comparison then runs, references, reports and records the planners as if the file said so.

use ocp::{ProblemDefinition, SpecError};

/// Whether `name` can name a planner: letters, digits, `-`, `_` and `.`, at most 64 of them
/// (it becomes a CSV value, a recording entity path and part of file names).
pub fn is_planner_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && name != "."
        && name != ".."
}

/// Add the planner table `table` (as `[planners.NAME]` would hold it: `algorithm` and its
/// settings) under `name`, and run it in `experiments` (`None`: every experiment of the file).
/// Refused, naming the key: a name the file already has or that is not a plain name, an
/// unknown experiment. The table is checked when the roster is built
/// ([`crate::roster::check_all`]).
pub fn add_planner(
    def: &mut ProblemDefinition,
    name: &str,
    table: toml::Table,
    experiments: Option<&[String]>,
) -> Result<(), SpecError> {
    let key = format!("planners.{name}");
    if !is_planner_name(name) {
        return Err(SpecError::invalid(
            &def.file,
            key,
            "a planner name is 1 to 64 letters, digits, `-`, `_` or `.`",
        ));
    }
    if def.spec.planners.contains_key(name) {
        return Err(SpecError::invalid(
            &def.file,
            key,
            "the file has a planner of this name already",
        ));
    }
    if let Some(chosen) = experiments {
        for e in chosen {
            if !def.spec.experiments.contains_key(e) {
                let known: Vec<&str> = def.spec.experiments.keys().map(String::as_str).collect();
                return Err(SpecError::invalid(
                    &def.file,
                    "experiments",
                    format!("no experiment `{e}` (known: {})", known.join(", ")),
                ));
            }
        }
    }
    let file_planners: Vec<String> = def.spec.planners.keys().cloned().collect();
    for (exp_name, exp) in def.spec.experiments.iter_mut() {
        let runs_it = experiments.is_none_or(|chosen| chosen.contains(exp_name));
        // An experiment without a list runs every planner of the file: spell the list out,
        // so the new planner joins only the experiments chosen.
        let list = exp.planners.get_or_insert_with(|| file_planners.clone());
        if runs_it {
            list.push(name.to_string());
        }
    }
    def.spec.planners.insert(name.to_string(), table);
    Ok(())
}

/// Run only the planners `names` of the file: each experiment keeps those of its planners
/// among them, an experiment left with none is dropped, and so are the checks on a planner or
/// experiment no longer run. Refused, naming the key: a name the file does not have, or a
/// selection that leaves no experiment.
pub fn keep_planners(def: &mut ProblemDefinition, names: &[String]) -> Result<(), SpecError> {
    for n in names {
        if !def.spec.planners.contains_key(n) {
            let known: Vec<&str> = def.spec.planners.keys().map(String::as_str).collect();
            return Err(SpecError::invalid(
                &def.file,
                "planners",
                format!("no planner `{n}` (known: {})", known.join(", ")),
            ));
        }
    }
    let file_planners: Vec<String> = def.spec.planners.keys().cloned().collect();
    for exp in def.spec.experiments.values_mut() {
        let list = exp.planners.get_or_insert_with(|| file_planners.clone());
        list.retain(|p| names.contains(p));
    }
    def.spec
        .experiments
        .retain(|_, e| e.planners.as_ref().is_some_and(|l| !l.is_empty()));
    if def.spec.experiments.is_empty() {
        return Err(SpecError::invalid(
            &def.file,
            "experiments",
            format!(
                "no experiment runs any of the planners {}",
                names.join(", ")
            ),
        ));
    }
    let experiments = &def.spec.experiments;
    def.spec.checks.retain(|c| {
        experiments
            .get(&c.experiment)
            .and_then(|e| e.planners.as_ref())
            .is_some_and(|l| l.contains(&c.planner))
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator() -> ProblemDefinition {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/oscillator.toml");
        ocp::load_problem(&path).unwrap()
    }

    fn runs(def: &ProblemDefinition, exp: &str) -> Vec<String> {
        def.spec.experiments[exp].planners.clone().unwrap()
    }

    #[test]
    fn an_added_planner_joins_the_chosen_experiments() {
        let mut def = oscillator();
        let table: toml::Table = "algorithm = \"paper\"".parse().unwrap();
        add_planner(&mut def, "mine", table.clone(), Some(&["single".into()])).unwrap();
        assert_eq!(
            runs(&def, "single"),
            ["paper", "paper-c2f", "paper-polished", "mine"]
        );
        assert!(!runs(&def, "anytime").contains(&"mine".to_string()));
        assert!(def.spec.planners.contains_key("mine"));
        crate::roster::check_all(&def, &planners::Registry::shipped()).unwrap();
        let e = add_planner(&mut def, "mine", table.clone(), None).unwrap_err();
        assert!(e.to_string().contains("planners.mine"), "{e}");
        let e = add_planner(&mut def, "a/b", table.clone(), None).unwrap_err();
        assert!(e.to_string().contains("planners.a/b"), "{e}");
        let e = add_planner(&mut def, "other", table, Some(&["nope".into()])).unwrap_err();
        assert!(e.to_string().contains("no experiment `nope`"), "{e}");
    }

    #[test]
    fn keeping_planners_drops_empty_experiments_and_their_checks() {
        let mut def = oscillator();
        assert!(!def.spec.checks.is_empty());
        keep_planners(&mut def, &["sst".into()]).unwrap();
        assert_eq!(def.spec.experiments.keys().collect::<Vec<_>>(), ["anytime"]);
        assert_eq!(runs(&def, "anytime"), ["sst"]);
        assert!(def.spec.checks.iter().all(|c| c.planner == "sst"));
        let e = keep_planners(&mut oscillator(), &["nope".into()]).unwrap_err();
        assert!(e.to_string().contains("no planner `nope`"), "{e}");
    }
}
