//! Each figure renders to a well-formed SVG holding the text it was given, draws as many
//! elements as its input asks for, and handles empty or degenerate input without panicking.

#[path = "../src/svgcheck.rs"]
mod svgcheck;

use plots::*;
use svgcheck::{Element, by_tag, parse, texts, tree_segments};

/// Parses and checks the document; also that no non-finite number leaked into it.
fn check(svg: &str) -> Vec<Element> {
    let els = parse(svg).unwrap_or_else(|e| panic!("malformed SVG: {e}"));
    for bad in ["NaN", "inf"] {
        if let Some(i) = svg.find(bad) {
            let from = svg[..i].rfind('<').unwrap_or(0);
            panic!(
                "SVG contains {bad}: {}",
                &svg[from..(i + 40).min(svg.len())]
            );
        }
    }
    els
}

fn has_text(els: &[Element], s: &str) -> bool {
    texts(els).iter().any(|t| t == s)
}

fn assert_texts(els: &[Element], wanted: &[&str]) {
    let all = texts(els);
    for w in wanted {
        assert!(all.iter().any(|t| t == w), "missing text {w:?} in {all:?}");
    }
}

/// Polylines drawn with one of the given stroke widths and more than two points (legend
/// swatches have exactly two).
fn data_polylines<'a>(els: &'a [Element], widths: &[&str]) -> Vec<&'a Element> {
    by_tag(els, "polyline")
        .into_iter()
        .filter(|e| {
            e.attr("stroke-width").is_some_and(|w| widths.contains(&w)) && e.points().len() > 2
        })
        .collect()
}

/// Edges on a grid, far enough apart that none share pixels.
fn grid_edges(n: usize) -> Vec<[[f64; 2]; 2]> {
    (0..n)
        .map(|i| {
            let (x, y) = ((i % 40) as f64, (i / 40) as f64);
            [[x, y], [x + 0.5, y + 0.3]]
        })
        .collect()
}

fn full_phase(edges: Vec<[[f64; 2]; 2]>) -> PhasePlot {
    PhasePlot {
        title: "Phase portrait".into(),
        x_label: "position".into(),
        y_label: "velocity".into(),
        state_box: Some(Bounds::new(0.0, 40.0, 0.0, 30.0)),
        goal: Some(Goal {
            center: [35.0, 25.0],
            radius: 1.0,
        }),
        start: Some([1.0, 1.0]),
        edges,
        best_path: Some(Curve {
            name: "best tree path".into(),
            points: vec![[1.0, 1.0], [10.0, 12.0], [35.0, 25.0]],
            ..Curve::default()
        }),
        references: vec![
            Curve {
                name: "Pontryagin".into(),
                points: (0..=200)
                    .map(|k| {
                        let s = k as f64 / 200.0;
                        [1.0 + 34.0 * s, 1.0 + 24.0 * s * s]
                    })
                    .collect(),
                ..Curve::default()
            },
            Curve {
                name: "QP".into(),
                points: (0..=10)
                    .map(|k| [1.0 + 3.4 * k as f64, 1.0 + 2.4 * k as f64])
                    .collect(),
                markers: true,
                color: Some([0, 128, 0]),
                ..Curve::default()
            },
        ],
        ..PhasePlot::default()
    }
}

#[test]
fn phase_portrait_has_title_labels_and_legend() {
    let svg = phase_portrait(&full_phase(grid_edges(50))).expect("renders");
    let els = check(&svg);
    assert_texts(
        &els,
        &[
            "Phase portrait",
            "position",
            "velocity",
            "best tree path",
            "Pontryagin",
            "QP",
            "start",
            "goal",
            "state box",
            "tree edges (50)",
        ],
    );
    // QP markers: one filled circle per knot in its colour (plus the legend's).
    let qp_markers = by_tag(&els, "circle")
        .into_iter()
        .filter(|e| e.attr("fill") == Some("#008000"))
        .count();
    assert_eq!(qp_markers, 11 + 1);
    // The dense Pontryagin curve is one polyline with all its points.
    assert!(
        data_polylines(&els, &["2"])
            .iter()
            .any(|e| e.points().len() == 201)
    );
}

