//! What the report's figures promise a reader, checked from the SVG text: one colour per
//! planner name in every figure, polished paths drawn solid beside their dashed raw paths,
//! the band's meaning in the legend (and an unbounded band drawn to the top), optimum lines
//! and other tools' points where they are given.

#[path = "../src/svgcheck.rs"]
mod svgcheck;

use std::collections::BTreeMap;

use plots::*;
use svgcheck::{Element, by_tag, parse, texts};

fn hex(c: Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

/// The colour of every element with a `data-planner`, by planner; panics if one planner has
/// two colours within the figure.
fn planner_colours(els: &[Element]) -> BTreeMap<String, String> {
    let mut out: BTreeMap<String, String> = BTreeMap::new();
    for e in els {
        let Some(p) = e.attr("data-planner") else {
            continue;
        };
        let c = e
            .attr("stroke")
            .filter(|s| *s != "none")
            .or(e.attr("fill"))
            .expect("a coloured element")
            .to_string();
        if let Some(old) = out.insert(p.to_string(), c.clone()) {
            assert_eq!(old, c, "planner {p} has two colours in one figure");
        }
    }
    out
}

const NAMES: [&str; 3] = ["paper", "ao-rrt", "my-own-planner"];

fn path(name: &str, k: f64, dashed: bool) -> Curve {
    Curve {
        name: format!("{name}{}", if dashed { " raw" } else { " polished" }),
        points: (0..=10)
            .map(|i| [i as f64 / 10.0, k * (i as f64 / 10.0).powi(2)])
            .collect(),
        color: Some(planner_color(name)),
        dashed,
        planner: Some(name.into()),
        ..Curve::default()
    }
}

fn phase() -> String {
    let mut paths = Vec::new();
    for (i, n) in NAMES.iter().enumerate() {
        paths.push(path(n, 1.0 + i as f64 * 0.1, false));
        paths.push(path(n, 1.3 + i as f64 * 0.1, true));
    }
    phase_portrait(&PhasePlot {
        title: "phase".into(),
        paths,
        references: vec![Curve {
            name: "QP".into(),
            points: vec![[0.0, 0.0], [1.0, 1.0]],
            color: Some([30, 30, 30]),
            ..Curve::default()
        }],
        ..PhasePlot::default()
    })
    .expect("phase")
}

fn controls() -> String {
    let mut series = Vec::new();
    for (i, n) in NAMES.iter().enumerate() {
        for dashed in [false, true] {
            series.push(ControlSeries {
                name: format!("{n} {dashed}"),
                times: vec![0.0, 0.1, 0.2],
                values: vec![i as f64, -(i as f64) + f64::from(u8::from(dashed))],
                color: Some(planner_color(n)),
                dashed,
                planner: Some(n.to_string()),
                ..ControlSeries::default()
            });
        }
    }
    series.push(ControlSeries {
        name: "QP".into(),
        times: vec![0.0, 0.1, 0.2],
        values: vec![0.5, 0.5],
        thin: true,
        ..ControlSeries::default()
    });
    controls_plot(&ControlsPlot {
        series,
        ..ControlsPlot::default()
    })
    .expect("controls")
}

fn anytime(upper_open: bool) -> String {
    let x: Vec<f64> = (0..20).map(|k| 10f64.powf(k as f64 / 4.0)).collect();
    let series = NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let median: Vec<f64> = x.iter().map(|v| 1.0 + i as f64 + 5.0 / v.sqrt()).collect();
            AnytimeSeries {
                name: n.to_string(),
                iterations: x.clone(),
                lower: median.iter().map(|m| m * 0.9).collect(),
                upper: median
                    .iter()
                    .enumerate()
                    .map(|(k, m)| {
                        if upper_open && k < 5 {
                            f64::INFINITY
                        } else {
                            m * 1.2
                        }
                    })
                    .collect(),
                median,
                color: Some(planner_color(n)),
                planner: Some(n.to_string()),
            }
        })
        .collect();
    anytime_curves(&AnytimePlot {
        series,
        band_label: "95% CI of the median".into(),
        references: vec![("J*_QP(18) = 0.639".into(), 0.639)],
        points: vec![PointSet {
            name: "OMPL SST".into(),
            points: vec![[1e3, 1.5], [1e4, 1.2]],
            shape: MarkerShape::Triangle,
        }],
        log_y: true,
        ..AnytimePlot::default()
    })
    .expect("anytime")
}

