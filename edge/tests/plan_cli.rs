//! `lac-edge plan` end to end: costs and paths on small maps worked out by hand, world
//! coordinates with an origin, and exit code 2 with one error line for bad input.

use std::f64::consts::SQRT_2;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ndarray::{Array, Array2};
use ndarray_npy::write_npy;
use serde_json::Value;

fn lac_edge(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lac-edge")).args(args).output().expect("runs")
}

fn plan(map: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["plan", "--map", map.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    lac_edge(&args)
}

fn json(out: &Output) -> Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn assert_bad_input(out: &Output, needle: &str) {
    assert_eq!(out.status.code(), Some(2), "stdout {}", String::from_utf8_lossy(&out.stdout));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one error line, got {err:?}");
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
}

/// 5 x 3 cells of 1 m with a wall at x = 2 for y = 0, 1 (gap at y = 2).
fn wall_map(dir: &Path) -> PathBuf {
    let mut grid = Array2::<f64>::zeros((3, 5));
    grid[[0, 2]] = 1.0;
    grid[[1, 2]] = 1.0;
    let path = dir.join("wall.npy");
    write_npy(&path, &grid).unwrap();
    path
}

#[test]
fn plans_a_straight_corridor_in_world_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("free.npy");
    write_npy(&map, &Array2::<f32>::zeros((5, 10))).unwrap();
    let out = json(&plan(
        &map,
        &[
            "--resolution",
            "0.1",
            "--start",
            "-0.95,2.05",
            "--goal",
            "-0.05,2.05",
            "--origin",
            "-1,2",
        ],
    ));
    assert!((out["cost"].as_f64().unwrap() - 0.9).abs() < 1e-9, "{out}");
    let path = out["path"].as_array().unwrap();
    assert_eq!(path.len(), 10);
    for (i, p) in path.iter().enumerate() {
        assert!((p[0].as_f64().unwrap() - (-0.95 + 0.1 * i as f64)).abs() < 1e-9);
        assert!((p[1].as_f64().unwrap() - 2.05).abs() < 1e-9);
    }
    assert!(out["expanded"].as_u64().unwrap() >= 1);
}

#[test]
fn goes_through_the_gap_and_honours_the_corner_rule() {
    let dir = tempfile::tempdir().unwrap();
    let map = wall_map(dir.path());
    let common = ["--resolution", "1", "--start", "0.5,0.5", "--goal", "4.5,0.5"];
    // Diagonals graze the wall's end: (0,0) (1,1) (2,2) (3,1) (4,0).
    let out = json(&plan(&map, &common));
    assert!((out["cost"].as_f64().unwrap() - 4.0 * SQRT_2).abs() < 1e-9, "{out}");
    let mut strict = common.to_vec();
    strict.push("--no-corner-cut");
    // Around the corner: sqrt2 + 1 + 1 into (2,2), then 1 + 1 + sqrt2 out.
    let out = json(&plan(&map, &strict));
    assert!((out["cost"].as_f64().unwrap() - (4.0 + 2.0 * SQRT_2)).abs() < 1e-9, "{out}");
    // Weight scales the cost of a hazard: make the gap cell cost 0.5 with w = 2.
    let mut grid = Array2::<f64>::zeros((3, 5));
    grid[[0, 2]] = 1.0;
    grid[[1, 2]] = 1.0;
    grid[[2, 2]] = 0.5;
    let weighted = dir.path().join("weighted.npy");
    write_npy(&weighted, &grid).unwrap();
    let mut args = common.to_vec();
    args.extend_from_slice(&["--weight", "2"]);
    let out = json(&plan(&weighted, &args));
    // Two diagonal steps touch the 0.5 cell: 2 sqrt2 (1 + 2 x 0.5) + 2 sqrt2.
    assert!((out["cost"].as_f64().unwrap() - 6.0 * SQRT_2).abs() < 1e-9, "{out}");
}

