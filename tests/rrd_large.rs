//! End to end at 10^5 iterations: the recording of `compare oscillator_u2` (five showcase
//! planners, four of them running 10^5 iterations and growing trees of 10^3 to 6 * 10^4
//! nodes) holds every edge each planner added and stays under [`MAX_BYTES`].
//!
//! One trial per experiment keeps the run short; the showcase re-runs one trial of each
//! planner with the recorder attached, as with the problem file's 10 trials.

mod common;

use serde_json::Value;
use viz::paths::TREE_ITERATION;

/// The size bound of issue 13: a 10^5-iteration recording stays under about 5 MB.
const MAX_BYTES: u64 = 5_000_000;

#[test]
fn a_recording_of_1e5_iteration_trees_holds_every_edge_in_under_5_mb() {
    let dir = tempfile::tempdir().expect("temp dir");
    common::compare("oscillator_u2", dir.path(), &["--trials", "1"]);
    let file = dir.path().join("oscillator_u2.rrd");
    let bytes = std::fs::metadata(&file).expect("the .rrd").len();
    let rrd = viz::readback::read(&file).unwrap_or_else(|e| panic!("{e}"));
    let json = std::fs::read_to_string(dir.path().join("summary.json")).expect("summary.json");
    let summary: Value = serde_json::from_str(&json).expect("summary.json parses");
    let paths = summary["showcase"]["paths"].as_array().expect("showcase");
    assert_eq!(paths.len(), 5, "paper, ao-rrt, ao-rrt-ih, sst, sst-connect");

    let end = rrd.last_time(TREE_ITERATION).expect("tree timeline");
    assert_eq!(
        end, 100_000,
        "the tree timeline ends with the 10^5-iteration runs"
    );
    let mut total = 0;
    for path in paths {
        let planner = path["planner"].as_str().expect("planner");
        let nodes = path["tree_nodes"].as_u64().expect("tree_nodes") as usize;
        let tree = format!("/phase/tree/{planner}");
        let final_tree = format!("/phase/final_tree/{planner}");
        let edges = if planner.starts_with("sst") {
            // SST removes dominated nodes: until its last iteration the recording shows every
            // edge it added, from there on exactly the tree it kept.
            let added = rrd.segment_count_at(&tree, TREE_ITERATION, end - 1);
            assert!(
                added > nodes - 1,
                "{planner}: {added} edges added, {nodes} kept"
            );
            eprintln!("{planner}: {} nodes added, {nodes} kept", added + 1);
            assert_eq!(
                rrd.segment_count_at(&tree, TREE_ITERATION, end),
                0,
                "{planner}"
            );
            let kept = rrd.segment_count_at(&final_tree, TREE_ITERATION, end);
            assert_eq!(kept, nodes - 1, "{planner}: the kept tree");
            added
        } else {
            let edges = rrd.segment_count_at(&tree, TREE_ITERATION, end);
            assert_eq!(edges, nodes - 1, "{planner}: every edge of the tree");
            assert!(!rrd.entities().contains(&final_tree), "{planner}");
            edges
        };
        total += edges;
        // The state box is [-2, 2]^2 and every node is inside it, so every segment is too
        // (the box is convex): no edge leaves the drawn outline.
        let outside = rrd
            .strips_at(&tree, TREE_ITERATION, end - 1)
            .iter()
            .chain(&rrd.strips_at(&tree, TREE_ITERATION, end))
            .chain(&rrd.strips_at(&final_tree, TREE_ITERATION, end))
            .flatten()
            .filter(|q| q.iter().any(|c| c.abs() > 2.0))
            .count();
        assert_eq!(outside, 0, "{planner}: tree vertices outside the state box");
    }
    assert!(
        total > 100_000,
        "{total} edges: the trees of 10^5 iterations"
    );
    eprintln!(
        "oscillator_u2.rrd: {bytes} bytes, {total} edges, {:.1} bytes per edge",
        bytes as f64 / total as f64
    );
    assert!(
        bytes < MAX_BYTES,
        "{bytes} bytes for {total} edges: over {MAX_BYTES}"
    );
}
