//! `[[obstacles]]` and `[collision]` in a problem file: good tables parse to the expected
//! obstacles (box, disc, the hull of a polygon's vertices), and every bad one is refused
//! with an error naming the file, the key and the reason.

use std::path::{Path, PathBuf};

use ocp::{AnyProblem, Obstacle, Obstacles, Shape, SpecError, SpecErrorKind, limits};

fn oscillator() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems");
    std::fs::read_to_string(dir.join("oscillator.toml")).unwrap()
}

/// The oscillator (states `x1`, `x2`; x0 = (0, 0), goal (1, 1), goal_tol 0.1, box [-2, 2]^2)
/// with `extra` appended.
fn with(extra: &str) -> String {
    format!("{}\n{extra}\n", oscillator())
}

fn file() -> PathBuf {
    PathBuf::from("problems/obstacles_bad.toml")
}

/// The obstacles of an accepted file.
fn obstacles(extra: &str) -> Obstacles {
    let def = ocp::parse_problem(&file(), &with(extra)).unwrap_or_else(|e| panic!("{e}"));
    let AnyProblem::Oscillator(p) = def.problem else {
        panic!("an oscillator")
    };
    p.obstacles
}

fn refused(extra: &str) -> SpecError {
    let e = ocp::parse_problem(&file(), &with(extra)).expect_err("must be refused");
    assert!(
        e.to_string()
            .starts_with("problems/obstacles_bad.toml: key `"),
        "no file and key: {e}"
    );
    e
}

/// Refused at exactly `key`, with a reason containing `reason`.
fn refused_at(extra: &str, key: &str, reason: &str) -> SpecError {
    let e = refused(extra);
    assert_eq!(e.key, key, "{e}");
    assert!(
        e.reason.contains(reason),
        "reason `{}` lacks `{reason}`",
        e.reason
    );
    e
}

const WALL: &str =
    "[[obstacles]]\nname = \"wall\"\naxes = [\"x1\", \"x2\"]\nmin = [-0.1, 0.3]\nmax = [0.4, 0.6]";

#[test]
fn good_tables_parse_to_the_expected_obstacles() {
    let set = obstacles(&format!(
        "{WALL}\n\
         [[obstacles]]\nname = \"disc\"\naxes = [1, 0]\ncenter = [-1.0, 0.5]\nradius = 0.25\n\
         [[obstacles]]\nvertices = [[1, -1], [1.5, -1.5], [1.2, -1.2], [2, -1], [1.5, -0.5]]\n\
         [collision]\nchecks_per_step = 7"
    ));
    assert_eq!(set.len(), 3);
    assert_eq!(set.checks_per_step(), 7);
    let list = set.as_slice();
    assert_eq!(
        list[0],
        Obstacle {
            name: "wall".into(),
            axes: [0, 1],
            shape: Shape::Box {
                min: [-0.1, 0.3],
                max: [0.4, 0.6]
            }
        }
    );
    assert_eq!(
        list[1],
        Obstacle {
            name: "disc".into(),
            axes: [1, 0],
            shape: Shape::Disc {
                center: [-1.0, 0.5],
                radius: 0.25
            }
        }
    );
    // The hull of the vertices, counter-clockwise from the lowest-leftmost, without the
    // interior point (1.2, -1.2); unnamed obstacles are named by their index.
    assert_eq!(list[2].name, "obstacle2");
    assert_eq!(list[2].axes, [0, 1]);
    let Shape::Polygon { vertices, faces } = &list[2].shape else {
        panic!("a polygon: {:?}", list[2].shape)
    };
    assert_eq!(
        vertices,
        &[[1.0, -1.0], [1.5, -1.5], [2.0, -1.0], [1.5, -0.5]]
    );
    assert_eq!(faces.len(), 4);
    assert!(list[2].contains_point([1.5, -1.0]));
    assert!(!list[2].contains_point([1.2, -1.2]), "on the hull's edge");
    // Without [collision] each step is checked at the default number of instants.
    let set = obstacles(WALL);
    assert_eq!(
        set.checks_per_step(),
        ocp::obstacles::DEFAULT_CHECKS_PER_STEP
    );
    // Without [[obstacles]] the free space is the state box.
    assert!(obstacles("").is_empty());
}