#[test]
fn tree_edges_scale_with_input() {
    for n in [1, 10, 1000] {
        let svg = phase_portrait(&full_phase(grid_edges(n))).expect("renders");
        let els = check(&svg);
        assert_eq!(tree_segments(&els), n, "edges drawn for {n}");
    }
    // Edges on the same pixels are drawn once; non-finite ones not at all.
    let mut edges = grid_edges(10);
    edges.extend(grid_edges(10));
    edges.push([[f64::NAN, 1.0], [2.0, 2.0]]);
    let els = check(&phase_portrait(&full_phase(edges)).expect("renders"));
    assert_eq!(tree_segments(&els), 10);
}

/// A deterministic stand-in for a tree's edges: short random steps in the box.
fn random_edges(n: usize) -> Vec<[[f64; 2]; 2]> {
    let mut s: u64 = 42;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (x, y) = (next() * 40.0, next() * 30.0);
            [[x, y], [x + next() - 0.5, y + next() - 0.5]]
        })
        .collect()
}

#[test]
fn ten_thousand_edges_stay_small_and_fast() {
    let plot = full_phase(random_edges(10_000));
    let t = std::time::Instant::now();
    let svg = phase_portrait(&plot).expect("renders");
    let elapsed = t.elapsed();
    let els = check(&svg);
    let drawn = tree_segments(&els);
    eprintln!(
        "10^4 edges: {} bytes, {drawn} segments drawn, {:?}",
        svg.len(),
        elapsed
    );
    assert!(drawn > 9_000, "only {drawn} of 10^4 edges drawn");
    assert!(svg.len() < 250_000, "SVG is {} bytes", svg.len());
    assert!(elapsed.as_secs_f64() < 5.0, "took {elapsed:?}");
    // One element per 4096 segments, not one per edge.
    let paths = by_tag(&els, "path").len();
    assert!(paths <= 3, "{paths} path elements");
}

#[test]
fn phase_portrait_degenerate_inputs() {
    // No tree path, no edges, no references: still a plot.
    let bare = PhasePlot {
        state_box: Some(Bounds::new(-1.0, 1.0, -1.0, 1.0)),
        ..PhasePlot::default()
    };
    let els = check(&phase_portrait(&bare).expect("box only"));
    assert_eq!(tree_segments(&els), 0);
    assert!(has_text(&els, "x1") && has_text(&els, "x2"));

    // A zero-width box.
    let flat = PhasePlot {
        state_box: Some(Bounds::new(1.0, 1.0, -1.0, 1.0)),
        start: Some([1.0, 0.0]),
        ..PhasePlot::default()
    };
    check(&phase_portrait(&flat).expect("zero-width box"));

    // A single point.
    let point = PhasePlot {
        start: Some([3.0, 3.0]),
        ..PhasePlot::default()
    };
    check(&phase_portrait(&point).expect("single point"));

    // NaN everywhere in the data, finite box: drawn without the NaNs.
    let mut nan = full_phase(vec![[[f64::NAN, 0.0], [1.0, 1.0]]]);
    nan.start = Some([f64::NAN, 0.0]);
    if let Some(c) = nan.best_path.as_mut() {
        c.points.insert(1, [f64::NAN, f64::INFINITY]);
    }
    nan.references[0].points = vec![[f64::NAN, f64::NAN]; 5];
    check(&phase_portrait(&nan).expect("NaN data"));

    // Nothing finite at all.
    let nothing = PhasePlot {
        start: Some([f64::NAN, 1.0]),
        edges: vec![[[f64::NAN, 0.0], [0.0, f64::INFINITY]]],
        ..PhasePlot::default()
    };
    assert!(matches!(
        phase_portrait(&nothing),
        Err(PlotError::NoData(_))
    ));
    assert!(matches!(
        phase_portrait(&PhasePlot::default()),
        Err(PlotError::NoData(_))
    ));

    // Invalid box, goal, size.
    let bad_box = PhasePlot {
        state_box: Some(Bounds::new(1.0, 0.0, 0.0, 1.0)),
        ..PhasePlot::default()
    };
    assert!(matches!(
        phase_portrait(&bad_box),
        Err(PlotError::InvalidInput(_))
    ));
    let inf_box = PhasePlot {
        state_box: Some(Bounds::new(0.0, f64::INFINITY, 0.0, 1.0)),
        ..PhasePlot::default()
    };
    assert!(matches!(
        phase_portrait(&inf_box),
        Err(PlotError::InvalidInput(_))
    ));
    let bad_goal = PhasePlot {
        goal: Some(Goal {
            center: [0.0, 0.0],
            radius: f64::NAN,
        }),
        ..full_phase(vec![])
    };
    assert!(matches!(
        phase_portrait(&bad_goal),
        Err(PlotError::InvalidInput(_))
    ));
    let tiny = PhasePlot {
        size: (10, 10),
        ..full_phase(vec![])
    };
    assert!(matches!(
        phase_portrait(&tiny),
        Err(PlotError::InvalidInput(_))
    ));
}

