//! Structural loads along every body by force summation (docs/loads.md): shear V, bending moment M and
//! axial load N at chosen stations, the forces in every connection, the equivalent axial line load and
//! the envelopes of a run, with the mode-displacement form (−EI w″ and its derivative, k Δ + c Δ̇) beside
//! them as a check.
//!
//! Every force on a body is an [`Item`]: a body-frame force (F₁ along e₁, F₂ along e₂) at a point
//! (A, B) from the structure CG, with a pure moment C, at a body station. The applied forces (thrust,
//! aerodynamics, drag, gravity) and the inertia forces −m r̈ of every mass (the distributed structure at
//! Gauss points, point masses and their pitch inertia, slosh masses, moving engine masses) come from the
//! model's own equations (`linear` for the linear model, `nonlinear` for the nonlinear one), so each
//! body's items balance exactly where the equations say the vehicle does. The loads at a station are
//! those the aft part exerts on the part forward of the station.
//!
//! Bending loads are per plane ([`PLANES`]: the planar model has the pitch plane only), so a second
//! bending plane adds a plane, not new fields.

mod linear;
mod nonlinear;

use crate::error::DynamicsError;
use crate::model::{CoupledModel, GAUSS_4};
use clusterflex_model::{ConnectionKind, Vehicle};
use clusterflex_structure::{element, eval_row, BeamModelKind, DofRow};

pub(crate) use linear::linear_load_rows;
pub(crate) use nonlinear::sample_loads as nonlinear_sample_loads;

/// Default number of load stations per body (nose and tail included).
pub const DEFAULT_STATIONS_PER_BODY: usize = 20;

/// The bending planes whose shear and moment are recovered, in the order of [`PlaneLoads`] vectors.
pub const PLANES: [&str; 1] = ["pitch"];

/// Where loads are recovered.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadStations {
    /// At most this many mesh nodes per body, evenly thinned, nose and tail included (at least 2).
    Nodes(usize),
    /// These body stations (m from each body's nose), one list per body in `Vehicle::bodies` order.
    Given(Vec<Vec<f64>>),
}

impl Default for LoadStations {
    fn default() -> Self {
        LoadStations::Nodes(DEFAULT_STATIONS_PER_BODY)
    }
}

/// A body-frame force on a body: F₁ along e₁ (toward the nose), F₂ along e₂, N, applied at (A, B),
/// m, from the structure CG along (e₁, e₂), with a pure moment C about e₃ = e₁ × e₂, N m, at body
/// station `station` (m).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Item {
    pub station: f64,
    pub f1: f64,
    pub f2: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

/// A mass of the structure as the load recovery integrates it: a Gauss point of the distributed
/// mass, or a concentrated mass on a node.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MassItem {
    /// Body station, m.
    pub station: f64,
    /// Arm d = X_cg − X, m.
    pub arm: f64,
    /// Mass, kg (Gauss weight × length × mass per length for a Gauss point).
    pub mass: f64,
    /// Pitch inertia about its own centre, kg m².
    pub inertia: f64,
    /// φᵢ, m/√kg, and dφᵢ/dX, rad/√kg, of the kept modes.
    pub shape: Vec<f64>,
    pub slope: Vec<f64>,
}

/// A load station with the rows its loads need.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StationData {
    pub body: usize,
    /// Body station, m.
    pub x: f64,
    pub arm: f64,
    /// φᵢ at the station (its deflection w = φ·η).
    pub shape: Vec<f64>,
    /// Mode-displacement rows: −EI φᵢ″ (N m per √kg m) and −(EI φᵢ″)′ (N per √kg m); `None` on a
    /// body that does not bend.
    pub moment_modal: Option<Vec<f64>>,
    pub shear_modal: Option<Vec<f64>>,
    /// Shell radius, m.
    pub radius: Option<f64>,
}

