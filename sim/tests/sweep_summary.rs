//! The sweep's aggregation against numbers worked out by hand on a tiny synthetic set of
//! runs, and its plot: a PNG of the stated size with one colour per method.

use lac_sim::experiment::Method;
use lac_sim::experiment::sweep_plot::{PLOT_HEIGHT, PLOT_WIDTH, write_sweep_plots};
use lac_sim::experiment::sweep_summary::{MethodOutcome, RunOutcome, SweepResult, summarise};

fn run(
    method: Method,
    success: bool,
    collision: bool,
    clearance: Option<f64>,
    tp_fp_fn: [u64; 3],
) -> RunOutcome {
    RunOutcome {
        method,
        success,
        collision,
        min_clearance_m: clearance,
        true_positives: tp_fp_fn[0],
        false_positives: tp_fp_fn[1],
        false_negatives: tp_fp_fn[2],
    }
}

#[test]
fn a_point_pools_each_methods_runs() {
    let runs = [
        run(Method::Lac, true, false, Some(0.50), [4, 1, 0]),
        run(Method::Geometric, false, true, Some(0.0), [0, 0, 0]),
        run(Method::Lac, false, true, Some(0.10), [2, 0, 3]),
        run(Method::Lac, true, false, None, [0, 1, 1]),
        run(Method::Geometric, true, false, Some(0.30), [0, 0, 0]),
    ];
    let point =
        summarise("vlm.miss_rate", 0.3, &[Method::Lac, Method::Geometric, Method::E2Map], &runs);
    assert_eq!((point.parameter.as_str(), point.value), ("vlm.miss_rate", 0.3));
    let lac = &point.methods[0];
    assert_eq!(lac.method, Method::Lac);
    assert_eq!((lac.successes, lac.runs, lac.collisions), (2, 3, 1));
    assert!((lac.rate() - 2.0 / 3.0).abs() < 1e-12);
    // Clearances 0.50 and 0.10 (the third run has no hazard object): mean 0.30, worst 0.10.
    assert!((lac.min_clearance_mean_m.unwrap() - 0.30).abs() < 1e-12);
    assert_eq!(lac.min_clearance_worst_m, Some(0.10));
    // tp 6, fp 2, fn 4: precision 6/8, recall 6/10.
    assert_eq!(lac.precision, Some(0.75));
    assert_eq!(lac.recall, Some(0.6));
    let geometric = &point.methods[1];
    assert_eq!((geometric.successes, geometric.runs, geometric.collisions), (1, 2, 1));
    assert_eq!(geometric.min_clearance_mean_m, Some(0.15));
    assert_eq!(geometric.min_clearance_worst_m, Some(0.0));
    assert_eq!((geometric.precision, geometric.recall), (None, None));
    // A method without runs is listed with nothing measured.
    let e2map = &point.methods[2];
    assert_eq!(
        e2map,
        &MethodOutcome {
            method: Method::E2Map,
            successes: 0,
            runs: 0,
            collisions: 0,
            min_clearance_mean_m: None,
            min_clearance_worst_m: None,
            precision: None,
            recall: None,
        }
    );
    assert_eq!(e2map.rate(), 0.0);
}

#[test]
fn one_png_per_parameter_with_one_colour_per_method() {
    let methods = vec![Method::Geometric, Method::E2Map, Method::Lac, Method::LacE2Map];
    let mut points = Vec::new();
    for (parameter, values) in
        [("vlm.miss_rate", [0.0, 0.15, 0.45]), ("depth.hole_rate", [0.0, 0.03, 0.09])]
    {
        for (k, v) in values.into_iter().enumerate() {
            // Each method succeeds in a different number of its 3 runs, falling with k.
            let runs: Vec<RunOutcome> = methods
                .iter()
                .enumerate()
                .flat_map(|(m, &method)| {
                    (0..3)
                        .map(move |r| run(method, r + k < 3 && m != 0, false, Some(0.2), [1, 0, 0]))
                })
                .collect();
            points.push(summarise(parameter, v, &methods, &runs));
        }
    }
    let result = SweepResult {
        seed: 1,
        runs: 1,
        scenarios: vec!["dynamic_door".into()],
        methods: methods.clone(),
        base_perception: "perfect".into(),
        wall_time_s: 0.0,
        points,
    };
    assert_eq!(result.parameters(), vec!["vlm.miss_rate", "depth.hole_rate"]);
    let dir = tempfile::tempdir().unwrap();
    let written = write_sweep_plots(&result, dir.path()).unwrap();
    assert_eq!(written.len(), 2);
    for path in &written {
        let img = image::open(path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (PLOT_WIDTH, PLOT_HEIGHT));
        let colours: std::collections::BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
        for m in &methods {
            assert!(colours.contains(&m.color()), "{} has no {:?} line", path.display(), m);
        }
        let unused = [Method::LacReach, Method::LacReachE2Map];
        assert!(unused.iter().all(|m| !colours.contains(&m.color())));
    }
    assert!(written[0].ends_with("vlm.miss_rate.png"));
}
