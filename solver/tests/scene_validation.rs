//! Every way a scene file or a `--set` override can be wrong gets an error that names the key,
//! the value given and what is allowed. Scenes here are partial files: keys left out
//! take the base-case defaults.

use icepic_solver::scene::{Shape, MAX_NODES, MAX_PARTICLES};
use icepic_solver::{Scene, SceneError, Simulation};

fn error_of(toml: &str) -> SceneError {
    Scene::from_toml(toml).expect_err(&format!("should be rejected:\n{toml}"))
}

fn message_of(toml: &str) -> String {
    error_of(toml).to_string()
}

/// The error is a range error for `key` whose message shows `key`, the value and the range.
fn assert_range_error(toml: &str, key: &str, allowed_fragment: &str) {
    match error_of(toml) {
        SceneError::Range { key: k, value, allowed } => {
            assert_eq!(k, key, "for\n{toml}");
            assert!(allowed.contains(allowed_fragment), "allowed '{allowed}' lacks '{allowed_fragment}'");
            let shown = SceneError::Range { key: k, value: value.clone(), allowed }.to_string();
            assert!(shown.starts_with(&format!("{key} = {value}")), "{shown}");
        }
        other => panic!("expected a range error for {key}, got {other:?}"),
    }
}

#[test]
fn the_base_case_and_an_empty_file_are_valid() {
    Scene::default().validate().unwrap();
    assert_eq!(Scene::from_toml("").unwrap(), Scene::default());
    assert_eq!(Scene::from_toml(&Scene::default().to_toml()).unwrap(), Scene::default());
}

#[test]
fn malformed_toml_reports_line_and_column() {
    let e = error_of("[domain]\nlength = 1300.0\nwidth = = 500\n");
    match &e {
        SceneError::Parse { line, column, .. } => assert_eq!((*line, *column), (Some(3), Some(9)), "{e}"),
        other => panic!("expected a parse error, got {other:?}"),
    }
    assert!(e.to_string().contains("line 3, column 9"), "{e}");
    let unclosed = message_of("[domain\nlength = 5\n");
    assert!(unclosed.contains("line 1, column 8"), "{unclosed}");
}

#[test]
fn column_counts_characters_not_bytes() {
    // The second '=' is the 9th character of the line but its 12th byte (é is two bytes).
    let e = error_of("# é\n\"ééé\" = = 1\n");
    assert!(e.to_string().contains("line 2, column 9:"), "{e}");
}

#[test]
fn unknown_key_names_the_key_and_suggests_the_nearest() {
    let e = error_of("[domain]\nlenght = 1300.0\n");
    let text = e.to_string();
    assert!(text.starts_with("domain.lenght: line 2, column 1: unknown field `lenght`"), "{text}");
    assert!(text.contains("(did you mean `domain.length`?)"), "{text}");
    assert!(matches!(e, SceneError::Parse { suggestion: Some(ref s), .. } if s == "domain.length"));
}

#[test]
fn unknown_table_suggests_the_nearest_table() {
    let text = message_of("[rheolgy]\np_star = 1.0\n");
    assert!(text.starts_with("rheolgy: line 1, column 2: unknown field `rheolgy`"), "{text}");
    assert!(text.contains("did you mean `rheology`?"), "{text}");
}

#[test]
fn unknown_key_far_from_any_gets_no_suggestion() {
    let text = message_of("[ice]\nzzzzzzzzzzzz = 1\n");
    assert!(text.contains("ice.zzzzzzzzzzzz") && !text.contains("did you mean"), "{text}");
}

#[test]
fn unknown_key_in_the_second_structure_names_its_index() {
    let text = message_of(
        "[[structure]]\nwidth = 50.0\ncenter = [400.0, 150.0]\n[[structure]]\nwidht = 50.0\ncenter = [400.0, 350.0]\n",
    );
    assert!(text.starts_with("structure[1].widht: line 5"), "{text}");
    assert!(text.contains("did you mean `structure[1].width`?"), "{text}");
}