/// A connection as the load recovery sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LinkData {
    pub name: String,
    pub kind: ConnectionKind,
    pub booster: usize,
    pub booster_x: f64,
    pub core_x: f64,
    /// Arm of the core point, m; the pair of connection forces acts at the core point.
    pub arm: f64,
    /// φ at the core point (its deflection B = w_c).
    pub core_shape: Vec<f64>,
    /// Δφ = φ_booster − φ_core and Δφ′.
    pub relative_shape: Vec<f64>,
    pub relative_slope: Vec<f64>,
    /// Lateral stiffness and damping of an elastic connection of the multi-beam model (0 otherwise).
    pub stiffness: f64,
    pub damping: f64,
    /// Rotational stiffness carried by the multi-beam model (0 otherwise), N m/rad.
    pub rotational_stiffness: f64,
    /// Whether this is its booster's forward-most connection, which carries the booster's axial load.
    pub carries_axial: bool,
}

/// One booster's connection-force solve: unknowns u = (P_j lateral forces on the booster, then C_j
/// moments of its rotational connections); u = u₀ + K (b − A u₀) with A the 2 × n balance rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BoosterBalance {
    pub body: usize,
    pub links: Vec<usize>,
    /// Links whose moment is an unknown.
    pub moment_links: Vec<usize>,
    /// Balance rows, 2 × n row-major: lateral force, moment about the structure CG.
    pub rows: Vec<f64>,
    /// K = W Aᵀ (A W Aᵀ)⁻¹, n × 2 row-major.
    pub gain: Vec<f64>,
}

/// Everything the load recovery precomputes from the vehicle and the coupled model.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadModel {
    pub(crate) masses: Vec<Vec<MassItem>>,
    pub(crate) stations: Vec<StationData>,
    pub(crate) links: Vec<LinkData>,
    pub(crate) balances: Vec<BoosterBalance>,
    /// Core station of every body's nose, m.
    pub(crate) nose_core_x: Vec<f64>,
    pub(crate) body_names: Vec<String>,
    /// Body station where the drag acts (the structure CG on the core), m.
    pub(crate) drag_station: f64,
    /// Tolerance of "at the station", m.
    pub(crate) station_tolerance: Vec<f64>,
}

/// Loads of one sample, flat in station and link order.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SampleLoads {
    pub axial: Vec<f64>,
    pub shear: Vec<f64>,
    pub moment: Vec<f64>,
    pub link_lateral: Vec<f64>,
    pub link_moment: Vec<f64>,
    pub link_axial: Vec<f64>,
    /// k Δ + c Δ̇ of every connection (0 for a rigid one), N.
    pub link_lateral_modal: Vec<f64>,
}

/// Bending loads of one plane at one station.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneLoads {
    /// Shear V, N: the force along the plane's lateral axis (e₂ for pitch) that the aft part exerts on
    /// the part forward of the station, by force summation, one per sample.
    pub shear: Vec<f64>,
    /// Bending moment M, N m, about the plane's normal (e₃ = e₁ × e₂ for pitch) that the aft part
    /// exerts on the forward part, about the deformed section centre, by force summation.
    pub moment: Vec<f64>,
    /// The mode-displacement form −(EI w″)′, N (`None` on a body that does not bend).
    pub shear_modal: Option<Vec<f64>>,
    /// The mode-displacement form −EI w″, N m.
    pub moment_modal: Option<Vec<f64>>,
}

/// Loads at one station of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionLoads {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body name.
    pub body_name: String,
    /// Body station, m from the body's nose.
    pub x: f64,
    /// Shell radius, m, when the vehicle file gives one.
    pub radius: Option<f64>,
    /// Axial load N, N, compression positive: the force along e₁ that the aft part exerts on the
    /// forward part.
    pub axial: Vec<f64>,
    /// Bending loads, one per plane of [`PLANES`].
    pub planes: Vec<PlaneLoads>,
}

impl SectionLoads {
    /// Equivalent axial line load N_eq = N/(2πR) + |M|/(πR²), N/m (compression positive, the most
    /// compressed fibre; |M| the resultant over the planes), one per sample; `None` without a radius.
    pub fn line_load(&self) -> Option<Vec<f64>> {
        let r = self.radius?;
        Some(
            (0..self.axial.len())
                .map(|k| {
                    let moment = self
                        .planes
                        .iter()
                        .map(|p| p.moment[k] * p.moment[k])
                        .sum::<f64>()
                        .sqrt();
                    line_load(self.axial[k], moment, r)
                })
                .collect(),
        )
    }
}

