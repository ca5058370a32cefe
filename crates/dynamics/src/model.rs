//! Vehicle → [`CoupledModel`]: the structure (with the frozen or fixed liquid), its free–free modes, the
//! slosh masses, and every force point of the coupled equations, all in modal coordinates.

use crate::control::{control_law, rigid_body_gains, ControlLaw, RigidBodyGains, RigidBodyPlant};
use crate::error::DynamicsError;
use clusterflex_liquid::{fixed_liquid, frozen_liquid, vehicle_slosh, TankSlosh};
use clusterflex_model::{BoosterKinematics, ConnectionKind, ControlKind, Vehicle};
use clusterflex_structure::{
    build_structure, eval_row, structure_modes, BeamModel, BeamModelKind, LiquidLoad, ModalBasis,
    StructureOptions,
};
use faer::Mat;

/// Default number of elastic modes kept.
pub const DEFAULT_N_MODES: usize = 20;

/// Gauss–Legendre points per element for the aerodynamic integrals. Four points integrate a degree-7
/// polynomial exactly; the linear integrand (constant dC_Nα/dx × cubic α × cubic φ) has degree 6.
pub(crate) const GAUSS_4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// What goes into the coupled model.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicsOptions {
    /// Multi-beam (core and boosters bend) or single-beam (boosters follow the core).
    pub kind: BeamModelKind,
    /// Override every connection's kind (`None`: as in the file).
    pub connection: Option<ConnectionKind>,
    /// Override every booster's kinematics, pin or chord (`None`: as in the file).
    pub kinematics: Option<BoosterKinematics>,
    /// Slosh masses on (each tank's liquid split into slosh modes and a fixed part) or off (frozen liquid).
    pub slosh: bool,
    /// Attitude control: PD (with the file's optional filter) or open loop.
    pub control: ControlKind,
    /// Elastic modes kept (0 keeps a rigid vehicle).
    pub n_modes: usize,
    /// Aerodynamic normal force and axial drag.
    pub aero: bool,
    /// Engine thrust.
    pub thrust: bool,
    /// Gravity (nonlinear model only; see docs/dynamics.md for why the time-slice linear model has none).
    pub gravity: bool,
    /// Structural modal damping, slosh damping and connection dampers.
    pub damping: bool,
    /// Motion of the gimballed engine masses (tail-wags-dog), for engines that give one.
    pub tail_wags_dog: bool,
}

impl Default for DynamicsOptions {
    /// Multi-beam, connections as in the file, slosh on, PD control, 20 modes, aero and thrust on,
    /// gravity off, damping on, tail-wags-dog on.
    fn default() -> Self {
        DynamicsOptions {
            kind: BeamModelKind::Multi,
            connection: None,
            kinematics: None,
            slosh: true,
            control: ControlKind::Pd,
            n_modes: DEFAULT_N_MODES,
            aero: true,
            thrust: true,
            gravity: false,
            damping: true,
            tail_wags_dog: true,
        }
    }
}

impl DynamicsOptions {
    /// The defaults with the controller kind of the vehicle file.
    pub fn for_vehicle(vehicle: &Vehicle) -> DynamicsOptions {
        DynamicsOptions {
            control: vehicle.control.kind,
            ..DynamicsOptions::default()
        }
    }
}

/// A structure point in modal form: the lateral displacement w = `shape`·η (m) and the slope
/// dw/dX = `slope`·η (rad) at one station, X the core station (positive aft).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalPoint {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Core station X, m.
    pub core_x: f64,
    /// Arm d = X_cg − X from the structure CG, m (positive when the point is forward of the CG).
    pub arm: f64,
    /// φᵢ at the point, one per kept mode, m/√kg.
    pub shape: Vec<f64>,
    /// dφᵢ/dX at the point, one per kept mode, rad/√kg (X positive aft).
    pub slope: Vec<f64>,
}

