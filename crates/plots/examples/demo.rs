//! Renders the four figures with synthetic data to /tmp/plots-demo/*.svg.
//!
//! `cargo run -p plots --example demo [OUT_DIR]`, then look at them, e.g. after
//! `rsvg-convert -o phase.png phase.svg`.

use plots::{
    AnytimePlot, AnytimeSeries, Bounds, ControlSeries, ControlShape, ControlsPlot, Curve, Goal,
    PhasePlot, RatioGroup, RatioPlot, anytime_curves, controls_plot, phase_portrait,
    ratio_distribution,
};
use std::error::Error;
use std::path::PathBuf;

/// A small deterministic generator (SplitMix64), so the example needs no dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// One explicit Euler step of the damped oscillator x1' = x2, x2' = -x1 + u.
fn step(x: [f64; 2], u: f64, dt: f64) -> [f64; 2] {
    [x[0] + dt * x[1], x[1] + dt * (-x[0] + u)]
}

/// A sampled-control RRT in miniature: pick a random target, extend its nearest node with
/// the best of a few sampled controls. Returns nodes (state, parent, control).
fn grow_tree(rng: &mut Rng, n: usize, bx: Bounds) -> Vec<([f64; 2], usize, f64)> {
    let dt = 0.1;
    let mut nodes: Vec<([f64; 2], usize, f64)> = vec![([0.0, 0.0], 0, 0.0)];
    while nodes.len() < n {
        let target = [
            bx.x_min + rng.uniform() * (bx.x_max - bx.x_min),
            bx.y_min + rng.uniform() * (bx.y_max - bx.y_min),
        ];
        let d2 = |p: [f64; 2]| (p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2);
        let (near, _) = nodes
            .iter()
            .enumerate()
            .map(|(i, (p, _, _))| (i, d2(*p)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let mut best: Option<([f64; 2], f64)> = None;
        for _ in 0..4 {
            let u = -1.0 + 2.0 * rng.uniform();
            let x = step(nodes[near].0, u, dt);
            if best.is_none_or(|(b, _)| d2(x) < d2(b)) {
                best = Some((x, u));
            }
        }
        if let Some((x, u)) = best
            && x[0] >= bx.x_min
            && x[0] <= bx.x_max
            && x[1] >= bx.y_min
            && x[1] <= bx.y_max
        {
            nodes.push((x, near, u));
        }
    }
    nodes
}

fn main() -> Result<(), Box<dyn Error>> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/plots-demo"));
    std::fs::create_dir_all(&out)?;
    let mut rng = Rng(7);

    // --- Phase portrait -------------------------------------------------------------
    let bx = Bounds::new(-1.5, 1.5, -1.5, 1.5);
    let goal = Goal {
        center: [1.0, 1.0],
        radius: 0.1,
    };
    let nodes = grow_tree(&mut rng, 10_000, bx);
    let edges: Vec<[[f64; 2]; 2]> = nodes
        .iter()
        .skip(1)
        .map(|(x, parent, _)| [nodes[*parent].0, *x])
        .collect();
    // The best path: the node nearest the goal, back to the root.
    let (mut i, _) = nodes
        .iter()
        .enumerate()
        .map(|(i, (p, _, _))| (i, (p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2)))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let mut path = vec![nodes[i].0];
    let mut path_u = Vec::new();
    while i != 0 {
        path_u.push(nodes[i].2);
        i = nodes[i].1;
        path.push(nodes[i].0);
    }
    path.reverse();
    path_u.reverse();
    // A smooth "Pontryagin" arc and a coarser "QP" polyline from start to goal.
    let pontryagin: Vec<[f64; 2]> = (0..=400)
        .map(|k| {
            let s = k as f64 / 400.0;
            [
                s * s * (3.0 - 2.0 * s),
                s + 0.25 * (std::f64::consts::PI * s).sin(),
            ]
        })
        .collect();
    let qp: Vec<[f64; 2]> = (0..=20)
        .map(|k| {
            let s = k as f64 / 20.0;
            [
                s * s * (3.0 - 2.0 * s) + 0.02 * (7.0 * s).sin(),
                s + 0.22 * (std::f64::consts::PI * s).sin(),
            ]
        })
        .collect();
    let phase = PhasePlot {
        title: "Oscillator: tree, best path and references".to_string(),
        x_label: "x1".to_string(),
        y_label: "x2".to_string(),
        state_box: Some(bx),
        goal: Some(goal),
        start: Some([0.0, 0.0]),
        edges,
        best_path: Some(Curve {
            name: format!("best tree path (J = {:.3})", 3.006),
            points: path,
            ..Curve::default()
        }),
        references: vec![
            Curve {
                name: "Pontryagin".to_string(),
                points: pontryagin,
                ..Curve::default()
            },
            Curve {
                name: "QP (Clarabel)".to_string(),
                points: qp,
                markers: true,
                ..Curve::default()
            },
        ],
        ..PhasePlot::default()
    };
    write(&out, "phase.svg", &phase_portrait(&phase)?)?;
    // A run that found nothing: the tree only, no best path, no references.
    let failed = PhasePlot {
        title: "No path found".to_string(),
        best_path: None,
        references: Vec::new(),
        edges: phase.edges[..300].to_vec(),
        ..phase.clone()
    };
    write(&out, "phase-no-path.svg", &phase_portrait(&failed)?)?;

    // --- Controls -------------------------------------------------------------------
    let dt = 0.1;
    let n = path_u.len();
    let tree_t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    let horizon = n as f64 * dt;
    let pont_t: Vec<f64> = (0..=300).map(|k| horizon * k as f64 / 300.0).collect();
    let pont_u: Vec<f64> = pont_t
        .iter()
        .map(|t| (0.9 * (1.0 - 2.0 * t / horizon)).clamp(-1.0, 1.0) + 0.2 * (3.0 * t).sin())
        .collect();
    let qp_n = 12;
    let qp_t: Vec<f64> = (0..=qp_n)
        .map(|k| horizon * k as f64 / qp_n as f64)
        .collect();
    let qp_u: Vec<f64> = qp_t[..qp_n]
        .iter()
        .map(|t| 0.85 * (1.0 - 2.0 * (t + horizon / 24.0) / horizon) + 0.18 * (3.0 * t).sin())
        .collect();
    let controls = ControlsPlot {
        title: "Controls".to_string(),
        series: vec![
            ControlSeries {
                name: "best tree path".to_string(),
                times: tree_t,
                values: path_u,
                shape: ControlShape::Steps,
                color: None,
                ..ControlSeries::default()
            },
            ControlSeries {
                name: "Pontryagin".to_string(),
                times: pont_t,
                values: pont_u,
                shape: ControlShape::Smooth,
                color: None,
                ..ControlSeries::default()
            },
            ControlSeries {
                name: "QP (Clarabel)".to_string(),
                times: qp_t,
                values: qp_u,
                shape: ControlShape::Steps,
                color: None,
                ..ControlSeries::default()
            },
        ],
        bounds: Some([-1.0, 1.0]),
        ..ControlsPlot::default()
    };
    write(&out, "controls.svg", &controls_plot(&controls)?)?;

    // --- Gap ratios -----------------------------------------------------------------
    let mut group = |name: &str, center: f64, spread: f64, n: usize| RatioGroup {
        name: name.to_string(),
        ratios: (0..n)
            .map(|_| 1.0 + center * (spread * rng.normal()).exp())
            .collect(),
        color: None,
        planner: None,
    };
    let ratios = RatioPlot {
        title: "Gap to the optimum, 60 trials each".to_string(),
        groups: vec![
            group("rrt-control p=0.5", 0.12, 0.6, 60),
            group("rrt-control p=0.1", 0.25, 0.5, 60),
            group("rrt-control discrete", 0.6, 0.4, 60),
        ],
        log_x: true,
        ..RatioPlot::default()
    };
    write(&out, "ratios.svg", &ratio_distribution(&ratios)?)?;
    // Linear axis, a group with failed trials (infinite ratios) and one with none usable.
    let mut with_failures = ratios.groups[0].clone();
    with_failures.name = "with failures".to_string();
    with_failures.ratios.extend([f64::INFINITY; 6]);
    let degenerate = RatioPlot {
        title: "Linear axis, failures and an empty group".to_string(),
        groups: vec![
            with_failures,
            RatioGroup {
                name: "never solved".to_string(),
                ratios: vec![f64::INFINITY; 10],
                color: None,
                ..RatioGroup::default()
            },
        ],
        log_x: false,
        ..RatioPlot::default()
    };
    write(
        &out,
        "ratios-degenerate.svg",
        &ratio_distribution(&degenerate)?,
    )?;

    // --- Anytime curves -------------------------------------------------------------
    let iterations: Vec<f64> = (0..=40).map(|k| 10f64.powf(1.0 + k as f64 * 0.1)).collect();
    let curve = |offset: f64, rate: f64, first: f64| {
        let med: Vec<f64> = iterations
            .iter()
            .map(|&it| {
                if it < first {
                    f64::NAN
                } else {
                    3.0 + offset * (it / first).powf(-rate)
                }
            })
            .collect();
        let lo: Vec<f64> = med.iter().map(|m| 3.0 + (m - 3.0) * 0.6).collect();
        let hi: Vec<f64> = med.iter().map(|m| 3.0 + (m - 3.0) * 1.7).collect();
        (med, lo, hi)
    };
    let (m1, l1, h1) = curve(2.0, 0.35, 40.0);
    let (m2, l2, h2) = curve(3.0, 0.25, 120.0);
    let anytime = AnytimePlot {
        title: "Best cost against iterations (median, 95% band)".to_string(),
        series: vec![
            AnytimeSeries {
                name: "rrt-control p=0.5".to_string(),
                iterations: iterations.clone(),
                median: m1,
                lower: l1,
                upper: h1,
                color: None,
                planner: None,
            },
            AnytimeSeries {
                name: "rrt-control discrete".to_string(),
                iterations,
                median: m2,
                lower: l2,
                upper: h2,
                color: None,
                planner: None,
            },
        ],
        references: vec![("J* (Pontryagin)".to_string(), 3.0)],
        ..AnytimePlot::default()
    };
    write(&out, "anytime.svg", &anytime_curves(&anytime)?)?;
    Ok(())
}

fn write(dir: &std::path::Path, name: &str, svg: &str) -> std::io::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, svg)?;
    println!("{} ({} bytes)", path.display(), svg.len());
    Ok(())
}