#[test]
fn wrong_type_names_the_key_the_value_and_the_expected_type() {
    let text = message_of("[domain]\nlength = \"long\"\n");
    assert!(
        text.starts_with("domain.length: line 2, column 10: invalid type: string \"long\", expected f64"),
        "{text}"
    );
    let text = message_of("[record]\nfields_every = -1\n");
    assert!(text.starts_with("record.fields_every: ") && text.contains("-1") && text.contains("u32"), "{text}");
    let text = message_of("[rheology]\ntension_cutoff = 1\n");
    assert!(text.starts_with("rheology.tension_cutoff: ") && text.contains("expected a boolean"), "{text}");
    let text = message_of("[structure]\ncenter = [1.0]\n");
    assert!(text.starts_with("structure.center: "), "{text}");
    let text = message_of("domain = 5\n");
    assert!(text.starts_with("domain: "), "{text}");
}

#[test]
fn unknown_shape_lists_the_allowed_shapes() {
    let text = message_of("[structure]\nshape = \"hexagon\"\n");
    assert!(text.starts_with("structure.shape: line 2, column 9: unknown variant `hexagon`"), "{text}");
    assert!(text.contains("`circle`") && text.contains("`rotated_square`"), "{text}");
}

#[test]
fn negative_or_zero_sizes_are_rejected_naming_the_key() {
    for (table, key) in [
        ("domain", "cell_size"),
        ("domain", "length"),
        ("domain", "width"),
        ("structure", "width"),
        ("ice", "thickness"),
        ("ice", "particles_per_cell"),
        ("ice", "density"),
        ("drift", "water_density"),
        ("drift", "air_density"),
        ("rheology", "p_star"),
        ("rheology", "e0"),
        ("solver", "min_thickness"),
        ("solver", "pseudo_tolerance"),
        ("solver", "linear_tolerance"),
    ] {
        for value in ["0.0", "-1.0", "nan", "inf"] {
            assert_range_error(&format!("[{table}]\n{key} = {value}\n"), &format!("{table}.{key}"), "> 0");
        }
    }
}

#[test]
fn a_negative_or_non_finite_floe_length_is_rejected_and_zero_is_the_papers_law() {
    for value in ["-1.0", "nan", "inf"] {
        assert_range_error(&format!("[rheology]\nfloe_length = {value}\n"), "rheology.floe_length", ">= 0");
    }
    assert_eq!(Scene::default().rheology.floe_length, 0.0);
}

#[test]
fn a_floe_length_needs_newtons_method() {
    let toml = "[rheology]\nfloe_length = 20.0\n[solver]\nnonlinear = \"zhang_hibler\"\nlinear = \"sor\"\n";
    assert_range_error(toml, "rheology.floe_length", "zhang_hibler");
}

#[test]
fn a_negative_or_non_finite_relaxation_time_is_rejected_and_zero_is_the_papers_law() {
    for value in ["-1.0", "nan", "inf"] {
        assert_range_error(&format!("[rheology]\nrelaxation_time = {value}\n"), "rheology.relaxation_time", ">= 0");
    }
    let scene = Scene::from_toml("[rheology]\nrelaxation_time = 0.0\n").unwrap();
    assert_eq!(scene.rheology.relaxation_time, 0.0);
    assert_eq!(Scene::default().rheology.relaxation_time, 0.0);
}

#[test]
fn domain_that_is_not_a_whole_number_of_cells_is_rejected() {
    assert_range_error("[domain]\nlength = 1305.0\n", "domain.length", "whole multiple");
    assert_range_error("[domain]\nlength = 1000.0\nwidth = 250.0\ncell_size = 250.0\n", "domain.width", "(>= 2)");
}

#[test]
fn friction_angle_outside_0_to_90_degrees_is_rejected() {
    for phi in ["0.0", "90.0", "-5.0", "95.0", "nan"] {
        assert_range_error(
            &format!("[rheology]\nfriction_angle_deg = {phi}\n"),
            "rheology.friction_angle_deg",
            "(0, 90)",
        );
    }
    for phi in ["0.5", "89.5"] {
        Scene::from_toml(&format!("[rheology]\nfriction_angle_deg = {phi}\n")).unwrap();
    }
}

#[test]
fn concentration_outside_0_to_1_is_rejected_and_1_is_allowed() {
    for c in ["0.0", "-0.1", "1.0000001", "nan"] {
        assert_range_error(&format!("[ice]\nconcentration = {c}\n"), "ice.concentration", "(0, 1]");
    }
    Scene::from_toml("[ice]\nconcentration = 1.0\n").unwrap();
}