/// One slosh mode as a point mass on a spring in its tank.
#[derive(Debug, Clone, PartialEq)]
pub struct SloshPoint {
    /// Tank name.
    pub tank: String,
    /// Mode number from 1.
    pub mode: usize,
    /// Where the slosh mass sits (station = tank bottom − slosh-mass height).
    pub point: ModalPoint,
    /// Slosh mass m_n, kg.
    pub mass: f64,
    /// Spring k_n, N/m.
    pub stiffness: f64,
    /// Dashpot c_n, N s/m (0 with damping off).
    pub damping: f64,
}

/// The moving part of a gimballed engine (tail-wags-dog).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineMass {
    /// Mass m_e, kg.
    pub mass: f64,
    /// Pitch inertia about its own CG, kg m² (= inertia about the gimbal − m_e l_e²).
    pub inertia_about_cg: f64,
    /// CG distance l_e aft of the gimbal, m.
    pub cg_offset: f64,
}

/// An engine: thrust along the local body axis at the gimbal.
#[derive(Debug, Clone, PartialEq)]
pub struct EnginePoint {
    /// Engine name.
    pub name: String,
    /// Gimbal point.
    pub point: ModalPoint,
    /// Thrust T, N (0 with thrust off).
    pub thrust: f64,
    /// Takes the gimbal deflection δ.
    pub gimbaled: bool,
    /// Moving mass, if modelled and tail-wags-dog is on.
    pub moving_mass: Option<EngineMass>,
}

/// One aerodynamic quadrature point.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroPoint {
    /// The point.
    pub point: ModalPoint,
    /// q S (dC_Nα/dx) × Gauss weight × element half-length: normal force per rad of local angle of
    /// attack, N/rad.
    pub normal_force_slope: f64,
}

/// An elastic connection: deflection Δ = w_booster − w_core = `relative_shape`·η, m.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionPoint {
    /// Connection name.
    pub name: String,
    /// Δφᵢ, one per kept mode, m/√kg.
    pub relative_shape: Vec<f64>,
    /// Lateral stiffness, N/m.
    pub stiffness: f64,
    /// Lateral damping, N s/m.
    pub damping: f64,
}

/// The flight condition as the equations use it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightData {
    /// Dynamic pressure q, Pa (frozen over the time slice).
    pub dynamic_pressure: f64,
    /// Airspeed V, m/s (frozen along the path for the aerodynamics).
    pub velocity: f64,
    /// Axial acceleration a of the reference motion, m/s²: (thrust − drag)/total mass with the options'
    /// forces (equals `flight.axial_acceleration` with thrust and aero on).
    pub axial_acceleration: f64,
    /// Axial drag D, N: Σ T − m a_x from the flight condition (0 with aero off).
    pub drag: f64,
    /// Gravity g, m/s² (0 with gravity off).
    pub gravity: f64,
    /// Flight-path angle γ of the reference path above the horizontal, rad.
    pub flight_path_angle: f64,
}

/// The assembled coupled model of one time slice: a plant and the control law chosen for it.
///
/// Built whole by [`coupled_model`] in one expression from its two parts (the plant first: the
/// structure, its modes, the points and the flight condition; then the control law from the plant's
/// rigid-body figures), and read-only after: the fields are private and read through the accessors,
/// so the per-mode lists, the points' shapes and the basis keep one length ([`CoupledModel::n_modes`]).
#[derive(Debug, Clone)]
pub struct CoupledModel {
    /// Everything but the controller.
    plant: Plant,
    /// Controller and actuator.
    control: ControlLaw,
}

