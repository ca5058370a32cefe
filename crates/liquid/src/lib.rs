//! The vehicle's propellant: each tank's slosh model from its geometry, fill and the flight's axial
//! acceleration, and the liquid the structure carries (frozen, or only the fixed parts when slosh is on).
//!
//! The glue between the vehicle description and the slosh physics: `clusterflex-slosh` knows nothing of
//! vehicles, `clusterflex-structure` nothing of slosh.
#![deny(missing_docs)]

mod frozen;

pub use frozen::frozen_liquid;

use clusterflex_model::{
    LiquidPitchInertia, RingBaffle, Tank, TankShape as VehicleTankShape, Vehicle,
};
use clusterflex_slosh::{
    fixed_beam_layout, slosh_model, station_of_height, DampingModel, LiquidInertia, ModeOverride,
    SloshError, SloshInput, SloshModel, SloshOverrides, TankShape,
};
use clusterflex_structure::{LiquidLoad, LiquidPoint};

/// One tank's slosh model, located on the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct TankSlosh {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Tank name.
    pub tank: String,
    /// Body station of the tank bottom, m.
    pub bottom: f64,
    /// Which damping model produced the damping ratios.
    pub damping_source: DampingSource,
    /// The equivalent mechanical model (heights above the tank bottom).
    pub model: SloshModel,
}

/// Which of the file's damping settings gives a tank's slosh damping ratios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DampingSource {
    /// The tank's own `slosh.damping_ratio`.
    GivenForTank,
    /// `flight.slosh_damping_ratio`, the default.
    GivenForFlight,
    /// The smooth-wall estimate from `slosh.kinematic_viscosity`.
    SmoothWall,
    /// The Miles ring-baffle estimate from `slosh.ring_baffle`.
    RingBaffle,
}

impl DampingSource {
    /// The words every product shows, e.g. `given (tank)`.
    pub fn name(self) -> &'static str {
        match self {
            DampingSource::GivenForTank => "given (tank)",
            DampingSource::GivenForFlight => "given (flight)",
            DampingSource::SmoothWall => "smooth wall",
            DampingSource::RingBaffle => "ring baffle",
        }
    }
}

impl std::fmt::Display for DampingSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl TankSlosh {
    /// Body station of slosh mode `k` (0-based): tank bottom − height, m.
    pub fn mode_station(&self, k: usize) -> f64 {
        station_of_height(self.bottom, self.model.modes[k].height)
    }
}

/// A tank's slosh model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("body `{body}`, tank `{tank}`")]
pub struct LiquidError {
    /// Body name.
    pub body: String,
    /// Tank name.
    pub tank: String,
    /// The slosh error.
    pub source: SloshError,
}

/// The slosh input of one tank at the vehicle's flight condition.
fn slosh_input(vehicle: &Vehicle, tank: &Tank) -> (SloshInput, DampingSource) {
    let settings = &tank.slosh;
    let (damping, damping_source) = match (
        settings.damping_ratio,
        settings.kinematic_viscosity,
        settings.ring_baffle,
    ) {
        (Some(z), _, _) => (DampingModel::Given(z), DampingSource::GivenForTank),
        (_, Some(nu), _) => (
            DampingModel::SmoothWall {
                kinematic_viscosity: nu,
            },
            DampingSource::SmoothWall,
        ),
        (
            _,
            _,
            Some(RingBaffle {
                width,
                depth_below_surface,
                wave_amplitude,
            }),
        ) => (
            DampingModel::RingBaffles {
                width,
                depth_below_surface,
                wave_amplitude,
            },
            DampingSource::RingBaffle,
        ),
        _ => (
            DampingModel::Given(vehicle.flight.slosh_damping_ratio),
            DampingSource::GivenForFlight,
        ),
    };
    let shape = match tank.shape {
        VehicleTankShape::Cylinder => TankShape::Cylinder {
            radius: tank.radius,
        },
        VehicleTankShape::Sphere => TankShape::Sphere {
            radius: tank.radius,
        },
    };
    let modes = settings
        .modes
        .iter()
        .map(|o| ModeOverride {
            angular_frequency: o.angular_frequency,
            mass: o.mass,
            height: o.station.map(|x| tank.bottom - x),
            damping_ratio: o.damping_ratio,
        })
        .collect();
    let input = SloshInput {
        shape,
        tank_height: tank.bottom - tank.top,
        liquid_mass: tank.liquid_mass,
        density: tank.density,
        axial_acceleration: vehicle.flight.axial_acceleration,
        n_modes: settings.n_modes,
        damping,
        overrides: SloshOverrides {
            modes,
            ..SloshOverrides::default()
        },
        liquid_inertia: match settings.liquid_inertia {
            LiquidPitchInertia::PotentialFlow => LiquidInertia::PotentialFlow,
            LiquidPitchInertia::Frozen => LiquidInertia::Frozen,
        },
    };
    (input, damping_source)
}

/// Every tank's slosh model, in `Vehicle::tanks` order.
pub fn vehicle_slosh(vehicle: &Vehicle) -> Result<Vec<TankSlosh>, LiquidError> {
    vehicle
        .tanks()
        .map(|(body, tank)| {
            let (input, damping_source) = slosh_input(vehicle, tank);
            let model = slosh_model(&input).map_err(|source| LiquidError {
                body: vehicle.bodies[body].name.clone(),
                tank: tank.name.clone(),
                source,
            })?;
            Ok(TankSlosh {
                body,
                tank: tank.name.clone(),
                bottom: tank.bottom,
                damping_source,
                model,
            })
        })
        .collect()
}

/// The liquid the structure carries when slosh is modelled: each tank's fixed part, laid as a linear line
/// density over the liquid column plus a point mass and inertia at the fixed CG (see
/// `clusterflex_slosh::fixed_beam_layout`). Mass, CG and pitch inertia of fixed part + slosh masses equal
/// those of the frozen liquid (tested).
pub fn fixed_liquid(
    vehicle: &Vehicle,
    slosh: &[TankSlosh],
) -> Result<Vec<LiquidLoad>, LiquidError> {
    slosh
        .iter()
        .map(|ts| {
            let layout = fixed_beam_layout(&ts.model).map_err(|source| LiquidError {
                body: vehicle.bodies[ts.body].name.clone(),
                tank: ts.tank.clone(),
                source,
            })?;
            let surface = ts.bottom - layout.column_length;
            let profile = if layout.line_density_bottom > 0.0 || layout.line_density_surface > 0.0 {
                vec![
                    (surface, layout.line_density_surface),
                    (ts.bottom, layout.line_density_bottom),
                ]
            } else {
                Vec::new()
            };
            let point = (layout.point_mass > 0.0 || layout.point_pitch_inertia > 0.0).then(|| {
                LiquidPoint {
                    station: station_of_height(ts.bottom, layout.point_height),
                    mass: layout.point_mass,
                    pitch_inertia: layout.point_pitch_inertia,
                }
            });
            Ok(LiquidLoad {
                body: ts.body,
                tank: ts.tank.clone(),
                profile,
                point,
            })
        })
        .collect()
}