/// Equivalent axial line load of a thin cylindrical shell of radius `radius` (m) under axial load
/// `axial` (N, compression positive) and bending moment magnitude `moment` (N m): N/(2πR) + |M|/(πR²),
/// N/m of circumference, at the most compressed fibre.
pub fn line_load(axial: f64, moment: f64, radius: f64) -> f64 {
    use std::f64::consts::PI;
    axial / (2.0 * PI * radius) + moment.abs() / (PI * radius * radius)
}

/// Loads in one plane of one connection.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneConnectionLoads {
    /// Lateral force the booster exerts on the core, N, by force summation (the booster's balance).
    pub force: Vec<f64>,
    /// The mode-displacement form k Δ + c Δ̇ of an elastic connection, N (`None` for a rigid one,
    /// whose force is a constraint force).
    pub force_modal: Option<Vec<f64>>,
    /// Moment the booster exerts on the core through a rotational spring, N m (zeros without one).
    pub moment: Vec<f64>,
}

/// Loads of one connection.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionLoads {
    /// Connection name.
    pub name: String,
    /// Rigid or elastic, after any override.
    pub kind: ConnectionKind,
    /// Booster body index.
    pub booster: usize,
    /// Axial force the booster exerts on the core along e₁ (toward the nose), N; the forward-most
    /// connection of each booster carries it, the others none.
    pub axial: Vec<f64>,
    /// Per plane of [`PLANES`].
    pub planes: Vec<PlaneConnectionLoads>,
}

/// Load histories of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadHistory {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Every load station, body by body, nose to tail.
    pub sections: Vec<SectionLoads>,
    /// Every connection, in file order.
    pub connections: Vec<ConnectionLoads>,
}

/// The smallest and largest value of a history and when they happen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Minimum.
    pub min: f64,
    /// Time of the minimum, s.
    pub t_min: f64,
    /// Maximum.
    pub max: f64,
    /// Time of the maximum, s.
    pub t_max: f64,
}

impl Extremes {
    /// Extremes of `values` sampled at `t` (the first sample of a tie).
    pub fn of(t: &[f64], values: &[f64]) -> Extremes {
        let mut e = Extremes {
            min: f64::INFINITY,
            t_min: f64::NAN,
            max: f64::NEG_INFINITY,
            t_max: f64::NAN,
        };
        for (&tk, &v) in t.iter().zip(values) {
            if v < e.min {
                (e.min, e.t_min) = (v, tk);
            }
            if v > e.max {
                (e.max, e.t_max) = (v, tk);
            }
        }
        e
    }
}

/// The envelope of one station over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeRow {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body name.
    pub body_name: String,
    /// Body station, m.
    pub x: f64,
    /// Shear extremes, N, per plane of [`PLANES`].
    pub shear: Vec<Extremes>,
    /// Bending moment extremes, N m, per plane of [`PLANES`].
    pub moment: Vec<Extremes>,
    /// Axial load extremes, N (compression positive).
    pub axial: Extremes,
    /// Equivalent axial line load extremes, N/m, when the body has a radius.
    pub line_load: Option<Extremes>,
}

impl LoadHistory {
    /// The envelope of every station: one row per body and station.
    pub fn envelope(&self) -> Vec<EnvelopeRow> {
        self.sections
            .iter()
            .map(|s| EnvelopeRow {
                body: s.body,
                body_name: s.body_name.clone(),
                x: s.x,
                shear: s
                    .planes
                    .iter()
                    .map(|p| Extremes::of(&self.t, &p.shear))
                    .collect(),
                moment: s
                    .planes
                    .iter()
                    .map(|p| Extremes::of(&self.t, &p.moment))
                    .collect(),
                axial: Extremes::of(&self.t, &s.axial),
                line_load: s.line_load().map(|n| Extremes::of(&self.t, &n)),
            })
            .collect()
    }