/// The plant of a coupled model: the structure in modal form, the points the forces act at and the
/// flight condition (everything the control law is chosen from).
#[derive(Debug, Clone)]
struct Plant {
    /// The options it was built with.
    options: DynamicsOptions,
    /// Body names, `Vehicle::bodies` order.
    body_names: Vec<String>,
    /// The structure (carrying frozen liquid, or only the fixed parts with slosh on).
    beam: BeamModel,
    /// Its free–free modes: the elastic ones are the kept modes ([`CoupledModel::n_modes`]), and every
    /// per-mode field (ω, ζ, G, the points' shapes) has one entry per kept mode.
    basis: ModalBasis,
    /// Structure mass m_s, kg (without slosh masses and moving engine masses).
    structure_mass: f64,
    /// Structure CG, core station, m.
    structure_cg_x: f64,
    /// Structure pitch inertia about its CG, kg m².
    structure_pitch_inertia: f64,
    /// ωᵢ of the kept modes, rad/s.
    angular_frequency: Vec<f64>,
    /// Modal damping ratio ζᵢ (0 with damping off).
    damping_ratio: Vec<f64>,
    /// G = Φᵀ M_translation Φ, n_modes × n_modes: ∫ w² dm = ηᵀ G η (the change of pitch inertia with
    /// deformation; the point inertias J are excluded).
    deformation_inertia: Mat<f64>,
    /// Connection damping in modal form, Σ c Δφ Δφᵀ, n_modes × n_modes, N s/m per (√kg)².
    connection_damping: Mat<f64>,
    /// Slosh masses (empty with slosh off).
    slosh: Vec<SloshPoint>,
    /// Engines.
    engines: Vec<EnginePoint>,
    /// Aerodynamic quadrature points (empty with aero off).
    aero: Vec<AeroPoint>,
    /// Nose (vertex) of every body, `Vehicle::bodies` order.
    noses: Vec<ModalPoint>,
    /// Elastic connections (rigid ones have no deflection).
    connections: Vec<ConnectionPoint>,
    /// Attitude sensor on the core.
    attitude_sensor: ModalPoint,
    /// Rate gyro on the core.
    rate_gyro: ModalPoint,
    /// Flight condition.
    flight: FlightData,
}

impl CoupledModel {
    /// The options it was built with.
    pub fn options(&self) -> &DynamicsOptions {
        &self.plant.options
    }

    /// Body names, `Vehicle::bodies` order.
    pub fn body_names(&self) -> &[String] {
        &self.plant.body_names
    }

    /// The structure (carrying frozen liquid, or only the fixed parts with slosh on).
    pub fn beam(&self) -> &BeamModel {
        &self.plant.beam
    }

    /// Its free–free modes; the elastic ones are the kept modes.
    pub fn basis(&self) -> &ModalBasis {
        &self.plant.basis
    }

    /// Structure mass m_s, kg (without slosh masses and moving engine masses).
    pub fn structure_mass(&self) -> f64 {
        self.plant.structure_mass
    }

    /// Structure CG, core station, m.
    pub fn structure_cg_x(&self) -> f64 {
        self.plant.structure_cg_x
    }

    /// Structure pitch inertia about its CG, kg m².
    pub fn structure_pitch_inertia(&self) -> f64 {
        self.plant.structure_pitch_inertia
    }

    /// ωᵢ of the kept modes, rad/s, `n_modes` of them.
    pub fn angular_frequency(&self) -> &[f64] {
        &self.plant.angular_frequency
    }

    /// Modal damping ratio ζᵢ (0 with damping off), `n_modes` of them.
    pub fn damping_ratio(&self) -> &[f64] {
        &self.plant.damping_ratio
    }

    /// Slosh masses, in coordinate order (empty with slosh off).
    pub fn slosh(&self) -> &[SloshPoint] {
        &self.plant.slosh
    }

    /// Engines.
    pub fn engines(&self) -> &[EnginePoint] {
        &self.plant.engines
    }

    /// Aerodynamic quadrature points (empty with aero off).
    pub fn aero(&self) -> &[AeroPoint] {
        &self.plant.aero
    }

    /// Elastic connections (rigid ones have no deflection).
    pub fn connections(&self) -> &[ConnectionPoint] {
        &self.plant.connections
    }

    /// Attitude sensor on the core.
    pub fn attitude_sensor(&self) -> &ModalPoint {
        &self.plant.attitude_sensor
    }

    /// Flight condition.
    pub fn flight(&self) -> &FlightData {
        &self.plant.flight
    }