#[test]
fn phase_view_clips_what_lies_outside() {
    let mut plot = full_phase(random_edges(2_000));
    plot.view = Some(Bounds::new(0.0, 10.0, 0.0, 10.0));
    let svg = phase_portrait(&plot).expect("renders");
    let els = check(&svg);
    let drawn = tree_segments(&els);
    assert!(
        drawn > 0 && drawn < 1_000,
        "{drawn} edges drawn in a 1/12 view"
    );
}

#[test]
fn titles_are_escaped() {
    let mut plot = full_phase(vec![]);
    plot.title = "J < 3 & \"best\"".into();
    let svg = phase_portrait(&plot).expect("renders");
    assert!(svg.contains("J &lt; 3 &amp; &quot;best&quot;"));
    let els = check(&svg);
    assert!(has_text(&els, "J < 3 & \"best\""));
}

/// A phase plane of [0, 10]^2 whose best path runs corner to corner (so its pixels give the
/// data-to-pixel mapping), a tree edge, and `obstacles`.
fn obstacle_phase(obstacles: Vec<Obstacle>) -> PhasePlot {
    let square = Bounds::new(0.0, 10.0, 0.0, 10.0);
    PhasePlot {
        state_box: Some(square),
        view: Some(square),
        edges: vec![[[1.0, 1.0], [4.0, 4.0]]],
        best_path: Some(Curve {
            name: "best".into(),
            points: vec![[0.0, 0.0], [5.0, 7.0], [10.0, 10.0]],
            ..Curve::default()
        }),
        obstacles,
        ..PhasePlot::default()
    }
}