    /// The sections of body `body`, nose to tail.
    pub fn body_sections(&self, body: usize) -> impl Iterator<Item = &SectionLoads> + '_ {
        self.sections.iter().filter(move |s| s.body == body)
    }
}

/// The load model: stations, the structure's masses as Gauss points and node masses, and every
/// connection's force solve.
pub fn load_model(
    vehicle: &Vehicle,
    cm: &CoupledModel,
    stations: &LoadStations,
) -> Result<LoadModel, DynamicsError> {
    let station_lists = station_lists(cm, stations)?;
    let nose_core_x: Vec<f64> = cm.noses.iter().map(|p| p.core_x).collect();
    let masses = station_lists
        .iter()
        .enumerate()
        .map(|(b, list)| mass_items(cm, b, list))
        .collect();
    let stations = station_lists
        .iter()
        .enumerate()
        .flat_map(|(b, list)| list.iter().map(move |&x| (b, x)))
        .map(|(b, x)| station_data(vehicle, cm, b, x))
        .collect();
    let links = link_data(cm);
    let balances = booster_balances(vehicle, cm, &links)?;
    let core_length = *cm.beam.bodies[0].nodes.last().expect("a mesh has nodes");
    Ok(LoadModel {
        masses,
        stations,
        links,
        balances,
        body_names: cm.body_names.clone(),
        drag_station: (cm.structure_cg_x - nose_core_x[0]).clamp(0.0, core_length),
        nose_core_x,
        station_tolerance: cm
            .beam
            .bodies
            .iter()
            .map(|m| 1e-9 * m.nodes.last().expect("a mesh has nodes"))
            .collect(),
    })
}

fn station_lists(
    cm: &CoupledModel,
    stations: &LoadStations,
) -> Result<Vec<Vec<f64>>, DynamicsError> {
    let lengths: Vec<f64> = cm
        .beam
        .bodies
        .iter()
        .map(|m| *m.nodes.last().expect("a mesh has nodes"))
        .collect();
    match stations {
        LoadStations::Nodes(n) => {
            if *n < 2 {
                return Err(DynamicsError::OptionOutOfRange {
                    quantity: "load stations per body",
                    value: *n as f64,
                    allowed: "at least 2 (nose and tail)".into(),
                });
            }
            Ok(cm
                .beam
                .bodies
                .iter()
                .map(|m| thinned(&m.nodes, *n))
                .collect())
        }
        LoadStations::Given(lists) => {
            if lists.len() != lengths.len() {
                return Err(DynamicsError::OptionOutOfRange {
                    quantity: "load station lists",
                    value: lists.len() as f64,
                    allowed: format!("one per body ({})", lengths.len()),
                });
            }
            lists
                .iter()
                .zip(&lengths)
                .map(|(list, &length)| {
                    let mut list = list.clone();
                    if let Some(&bad) = list
                        .iter()
                        .find(|x| !(x.is_finite() && (0.0..=length).contains(*x)))
                    {
                        return Err(DynamicsError::OptionOutOfRange {
                            quantity: "load station",
                            value: bad,
                            allowed: format!("[0, {length}] m (the body)"),
                        });
                    }
                    list.sort_by(f64::total_cmp);
                    list.dedup();
                    Ok(list)
                })
                .collect()
        }
    }
}

/// At most `n` of `nodes`, evenly spaced in index, first and last included.
fn thinned(nodes: &[f64], n: usize) -> Vec<f64> {
    let last = nodes.len() - 1;
    if nodes.len() <= n {
        return nodes.to_vec();
    }
    let mut picked: Vec<f64> = (0..n)
        .map(|k| nodes[((k * last) as f64 / (n - 1) as f64).round() as usize])
        .collect();
    picked.dedup();
    picked
}

