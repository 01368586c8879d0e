//! The README and the book agree with the files they show (issue 24).
//!
//! - The README's tables copied from a report (`<!-- report-table: PROBLEM ANCHOR -->` …
//!   `<!-- /report-table -->`) equal the first table of that anchored section of
//!   `reports/PROBLEM/report.md`. `RRT_CONTROL_BLESS=1 cargo test --test docs` rewrites them.
//! - The README stays a landing page: at most 250 lines, the two commands first.
//! - The book's SUMMARY.md lists every chapter in docs/src and every problem's report, and
//!   every `{{#include file:anchor}}` of a chapter names a file and an anchor that exist.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The lines between `ANCHOR: name` and `ANCHOR_END: name` (mdBook's include syntax), or why not.
fn anchored(text: &str, name: &str) -> Result<Vec<String>, String> {
    let is_marker = |line: &str, tag: &str| {
        line.split_once(tag)
            .map(|(_, rest)| {
                rest.trim_start().starts_with(name) && {
                    let after = &rest.trim_start()[name.len()..];
                    after.is_empty()
                        || !after.starts_with(|c: char| c.is_alphanumeric() || c == '_' || c == '-')
                }
            })
            .unwrap_or(false)
    };
    let mut lines = text.lines();
    if !lines.by_ref().any(|l| is_marker(l, "ANCHOR:")) {
        return Err(format!("no `ANCHOR: {name}`"));
    }
    let mut body = Vec::new();
    for line in lines {
        if is_marker(line, "ANCHOR_END:") {
            return Ok(body);
        }
        if !line.contains("ANCHOR:") && !line.contains("ANCHOR_END:") {
            body.push(line.to_string());
        }
    }
    Err(format!("`ANCHOR: {name}` has no `ANCHOR_END: {name}`"))
}

/// The first Markdown table (consecutive lines starting with `|`) of `lines`.
fn first_table(lines: &[String]) -> Vec<String> {
    lines
        .iter()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .cloned()
        .collect()
}

/// The README's report-table regions: (problem, anchor, line range of the region's body).
fn report_table_regions(readme: &[&str]) -> Vec<(String, String, std::ops::Range<usize>)> {
    let mut regions = Vec::new();
    let mut i = 0;
    while i < readme.len() {
        if let Some(spec) = readme[i].strip_prefix("<!-- report-table:") {
            let spec = spec.trim_end_matches("-->").trim();
            let (problem, anchor) = spec.split_once(' ').unwrap_or_else(|| {
                panic!(
                    "README.md:{}: want `<!-- report-table: PROBLEM ANCHOR -->`",
                    i + 1
                )
            });
            let end = (i + 1..readme.len())
                .find(|&j| readme[j].starts_with("<!-- /report-table -->"))
                .unwrap_or_else(|| panic!("README.md:{}: no `<!-- /report-table -->`", i + 1));
            regions.push((problem.to_string(), anchor.trim().to_string(), i + 1..end));
            i = end;
        }
        i += 1;
    }
    regions
}

#[test]
fn readme_tables_match_their_reports() {
    let path = root().join("README.md");
    let text = read(&path);
    let lines: Vec<&str> = text.lines().collect();
    let regions = report_table_regions(&lines);
    assert!(!regions.is_empty(), "README.md has no report-table region");
    let bless = std::env::var_os("RRT_CONTROL_BLESS").is_some();
    let mut out: Vec<String> = Vec::new();
    let mut next = 0;
    let mut stale = Vec::new();
    for (problem, anchor, range) in &regions {
        let report = root().join("reports").join(problem).join("report.md");
        let section = anchored(&read(&report), anchor).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (README.md's report-table names it)",
                report.display()
            )
        });
        let want = first_table(&section);
        assert!(
            !want.is_empty(),
            "{}: section `{anchor}` has no table",
            report.display()
        );
        let have: Vec<String> = lines[range.clone()].iter().map(|s| s.to_string()).collect();
        if have != want {
            stale.push(format!("{problem} {anchor}"));
        }
        out.extend(lines[next..range.start].iter().map(|s| s.to_string()));
        out.extend(want);
        next = range.end;
    }
    out.extend(lines[next..].iter().map(|s| s.to_string()));
    if bless && !stale.is_empty() {
        fs::write(&path, out.join("\n") + "\n").expect("write README.md");
        return;
    }
    assert!(
        stale.is_empty(),
        "README.md's tables differ from their reports ({}): run `RRT_CONTROL_BLESS=1 cargo test --test docs` to copy them",
        stale.join(", ")
    );
}