    /// Controller and actuator.
    pub fn control(&self) -> &ControlLaw {
        &self.control
    }

    /// Elastic modes kept: the basis's elastic modes, the one place their number is stored.
    pub fn n_modes(&self) -> usize {
        self.plant.basis.modes.len()
    }

    /// Total mass, kg: structure, slosh masses and moving engine masses.
    pub fn total_mass(&self) -> f64 {
        self.plant.mass_budget().total_mass()
    }

    /// Total CG, core station, m.
    pub fn total_cg_x(&self) -> f64 {
        self.plant.mass_budget().total_cg_x()
    }

    /// Total pitch inertia about the total CG, kg m² (moving engines' own inertia included).
    pub fn total_pitch_inertia(&self) -> f64 {
        self.plant.mass_budget().total_pitch_inertia()
    }

    /// φᵢ and dφᵢ/dX (X positive aft) of the kept modes at station `x` (m from the body's nose) of body
    /// `body`: the modal data any independent assembly of the equations needs.
    pub fn mode_shape(&self, body: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
        self.plant.modal_structure().mode_shape(body, x)
    }

    /// G = Φᵀ M_translation Φ, n_modes × n_modes (see the field).
    pub(crate) fn deformation_inertia(&self) -> &Mat<f64> {
        &self.plant.deformation_inertia
    }

    /// Connection damping in modal form, n_modes × n_modes.
    pub(crate) fn connection_damping(&self) -> &Mat<f64> {
        &self.plant.connection_damping
    }

    /// Nose (vertex) of every body, `Vehicle::bodies` order.
    pub(crate) fn noses(&self) -> &[ModalPoint] {
        &self.plant.noses
    }

    /// Rate gyro on the core.
    pub(crate) fn rate_gyro(&self) -> &ModalPoint {
        &self.plant.rate_gyro
    }

    /// The same plant under another control law.
    pub(crate) fn with_control(&self, control: ControlLaw) -> CoupledModel {
        CoupledModel {
            plant: self.plant.clone(),
            control,
        }
    }
}

impl Plant {
    fn mass_budget(&self) -> MassBudget<'_> {
        MassBudget {
            structure_mass: self.structure_mass,
            structure_cg_x: self.structure_cg_x,
            structure_pitch_inertia: self.structure_pitch_inertia,
            slosh: &self.slosh,
            engines: &self.engines,
        }
    }

    fn modal_structure(&self) -> ModalStructure<'_> {
        ModalStructure {
            beam: &self.beam,
            basis: &self.basis,
        }
    }

    /// See [`MassBudget::rigid_body_plant`].
    fn rigid_body_plant(&self) -> RigidBodyPlant {
        self.mass_budget().rigid_body_plant(&self.aero)
    }
}

/// The structure in modal form while the coupled model is being built: its mesh and the kept modes
/// (every elastic mode of the basis).
struct ModalStructure<'a> {
    beam: &'a BeamModel,
    basis: &'a ModalBasis,
}

impl ModalStructure<'_> {
    /// See [`CoupledModel::mode_shape`].
    fn mode_shape(&self, body: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
        let (w_row, slope_row) = self.beam.point_rows(body, x);
        let modes = &self.basis.modes;
        (
            modes.iter().map(|m| eval_row(&w_row, &m.shape)).collect(),
            modes
                .iter()
                .map(|m| eval_row(&slope_row, &m.shape))
                .collect(),
        )
    }

    fn modal_point(&self, vehicle: &Vehicle, body: usize, x: f64) -> ModalPoint {
        let (shape, slope) = self.mode_shape(body, x);
        let core_x = vehicle.bodies[body].core_station(x);
        ModalPoint {
            body,
            core_x,
            arm: self.basis.rigid.cg_core_x - core_x,
            shape,
            slope,
        }
    }
}

/// The masses of the coupled model: the structure's and the points beside it (slosh masses, moving
/// engine masses).
struct MassBudget<'a> {
    structure_mass: f64,
    structure_cg_x: f64,
    structure_pitch_inertia: f64,
    slosh: &'a [SloshPoint],
    engines: &'a [EnginePoint],
}

