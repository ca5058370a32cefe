//! Every error class names the quantity, its value and the allowed range.

mod common;
use clusterflex_slosh::{
    fixed_beam_layout, liquid_depth, liquid_mass_from_fill, slosh_model, AllowedRange,
    DampingModel, FixedField, ModeField, ModeOverride, Quantity, SloshError, SloshInput, TankShape,
};
use common::cylinder_input;

fn base() -> SloshInput {
    cylinder_input(2.0, 3.0, 13.1, 2)
}

#[track_caller]
fn check(input: &SloshInput, expected_message: &str) -> SloshError {
    let err = slosh_model(input).unwrap_err();
    assert_eq!(err.to_string(), expected_message);
    err
}

#[test]
fn empty_and_over_full_tanks() {
    let mut input = base();
    let capacity = input.density * (std::f64::consts::PI * 2.0 * 2.0 * input.tank_height);
    input.liquid_mass = 0.0;
    let err = check(
        &input,
        &format!("empty tank: liquid_mass = 0 kg, allowed (0, {capacity}] kg"),
    );
    assert_eq!(
        err,
        SloshError::EmptyTank {
            liquid_mass: 0.0,
            capacity_mass: capacity
        }
    );
    input.liquid_mass = -5.0;
    assert!(matches!(
        slosh_model(&input),
        Err(SloshError::EmptyTank { .. })
    ));
    input.liquid_mass = 1.01 * capacity;
    let err = slosh_model(&input).unwrap_err();
    assert!(matches!(err, SloshError::OverFullTank { close: ']', .. }));
    assert!(
        err.to_string()
            .starts_with("over-full tank: liquid_mass = "),
        "{err}"
    );
    // Exactly full cylinder: allowed, free surface at the top.
    input.liquid_mass = capacity;
    assert_eq!(slosh_model(&input).unwrap().liquid_depth, input.tank_height);
    // A full sphere has no free surface.
    let sphere = TankShape::Sphere { radius: 1.0 };
    let full = 1000.0 * 4.0 / 3.0 * std::f64::consts::PI;
    let err = liquid_depth(&sphere, 2.0, 1000.0, full).unwrap_err();
    assert_eq!(err.to_string(), format!("over-full tank: liquid_mass = {full} kg, allowed (0, {full}) kg (density × tank volume)"));
    input.liquid_mass = f64::NAN;
    check(
        &input,
        "liquid_mass = NaN is outside the allowed range (-inf, inf)",
    );
}

#[test]
fn acceleration_must_be_positive_and_finite() {
    for accel in [0.0, -9.81, f64::INFINITY, f64::NAN] {
        let mut input = base();
        input.axial_acceleration = accel;
        let err = check(
            &input,
            &format!("axial_acceleration = {accel} is outside the allowed range (0, inf)"),
        );
        // Structured, so a caller can add its own path (compared by fields: NaN ≠ NaN).
        assert!(matches!(
            err,
            SloshError::OutOfRange { quantity: Quantity::AxialAcceleration, allowed, .. } if allowed == AllowedRange::POSITIVE
        ));
    }
}

#[test]
fn geometry_density_and_mode_count() {
    let mut input = base();
    input.shape = TankShape::Cylinder { radius: -1.0 };
    check(
        &input,
        "shape.radius = -1 is outside the allowed range (0, inf)",
    );
    let mut input = base();
    input.density = 0.0;
    check(&input, "density = 0 is outside the allowed range (0, inf)");
    let mut input = base();
    input.tank_height = f64::NAN;
    check(
        &input,
        "tank_height = NaN is outside the allowed range (0, inf)",
    );
    let mut input = base();
    input.n_modes = 0;
    check(&input, "n_modes = 0 is outside the allowed range [1, 1000]");
    // A sphere's height must be its diameter (to round-off).
    let sphere = TankShape::Sphere { radius: 1.0 };
    let err = liquid_mass_from_fill(&sphere, 2.5, 1000.0, 0.5).unwrap_err();
    assert!(
        matches!(err, SloshError::OutOfRange { quantity: Quantity::TankHeight, value, .. } if value == 2.5)
    );
    let err =
        liquid_mass_from_fill(&TankShape::Cylinder { radius: 1.0 }, 2.0, 1000.0, 1.5).unwrap_err();
    assert_eq!(
        err.to_string(),
        "fill_fraction = 1.5 is outside the allowed range (0, 1]"
    );
}