#[test]
fn structure_reaching_outside_the_domain_is_rejected() {
    // Base domain 1300 m x 500 m; a 100 m circle has half-extent 50 m.
    for center in ["[40.0, 250.0]", "[1260.0, 250.0]", "[460.0, 40.0]", "[460.0, 460.0]", "[-460.0, 250.0]"] {
        assert_range_error(&format!("[structure]\ncenter = {center}\n"), "structure.center", "inside the domain");
    }
    let e = message_of("[structure]\ncenter = [460.0, 460.0]\n");
    assert!(e.contains("[460, 460]") && e.contains("y in [50.0, 450.0]"), "{e}");
}

#[test]
fn structure_touching_a_wall_is_allowed() {
    Scene::from_toml("[structure]\ncenter = [460.0, 50.0]\n").unwrap();
    Scene::from_toml("[structure]\ncenter = [460.0, 450.0]\n").unwrap();
}

#[test]
fn the_second_of_several_structures_is_named_by_index() {
    let toml = "[[structure]]\ncenter = [460.0, 150.0]\n[[structure]]\ncenter = [460.0, 480.0]\n";
    assert_range_error(toml, "structure[1].center", "inside the domain");
}

#[test]
fn structure_between_grid_nodes_is_rejected() {
    // A 4 m circle centred in a 10 m cell contains no node.
    assert_range_error(
        "[structure]\nwidth = 4.0\ncenter = [465.0, 255.0]\n",
        "structure.width",
        "at least one grid node",
    );
    Scene::from_toml("[structure]\nwidth = 4.0\ncenter = [460.0, 250.0]\n").unwrap();
}

#[test]
fn ice_region_outside_the_domain_is_rejected() {
    assert_range_error("[ice]\nx_min = -10.0\n", "ice.x_min", "[0, 1300]");
    assert_range_error("[ice]\nx_max = 1310.0\n", "ice.x_max", "[0, 1300]");
    assert_range_error("[ice]\ny_min = -1.0\n", "ice.y_min", "[0, 500]");
    assert_range_error("[ice]\ny_max = 501.0\n", "ice.y_max", "[0, 500]");
    assert_range_error("[ice]\nx_min = 800.0\nx_max = 700.0\n", "ice.x_max", ">= ice.x_min");
    assert_range_error("[ice]\ny_min = 300.0\ny_max = 200.0\n", "ice.y_max", ">= ice.y_min");
}

#[test]
fn an_empty_ice_region_is_valid_and_runs_with_no_force() {
    let scene = Scene::from_toml(
        "[domain]\nlength = 200.0\nwidth = 100.0\ncell_size = 20.0\n\
         [structure]\nwidth = 40.0\ncenter = [60.0, 50.0]\n\
         [ice]\nx_min = 200.0\nx_max = 200.0\n[time]\nduration = 3.0\n",
    )
    .unwrap();
    let out = Simulation::run(&scene, |_, _| {}).unwrap();
    assert_eq!(out.diagnostics[0].particles, 0);
    assert!(out.forces.iter().all(|f| f.fx == 0.0 && f.fy == 0.0), "{:?}", out.forces);
}

#[test]
fn grid_too_large_for_memory_is_rejected_before_allocating() {
    let e = error_of("[domain]\ncell_size = 0.1\n");
    assert!(matches!(e, SceneError::TooLarge { .. }), "{e:?}");
    assert!(e.to_string().contains(&format!("at most {MAX_NODES} nodes")), "{e}");
    // Absurd sizes must not overflow the node count on the way to the check.
    for toml in ["[domain]\ncell_size = 1e-300\n", "[domain]\nlength = 1e300\nwidth = 1e300\ncell_size = 1.0\n"] {
        assert!(matches!(error_of(toml), SceneError::TooLarge { .. }), "{toml}");
    }
}

#[test]
fn too_many_particles_is_rejected_before_allocating() {
    let e = error_of("[ice]\nparticles_per_cell = 1e6\n");
    assert!(matches!(e, SceneError::TooLarge { .. }), "{e:?}");
    assert!(e.to_string().contains(&format!("{MAX_PARTICLES:.0e}")), "{e}");
}

#[test]
fn too_many_time_steps_is_rejected() {
    let e = error_of("[time]\ndt = 1e-6\nduration = 300.0\n");
    assert!(matches!(e, SceneError::TooLarge { .. }) && e.to_string().contains("time steps"), "{e:?}");
}

#[test]
fn non_positive_time_step_is_rejected() {
    for dt in ["0.0", "-1.0"] {
        assert_range_error(&format!("[time]\ndt = {dt}\n"), "time.dt", "> 0");
    }
}