impl MassBudget<'_> {
    fn total_mass(&self) -> f64 {
        self.structure_mass + self.points().map(|(m, _)| m).sum::<f64>()
    }

    /// Mass points other than the structure: (mass kg, arm m of its rest position from the structure CG,
    /// positive forward).
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let slosh = self.slosh.iter().map(|s| (s.mass, s.point.arm));
        let engines = self
            .engines
            .iter()
            .filter_map(|e| e.moving_mass.map(|m| (m.mass, e.point.arm - m.cg_offset)));
        slosh.chain(engines)
    }

    fn total_cg_x(&self) -> f64 {
        let moment: f64 = self.points().map(|(m, d)| m * d).sum();
        self.structure_cg_x - moment / self.total_mass()
    }

    fn total_pitch_inertia(&self) -> f64 {
        let shift = self.structure_cg_x - self.total_cg_x();
        let engines: f64 = self
            .engines
            .iter()
            .filter_map(|e| e.moving_mass)
            .map(|m| m.inertia_about_cg)
            .sum();
        self.structure_pitch_inertia
            + self.structure_mass * shift * shift
            + self
                .points()
                .map(|(m, d)| m * (d - shift).powi(2))
                .sum::<f64>()
            + engines
    }

    /// The rigid-body figures of the default gains: total pitch inertia, the aerodynamic and gimballed
    /// thrust moments about the total CG.
    fn rigid_body_plant(&self, aero: &[AeroPoint]) -> RigidBodyPlant {
        let cg = self.total_cg_x();
        let gimballed = self.engines.iter().filter(|e| e.gimbaled);
        RigidBodyPlant {
            pitch_inertia: self.total_pitch_inertia(),
            normal_force_moment: aero
                .iter()
                .map(|p| p.normal_force_slope * (cg - p.point.core_x))
                .sum(),
            gimballed_thrust: gimballed.clone().map(|e| e.thrust).sum(),
            gimballed_thrust_moment: gimballed.map(|e| e.thrust * (e.point.core_x - cg)).sum(),
        }
    }
}

/// Builds the structure (with the slosh split when slosh is on), its modes and the coupled equations' data,
/// then the control law of `options.control` for that plant ([`ControlLaw`]: the file's gains or the
/// defaults of [`default_gains`], the file's filter, the actuator).
///
/// # Errors
/// The liquid's, the structure's and the modes' errors; [`DynamicsError::NoControlAuthority`] when the
/// default gains are needed and the vehicle has no gimballed thrust aft of the CG; the filter's
/// realization error.
pub fn coupled_model(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
) -> Result<CoupledModel, DynamicsError> {
    let plant = plant(vehicle, options)?;
    let control = control_law(vehicle, &plant.rigid_body_plant(), options.control)?;
    Ok(CoupledModel { plant, control })
}