#[test]
fn obstacles_are_grey_polygons_under_the_tree_with_their_names() {
    let wall = Obstacle {
        name: "wall <1>".into(),
        outline: vec![[2.0, 3.0], [6.0, 3.0], [6.0, 5.0], [2.0, 5.0], [2.0, 3.0]],
    };
    // Half outside the view on the right: clipped at x = 10.
    let ledge = Obstacle {
        name: "ledge".into(),
        outline: vec![[8.0, 8.0], [12.0, 8.0], [12.0, 9.0], [8.0, 9.0]],
    };
    let svg = phase_portrait(&obstacle_phase(vec![wall, ledge])).expect("renders");
    let els = check(&svg);
    // The pixel mapping from the best path (stroke 4): (0, 0) and (10, 10) are its ends.
    let best = data_polylines(&els, &["4"]);
    assert_eq!(best.len(), 1);
    let pts = best[0].points();
    let ((x0, y0), (x1, y1)) = (pts[0], pts[2]);
    let px = |p: [f64; 2]| (x0 + p[0] / 10.0 * (x1 - x0), y0 + p[1] / 10.0 * (y1 - y0));
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() <= 1.0 && (a.1 - b.1).abs() <= 1.0;

    let polygons: Vec<&Element> = by_tag(&els, "polygon")
        .into_iter()
        .filter(|e| e.attr("class") == Some("obstacle"))
        .collect();
    assert_eq!(polygons.len(), 2);
    let wall_px = polygons[0].points();
    let want = [[2.0, 3.0], [6.0, 3.0], [6.0, 5.0], [2.0, 5.0]];
    assert_eq!(
        wall_px.len(),
        want.len(),
        "closing point dropped: {wall_px:?}"
    );
    for (got, w) in wall_px.iter().zip(want) {
        assert!(near(*got, px(w)), "{got:?} for {w:?} (at {:?})", px(w));
    }
    assert_eq!(polygons[0].attr("data-name"), Some("wall <1>"));
    assert_eq!(polygons[0].attr("fill"), Some("#D9D9D9"));
    let ledge_px = polygons[1].points();
    assert_eq!(ledge_px.len(), 4, "{ledge_px:?}");
    for w in [[8.0, 8.0], [10.0, 8.0], [10.0, 9.0], [8.0, 9.0]] {
        assert!(
            ledge_px.iter().any(|p| near(*p, px(w))),
            "{w:?} missing from {ledge_px:?}"
        );
    }

    // The names at the centres, escaped in the text.
    assert!(svg.contains(">wall &lt;1&gt;</text>"));
    let names: Vec<&Element> = by_tag(&els, "text")
        .into_iter()
        .filter(|e| e.attr("class") == Some("obstacle-name"))
        .collect();
    assert_eq!(names.len(), 2);
    assert_eq!(names[0].text, "wall <1>");
    let at = (names[0].num("x").expect("x"), names[0].num("y").expect("y"));
    assert!(near(at, px([4.0, 4.0])), "{at:?}");
    assert_eq!(names[1].text, "ledge");
    assert_texts(&els, &["obstacles"]);

    // Drawing order: obstacles, tree, names, best path.
    let index = |f: &dyn Fn(&Element) -> bool| els.iter().position(f).expect("element present");
    let polygon = index(&|e| e.attr("class") == Some("obstacle"));
    let tree = index(&|e| e.attr("class") == Some("tree-edges"));
    let name = index(&|e| e.attr("class") == Some("obstacle-name"));
    let path = index(&|e| e.tag == "polyline" && e.attr("stroke-width") == Some("4"));
    assert!(
        polygon < tree && tree < name && name < path,
        "{polygon} {tree} {name} {path}"
    );
}

#[test]
fn obstacles_outside_the_view_or_degenerate_draw_nothing_and_none_add_nothing() {
    let plain = phase_portrait(&obstacle_phase(Vec::new())).expect("renders");
    assert!(
        !plain.contains("obstacle"),
        "an obstacle-free figure mentions obstacles"
    );
    let away = phase_portrait(&obstacle_phase(vec![
        Obstacle {
            name: "away".into(),
            outline: vec![[20.0, 20.0], [21.0, 20.0], [21.0, 21.0]],
        },
        Obstacle {
            name: "flat".into(),
            outline: vec![[1.0, 1.0], [2.0, 1.0], [f64::NAN, 3.0]],
        },
    ]))
    .expect("renders");
    let els = check(&away);
    assert!(
        !by_tag(&els, "polygon")
            .iter()
            .any(|e| e.attr("class") == Some("obstacle"))
    );
    assert!(!away.contains("obstacle-name"));
}

fn steps(name: &str, n: usize) -> ControlSeries {
    ControlSeries {
        name: name.into(),
        times: (0..=n).map(|k| k as f64 * 0.1).collect(),
        values: (0..n).map(|k| (k as f64 * 0.7).sin()).collect(),
        shape: ControlShape::Steps,
        ..ControlSeries::default()
    }
}

fn smooth(name: &str, n: usize) -> ControlSeries {
    let times: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
    ControlSeries {
        name: name.into(),
        values: times.iter().map(|t| (3.0 * t).cos()).collect(),
        times,
        shape: ControlShape::Smooth,
        ..ControlSeries::default()
    }
}

