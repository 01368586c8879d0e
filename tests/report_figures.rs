//! The committed reports' figures keep what issue 13 asked of them, read from the SVG text:
//! every element of a planner (`data-planner`) has that planner's one colour in every figure
//! of every report; a polished planner's showcase path is drawn solid beside its dashed raw
//! path (and an unpolished one is not dashed); the anytime figures name their band; the
//! fixed-horizon figure draws the optimum; the peers' published points are on the figure.

#[path = "../crates/plots/src/svgcheck.rs"]
mod svgcheck;

use std::path::{Path, PathBuf};

use serde_json::Value;
use svgcheck::{Element, by_tag, parse, texts};

/// The report folders: those under `reports/`, or under `$REPORTS_DIR` (to check the output
/// of a fresh `compare --out` before committing it).
fn reports() -> Vec<PathBuf> {
    let custom = std::env::var_os("REPORTS_DIR").map(PathBuf::from);
    let root = custom
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("reports"));
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("reports/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("summary.json").is_file())
        .collect();
    dirs.sort();
    assert!(
        dirs.len() >= if custom.is_some() { 1 } else { 5 },
        "expected the committed reports in {root:?}"
    );
    dirs
}

fn svgs(dir: &Path) -> Vec<(String, Vec<Element>)> {
    let mut out: Vec<(String, Vec<Element>)> = std::fs::read_dir(dir)
        .expect("report dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("svg");
            let els = parse(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.file_name().unwrap().to_string_lossy().into_owned(), els)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn hex(c: plots::Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("json"))
        .expect("summary.json parses")
}

#[test]
fn every_planner_has_its_one_colour_in_every_figure_of_every_report() {
    let mut checked = 0;
    for dir in reports() {
        for (name, els) in svgs(&dir) {
            for e in els.iter().filter(|e| e.attr("data-planner").is_some()) {
                let planner = e.attr("data-planner").unwrap();
                let colour = e
                    .attr("stroke")
                    .filter(|s| *s != "none")
                    .or(e.attr("fill"))
                    .unwrap_or_default();
                assert_eq!(
                    colour,
                    hex(plots::planner_color(planner)),
                    "{}/{name}: {planner}",
                    dir.display()
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "only {checked} planner elements found");
}

#[test]
fn polished_planners_are_drawn_polished_with_the_raw_path_dashed() {
    for dir in reports() {
        let s = summary(&dir);
        let Some(paths) = s["showcase"]["paths"].as_array() else {
            continue;
        };
        for figure in ["phase.svg", "controls.svg"] {
            let text = std::fs::read_to_string(dir.join(figure)).expect("figure");
            let els = parse(&text).expect("well formed");
            for p in paths.iter().filter(|p| p["steps"].is_u64()) {
                let name = p["planner"].as_str().unwrap();
                let polish = s["spec"]["planners"][name]["polish"].as_bool() == Some(true);
                let lines: Vec<&Element> = by_tag(&els, "polyline")
                    .into_iter()
                    .filter(|e| {
                        e.attr("data-planner") == Some(name) && e.attr("class") == Some("path")
                    })
                    .collect();
                let dashed = lines
                    .iter()
                    .filter(|e| e.attr("stroke-dasharray").is_some())
                    .count();
                let solid = lines.len() - dashed;
                let at = format!("{}/{figure}: {name}", dir.display());
                assert!(solid >= 1, "{at}: no solid path");
                let rejected = texts(&els)
                    .iter()
                    .any(|t| t.starts_with(&format!("{name} (polish rejected)")));
                if polish && !rejected {
                    assert!(dashed >= 1, "{at}: polished, but no dashed raw path");
                } else {
                    assert_eq!(dashed, 0, "{at}: not polished, but a dashed path");
                }
            }
        }
    }
}

#[test]
fn anytime_figures_name_their_band_and_draw_optimum_and_peers() {
    let mut anytime = 0;
    for dir in reports() {
        let s = summary(&dir);
        for (name, els) in svgs(&dir) {
            let Some(exp) = ["anytime_ratio_", "anytime_time_", "anytime_"]
                .iter()
                .find_map(|p| name.strip_prefix(p))
                .and_then(|n| n.strip_suffix(".svg"))
            else {
                continue;
            };
            anytime += 1;
            let t = texts(&els);
            assert!(
                t.iter().any(|x| x == "shaded: 95% CI of the median"),
                "{}/{name}: the band is not named: {t:?}",
                dir.display()
            );
            let optimum = by_tag(&els, "polyline")
                .iter()
                .filter(|e| e.attr("class") == Some("optimum"))
                .count();
            let fixed = s["experiments"]
                .as_array()
                .unwrap()
                .iter()
                .find(|e| e["name"] == exp)
                .is_some_and(|e| !e["fixed_horizon_references"].as_array().unwrap().is_empty());
            if name.starts_with("anytime_ratio_") || fixed {
                assert!(optimum >= 1, "{}/{name}: no optimum line", dir.display());
            }
            if name.starts_with("anytime_time_") {
                continue;
            }
            let ratio = name.starts_with("anytime_ratio_");
            let peers = s["spec"]["experiments"][exp]["peers"]
                .as_array()
                .map_or(0, |p| {
                    p.iter()
                        .filter(|p| p[if ratio { "ratio" } else { "cost" }].is_number())
                        .count()
                });
            let drawn = els
                .iter()
                .filter(|e| e.attr("class") == Some("peer"))
                .count();
            assert_eq!(drawn, peers, "{}/{name}: peer points", dir.display());
        }
    }
    assert!(anytime >= 6, "only {anytime} anytime figures");
}