#[test]
fn a_box_needs_min_below_max_on_both_axes() {
    let e = refused_at(
        "[[obstacles]]\nmin = [0.5, 0.3]\nmax = [0.4, 0.6]",
        "obstacles[0].min[0]",
        "must be below obstacles[0].max[0]",
    );
    assert_eq!(e.kind, SpecErrorKind::Invalid);
    refused_at(
        "[[obstacles]]\nmin = [-0.1, 0.6]\nmax = [0.4, 0.6]",
        "obstacles[0].min[1]",
        "min 0.6 >= max 0.6",
    );
    refused_at(
        "[[obstacles]]\nmin = [-0.1]\nmax = [0.4, 0.6]",
        "obstacles[0].min",
        "must have 2 entries",
    );
}

#[test]
fn a_disc_needs_a_positive_finite_radius() {
    for r in ["0.0", "-0.5", "-0.0"] {
        refused_at(
            &format!("[[obstacles]]\ncenter = [1.0, -1.0]\nradius = {r}"),
            "obstacles[0].radius",
            "must be > 0",
        );
    }
    refused_at(
        "[[obstacles]]\ncenter = [1.0, -1.0]\nradius = nan",
        "obstacles[0].radius",
        "finite",
    );
    refused_at(
        "[[obstacles]]\ncenter = [1.0, -1.0]\nradius = 1e300",
        "obstacles[0].radius",
        "MAX_STATE_MAGNITUDE",
    );
    refused_at(
        "[[obstacles]]\ncenter = [nan, -1.0]\nradius = 0.1",
        "obstacles[0].center[0]",
        "finite",
    );
}

#[test]
fn a_polygon_needs_three_vertices_that_are_not_collinear() {
    refused_at(
        "[[obstacles]]\nvertices = [[1.0, 1.5], [1.5, 1.5]]",
        "obstacles[0].vertices",
        "at least three vertices (got 2)",
    );
    refused_at(
        "[[obstacles]]\nvertices = []",
        "obstacles[0].vertices",
        "at least three vertices (got 0)",
    );
    // Three points on y = 3x - 0.6 (in floating point their cross product is 1.4e-17, not 0),
    // four on a line through repeated points, three copies of one point.
    for v in [
        "[[1.1, 2.7], [1.2, 3.0], [1.3, 3.3]]",
        "[[-1.0, -1.0], [-1.5, -1.5], [-1.0, -1.0], [-1.8, -1.8]]",
        "[[1.5, -1.5], [1.5, -1.5], [1.5, -1.5]]",
    ] {
        refused_at(
            &format!("[[obstacles]]\nvertices = {v}"),
            "obstacles[0].vertices",
            "collinear",
        );
    }
    refused_at(
        "[[obstacles]]\nvertices = [[1.0, 1.5], [1.5, 1.5, 0.0], [1.2, 1.8]]",
        "obstacles[0].vertices[1]",
        "must have 2 entries",
    );
    refused_at(
        "[[obstacles]]\nvertices = [[1.0, 1.5], [1.5, inf], [1.2, 1.8]]",
        "obstacles[0].vertices[1][1]",
        "finite",
    );
    let many = vec!["[1.5, 1.5]"; limits::MAX_POLYGON_VERTICES + 1].join(", ");
    refused_at(
        &format!("[[obstacles]]\nvertices = [{many}]"),
        "obstacles[0].vertices",
        "MAX_POLYGON_VERTICES",
    );
    // A thin but real triangle is a polygon.
    let set = obstacles("[[obstacles]]\nvertices = [[1.0, 1.5], [1.9, 1.5], [1.0, 1.501]]");
    assert!(matches!(set.as_slice()[0].shape, Shape::Polygon { .. }));
}

#[test]
fn an_axis_must_be_a_state() {
    let e = refused_at(
        "[[obstacles]]\naxes = [\"x1\", \"v\"]\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]",
        "obstacles[0].axes[1]",
        "`v` is not a state",
    );
    assert!(e.reason.contains("`x1`, `x2`"), "{e}");
    for (i, why) in [("2", "2 is not a state index (0..2)"), ("-1", "-1 is not")] {
        refused_at(
            &format!("[[obstacles]]\naxes = [{i}, 1]\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]"),
            "obstacles[0].axes[0]",
            why,
        );
    }
    refused_at(
        "[[obstacles]]\naxes = [\"x1\"]\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]",
        "obstacles[0].axes",
        "must name two states (got 1)",
    );
    let e = refused("[[obstacles]]\naxes = [0, 1.5]\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]");
    assert_eq!(e.key, "obstacles[0].axes[1]", "{e}");
}

