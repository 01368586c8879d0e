//! The file is written whole: temp file in the same directory, renamed by `finish`; every
//! failure leaves neither a partial target nor a temp file.

mod common;

use common::{listing, read, scratch_dir};
use viz::{ComparisonRecording, VizError, scene};

fn log_something(rec: &ComparisonRecording) {
    scene::log_start(rec.stream(), [0.0, 0.0]).expect("log start");
}

#[test]
fn target_appears_only_at_finish_and_no_temp_file_remains() {
    let dir = scratch_dir("whole");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    let during = listing(&dir);
    assert_eq!(during.len(), 1, "{during:?}");
    assert!(
        during[0].starts_with(".osc.rrd.") && during[0].ends_with(".tmp"),
        "{during:?}"
    );
    assert!(!target.exists(), "target must not exist before finish");

    let written = rec.finish().expect("finish");
    assert_eq!(written, target);
    assert_eq!(listing(&dir), vec!["osc.rrd".to_owned()]);
    let rrd = read(&target);
    assert_eq!(rrd.recordings, 1);
    assert!(rrd.entities().contains("/phase/start"));
    assert!(rrd.footer_manifests >= 1, "the file ends with its footer");
}

#[test]
fn finish_replaces_an_existing_file_and_creates_missing_directories() {
    let dir = scratch_dir("replace");
    let target = dir.join("reports/osc/osc.rrd");
    std::fs::create_dir_all(target.parent().expect("parent")).expect("mkdir");
    std::fs::write(&target, b"old").expect("old file");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    assert_eq!(
        std::fs::read(&target).expect("old"),
        b"old",
        "old file kept until finish"
    );
    rec.finish().expect("finish");
    assert!(read(&target).entities().contains("/phase/start"));

    let fresh = dir.join("new/sub/dir/x.rrd");
    ComparisonRecording::create("rrt-control", &fresh)
        .expect("create in new dirs")
        .finish()
        .expect("finish");
    assert!(fresh.is_file());
}

#[test]
fn dropping_without_finish_leaves_nothing() {
    let dir = scratch_dir("drop");
    let rec = ComparisonRecording::create("rrt-control", dir.join("osc.rrd")).expect("create");
    log_something(&rec);
    drop(rec);
    assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
}

#[test]
fn failed_rename_leaves_no_partial_file() {
    // The target is a non-empty directory: everything works until the final rename.
    let dir = scratch_dir("rename-fails");
    let target = dir.join("osc.rrd");
    std::fs::create_dir_all(target.join("occupied")).expect("blocking dir");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    let err = rec
        .finish()
        .expect_err("rename onto a non-empty directory must fail");
    assert!(matches!(err, VizError::Rename { .. }), "{err}");
    assert_eq!(
        listing(&dir),
        vec!["osc.rrd".to_owned()],
        "only the blocking directory"
    );
    assert!(target.join("occupied").is_dir());
}

#[test]
fn unusable_directory_fails_at_create_and_writes_nothing() {
    let dir = scratch_dir("bad-dir");
    std::fs::write(dir.join("file"), b"x").expect("file");
    let err = ComparisonRecording::create("rrt-control", dir.join("file/osc.rrd"))
        .err()
        .expect("a file as directory must fail");
    assert!(matches!(err, VizError::CreateDir { .. }), "{err}");
    assert_eq!(listing(&dir), vec!["file".to_owned()]);

    let err = ComparisonRecording::create("", dir.join("osc.rrd"))
        .err()
        .expect("empty app id");
    assert!(matches!(err, VizError::InvalidAppId(_)), "{err}");
    let err = ComparisonRecording::create("rrt-control", dir.join(".."))
        .err()
        .expect("not a file path");
    assert!(matches!(err, VizError::NotAFile(_)), "{err}");
    assert_eq!(listing(&dir), vec!["file".to_owned()]);
}

#[test]
fn blueprint_is_stored_and_activated() {
    let dir = scratch_dir("blueprint");
    let target = dir.join("osc.rrd");
    let rec = ComparisonRecording::create("rrt-control", &target).expect("create");
    log_something(&rec);
    rec.finish().expect("finish");
    let rrd = read(&target);
    assert_eq!(rrd.blueprints, 1);
    assert!(rrd.blueprint_activated);
    // Views of the layout: phase plane, static controls plot, control series, gap, cost,
    // summary; plus containers.
    let views = rrd
        .blueprint_entities
        .iter()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .count();
    assert_eq!(views, 6, "{:?}", rrd.blueprint_entities);
    assert!(rrd.blueprint_entities.contains("/viewport"));
}