#[test]
fn duration_shorter_than_the_time_step_is_rejected() {
    assert_range_error("[time]\ndt = 2.0\nduration = 1.0\n", "time.duration", ">= time.dt = 2");
    Scene::from_toml("[time]\ndt = 2.0\nduration = 2.0\n").unwrap();
}

#[test]
fn other_out_of_range_values_are_rejected_naming_the_key() {
    assert_range_error("[drift]\nspeed = -0.5\n", "drift.speed", ">= 0");
    assert_range_error("[drift]\nwind_speed = nan\n", "drift.wind_speed", "finite");
    assert_range_error("[drift]\nwind_direction_deg = 270.0\n", "drift.wind_direction_deg", "[-180, 180]");
    assert_range_error("[drift]\nwind_direction_deg = nan\n", "drift.wind_direction_deg", "[-180, 180]");
    assert_range_error("[drift]\nwater_drag = -1.0\n", "drift.water_drag", ">= 0");
    assert_range_error("[rheology]\nk = -1.0\n", "rheology.k", ">= 0");
    assert_range_error("[solver]\nsor_omega = 2.0\n", "solver.sor_omega", "(0, 2)");
    assert_range_error("[solver]\nmax_pseudo_iterations = 0\n", "solver.max_pseudo_iterations", ">= 1");
    assert_range_error("[solver]\nflip = 1.5\n", "solver.flip", "[0, 1]");
    assert_range_error("[solver]\nflip = nan\n", "solver.flip", "[0, 1]");
    assert_range_error("[structure]\ncenter = [nan, 250.0]\n", "structure.center", "finite");
}

#[test]
fn override_of_an_unknown_key_names_it_and_suggests_the_nearest() {
    let text = Scene::default().with_override("rheology.friction_angle=35").unwrap_err().to_string();
    assert!(text.starts_with("--set rheology.friction_angle=35: rheology.friction_angle: unknown field"), "{text}");
    assert!(text.contains("did you mean `rheology.friction_angle_deg`?"), "{text}");
    assert!(!text.contains("line"), "line numbers of the re-serialized scene mean nothing: {text}");
    let text = Scene::default().with_override("rheolgy.k=3").unwrap_err().to_string();
    assert!(text.contains("did you mean `rheology`?"), "{text}");
}

#[test]
fn override_of_the_wrong_type_names_the_key_and_the_expected_type() {
    let text = Scene::default().with_override("domain.length=long").unwrap_err().to_string();
    assert_eq!(text, "--set domain.length=long: domain.length: invalid type: string \"long\", expected f64");
    let text = Scene::default().with_override("time=5").unwrap_err().to_string();
    assert!(text.starts_with("--set time=5: time: invalid type"), "{text}");
}

#[test]
fn override_out_of_range_names_the_assignment_the_key_and_the_range() {
    let text = Scene::default().with_override("ice.concentration=1.5").unwrap_err().to_string();
    assert_eq!(text, "--set ice.concentration=1.5: ice.concentration = 1.5: allowed is (0, 1]");
}

#[test]
fn malformed_override_paths_are_explained() {
    let s = Scene::default();
    for (a, fragment) in [
        ("rheology.k", "expected KEY=VALUE"),
        ("=3", "key before '=' is empty"),
        ("structure[0].width=50", "single table"),
        ("rheology.k.x=1", "is a value, not a table"),
        ("structure[x].width=1", "NAME or NAME[INDEX]"),
    ] {
        let text = s.with_override(a).unwrap_err().to_string();
        assert!(text.starts_with(&format!("--set {a}: ")) && text.contains(fragment), "{a}: {text}");
    }
    let two =
        Scene::from_toml("[[structure]]\ncenter = [460.0, 150.0]\n[[structure]]\ncenter = [460.0, 350.0]\n").unwrap();
    let text = two.with_override("structure.width=50").unwrap_err().to_string();
    assert!(text.contains("write structure[INDEX].width"), "{text}");
    let text = two.with_override("structure[2].width=50").unwrap_err().to_string();
    assert!(text.contains("has 2 entries"), "{text}");
    assert_eq!(two.with_override("structure[1].width=50").unwrap().structures()[1].width, 50.0);
}

