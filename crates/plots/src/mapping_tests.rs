//! Coordinate mapping: known data points land on known pixels. The plotting area's pixels
//! come from plotters' layout, independent of this crate's axis mapping, so a flipped,
//! swapped or shifted axis fails here.

use crate::svgcheck::{Element, by_tag, parse};
use crate::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1.0
}

/// The polyline with the given stroke width and the most points (legend swatches have two).
fn widest_polyline<'a>(els: &'a [Element], width: &str) -> &'a Element {
    by_tag(els, "polyline")
        .into_iter()
        .filter(|e| e.attr("stroke-width") == Some(width))
        .max_by_key(|e| e.points().len())
        .expect("a polyline with that width")
}

#[test]
fn phase_box_corners_are_plot_corners() {
    let bx = Bounds::new(0.0, 2.0, -1.0, 1.0);
    let plot = PhasePlot {
        state_box: Some(bx),
        view: Some(bx),
        start: Some([0.0, -1.0]),
        best_path: Some(Curve {
            name: "best".into(),
            points: vec![[0.0, -1.0], [1.0, 0.5], [2.0, 1.0]],
            ..Curve::default()
        }),
        edges: vec![[[0.0, 1.0], [2.0, -1.0]]],
        ..PhasePlot::default()
    };
    let r = phase::render(&plot).expect("renders");
    let (left, top, right, bottom) = r.plot_area;
    let (left, top, right, bottom) = (left as f64, top as f64, right as f64, bottom as f64);
    let els = parse(&r.svg).expect("well formed");

    // The best path (stroke 4) runs from the bottom-left to the top-right corner.
    let pts = widest_polyline(&els, "4").points();
    assert_eq!(pts.len(), 3);
    let (x0, y0) = pts[0];
    let (x2, y2) = pts[2];
    assert!(
        close(x0, left) && close(y0, bottom),
        "{:?} vs ({left},{bottom})",
        pts[0]
    );
    assert!(
        close(x2, right) && close(y2, top),
        "{:?} vs ({right},{top})",
        pts[2]
    );
    // The middle point: x at half the width, y at three quarters of the height up.
    let (x1, y1) = pts[1];
    assert!(close(x1, (left + right) / 2.0), "{x1}");
    assert!(close(y1, bottom - 0.75 * (bottom - top)), "{y1}");

    // The start marker: the black dot of radius 5 left-most (the legend's is on the right).
    let start = by_tag(&els, "circle")
        .into_iter()
        .filter(|e| e.attr("r") == Some("5") && e.attr("fill") == Some("#000000"))
        .min_by(|a, b| a.num("cx").partial_cmp(&b.num("cx")).expect("numbers"))
        .expect("start marker");
    assert!(close(start.num("cx").expect("cx"), left));
    assert!(close(start.num("cy").expect("cy"), bottom));

    // The single tree edge: top-left to bottom-right.
    let path = by_tag(&els, "path")
        .into_iter()
        .find(|e| e.attr("class") == Some("tree-edges"))
        .expect("tree path");
    let d = path.attr("d").expect("d");
    let nums: Vec<f64> = d
        .split(['M', 'l', ' '])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().expect("number"))
        .collect();
    assert_eq!(nums.len(), 4, "{d}");
    assert!(close(nums[0], left) && close(nums[1], top), "{d}");
    assert!(
        close(nums[0] + nums[2], right) && close(nums[1] + nums[3], bottom),
        "{d}"
    );
}

#[test]
fn controls_points_map_linearly() {
    let plot = ControlsPlot {
        series: vec![ControlSeries {
            name: "u".into(),
            times: vec![0.0, 1.0, 2.0],
            values: vec![-1.0, 1.0],
            shape: ControlShape::Steps,
            ..ControlSeries::default()
        }],
        ..ControlsPlot::default()
    };
    let r = controls::render(&plot).expect("renders");
    let (left, top, right, bottom) = r.plot_area;
    let (vx0, vx1, vy0, vy1) = r.view;
    let px = |t: f64| left as f64 + (t - vx0) / (vx1 - vx0) * (right - left) as f64;
    let py = |u: f64| bottom as f64 - (u - vy0) / (vy1 - vy0) * (bottom - top) as f64;
    let els = parse(&r.svg).expect("well formed");
    let pts = widest_polyline(&els, "3").points();
    // Steps: (0,-1) (1,-1) (1,1) (2,1).
    let want = [(0.0, -1.0), (1.0, -1.0), (1.0, 1.0), (2.0, 1.0)];
    assert_eq!(pts.len(), want.len(), "{pts:?}");
    for ((x, y), (t, u)) in pts.iter().zip(want) {
        assert!(
            close(*x, px(t)) && close(*y, py(u)),
            "({x},{y}) for ({t},{u})"
        );
    }
}

#[test]
fn log_axis_maps_decades_evenly() {
    let plot = AnytimePlot {
        series: vec![AnytimeSeries {
            name: "a".into(),
            iterations: vec![1.0, 10.0, 100.0],
            median: vec![3.0, 2.0, 1.0],
            ..AnytimeSeries::default()
        }],
        ..AnytimePlot::default()
    };
    let r = anytime::render(&plot).expect("renders");
    let els = parse(&r.svg).expect("well formed");
    let pts = widest_polyline(&els, "2").points();
    assert_eq!(pts.len(), 3);
    // Equal steps in log10(iterations) and in cost: equally spaced pixels.
    let dx1 = pts[1].0 - pts[0].0;
    let dx2 = pts[2].0 - pts[1].0;
    assert!(dx1 > 50.0 && close(dx1, dx2), "{pts:?}");
    let (left, _, right, _) = r.plot_area;
    let (vx0, vx1, _, _) = r.view;
    let want_x0 = left as f64
        + (1f64.log10() - vx0.log10()) / (vx1.log10() - vx0.log10()) * (right - left) as f64;
    assert!(close(pts[0].0, want_x0), "{} vs {want_x0}", pts[0].0);
}