#[test]
fn unknown_cells_block_unless_priced_and_no_path_is_null() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = Array2::<f32>::zeros((1, 3));
    grid[[0, 1]] = f32::NAN;
    let map = dir.path().join("unknown.npy");
    write_npy(&map, &grid).unwrap();
    let common = ["--resolution", "1", "--start", "0.5,0.5", "--goal", "2.5,0.5"];
    let out = json(&plan(&map, &common));
    assert!(out["cost"].is_null());
    assert_eq!(out["path"].as_array().unwrap().len(), 0);
    let mut priced = common.to_vec();
    priced.extend_from_slice(&["--unknown-cost", "0.5", "--weight", "1"]);
    let out = json(&plan(&map, &priced));
    assert!((out["cost"].as_f64().unwrap() - 3.0).abs() < 1e-9, "{out}");
}

#[test]
fn blocked_endpoints_error_or_snap() {
    let dir = tempfile::tempdir().unwrap();
    let map = wall_map(dir.path());
    let args = ["--resolution", "1", "--start", "2.5,0.5", "--goal", "4.5,0.5"];
    assert_bad_input(&plan(&map, &args), "impassable");
    let mut snapped = args.to_vec();
    snapped.extend_from_slice(&["--snap", "1.5"]);
    let out = json(&plan(&map, &snapped));
    let first = &out["path"][0];
    // Nearest free cells to (2, 0) are (1, 0) and (3, 0); ties go to the lower index.
    assert_eq!((first[0].as_f64().unwrap(), first[1].as_f64().unwrap()), (1.5, 0.5));
}

#[test]
fn bad_files_and_arguments_exit_with_code_2_and_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let common = ["--resolution", "0.1", "--start", "0.05,0.05", "--goal", "0.15,0.05"];
    assert_bad_input(&plan(&dir.path().join("missing.npy"), &common), "cannot open");

    let three_d = dir.path().join("cube.npy");
    write_npy(&three_d, &Array::<f32, _>::zeros((2, 2, 2))).unwrap();
    assert_bad_input(&plan(&three_d, &common), "2-D");

    let ints = dir.path().join("ints.npy");
    write_npy(&ints, &Array2::<i32>::zeros((2, 2))).unwrap();
    assert_bad_input(&plan(&ints, &common), "dtype");

    let mut values = Array2::<f32>::zeros((2, 2));
    values[[1, 0]] = 100.0;
    let out_of_range = dir.path().join("range.npy");
    write_npy(&out_of_range, &values).unwrap();
    assert_bad_input(&plan(&out_of_range, &common), "x=0, y=1");

    let good = dir.path().join("good.npy");
    write_npy(&good, &Array2::<f32>::zeros((2, 2))).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let truncated = dir.path().join("truncated.npy");
    std::fs::write(&truncated, &bytes[..bytes.len() - 3]).unwrap();
    assert_bad_input(&plan(&truncated, &common), "data bytes");
    let garbage = dir.path().join("garbage.npy");
    std::fs::write(&garbage, b"P6 not a numpy file").unwrap();
    assert_bad_input(&plan(&garbage, &common), "not a .npy file");

    assert_bad_input(
        &plan(&good, &["--resolution", "0.1", "--start", "5,5", "--goal", "0.15,0.05"]),
        "outside the map",
    );
    assert_bad_input(
        &plan(&good, &["--resolution", "0", "--start", "0.05,0.05", "--goal", "0.15,0.05"]),
        "--resolution",
    );
    assert_bad_input(
        &plan(
            &good,
            &[
                "--resolution",
                "0.1",
                "--start",
                "0.05,0.05",
                "--goal",
                "0.15,0.05",
                "--weight",
                "-1",
            ],
        ),
        "cost_weight",
    );
    let out = plan(&good, &["--resolution", "0.1", "--start", "x,1", "--goal", "0.15,0.05"]);
    assert_eq!(out.status.code(), Some(2), "clap rejects a malformed point");
}
