//! Given values replace derived ones, dependent parameters follow them, and sources are reported.

mod common;
use clusterflex_slosh::{
    liquid_depth, liquid_mass_from_fill, slosh_model, station_of_height, ModeOverride,
    ParameterSource, TankShape,
};
use common::{assert_rel, cylinder_input, split_totals};

#[test]
fn given_mode_values_drive_the_dependent_parameters_and_are_flagged() {
    let mut input = cylinder_input(2.0, 3.0, 13.1, 2);
    let derived = slosh_model(&input).unwrap();
    let given = ModeOverride {
        angular_frequency: Some(4.0),
        mass: Some(5000.0),
        height: Some(2.5),
        damping_ratio: Some(0.02),
    };
    input.overrides.modes = vec![given];
    let model = slosh_model(&input).unwrap();
    let mode = &model.modes[0];
    assert_eq!(
        (
            mode.angular_frequency,
            mode.mass,
            mode.height,
            mode.damping_ratio
        ),
        (4.0, 5000.0, 2.5, 0.02)
    );
    // k = m ω², L = a/ω², hinge = height + L, c = 2ζmω (round-off).
    assert_rel("k", mode.stiffness, 5000.0 * 16.0, 1e-15);
    assert_rel("L", mode.pendulum_length, 13.1 / 16.0, 1e-15);
    assert_rel(
        "hinge",
        mode.pendulum_hinge_height,
        2.5 + 13.1 / 16.0,
        1e-15,
    );
    assert_rel(
        "c",
        mode.damping_coefficient,
        2.0 * 0.02 * 5000.0 * 4.0,
        1e-15,
    );
    assert_eq!(mode.source.angular_frequency, ParameterSource::Given);
    assert_eq!(mode.source.damping_ratio, ParameterSource::Given);
    // Mode 2 untouched and derived.
    assert_eq!(model.modes[1], derived.modes[1]);
    assert_eq!(model.modes[1].source.mass, ParameterSource::Derived);
    // The fixed part still preserves the totals around the given mode 1 (round-off; 1e-9 required).
    let (mass, moment, _) = split_totals(&model);
    assert_rel("mass", mass, model.liquid_mass, 1e-9);
    assert_rel(
        "cg",
        moment / model.liquid_mass,
        model.liquid_cg_height,
        1e-9,
    );
    assert_eq!(model.fixed.mass_source, ParameterSource::Derived);
    // A given fixed inertia is used as is and flagged.
    input.overrides.fixed.pitch_inertia = Some(1234.0);
    let model = slosh_model(&input).unwrap();
    assert_eq!(
        (model.fixed.pitch_inertia, model.fixed.pitch_inertia_source),
        (1234.0, ParameterSource::Given)
    );
}

#[test]
fn depth_from_mass_and_fill_and_station_convention() {
    let cylinder = TankShape::Cylinder { radius: 2.5 };
    // RV-1 core LOX: 123.5 t of LOX (1141 kg/m³) in R = 2.5 m: h = m/(ρπR²) computed here.
    let depth = liquid_depth(&cylinder, 7.5, 1141.0, 123_500.0).unwrap();
    assert_rel(
        "depth",
        depth,
        123_500.0 / (1141.0 * std::f64::consts::PI * 6.25),
        1e-15,
    );
    let mass = liquid_mass_from_fill(&cylinder, 7.5, 1141.0, 0.4).unwrap();
    assert_rel(
        "fill",
        liquid_depth(&cylinder, 7.5, 1141.0, mass).unwrap(),
        0.4 * 7.5,
        1e-14,
    );
    // Sphere: the depth returned reproduces the mass through the cap volume π h² (3R − h)/3.
    let sphere = TankShape::Sphere { radius: 1.5 };
    let mass = liquid_mass_from_fill(&sphere, 3.0, 820.0, 0.3).unwrap();
    let h = liquid_depth(&sphere, 3.0, 820.0, mass).unwrap();
    assert_rel(
        "sphere cap",
        820.0 * std::f64::consts::PI * h * h * (4.5 - h) / 3.0,
        mass,
        1e-14,
    );
    // Body station increases aft; the liquid settles aft on the bottom: a point 2 m above a bottom at
    // station 51.5 is at station 49.5.
    assert_eq!(station_of_height(51.5, 2.0), 49.5);
}