/// The structure's masses on body `b`: 4 Gauss points on every piece of every element (the elements
/// split at the load stations, so each station cuts between points), which integrate the inertia of
/// the linear mass per length times the cubic deflection (and its square, degree 7) exactly; and
/// the concentrated masses on the nodes.
fn mass_items(cm: &CoupledModel, b: usize, stations: &[f64]) -> Vec<MassItem> {
    let mesh = &cm.beam.bodies[b];
    let mut items = Vec::new();
    let mut item = |x: f64, mass: f64, inertia: f64| {
        let (shape, slope) = cm.mode_shape(b, x);
        items.push(MassItem {
            station: x,
            arm: cm.structure_cg_x - (cm.noses[b].core_x + x),
            mass,
            inertia,
            shape,
            slope,
        });
    };
    for (e, &[m1, m2]) in mesh.mass_per_length.iter().enumerate() {
        let (x1, x2) = (mesh.nodes[e], mesh.nodes[e + 1]);
        let mut cuts = vec![x1];
        cuts.extend(stations.iter().copied().filter(|&x| x > x1 && x < x2));
        cuts.push(x2);
        for w in cuts.windows(2) {
            let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            for &(xi, weight) in &GAUSS_4 {
                let x = mid + half * xi;
                let m = m1 + (m2 - m1) * (x - x1) / (x2 - x1);
                item(x, weight * half * m, 0.0);
            }
        }
    }
    for c in &mesh.concentrated {
        item(mesh.nodes[c.node], c.mass, c.pitch_inertia);
    }
    items
}

/// The modal values of a row of local Hermite coefficients on the element holding `x`.
fn element_row(
    cm: &CoupledModel,
    b: usize,
    x: f64,
    coefficients: impl Fn(f64, f64) -> [f64; 4],
) -> Vec<f64> {
    let mesh = &cm.beam.bodies[b];
    let n = mesh.nodes.len();
    let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, n - 1) - 1;
    let h = mesh.nodes[e + 1] - mesh.nodes[e];
    let xi = ((x - mesh.nodes[e]) / h).clamp(0.0, 1.0);
    let coef = coefficients(xi, h);
    let local = [
        &mesh.dofs[e][0],
        &mesh.dofs[e][1],
        &mesh.dofs[e + 1][0],
        &mesh.dofs[e + 1][1],
    ];
    let row: DofRow = local
        .iter()
        .zip(coef)
        .flat_map(|(r, c)| r.iter().map(move |&(d, v)| (d, c * v)))
        .collect();
    cm.basis.modes[..cm.n_modes]
        .iter()
        .map(|m| eval_row(&row, &m.shape))
        .collect()
}

fn station_data(vehicle: &Vehicle, cm: &CoupledModel, b: usize, x: f64) -> StationData {
    let body = &vehicle.bodies[b];
    let (shape, _) = cm.mode_shape(b, x);
    let modal = cm.beam.bodies[b].elastic.then(|| {
        let mesh = &cm.beam.bodies[b];
        let n = mesh.nodes.len();
        let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, n - 1) - 1;
        let (x1, x2) = (mesh.nodes[e], mesh.nodes[e + 1]);
        let ei1 = body.section_at(x1).1.bending_stiffness;
        let ei2 = body.section_at(x2).0.bending_stiffness;
        let ei_x = ei1 + (ei2 - ei1) * ((x - x1) / (x2 - x1)).clamp(0.0, 1.0);
        let ei_slope = (ei2 - ei1) / (x2 - x1);
        let curvature = element_row(cm, b, x, element::shape_curvature);
        let third = element_row(cm, b, x, |_, h| element::shape_curvature_slope(h));
        let moment: Vec<f64> = curvature.iter().map(|c| -ei_x * c).collect();
        let shear: Vec<f64> = curvature
            .iter()
            .zip(&third)
            .map(|(c, t)| -(ei_slope * c + ei_x * t))
            .collect();
        (moment, shear)
    });
    let (moment_modal, shear_modal) = match modal {
        Some((m, v)) => (Some(m), Some(v)),
        None => (None, None),
    };
    StationData {
        body: b,
        x,
        arm: cm.structure_cg_x - (cm.noses[b].core_x + x),
        shape,
        moment_modal,
        shear_modal,
        radius: body.radius_at(x),
    }
}