#[test]
fn overrides_applied_together_may_shrink_the_domain_with_its_ice() {
    let sets =
        ["domain.length=400", "domain.width=200", "structure.center=[120,100]", "ice.x_min=150", "ice.x_max=400"];
    let s = Scene::default().with_overrides(&sets).unwrap();
    assert_eq!((s.domain.length, s.ice.x_max), (400.0, 400.0));
    // One at a time, the first already leaves the structure outside the domain: the error names
    // the key that is wrong, not the assignment that made it so.
    let text = Scene::default().with_override("domain.length=400").unwrap_err().to_string();
    assert!(text.starts_with("structure.center = [460, 250] with half-extent [50.0, 50.0]: allowed is"), "{text}");
}

#[test]
fn adaptive_time_step_keys_are_range_checked() {
    let adaptive = "[time]\nadaptive = true\ndt = 1.0\n";
    assert_range_error(&format!("{adaptive}cfl = 0.0\n"), "time.cfl", "> 0");
    assert_range_error(&format!("{adaptive}cfl = -1.0\n"), "time.cfl", "> 0");
    assert_range_error(&format!("{adaptive}dt_max = 0.5\n"), "time.dt_max", ">= time.dt = 1");
    assert_range_error(&format!("{adaptive}dt_min = 0.0\n"), "time.dt_min", "(0, time.dt = 1]");
    assert_range_error(&format!("{adaptive}dt_min = 2.0\n"), "time.dt_min", "(0, time.dt = 1]");
    assert_range_error(&format!("{adaptive}max_pressure_change = 0.0\n"), "time.max_pressure_change", "> 0");
    assert_range_error(&format!("{adaptive}max_pressure_change = -0.1\n"), "time.max_pressure_change", "> 0");
    Scene::from_toml(&format!("{adaptive}cfl = 0.5\ndt_max = 4.0\ndt_min = 0.01\nmax_pressure_change = 0.05\n"))
        .unwrap();
    // Ten halvings of the default dt_min over 300 s fit; 1e-6 s would allow 3e8 steps.
    match error_of(&format!("{adaptive}dt_min = 1e-6\n")) {
        SceneError::TooLarge { what, limit } => {
            assert!(what.contains("time.dt_min"), "{what}");
            assert!(limit.contains("raise time.dt_min"), "{limit}");
        }
        other => panic!("expected too large, got {other:?}"),
    }
}

#[test]
fn adaptive_time_step_keys_without_adaptive_are_rejected() {
    for key in ["cfl = 0.5", "dt_max = 2.0", "dt_min = 0.1", "max_pressure_change = 0.05"] {
        let name = format!("time.{}", key.split(' ').next().unwrap());
        assert_range_error(&format!("[time]\nadaptive = false\n{key}\n"), &name, "only with time.adaptive = true");
    }
}

#[test]
fn the_time_step_is_adaptive_unless_a_scene_says_otherwise_and_the_choice_is_written() {
    assert!(Scene::default().time.adaptive);
    let text = Scene::default().to_toml();
    assert!(text.contains("adaptive = true"), "{text}");
    // The controller's bounds are written only when set.
    for key in ["cfl", "dt_max", "dt_min"] {
        assert!(!text.contains(key), "{key} in\n{text}");
    }
    for scene in ["[time]\nadaptive = false\n", "[time]\ncfl = 0.5\n"] {
        let s = Scene::from_toml(scene).unwrap();
        assert_eq!(Scene::from_toml(&s.to_toml()).unwrap(), s);
    }
}

#[test]
fn an_unset_dt_min_stays_within_the_step_limit_for_long_runs() {
    // ten halvings of 1 s over 2000 s would be 2e6 steps: the default is raised to 2e-3 s.
    let s = Scene::from_toml("[time]\ndt = 1.0\nduration = 2000.0\n").unwrap();
    assert_eq!(s.time.dt_min(), 2000.0 / 1e6);
    let short = Scene::default();
    assert_eq!(short.time.dt_min(), short.time.dt / 1024.0);
}

#[test]
fn each_shape_is_named_as_a_scene_file_spells_it_and_a_wrong_structure_says_what_is_expected() {
    for shape in Shape::ALL {
        let s = Scene::from_toml(&format!("[structure]\nshape = \"{}\"\n", shape.name())).unwrap();
        assert_eq!(s.structures()[0].shape, shape, "{}", shape.name());
    }
    let text = message_of("structure = 5\n");
    assert!(text.contains("a [structure] table or an array of [[structure]] tables"), "{text}");
}