#[test]
fn damping_inputs() {
    let mut input = base();
    input.damping = DampingModel::Given(1.2);
    check(
        &input,
        "damping.given = 1.2 is outside the allowed range [0, 1)",
    );
    input.damping = DampingModel::SmoothWall {
        kinematic_viscosity: -1e-6,
    };
    check(
        &input,
        "damping.kinematic_viscosity = -0.000001 is outside the allowed range (0, inf)",
    );
    input.damping = DampingModel::RingBaffles {
        width: 2.0,
        depth_below_surface: 0.5,
        wave_amplitude: 0.1,
    };
    check(
        &input,
        "damping.width = 2 is outside the allowed range (0, 2)",
    );
    input.damping = DampingModel::RingBaffles {
        width: 0.2,
        depth_below_surface: 3.5,
        wave_amplitude: 0.1,
    };
    check(
        &input,
        "damping.depth_below_surface = 3.5 is outside the allowed range [0, 3]",
    );
    // A wide ring right at the surface with a large wave: Miles' estimate leaves its range (ζ ≥ 1).
    input.damping = DampingModel::RingBaffles {
        width: 1.9,
        depth_below_surface: 0.0,
        wave_amplitude: 2.0,
    };
    let err = slosh_model(&input).unwrap_err();
    assert!(
        matches!(
            err,
            SloshError::OutOfRange {
                quantity: Quantity::EstimatedDampingRatio,
                ..
            }
        ),
        "{err}"
    );
    let mut sphere = base();
    sphere.shape = TankShape::Sphere { radius: 2.0 };
    sphere.tank_height = 4.0;
    sphere.liquid_mass = 1000.0;
    sphere.damping = DampingModel::RingBaffles {
        width: 0.2,
        depth_below_surface: 0.1,
        wave_amplitude: 0.1,
    };
    check(
        &sphere,
        "ring-baffle damping is not available for a spherical tank",
    );
}

#[test]
fn bad_overrides_name_their_mode_and_field() {
    let mut input = base();
    let m_l = input.liquid_mass;
    input.overrides.modes = vec![ModeOverride::default(); 3];
    check(
        &input,
        "overrides.modes.len() = 3 is outside the allowed range [0, 2]",
    );
    input.overrides.modes = vec![ModeOverride {
        angular_frequency: Some(-1.0),
        ..Default::default()
    }];
    check(
        &input,
        "overrides.modes[0].angular_frequency = -1 is outside the allowed range (0, inf)",
    );
    input.overrides.modes = vec![
        ModeOverride::default(),
        ModeOverride {
            mass: Some(2.0 * m_l),
            ..Default::default()
        },
    ];
    let err = slosh_model(&input).unwrap_err();
    assert!(matches!(
        err,
        SloshError::OutOfRange {
            quantity: Quantity::ModeOverride {
                mode_idx: 1,
                field: ModeField::Mass
            },
            ..
        }
    ));
    input.overrides.modes = vec![ModeOverride {
        height: Some(10.0),
        ..Default::default()
    }];
    check(
        &input,
        "overrides.modes[0].height = 10 is outside the allowed range [0, 4.5]",
    );
    input.overrides.modes = vec![ModeOverride {
        damping_ratio: Some(1.0),
        ..Default::default()
    }];
    check(
        &input,
        "overrides.modes[0].damping_ratio = 1 is outside the allowed range [0, 1)",
    );
    // A given mode-2 frequency below mode 1 breaks the increasing order.
    let omega_1 = slosh_model(&base()).unwrap().modes[0].angular_frequency;
    input.overrides.modes = vec![
        ModeOverride::default(),
        ModeOverride {
            angular_frequency: Some(1.0),
            ..Default::default()
        },
    ];
    check(&input, &format!("overrides.modes[1].angular_frequency = 1 is outside the allowed range ({omega_1}, inf)"));
    // Given slosh masses that leave nothing fixed.
    let heavy = ModeOverride {
        mass: Some(0.6 * m_l),
        ..Default::default()
    };
    input.overrides.modes = vec![heavy, heavy];
    let err = slosh_model(&input).unwrap_err();
    assert_eq!(
        err,
        SloshError::SloshMassExceedsLiquid {
            slosh_mass: 1.2 * m_l,
            liquid_mass: m_l
        }
    );
    input.overrides.modes.clear();
    input.overrides.fixed.pitch_inertia = Some(-1.0);
    check(
        &input,
        "overrides.fixed.pitch_inertia = -1 is outside the allowed range [0, inf)",
    );
    input.overrides.fixed.pitch_inertia = None;
    input.overrides.fixed.mass = Some(0.0);
    let err = slosh_model(&input).unwrap_err();
    assert!(matches!(
        err,
        SloshError::OutOfRange {
            quantity: Quantity::FixedOverride(FixedField::Mass),
            ..
        }
    ));
}

#[test]
fn negative_fixed_inertia_from_overrides_is_refused_by_the_beam_layout() {
    // A heavy slosh mass given at the top of a deep tank takes more pitch inertia than the rigid liquid has.
    let mut input = cylinder_input(1.0, 3.0, 13.1, 1);
    input.overrides.modes = vec![ModeOverride {
        mass: Some(0.9 * input.liquid_mass),
        height: Some(4.5),
        ..Default::default()
    }];
    let model = slosh_model(&input).unwrap();
    assert!(model.fixed.pitch_inertia < 0.0);
    let err = fixed_beam_layout(&model).unwrap_err();
    assert_eq!(
        err,
        SloshError::NegativeFixedInertia {
            pitch_inertia: model.fixed.pitch_inertia
        }
    );
    assert!(
        err.to_string().starts_with("fixed pitch inertia = -"),
        "{err}"
    );
}