#[test]
fn an_axis_cannot_be_used_twice() {
    for axes in ["[\"x2\", \"x2\"]", "[\"x1\", 0]", "[1, 1]"] {
        refused_at(
            &format!("[[obstacles]]\naxes = {axes}\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]"),
            "obstacles[0].axes[1]",
            "must differ from axes[0]",
        );
    }
}

#[test]
fn the_start_must_not_lie_inside_an_obstacle() {
    let e = refused_at(
        &format!("{WALL}\n[[obstacles]]\nname = \"round\"\ncenter = [0.1, -0.1]\nradius = 0.2"),
        "obstacles[1]",
        "the start problem.x0 lies inside obstacle `round`",
    );
    assert!(e.reason.contains("(0, 0)"), "{e}");
    refused_at(
        "[[obstacles]]\nvertices = [[-1, -1], [1, -1], [0, 1]]",
        "obstacles[0]",
        "problem.x0",
    );
    // On the boundary is free (obstacles are open).
    obstacles("[[obstacles]]\nmin = [0.0, -1.0]\nmax = [1.0, 1.0]");
    obstacles("[[obstacles]]\ncenter = [0.5, 0.0]\nradius = 0.5");
}

#[test]
fn the_whole_goal_ball_must_not_lie_inside_an_obstacle() {
    // The goal ball: centre (1, 1), radius 0.1.
    for shape in [
        "min = [0.8, 0.8]\nmax = [1.2, 1.2]",
        "center = [1.05, 1.0]\nradius = 0.2",
        "vertices = [[0.5, 0.5], [1.5, 0.5], [1.0, 1.6]]",
    ] {
        refused_at(
            &format!("[[obstacles]]\nname = \"lid\"\n{shape}"),
            "obstacles[0]",
            "the whole goal ball",
        );
    }
    // Partly inside (the centre too) is accepted: the rest of the ball can be reached.
    for shape in [
        "min = [0.95, 0.8]\nmax = [1.2, 1.2]",
        "center = [1.1, 1.0]\nradius = 0.2",
        "min = [0.8, 0.8]\nmax = [1.2, 1.0999]",
    ] {
        let set = obstacles(&format!("[[obstacles]]\n{shape}"));
        assert_eq!(set.len(), 1);
    }
}

#[test]
fn checks_per_step_is_between_one_and_the_limit() {
    refused_at(
        &format!("{WALL}\n[collision]\nchecks_per_step = 0"),
        "collision.checks_per_step",
        "at least 1",
    );
    refused_at(
        &format!(
            "{WALL}\n[collision]\nchecks_per_step = {}",
            limits::MAX_CHECKS_PER_STEP + 1
        ),
        "collision.checks_per_step",
        "MAX_CHECKS_PER_STEP",
    );
    for bad in ["-1", "4294967296", "2.5", "\"4\""] {
        let e = refused(&format!("{WALL}\n[collision]\nchecks_per_step = {bad}"));
        assert_eq!(e.key, "collision.checks_per_step", "{e}");
    }
    refused_at(
        "[collision]\nchecks_per_stp = 4",
        "collision.checks_per_stp",
        "unknown field",
    );
    let set = obstacles(&format!(
        "{WALL}\n[collision]\nchecks_per_step = {}",
        limits::MAX_CHECKS_PER_STEP
    ));
    assert_eq!(set.checks_per_step(), limits::MAX_CHECKS_PER_STEP);
}

#[test]
fn more_obstacles_than_the_limit_are_refused() {
    // Tiny boxes along the bottom of the box, away from the start and the goal.
    let boxes = |n: usize| {
        (0..n)
            .map(|k| {
                let x = -2.0 + 4.0 * k as f64 / n as f64;
                format!(
                    "[[obstacles]]\nmin = [{x}, -2.0]\nmax = [{}, -1.9]\n",
                    x + 1e-3
                )
            })
            .collect::<String>()
    };
    refused_at(
        &boxes(limits::MAX_OBSTACLES + 1),
        "obstacles",
        &format!(
            "{} obstacles is beyond the limit of {}",
            limits::MAX_OBSTACLES + 1,
            limits::MAX_OBSTACLES
        ),
    );
    assert_eq!(
        obstacles(&boxes(limits::MAX_OBSTACLES)).len(),
        limits::MAX_OBSTACLES
    );
}