fn link_data(cm: &CoupledModel) -> Vec<LinkData> {
    let multi = cm.beam.kind == BeamModelKind::Multi;
    let links = &cm.beam.connections;
    links
        .iter()
        .map(|l| {
            let (core_shape, core_slope) = cm.mode_shape(0, l.core_x);
            let (booster_shape, booster_slope) = cm.mode_shape(l.booster, l.booster_x);
            let forward_most = links
                .iter()
                .filter(|o| o.booster == l.booster)
                .map(|o| o.booster_x)
                .fold(f64::INFINITY, f64::min);
            let elastic = multi && l.kind == ConnectionKind::Elastic;
            let damping = if cm.options.damping {
                l.lateral_damping
            } else {
                0.0
            };
            LinkData {
                name: l.name.clone(),
                kind: l.kind,
                booster: l.booster,
                booster_x: l.booster_x,
                core_x: l.core_x,
                arm: cm.structure_cg_x - l.core_x,
                relative_shape: booster_shape
                    .iter()
                    .zip(&core_shape)
                    .map(|(b, c)| b - c)
                    .collect(),
                relative_slope: booster_slope
                    .iter()
                    .zip(&core_slope)
                    .map(|(b, c)| b - c)
                    .collect(),
                core_shape,
                stiffness: if elastic { l.lateral_stiffness } else { 0.0 },
                damping: if elastic { damping } else { 0.0 },
                rotational_stiffness: if multi { l.rotational_stiffness } else { 0.0 },
                carries_axial: l.booster_x == forward_most,
            }
        })
        .collect()
}

/// Per booster: its two balance equations (lateral force, moment about the structure CG) over the
/// unknown connection forces, and the gain of the smallest correction (lengths weighted by the booster
/// length, so forces and moments compare) that makes the mode-displacement estimates balance. With two
/// lateral connections at different stations the balance alone decides the forces.
fn booster_balances(
    vehicle: &Vehicle,
    cm: &CoupledModel,
    links: &[LinkData],
) -> Result<Vec<BoosterBalance>, DynamicsError> {
    (1..cm.body_names.len())
        .map(|b| {
            let mine: Vec<usize> = (0..links.len())
                .filter(|&j| links[j].booster == b)
                .collect();
            let moment_links: Vec<usize> = mine
                .iter()
                .copied()
                .filter(|&j| links[j].rotational_stiffness > 0.0)
                .collect();
            let n = mine.len() + moment_links.len();
            let mut rows = vec![0.0; 2 * n];
            for (k, &j) in mine.iter().enumerate() {
                rows[k] = 1.0;
                rows[n + k] = links[j].arm;
            }
            for k in 0..moment_links.len() {
                rows[n + mine.len() + k] = 1.0;
            }
            let length = vehicle.bodies[b].length;
            let weight: Vec<f64> = (0..n)
                .map(|k| if k < mine.len() { 1.0 } else { length * length })
                .collect();
            // A W Aᵀ (2 × 2) and its inverse.
            let s = |r: usize, c: usize| -> f64 {
                (0..n)
                    .map(|k| rows[r * n + k] * weight[k] * rows[c * n + k])
                    .sum()
            };
            let (s00, s01, s11) = (s(0, 0), s(0, 1), s(1, 1));
            let det = s00 * s11 - s01 * s01;
            if !(det.abs() > 1e-12 * (s00 * s11).abs()) || n == 0 {
                return Err(DynamicsError::ConnectionLoadsUndetermined {
                    booster: cm.body_names[b].clone(),
                });
            }
            let inv = [s11 / det, -s01 / det, -s01 / det, s00 / det];
            let gain = (0..n)
                .flat_map(|k| {
                    let (a0, a1) = (rows[k] * weight[k], rows[n + k] * weight[k]);
                    [a0 * inv[0] + a1 * inv[2], a0 * inv[1] + a1 * inv[3]]
                })
                .collect();
            Ok(BoosterBalance {
                body: b,
                links: mine,
                moment_links,
                rows,
                gain,
            })
        })
        .collect()
}

impl LoadModel {
    /// Number of load stations over all bodies.
    pub fn n_stations(&self) -> usize {
        self.stations.len()
    }