#[test]
fn readme_is_a_landing_page_with_the_two_commands_first() {
    let text = read(&root().join("README.md"));
    let n = text.lines().count();
    assert!(
        n <= 250,
        "README.md has {n} lines; the limit is 250 (detail belongs in docs/src)"
    );
    let first_section = text
        .split("\n## ")
        .nth(1)
        .expect("README.md has no ## section");
    assert!(
        first_section.starts_with("The two commands"),
        "README.md's first section is `{}`, not the two commands",
        first_section.lines().next().unwrap_or("")
    );
    let block = first_section
        .split("```")
        .nth(1)
        .expect("the two commands' section has no code block");
    for command in [
        "cargo run --release -- compare oscillator",
        "cargo test --workspace",
    ] {
        assert!(
            block.contains(command),
            "the first code block lacks `{command}`"
        );
    }
}

/// Relative link targets `](target)` of a Markdown text, without fragments or web links.
fn link_targets(text: &str) -> Vec<String> {
    text.split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .map(|t| t.split('#').next().unwrap_or("").to_string())
        .filter(|t| !t.is_empty() && !t.contains("://") && !t.starts_with("mailto:"))
        .collect()
}

#[test]
fn readme_links_resolve() {
    let text = read(&root().join("README.md"));
    let missing: Vec<String> = link_targets(&text)
        .into_iter()
        .filter(|t| !root().join(t).exists())
        .collect();
    assert!(
        missing.is_empty(),
        "README.md links to missing files: {missing:?}"
    );
}

fn chapters() -> Vec<PathBuf> {
    let src = root().join("docs/src");
    let mut files: Vec<PathBuf> = fs::read_dir(&src)
        .expect("docs/src")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    files.sort();
    files
}

#[test]
fn the_summary_lists_every_chapter_and_every_problem_report() {
    let src = root().join("docs/src");
    let summary = read(&src.join("SUMMARY.md"));
    let targets = link_targets(&summary);
    for t in &targets {
        assert!(
            src.join(t).is_file(),
            "docs/src/SUMMARY.md links to missing {t}"
        );
    }
    for chapter in chapters() {
        let name = chapter.file_name().unwrap().to_string_lossy().to_string();
        if name != "SUMMARY.md" {
            assert!(
                targets.contains(&name),
                "docs/src/{name} is not in SUMMARY.md"
            );
        }
    }
    for entry in fs::read_dir(root().join("problems")).expect("problems/") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|x| x == "toml") {
            let name = path.file_stem().unwrap().to_string_lossy();
            let page = format!("reports/{name}/report.md");
            assert!(
                targets.contains(&page),
                "SUMMARY.md has no page for problems/{name}.toml ({page})"
            );
        }
    }
}

#[test]
fn every_include_names_a_file_and_anchor_that_exist() {
    let mut includes = 0;
    for chapter in chapters() {
        let text = read(&chapter);
        for piece in text.split("{{#include ").skip(1) {
            let arg = piece.split("}}").next().unwrap().trim();
            let (file, anchor) = match arg.split_once(':') {
                Some((f, a)) => (f, Some(a)),
                None => (arg, None),
            };
            let path = chapter.parent().unwrap().join(file);
            assert!(
                path.is_file(),
                "{}: includes missing {file}",
                chapter.display()
            );
            // A line range (`file:10:20`) is not an anchor.
            let named = anchor.filter(|a| !a.chars().next().is_some_and(|c| c.is_ascii_digit()));
            if let Some(Err(e)) = named.map(|a| anchored(&read(&path), a)) {
                panic!(
                    "{}: includes {file}:{}: {e}",
                    chapter.display(),
                    named.unwrap_or("")
                );
            }
            includes += 1;
        }
    }
    assert!(includes > 0, "no chapter includes a generated file");
}

#[test]
fn the_checks_fail_on_what_they_guard() {
    let report = "intro\n<!-- ANCHOR: gaps -->\n## Gaps\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\ntext\n<!-- ANCHOR_END: gaps -->\n";
    let section = anchored(report, "gaps").unwrap();
    assert_eq!(
        first_table(&section),
        ["| a | b |", "|---|---|", "| 1 | 2 |"]
    );
    assert!(
        anchored(report, "gap").is_err(),
        "a prefix of an anchor is not that anchor"
    );
    assert!(anchored(report, "missing").is_err());
    assert!(anchored("<!-- ANCHOR: open -->\n", "open").is_err());
    let readme = [
        "x",
        "<!-- report-table: p gaps -->",
        "| old |",
        "<!-- /report-table -->",
    ];
    let regions = report_table_regions(&readme);
    assert_eq!(regions, vec![("p".to_string(), "gaps".to_string(), 2..3)]);
    assert_eq!(
        link_targets("[a](b.md#x) [c](https://e) [d](docs/src/e.md)"),
        ["b.md", "docs/src/e.md"]
    );
}