#[test]
fn an_obstacle_is_exactly_one_shape() {
    refused_at(
        "[[obstacles]]\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]\nradius = 0.1",
        "obstacles[0]",
        "gives min, max, radius: an obstacle is exactly one of",
    );
    refused_at(
        "[[obstacles]]\ncenter = [0.5, 0.5]\nradius = 0.1\nvertices = [[1, 1], [1, 0], [0, 1]]",
        "obstacles[0]",
        "gives center, radius, vertices",
    );
    refused_at(
        "[[obstacles]]\nname = \"nothing\"",
        "obstacles[0]",
        "gives no shape",
    );
    refused_at(
        "[[obstacles]]\nmin = [0.5, 0.5]",
        "obstacles[0]",
        "gives min:",
    );
    refused_at(
        &format!("{WALL}\n[[obstacles]]\ncenter = [0.5, -0.5]"),
        "obstacles[1]",
        "gives center:",
    );
}

#[test]
fn obstacle_names_are_unique_plain_file_names() {
    refused_at(
        &format!("{WALL}\n{WALL}"),
        "obstacles[1].name",
        "`wall` names two obstacles",
    );
    // A name may not take the default name of another obstacle.
    let e = refused_at(
        "[[obstacles]]\nname = \"obstacle1\"\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]\n\
         [[obstacles]]\nmin = [-0.6, 0.5]\nmax = [-0.5, 0.6]",
        "obstacles[0].name",
        "`obstacle1` names two obstacles",
    );
    assert!(e.reason.contains("default name of obstacles[1]"), "{e}");
    refused_at(
        "[[obstacles]]\nname = \"../up\"\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]",
        "obstacles[0].name",
        "not a plain file name",
    );
    refused_at(
        "[[obstacles]]\nname = \"\"\nmin = [0.5, 0.5]\nmax = [0.6, 0.6]",
        "obstacles[0].name",
        "is empty",
    );
}

#[test]
fn an_unknown_key_in_an_obstacle_table_is_refused() {
    let e = refused_at(
        &format!("{WALL}\ncolour = \"red\""),
        "obstacles[0].colour",
        "unknown field",
    );
    assert_eq!(e.kind, SpecErrorKind::Parse);
    refused_at(
        &format!("{WALL}\n[[obstacles]]\ncentre = [0.5, -0.5]\nradius = 0.1"),
        "obstacles[1].centre",
        "unknown field",
    );
    let e = refused(&format!("{WALL}\nradius = \"big\""));
    assert_eq!(e.key, "obstacles[0].radius", "{e}");
}

#[test]
fn coordinates_beyond_the_limit_are_refused() {
    refused_at(
        "[[obstacles]]\nmin = [-1e200, 0.5]\nmax = [0.6, 0.6]",
        "obstacles[0].min[0]",
        "MAX_STATE_MAGNITUDE",
    );
    refused_at(
        "[[obstacles]]\nmin = [0.5, 0.5]\nmax = [0.6, nan]",
        "obstacles[0].max[1]",
        "finite",
    );
}

#[test]
fn a_small_polygon_far_from_the_origin_is_a_polygon() {
    // A state box near 1e5: the hull's area (5e-7) is far below the round-off of
    // coordinates products about the origin (1e10 * 2e-16), but not of its own extent.
    let text = oscillator()
        .replace("x0 = [0.0, 0.0]", "x0 = [100000.0, 100000.0]")
        .replace("goal = [1.0, 1.0]", "goal = [100001.0, 100001.0]")
        .replace("state_min = [-2.0, -2.0]", "state_min = [99998.0, 99998.0]")
        .replace("state_max = [2.0, 2.0]", "state_max = [100002.0, 100002.0]");
    let text = format!(
        "{text}\n[[obstacles]]\nvertices = [[100000.5, 100000.5], [100000.501, 100000.5], \
         [100000.5, 100000.501]]\n"
    );
    let def = ocp::parse_problem(&file(), &text).unwrap_or_else(|e| panic!("{e}"));
    let AnyProblem::Oscillator(p) = def.problem else {
        panic!("an oscillator")
    };
    let o = &p.obstacles.as_slice()[0];
    assert!(o.contains_point([100000.5002, 100000.5002]));
    assert!(!o.contains_point([100000.5008, 100000.5008]));
}