/// The plant of [`coupled_model`].
fn plant(vehicle: &Vehicle, options: &DynamicsOptions) -> Result<Plant, DynamicsError> {
    let tanks = if options.slosh {
        vehicle_slosh(vehicle)?
    } else {
        Vec::new()
    };
    let liquid = if options.slosh {
        fixed_liquid(vehicle, &tanks)?
    } else {
        frozen_liquid(vehicle)
    };
    let structure_options = StructureOptions {
        kind: options.kind,
        connection: options.connection,
        kinematics: options.kinematics,
        liquid,
    };
    let beam = build_structure(vehicle, &structure_options)?;
    let basis = structure_modes(vehicle, &beam, options.n_modes)?;
    let n_modes = basis.modes.len();
    let flight = &vehicle.flight;
    let zeta = if options.damping {
        flight.structural_damping_ratio
    } else {
        0.0
    };
    let modal = ModalStructure {
        beam: &beam,
        basis: &basis,
    };
    let connections = connection_points(&modal, options.damping);
    let slosh = slosh_points(vehicle, &modal, &tanks, options.damping);
    let engines = engine_points(vehicle, &modal, options);
    let aero = if options.aero {
        aero_points(vehicle, &modal)
    } else {
        Vec::new()
    };
    let budget = MassBudget {
        structure_mass: basis.rigid.mass,
        structure_cg_x: basis.rigid.cg_core_x,
        structure_pitch_inertia: basis.rigid.pitch_inertia,
        slosh: &slosh,
        engines: &engines,
    };
    let nominal_thrust: f64 = vehicle
        .bodies
        .iter()
        .flat_map(|b| &b.engines)
        .map(|e| e.thrust)
        .sum();
    let total_mass = budget.total_mass();
    let drag = if options.aero {
        nominal_thrust - total_mass * flight.axial_acceleration
    } else {
        0.0
    };
    let thrust: f64 = engines.iter().map(|e| e.thrust).sum();
    Ok(Plant {
        options: options.clone(),
        body_names: vehicle.bodies.iter().map(|b| b.name.clone()).collect(),
        structure_mass: basis.rigid.mass,
        structure_cg_x: basis.rigid.cg_core_x,
        structure_pitch_inertia: basis.rigid.pitch_inertia,
        angular_frequency: basis.modes.iter().map(|m| m.angular_frequency).collect(),
        damping_ratio: vec![zeta; n_modes],
        deformation_inertia: deformation_inertia(vehicle, &modal, &structure_options.liquid),
        connection_damping: connection_damping(&connections, n_modes),
        noses: (0..vehicle.bodies.len())
            .map(|b| modal.modal_point(vehicle, b, 0.0))
            .collect(),
        attitude_sensor: modal.modal_point(vehicle, 0, vehicle.sensors.attitude_core_x),
        rate_gyro: modal.modal_point(vehicle, 0, vehicle.sensors.rate_gyro_core_x),
        flight: FlightData {
            dynamic_pressure: flight.dynamic_pressure,
            velocity: flight.velocity,
            axial_acceleration: (thrust - drag) / total_mass,
            drag,
            gravity: if options.gravity { flight.gravity } else { 0.0 },
            flight_path_angle: flight.flight_path_angle,
        },
        connections,
        slosh,
        engines,
        aero,
        beam,
        basis,
    })
}

/// Connection damping in modal form, Σ c Δφ Δφᵀ, `n_modes × n_modes`.
fn connection_damping(connections: &[ConnectionPoint], n_modes: usize) -> Mat<f64> {
    let mut damping = Mat::zeros(n_modes, n_modes);
    for c in connections {
        for i in 0..n_modes {
            for j in 0..n_modes {
                damping[(i, j)] += c.damping * c.relative_shape[i] * c.relative_shape[j];
            }
        }
    }
    damping
}

/// Every tank's slosh modes as point masses on springs.
fn slosh_points(
    vehicle: &Vehicle,
    modal: &ModalStructure,
    tanks: &[TankSlosh],
    damping: bool,
) -> Vec<SloshPoint> {
    tanks
        .iter()
        .flat_map(|t| {
            t.model.modes.iter().enumerate().map(|(k, m)| SloshPoint {
                tank: t.tank.clone(),
                mode: k + 1,
                point: modal.modal_point(vehicle, t.body, t.mode_station(k)),
                mass: m.mass,
                stiffness: m.stiffness,
                damping: if damping { m.damping_coefficient } else { 0.0 },
            })
        })
        .collect()
}

/// The default PD gains of `cm` from its rigid-body figures (μ_α, μ_c): see [`RigidBodyGains`] and
/// docs/dynamics.md §6.
///
/// # Errors
/// [`DynamicsError::NoControlAuthority`] without gimballed thrust, or with its thrust at or ahead of
/// the CG.
pub fn default_gains(cm: &CoupledModel) -> Result<RigidBodyGains, DynamicsError> {
    rigid_body_gains(&cm.plant.rigid_body_plant())
}