fn boxes() -> String {
    ratio_distribution(&RatioPlot {
        groups: NAMES
            .iter()
            .map(|n| RatioGroup {
                name: n.to_string(),
                ratios: vec![1.0, 2.0, 3.0, 5.0],
                color: Some(planner_color(n)),
                planner: Some(n.to_string()),
            })
            .collect(),
        reference: None,
        ..RatioPlot::default()
    })
    .expect("boxes")
}

#[test]
fn a_planner_has_one_colour_in_every_figure() {
    let figures = [phase(), controls(), anytime(false), boxes()];
    for svg in &figures {
        let els = parse(svg).expect("well formed");
        let colours = planner_colours(&els);
        assert_eq!(colours.len(), NAMES.len(), "{colours:?}");
        for n in NAMES {
            assert_eq!(colours[n], hex(planner_color(n)), "{n}");
        }
    }
    // Distinct planners, distinct colours.
    let c: Vec<Rgb> = NAMES.iter().map(|n| planner_color(n)).collect();
    assert!(c[0] != c[1] && c[1] != c[2] && c[0] != c[2]);
}

#[test]
fn polished_paths_are_solid_and_raw_paths_dashed() {
    for svg in [phase(), controls()] {
        let els = parse(&svg).expect("well formed");
        for n in NAMES {
            let mine: Vec<&Element> = by_tag(&els, "polyline")
                .into_iter()
                .filter(|e| e.attr("data-planner") == Some(n) && e.attr("class") == Some("path"))
                .collect();
            let dashed = mine
                .iter()
                .filter(|e| e.attr("stroke-dasharray").is_some())
                .count();
            assert_eq!((mine.len() - dashed, dashed), (1, 1), "{n}: {mine:?}");
        }
        // The reference has no planner.
        assert!(
            by_tag(&els, "polyline").iter().any(|e| {
                e.attr("class") == Some("reference") && e.attr("data-planner").is_none()
            })
        );
    }
}

#[test]
fn anytime_legend_names_the_band_and_draws_optimum_and_peers() {
    let els = parse(&anytime(false)).expect("well formed");
    let t = texts(&els);
    for want in [
        "shaded: 95% CI of the median",
        "J*_QP(18) = 0.639",
        "OMPL SST",
    ] {
        assert!(t.iter().any(|s| s == want), "missing {want:?} in {t:?}");
    }
    assert!(!t.iter().any(|s| s.contains("unbounded")));
    // The optimum line is horizontal and lies below every median (0.639 < 1).
    let opt = by_tag(&els, "polyline")
        .into_iter()
        .find(|e| e.attr("class") == Some("optimum"))
        .expect("optimum line");
    let p = opt.points();
    assert_eq!(p.len(), 2);
    assert_eq!(p[0].1, p[1].1);
    for m in by_tag(&els, "polyline")
        .into_iter()
        .filter(|e| e.attr("class") == Some("median"))
    {
        assert!(m.points().iter().all(|q| q.1 < p[0].1), "a median below J*");
    }
    // Two peer points, hollow triangles.
    let peers: Vec<&Element> = by_tag(&els, "polygon")
        .into_iter()
        .filter(|e| e.attr("class") == Some("peer"))
        .collect();
    assert_eq!(peers.len(), 2);
    assert!(peers.iter().all(|e| e.points().len() == 3));
    // One band per planner.
    let bands = by_tag(&els, "polygon")
        .into_iter()
        .filter(|e| e.attr("class") == Some("band"))
        .count();
    assert_eq!(bands, NAMES.len());
}

#[test]
fn an_unbounded_band_reaches_the_top_and_says_so() {
    let closed = parse(&anytime(false)).expect("well formed");
    let open = parse(&anytime(true)).expect("well formed");
    assert!(texts(&open).iter().any(|s| s.contains("unbounded above")));
    let top = |els: &[Element]| {
        by_tag(els, "polygon")
            .into_iter()
            .filter(|e| e.attr("class") == Some("band"))
            .flat_map(|e| e.points())
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
    };
    let bands = |els: &[Element]| {
        by_tag(els, "polygon")
            .into_iter()
            .filter(|e| e.attr("class") == Some("band"))
            .count()
    };
    // The open band starts at the first grid point too (not where the upper edge becomes
    // finite), and reaches higher (a smaller pixel y) than any closed band.
    assert_eq!(bands(&open), bands(&closed));
    assert!(
        top(&open) < top(&closed),
        "{} vs {}",
        top(&open),
        top(&closed)
    );
}