#[test]
fn controls_plot_draws_steps_curves_and_bounds() {
    let plot = ControlsPlot {
        title: "Controls".into(),
        series: vec![steps("tree", 20), smooth("Pontryagin", 200), steps("QP", 8)],
        bounds: Some([-1.0, 1.0]),
        ..ControlsPlot::default()
    };
    let els = check(&controls_plot(&plot).expect("renders"));
    assert_texts(
        &els,
        &[
            "Controls",
            "t [s]",
            "u",
            "tree",
            "Pontryagin",
            "QP",
            "control bounds",
        ],
    );
    let lines = data_polylines(&els, &["2", "3"]);
    let lens: Vec<usize> = lines.iter().map(|e| e.points().len()).collect();
    // Steps: two points per value; the smooth curve: one per sample.
    assert_eq!(lens, vec![40, 200, 16], "{lens:?}");
    // The bounds: dashed, so several short segments in the bound colour.
    let dashes = by_tag(&els, "polyline")
        .into_iter()
        .filter(|e| e.attr("stroke") == Some("#505050"))
        .count();
    assert!(dashes > 10, "{dashes} dash segments");
}

#[test]
fn controls_plot_degenerate_inputs() {
    // A NaN value breaks a step series in two.
    let mut s = steps("tree", 10);
    s.values[4] = f64::NAN;
    let plot = ControlsPlot {
        series: vec![s],
        bounds: Some([f64::NEG_INFINITY, f64::INFINITY]),
        ..ControlsPlot::default()
    };
    let els = check(&controls_plot(&plot).expect("renders"));
    let lens: Vec<usize> = data_polylines(&els, &["3"])
        .iter()
        .map(|e| e.points().len())
        .collect();
    assert_eq!(lens, vec![8, 10]);
    assert!(!has_text(&els, "control bounds"), "infinite bounds drawn");

    // A constant control over one instant: zero-width ranges.
    let flat = ControlsPlot {
        series: vec![ControlSeries {
            name: "u".into(),
            times: vec![1.0, 1.0],
            values: vec![0.5],
            ..ControlSeries::default()
        }],
        ..ControlsPlot::default()
    };
    check(&controls_plot(&flat).expect("degenerate ranges"));

    // Nothing to draw.
    assert!(matches!(
        controls_plot(&ControlsPlot::default()),
        Err(PlotError::NoData(_))
    ));
    let all_nan = ControlsPlot {
        series: vec![ControlSeries {
            values: vec![f64::NAN; 3],
            times: vec![0.0, 1.0, 2.0, 3.0],
            ..ControlSeries::default()
        }],
        ..ControlsPlot::default()
    };
    assert!(matches!(controls_plot(&all_nan), Err(PlotError::NoData(_))));

    // Lengths that do not fit the shape.
    let mut bad = steps("tree", 5);
    bad.times.pop();
    let plot = ControlsPlot {
        series: vec![bad],
        ..ControlsPlot::default()
    };
    assert!(matches!(
        controls_plot(&plot),
        Err(PlotError::InvalidInput(_))
    ));
    let plot = ControlsPlot {
        series: vec![steps("tree", 5)],
        bounds: Some([1.0, -1.0]),
        ..ControlsPlot::default()
    };
    assert!(matches!(
        controls_plot(&plot),
        Err(PlotError::InvalidInput(_))
    ));
}

/// Dots of one group: filled circles in its colour (the legend's dot uses group 0's).
fn dots(els: &[Element], color: &str) -> usize {
    by_tag(els, "circle")
        .into_iter()
        .filter(|e| e.attr("fill") == Some(color))
        .count()
}

