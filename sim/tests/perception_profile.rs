//! Perception profiles: the two named ones, a file setting a few parameters, unknown
//! keys and out-of-range values rejected with the parameter named.

use lac_sim::perception::{NAMED_PROFILES, PerceptionProfile, ProfileError};

#[test]
fn the_named_profiles() {
    for name in NAMED_PROFILES {
        let p = PerceptionProfile::from_arg(name).unwrap();
        assert_eq!(p.name, name);
        p.validate().unwrap();
    }
    let perfect = PerceptionProfile::perfect();
    assert!(
        perfect
            .parameters()
            .iter()
            .all(|(name, v)| { *v == 0.0 || *name == "segmentation.false_blob_radius_px" })
    );
    let realistic = PerceptionProfile::realistic();
    let zero: Vec<_> =
        realistic.parameters().into_iter().filter(|(_, v)| *v == 0.0).map(|(n, _)| n).collect();
    assert!(zero.is_empty(), "realistic sets every parameter: {zero:?}");
    assert_eq!(PerceptionProfile::default(), perfect);
}

#[test]
fn a_profile_written_as_toml_reads_back_the_same() {
    let realistic = PerceptionProfile::realistic();
    let text = toml::to_string(&realistic).unwrap();
    assert_eq!(PerceptionProfile::parse(&text, "x.toml").unwrap(), realistic);
}

#[test]
fn a_file_sets_some_parameters_and_keeps_the_rest_perfect() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("noisy_depth.toml");
    std::fs::write(&path, "[depth]\nnoise_quadratic_per_m = 0.004\nhole_rate = 0.1\n").unwrap();
    let p = PerceptionProfile::from_arg(path.to_str().unwrap()).unwrap();
    assert_eq!(p.name, "noisy_depth");
    assert_eq!(p.depth.noise_quadratic_per_m, 0.004);
    assert_eq!(p.depth.hole_rate, 0.1);
    assert_eq!(p.vlm, PerceptionProfile::perfect().vlm);
    let named = PerceptionProfile::parse("name = \"mine\"\n[vlm]\nmiss_rate = 0.5\n", "f.toml");
    assert_eq!(named.unwrap().name, "mine");
}

#[test]
fn unknown_keys_are_rejected() {
    for (text, key) in [
        ("[vlm]\nmiss_rat = 0.1\n", "miss_rat"),
        ("[lidar]\nrange = 3\n", "lidar"),
        ("speed = 1\n", "speed"),
    ] {
        let err = PerceptionProfile::parse(text, "bad.toml").unwrap_err();
        assert!(matches!(err, ProfileError::Toml { .. }), "{text}: {err}");
        let message = err.to_string();
        assert!(message.contains("unknown field") && message.contains(key), "{message}");
    }
    let missing = PerceptionProfile::from_arg("/nonexistent/profile.toml").unwrap_err();
    assert!(matches!(missing, ProfileError::Read { .. }));
}

#[test]
fn out_of_range_values_name_the_parameter() {
    let cases = [
        ("[vlm]\nmiss_rate = 1.5\n", "vlm.miss_rate"),
        ("[vlm]\nfalse_hazard_rate = -0.1\n", "vlm.false_hazard_rate"),
        ("[segmentation]\nframe_miss_rate = 2\n", "segmentation.frame_miss_rate"),
        ("[segmentation]\nmask_boundary_px = 100\n", "segmentation.mask_boundary_px"),
        ("[depth]\nhole_rate = nan\n", "depth.hole_rate"),
        ("[odometry]\nscale_error_std = 0.9\n", "odometry.scale_error_std"),
    ];
    for (text, parameter) in cases {
        let err = PerceptionProfile::parse(text, "bad.toml").unwrap_err();
        match &err {
            ProfileError::Invalid { parameter: p, .. } => assert_eq!(p, parameter),
            other => panic!("{text}: {other}"),
        }
        assert!(err.to_string().contains(parameter), "{err}");
    }
    let mut p = PerceptionProfile::perfect();
    assert!(matches!(p.set_parameter("vlm.miss_rate", 3.0), Err(ProfileError::Invalid { .. })));
    assert!(matches!(p.set_parameter("vlm.nope", 0.1), Err(ProfileError::UnknownParameter(_))));
}