    /// Number of connections.
    pub fn n_connections(&self) -> usize {
        self.links.len()
    }

    /// (body, body station m) of every load station, in output order.
    pub fn stations(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.stations.iter().map(|s| (s.body, s.x))
    }

    /// The body station of a structure point at core station `core_x` on body `b`.
    pub(crate) fn body_station(&self, b: usize, core_x: f64) -> f64 {
        core_x - self.nose_core_x[b]
    }

    /// Adds the connection forces to the items of the boosters and the core and returns them: every
    /// booster's balance decides its connection forces from the mode-displacement estimates
    /// (`lateral_estimate`: k Δ + c Δ̇ on the core, N; `moment_estimate`: k_r Δw′ on the booster, N m).
    pub(crate) fn add_connections(
        &self,
        items: &mut [Vec<Item>],
        eta: &[f64],
        lateral_estimate: &[f64],
        moment_estimate: &[f64],
        out: &mut SampleLoads,
    ) {
        let n_links = self.links.len();
        out.link_lateral = vec![0.0; n_links];
        out.link_moment = vec![0.0; n_links];
        out.link_axial = vec![0.0; n_links];
        for bal in &self.balances {
            let totals = Totals::of(&items[bal.body]);
            let axial_on_booster = -totals.f1;
            let fwd = bal
                .links
                .iter()
                .copied()
                .find(|&j| self.links[j].carries_axial);
            let axial_offset = fwd.map_or(0.0, |j| {
                crate::nonlinear::dot(&self.links[j].core_shape, eta)
            });
            let mut u: Vec<f64> = bal
                .links
                .iter()
                .map(|&j| -lateral_estimate[j])
                .chain(bal.moment_links.iter().map(|&j| moment_estimate[j]))
                .collect();
            let n = u.len();
            let b_rhs = [-totals.f2, -totals.moment + axial_offset * axial_on_booster];
            let residual: Vec<f64> = (0..2)
                .map(|r| b_rhs[r] - (0..n).map(|k| bal.rows[r * n + k] * u[k]).sum::<f64>())
                .collect();
            for (k, uk) in u.iter_mut().enumerate() {
                *uk += bal.gain[2 * k] * residual[0] + bal.gain[2 * k + 1] * residual[1];
            }
            for (k, &j) in bal.links.iter().enumerate() {
                let link = &self.links[j];
                let axial = if Some(j) == fwd {
                    axial_on_booster
                } else {
                    0.0
                };
                let moment = bal
                    .moment_links
                    .iter()
                    .position(|&m| m == j)
                    .map_or(0.0, |m| u[bal.links.len() + m]);
                let at = Item {
                    station: link.booster_x,
                    f1: axial,
                    f2: u[k],
                    a: link.arm,
                    b: crate::nonlinear::dot(&link.core_shape, eta),
                    c: moment,
                };
                items[bal.body].push(at);
                items[0].push(Item {
                    station: link.core_x,
                    f1: -at.f1,
                    f2: -at.f2,
                    c: -at.c,
                    ..at
                });
                out.link_lateral[j] = -at.f2;
                out.link_moment[j] = -at.c;
                out.link_axial[j] = -at.f1;
            }
        }
    }

    /// Axial load, shear and moment at every station from every body's items (connections included).
    pub(crate) fn sum_stations(&self, items: &[Vec<Item>], eta: &[f64], out: &mut SampleLoads) {
        let n = self.stations.len();
        out.axial = vec![0.0; n];
        out.shear = vec![0.0; n];
        out.moment = vec![0.0; n];
        let mut first = 0;
        for (b, body_items) in items.iter().enumerate() {
            let count = self.stations[first..]
                .iter()
                .take_while(|s| s.body == b)
                .count();
            let stations = &self.stations[first..first + count];
            let tol = self.station_tolerance[b];
            // Each item into the first station whose forward part holds it (the tail's holds all).
            let mut buckets = vec![Totals::default(); count];
            for item in body_items {
                let s = stations
                    .partition_point(|st| st.x <= item.station + tol)
                    .min(count - 1);
                buckets[s].add(item);
            }
            let mut running = Totals::default();
            for (k, (st, bucket)) in stations.iter().zip(&buckets).enumerate() {
                running.f1 += bucket.f1;
                running.f2 += bucket.f2;
                running.moment += bucket.moment;
                let w = crate::nonlinear::dot(&st.shape, eta);
                out.axial[first + k] = -running.f1;
                out.shear[first + k] = -running.f2;
                out.moment[first + k] = -(running.moment - st.arm * running.f2 + w * running.f1);
            }
            first += count;
        }
    }