#[test]
fn ratio_distribution_marks_median_and_one() {
    let plot = RatioPlot {
        title: "Gap ratios".into(),
        groups: vec![
            RatioGroup {
                name: "p=0.5".into(),
                ratios: vec![1.0, 1.5, 2.0, 1.25, 1.75],
                color: Some([200, 0, 0]),
                ..RatioGroup::default()
            },
            RatioGroup {
                name: "discrete".into(),
                ratios: vec![1.1, f64::NAN, 1.3, f64::INFINITY, 1.2],
                color: Some([0, 0, 200]),
                ..RatioGroup::default()
            },
        ],
        ..RatioPlot::default()
    };
    let els = check(&ratio_distribution(&plot).expect("renders"));
    assert_texts(
        &els,
        &[
            "Gap ratios",
            "J_tree / J*",
            "p=0.5",
            "discrete",
            "n = 5",
            "n = 3 (2 dropped)",
            "median 1.5",
            "median 1.2",
            "ratio 1 (J_tree = J*)",
        ],
    );
    assert_eq!(dots(&els, "#C80000"), 5 + 1);
    assert_eq!(dots(&els, "#0000C8"), 3);
    // The line at 1 is vertical: dashes with a common x, left of the medians' marks
    // (the legend's sample dashes are horizontal).
    let vertical_dashes: Vec<f64> = by_tag(&els, "polyline")
        .into_iter()
        .filter(|e| e.attr("stroke") == Some("#1E1E1E") && e.attr("stroke-width") == Some("1"))
        .map(|e| e.points())
        .filter(|p| p.len() == 2 && p[0].0 == p[1].0)
        .map(|p| p[0].0)
        .collect();
    assert!(vertical_dashes.len() > 4, "{vertical_dashes:?}");
    assert!(
        vertical_dashes
            .iter()
            .all(|x| (x - vertical_dashes[0]).abs() < 0.5)
    );
    let median_x: Vec<f64> = by_tag(&els, "polyline")
        .into_iter()
        .filter(|e| e.attr("stroke") == Some("#1E1E1E") && e.attr("stroke-width") == Some("3"))
        .map(|e| e.points())
        .filter(|p| p.len() == 2 && p[0].0 == p[1].0)
        .map(|p| p[0].0)
        .collect();
    assert_eq!(median_x.len(), 2, "{median_x:?}");
    assert!(median_x.iter().all(|x| *x > vertical_dashes[0]));
}

#[test]
fn ratio_distribution_degenerate_inputs() {
    // Log axis: non-positive ratios dropped; an empty group says so.
    let plot = RatioPlot {
        groups: vec![
            RatioGroup {
                name: "a".into(),
                ratios: vec![0.0, -1.0, 2.0, 20.0],
                color: None,
                ..RatioGroup::default()
            },
            RatioGroup {
                name: "empty".into(),
                ratios: vec![],
                color: None,
                ..RatioGroup::default()
            },
        ],
        log_x: true,
        ..RatioPlot::default()
    };
    let els = check(&ratio_distribution(&plot).expect("renders"));
    assert_texts(&els, &["n = 2 (2 dropped)", "no data"]);

    // All ratios equal to 1: a zero-width range.
    let plot = RatioPlot {
        groups: vec![RatioGroup {
            name: "exact".into(),
            ratios: vec![1.0; 10],
            color: None,
            ..RatioGroup::default()
        }],
        ..RatioPlot::default()
    };
    let els = check(&ratio_distribution(&plot).expect("renders"));
    assert!(has_text(&els, "median 1"));

    assert!(matches!(
        ratio_distribution(&RatioPlot::default()),
        Err(PlotError::NoData(_))
    ));
    let plot = RatioPlot {
        groups: vec![RatioGroup::default()],
        size: Some((5, 5)),
        ..RatioPlot::default()
    };
    assert!(matches!(
        ratio_distribution(&plot),
        Err(PlotError::InvalidInput(_))
    ));
}

fn anytime_series(name: &str, first: usize) -> AnytimeSeries {
    let iterations: Vec<f64> = (0..30).map(|k| 10f64.powf(1.0 + k as f64 / 10.0)).collect();
    let median: Vec<f64> = iterations
        .iter()
        .enumerate()
        .map(|(k, it)| {
            if k < first {
                f64::NAN
            } else {
                3.0 + 10.0 / it.sqrt()
            }
        })
        .collect();
    AnytimeSeries {
        name: name.into(),
        lower: median.iter().map(|m| m - 0.2).collect(),
        upper: median.iter().map(|m| m + 0.3).collect(),
        iterations,
        median,
        color: None,
        planner: Some(name.into()),
    }
}