/// G = I − Σ J φ′ φ′ᵀ over every point inertia J of the structure (point masses and fixed-liquid
/// inertias), since ΦᵀMΦ = I and M = M_translation + Σ J (slope row)(slope row)ᵀ.
fn deformation_inertia(
    vehicle: &Vehicle,
    modal: &ModalStructure,
    liquid: &[LiquidLoad],
) -> Mat<f64> {
    let n = modal.basis.modes.len();
    let mut g = Mat::identity(n, n);
    let point_inertias = vehicle
        .bodies
        .iter()
        .enumerate()
        .flat_map(|(b, body)| {
            body.point_masses
                .iter()
                .map(move |p| (b, p.x, p.pitch_inertia))
        })
        .chain(
            liquid
                .iter()
                .filter_map(|l| l.point.map(|p| (l.body, p.station, p.pitch_inertia))),
        );
    for (b, x, j) in point_inertias {
        // Point inertias sit on nodes, where the Hermite slope row is the nodal rotation DOF.
        let (_, slope) = modal.mode_shape(b, x);
        for i in 0..n {
            for k in 0..n {
                g[(i, k)] -= j * slope[i] * slope[k];
            }
        }
    }
    g
}

fn connection_points(modal: &ModalStructure, damping: bool) -> Vec<ConnectionPoint> {
    modal
        .beam
        .connections
        .iter()
        .filter(|l| l.kind == ConnectionKind::Elastic && modal.beam.kind == BeamModelKind::Multi)
        .map(|l| {
            let booster = modal.mode_shape(l.booster, l.booster_x).0;
            let core = modal.mode_shape(0, l.core_x).0;
            ConnectionPoint {
                name: l.name.clone(),
                relative_shape: booster.iter().zip(&core).map(|(b, c)| b - c).collect(),
                stiffness: l.lateral_stiffness,
                damping: if damping { l.lateral_damping } else { 0.0 },
            }
        })
        .collect()
}

fn engine_points(
    vehicle: &Vehicle,
    modal: &ModalStructure,
    options: &DynamicsOptions,
) -> Vec<EnginePoint> {
    vehicle
        .bodies
        .iter()
        .enumerate()
        .flat_map(|(b, body)| body.engines.iter().map(move |e| (b, e)))
        .map(|(b, e)| EnginePoint {
            name: e.name.clone(),
            point: modal.modal_point(vehicle, b, e.x),
            thrust: if options.thrust { e.thrust } else { 0.0 },
            gimbaled: e.gimbaled,
            moving_mass: e
                .gimballed_mass
                .filter(|_| options.tail_wags_dog && e.gimbaled)
                .map(|g| EngineMass {
                    mass: g.mass,
                    inertia_about_cg: (g.inertia_about_gimbal - g.mass * g.cg_offset * g.cg_offset)
                        .max(0.0),
                    cg_offset: g.cg_offset,
                }),
        })
        .collect()
}

/// Gauss points of every aerodynamic segment, split at the mesh nodes so each piece is one element.
fn aero_points(vehicle: &Vehicle, modal: &ModalStructure) -> Vec<AeroPoint> {
    let q_s = vehicle.flight.dynamic_pressure * vehicle.flight.reference_area;
    let mut points = Vec::new();
    for (b, body) in vehicle.bodies.iter().enumerate() {
        let nodes = &modal.beam.bodies[b].nodes;
        for seg in &body.aero {
            let mut cuts: Vec<f64> = vec![seg.x0, seg.x1];
            cuts.extend(nodes.iter().copied().filter(|&x| x > seg.x0 && x < seg.x1));
            cuts.sort_by(f64::total_cmp);
            for w in cuts.windows(2) {
                let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
                for &(xi, weight) in &GAUSS_4 {
                    points.push(AeroPoint {
                        point: modal.modal_point(vehicle, b, mid + half * xi),
                        normal_force_slope: q_s * seg.dcna_dx * weight * half,
                    });
                }
            }
        }
    }
    points
}