    /// The mode-displacement estimates of every connection: k Δ + c Δ̇ on the core (N) and the
    /// rotational spring's moment k_r Δw′ on the booster (N m).
    pub(crate) fn connection_estimates(
        &self,
        eta: &[f64],
        eta_rate: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        use crate::nonlinear::dot;
        self.links
            .iter()
            .map(|l| {
                (
                    l.stiffness * dot(&l.relative_shape, eta)
                        + l.damping * dot(&l.relative_shape, eta_rate),
                    l.rotational_stiffness * dot(&l.relative_slope, eta),
                )
            })
            .unzip()
    }

    /// The loads of one sample from the items of every body (without connections).
    pub(crate) fn finish(
        &self,
        mut items: Vec<Vec<Item>>,
        eta: &[f64],
        eta_rate: &[f64],
    ) -> SampleLoads {
        let mut out = SampleLoads::default();
        let (lateral, moment) = self.connection_estimates(eta, eta_rate);
        self.add_connections(&mut items, eta, &lateral, &moment, &mut out);
        out.link_lateral_modal = lateral;
        self.sum_stations(&items, eta, &mut out);
        out
    }

    /// Assembles a history from per-sample loads and the modal coordinates η of every sample.
    pub(crate) fn history(
        &self,
        t: Vec<f64>,
        samples: &[SampleLoads],
        eta: &[Vec<f64>],
    ) -> LoadHistory {
        use crate::nonlinear::dot;
        let column = |f: &dyn Fn(&SampleLoads) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
        let modal = |row: &Option<Vec<f64>>| {
            row.as_ref()
                .map(|r| eta.iter().map(|e| dot(r, e)).collect::<Vec<f64>>())
        };
        let sections = self
            .stations
            .iter()
            .enumerate()
            .map(|(i, st)| SectionLoads {
                body: st.body,
                body_name: self.body_names[st.body].clone(),
                x: st.x,
                radius: st.radius,
                axial: column(&|s| s.axial[i]),
                planes: vec![PlaneLoads {
                    shear: column(&|s| s.shear[i]),
                    moment: column(&|s| s.moment[i]),
                    shear_modal: modal(&st.shear_modal),
                    moment_modal: modal(&st.moment_modal),
                }],
            })
            .collect();
        let connections = self
            .links
            .iter()
            .enumerate()
            .map(|(j, l)| ConnectionLoads {
                name: l.name.clone(),
                kind: l.kind,
                booster: l.booster,
                axial: column(&|s| s.link_axial[j]),
                planes: vec![PlaneConnectionLoads {
                    force: column(&|s| s.link_lateral[j]),
                    force_modal: (l.stiffness > 0.0).then(|| column(&|s| s.link_lateral_modal[j])),
                    moment: column(&|s| s.link_moment[j]),
                }],
            })
            .collect();
        LoadHistory {
            t,
            sections,
            connections,
        }
    }
}

/// Σ F₁, Σ F₂ and Σ (A F₂ − B F₁ + C) (the moment about the structure CG) of a set of items.
#[derive(Debug, Clone, Copy, Default)]
struct Totals {
    f1: f64,
    f2: f64,
    moment: f64,
}

impl Totals {
    fn add(&mut self, i: &Item) {
        self.f1 += i.f1;
        self.f2 += i.f2;
        self.moment += i.a * i.f2 - i.b * i.f1 + i.c;
    }
    fn of(items: &[Item]) -> Totals {
        let mut t = Totals::default();
        items.iter().for_each(|i| t.add(i));
        t
    }
}