#[test]
fn anytime_curves_draw_bands_and_medians() {
    let plot = AnytimePlot {
        title: "Anytime".into(),
        series: vec![anytime_series("a", 0), anytime_series("b", 5)],
        references: vec![("J*".into(), 3.0)],
        ..AnytimePlot::default()
    };
    let els = check(&anytime_curves(&plot).expect("renders"));
    assert_texts(
        &els,
        &[
            "Anytime",
            "iterations",
            "best cost J",
            "a",
            "shaded: band",
            "J*",
        ],
    );
    // Powers of ten on the log axis.
    assert!(has_text(&els, "10²"), "{:?}", texts(&els));
    assert_eq!(by_tag(&els, "polygon").len(), 2);
    let lens: Vec<usize> = data_polylines(&els, &["2"])
        .iter()
        .map(|e| e.points().len())
        .collect();
    assert_eq!(lens, vec![30, 25]);
}

#[test]
fn anytime_curves_degenerate_inputs() {
    // A gap in the band splits it; log y drops non-positive costs; no band at all is fine.
    let mut s = anytime_series("a", 0);
    s.lower[10] = f64::NAN;
    s.median[20] = -1.0;
    let mut t = anytime_series("no band", 0);
    t.lower.clear();
    t.upper.clear();
    let plot = AnytimePlot {
        series: vec![s, t],
        log_y: true,
        references: vec![("J* (negative, not drawn)".into(), -3.0)],
        ..AnytimePlot::default()
    };
    let els = check(&anytime_curves(&plot).expect("renders"));
    assert_eq!(by_tag(&els, "polygon").len(), 2);
    assert!(!has_text(&els, "J* (negative, not drawn)"));

    // A single point: zero-width ranges.
    let one = AnytimePlot {
        series: vec![AnytimeSeries {
            name: "one".into(),
            iterations: vec![100.0],
            median: vec![2.0],
            ..AnytimeSeries::default()
        }],
        ..AnytimePlot::default()
    };
    check(&anytime_curves(&one).expect("renders"));

    assert!(matches!(
        anytime_curves(&AnytimePlot::default()),
        Err(PlotError::NoData(_))
    ));
    let nan = AnytimePlot {
        series: vec![AnytimeSeries {
            name: "nan".into(),
            iterations: vec![0.0, 10.0],
            median: vec![1.0, f64::NAN],
            ..AnytimeSeries::default()
        }],
        ..AnytimePlot::default()
    };
    assert!(matches!(anytime_curves(&nan), Err(PlotError::NoData(_))));
    let mut bad = anytime_series("bad", 0);
    bad.upper.pop();
    let plot = AnytimePlot {
        series: vec![bad],
        ..AnytimePlot::default()
    };
    assert!(matches!(
        anytime_curves(&plot),
        Err(PlotError::InvalidInput(_))
    ));
}

#[test]
fn extreme_finite_values_do_not_break_the_layout() {
    for (a, b) in [
        (-f64::MAX, f64::MAX),
        (1e-300, 2e-300),
        (1e300, 1e300),
        (-0.0, 0.0),
    ] {
        let phase = PhasePlot {
            start: Some([a, b]),
            best_path: Some(Curve {
                name: "p".into(),
                points: vec![[a, a], [b, b]],
                ..Curve::default()
            }),
            edges: vec![[[a, b], [b, a]]],
            ..PhasePlot::default()
        };
        check(&phase_portrait(&phase).expect("phase"));
        let controls = ControlsPlot {
            series: vec![ControlSeries {
                name: "u".into(),
                times: vec![a, b],
                values: vec![b],
                ..ControlSeries::default()
            }],
            bounds: Some([a, b]),
            ..ControlsPlot::default()
        };
        check(&controls_plot(&controls).expect("controls"));
        for log_x in [false, true] {
            let ratios = RatioPlot {
                groups: vec![RatioGroup {
                    name: "r".into(),
                    ratios: vec![a, b],
                    color: None,
                    ..RatioGroup::default()
                }],
                log_x,
                ..RatioPlot::default()
            };
            check(&ratio_distribution(&ratios).expect("ratios"));
        }
        let any = AnytimePlot {
            series: vec![AnytimeSeries {
                name: "s".into(),
                iterations: vec![a.abs().max(1.0), b.abs().max(2.0)],
                median: vec![a, b],
                lower: vec![a, a],
                upper: vec![b, b],
                color: None,
                planner: None,
            }],
            log_x: false,
            ..AnytimePlot::default()
        };
        check(&anytime_curves(&any).expect("anytime"));
    }
}
