//! Vehicle → [`BeamModel`]: mesh every body, assemble the Hermite elements, point masses, liquid and
//! connections into global mass and stiffness matrices.
//!
//! Every body has *local* DOFs, two per node (w, θ). A local DOF maps to a linear combination of *global*
//! DOFs: itself (multi-beam), the core's lateral DOF at a rigid connection (shared displacement), the
//! chord slope at B and H (chord kinematics), or the interpolation of two core displacements (single-beam
//! follower booster). Global matrices are
//! `Tᵀ M_local T`, assembled from triplets.

use crate::element;
use clusterflex_model::{mass_properties, BoosterKinematics, ConnectionKind, Vehicle};

/// Which structural idealization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamModelKind {
    /// Core and every booster are elastic beams joined at their connections.
    Multi,
    /// The paper's traditional model: only the core bends; each booster is a rigid body following the
    /// core's displacement interpolated linearly between its forward and aft connection points.
    Single,
}

/// How the structure is built.
#[derive(Debug, Clone, PartialEq)]
pub struct StructureOptions {
    /// Multi- or single-beam.
    pub kind: BeamModelKind,
    /// Override the connection type of every connection (the `--connection` switch).
    pub connection: Option<ConnectionKind>,
    /// Override every booster's kinematics (the `--kinematics` switch); multi-beam only, a single-beam
    /// booster is a rigid chord follower whatever this says.
    pub kinematics: Option<BoosterKinematics>,
    /// The liquid laid on the structure (frozen liquid, or only the fixed part when slosh is modelled).
    pub liquid: Vec<LiquidLoad>,
}

impl StructureOptions {
    /// Multi- or single-beam carrying `liquid` (`clusterflex_liquid::frozen_liquid`, say), the
    /// connections as in the file.
    pub fn with_liquid(kind: BeamModelKind, liquid: Vec<LiquidLoad>) -> StructureOptions {
        StructureOptions {
            kind,
            connection: None,
            kinematics: None,
            liquid,
        }
    }
}

/// Liquid carried rigidly by a body: a piecewise-linear line density plus optional point inertias.
#[derive(Debug, Clone, PartialEq)]
pub struct LiquidLoad {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Tank name, for reports.
    pub tank: String,
    /// (body station m, line density kg/m), stations increasing; linear between rows.
    pub profile: Vec<(f64, f64)>,
    /// A concentrated part at a node.
    pub point: Option<LiquidPoint>,
}

/// A concentrated share of a tank's liquid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiquidPoint {
    /// Body station, m.
    pub station: f64,
    /// Mass, kg (≥ 0).
    pub mass: f64,
    /// Pitch inertia about the point, kg m² (≥ 0).
    pub pitch_inertia: f64,
}

/// Station of the centroid of a piecewise-linear line density (a [`LiquidLoad::profile`]), m.
pub fn profile_centroid(profile: &[(f64, f64)]) -> f64 {
    let (mut m0, mut m1) = (0.0, 0.0);
    for w in profile.windows(2) {
        let ((a, da), (b, db)) = (w[0], w[1]);
        let len = b - a;
        m0 += 0.5 * (da + db) * len;
        m1 += len * (da * (2.0 * a + b) + db * (a + 2.0 * b)) / 6.0;
    }
    if m0 > 0.0 {
        m1 / m0
    } else {
        profile[0].0
    }
}

/// Length of a profile (a [`LiquidLoad::profile`]), m.
pub fn profile_span(profile: &[(f64, f64)]) -> f64 {
    match (profile.first(), profile.last()) {
        (Some(first), Some(last)) => last.0 - first.0,
        _ => 0.0,
    }
}

/// Mass of a piecewise-linear line density (a [`LiquidLoad::profile`]), kg.
pub fn profile_mass(profile: &[(f64, f64)]) -> f64 {
    profile
        .windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum()
}

/// A sparse linear combination of global DOFs: (dof index, coefficient).
pub type DofRow = Vec<(usize, f64)>;

/// The mesh of one body and how its local DOFs map to global DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMesh {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body name.
    pub name: String,
    /// Node stations, m, increasing from 0 to the body length.
    pub nodes: Vec<f64>,
    /// Per node, the global rows of its lateral displacement w and its slope θ.
    pub dofs: Vec<[DofRow; 2]>,
    /// Whether the body bends (false: a rigid follower in the single-beam model).
    pub elastic: bool,
    /// A booster's kinematics as built (after any override; `Pin` for the core and for single-beam
    /// followers).
    pub kinematics: BoosterKinematics,
    /// Per element, the mass per length (kg/m, dry structure and the liquid it carries) at its forward
    /// and aft node; linear between them, as in the element mass matrix.
    pub mass_per_length: Vec<[f64; 2]>,
    /// Concentrated masses (point masses and the fixed liquid's point parts), at their stations.
    pub concentrated: Vec<ConcentratedMass>,
}

/// A concentrated mass at a body station, as the mass matrix carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConcentratedMass {
    /// Body station, m (on a node, or between nodes where a breakpoint was merged away; the mass
    /// matrix carries it on the Hermite interpolation there).
    pub station: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Pitch inertia about its own centre, kg m².
    pub pitch_inertia: f64,
}

/// A connection as built into the structure.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionLink {
    /// Name.
    pub name: String,
    /// Behaviour after any override.
    pub kind: ConnectionKind,
    /// Booster body index.
    pub booster: usize,
    /// Core station, m.
    pub core_x: f64,
    /// Booster station, m.
    pub booster_x: f64,
    /// Lateral stiffness, N/m (elastic only, else 0).
    pub lateral_stiffness: f64,
    /// Lateral damping, N s/m (elastic only, else 0).
    pub lateral_damping: f64,
    /// Rotational stiffness between slopes, N m/rad.
    pub rotational_stiffness: f64,
}

/// Symmetric sparse matrix as (row, column, value) triplets, both triangles stored, duplicates summed.
pub type Triplets = Vec<(usize, usize, f64)>;

/// The assembled structure.
#[derive(Debug, Clone)]
pub struct BeamModel {
    /// Multi or single.
    pub kind: BeamModelKind,
    /// Number of global DOFs.
    pub n_dof: usize,
    /// One mesh per body, in `Vehicle::bodies` order.
    pub bodies: Vec<BodyMesh>,
    /// Stiffness matrix, n_dof × n_dof, symmetric (N/m, N, N m).
    pub stiffness: Triplets,
    /// Mass matrix, n_dof × n_dof, symmetric positive definite (kg, kg m, kg m²).
    pub mass: Triplets,
    /// Each body's share of `mass` (its dry structure, point masses and liquid), same DOFs; `mass` is
    /// exactly their sum (the concatenation of their triplets).
    pub body_mass: Vec<Triplets>,
    /// Each body's own bending stiffness (its elements), same DOFs; `stiffness` is their sum plus the
    /// connection springs.
    pub body_stiffness: Vec<Triplets>,
    /// Connections (empty links are kept for rigid ones, to report them).
    pub connections: Vec<ConnectionLink>,
}

/// Why the structure cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StructureError {
    /// `--connection elastic` asked for a connection without stiffness.
    #[error("connection `{connection}` has no lateral_stiffness, so it cannot be made elastic")]
    MissingStiffness {
        /// Connection name.
        connection: String,
    },
    /// A single-beam booster needs two connection points on the core.
    #[error(
        "booster `{booster}` needs connections at two different stations for the single-beam model"
    )]
    SingleBeamNeedsTwoPoints {
        /// Booster name.
        booster: String,
    },
    /// Chord kinematics need two connection points on the booster.
    #[error(
        "booster `{booster}` needs connections at two different stations for chord kinematics \
         (B and H); use pin kinematics"
    )]
    ChordNeedsTwoPoints {
        /// Booster name.
        booster: String,
    },
    /// The component-mode formulation needs the paper's kinematics.
    #[error(
        "the component-mode formulation needs chord kinematics on every booster (bodies[].kinematics = \
         \"chord\"): its booster modes have zero displacement and slope at B and H"
    )]
    ComponentModesNeedChord,
    /// Component modes given as data reach the coupled dynamics only through the beam model.
    #[error(
        "component modes given as data (model.component_modes) give the free–free modes at the data's \
         stations only; the coupled dynamics need the mode shapes at every force point of the beam model \
         (aerodynamic stations, sensors, tanks, engines, connections): without model.component_modes the \
         component-mode formulation takes its components from the beam model"
    )]
    ComponentModeDataHasNoBeamShapes,
    /// Component-mode data that does not fit the vehicle.
    #[error("component modes, {field}: {cause}")]
    ComponentModesMismatch {
        /// Field path in the component-modes data.
        field: String,
        /// What does not fit.
        cause: String,
    },
    /// The component-mode basis is smaller than the modes asked for.
    #[error(
        "{requested} elastic modes asked for, but the component-mode basis has only {available}: raise \
         model.core_modes or model.booster_modes (--core-modes, --booster-modes), or ask for fewer modes"
    )]
    TooFewComponentModes {
        /// Requested.
        requested: usize,
        /// Available (the basis size less the two rigid-body modes).
        available: usize,
    },
    /// The eigensolver failed.
    #[error("numerical failure of the eigensolver (shift-invert Lanczos on K + sM): {cause}")]
    Eigen {
        /// What failed.
        cause: String,
    },
    /// More zero-frequency modes than the two rigid-body modes.
    #[error("the structure has {found} zero-frequency modes, expected 2 (translation and pitch): it is a mechanism; \
             a booster held by connections too soft to carry it (connections[].lateral_stiffness, \
             rotational_stiffness) is the usual cause")]
    Mechanism {
        /// Number of zero-frequency modes found.
        found: usize,
    },
    /// Fewer modes exist than were asked for.
    #[error(
        "{requested} elastic modes asked for, but the mesh has only {available}: refine the mesh"
    )]
    TooFewDofs {
        /// Requested.
        requested: usize,
        /// Available.
        available: usize,
    },
}

/// Share of the first elastic eigenvalue that the rounding of the mesh's largest eigenvalue may reach:
/// the eigensolver factors K + sM, whose rounding moves the low eigenvalues by about ε λ_max (measured
/// on RV-1: 5e-5 ε λ_max… 3e-3 ε λ_max), so with ε λ_max ≤ λ₁/10 the first frequency keeps about five
/// digits. Finer elements only add rounding: on RV-1 the Hermite element's discretization error is
/// below 1e-6 already at 20 elements per metre, while at 100 per metre rounding moved λ₁ by 0.4 % and
/// at 300 per metre K + sM could no longer be factored.
const ROUNDING_SHARE_OF_FIRST_EIGENVALUE: f64 = 0.1;

/// An upper estimate of the first elastic eigenvalue λ₁ = ω₁², s⁻²: the first free–free eigenvalue of a
/// uniform beam with the core's length, the vehicle's total mass and the core's largest bending
/// stiffness.
pub(crate) fn first_eigenvalue_estimate(vehicle: &Vehicle) -> f64 {
    let core = vehicle.core();
    let ei = core
        .stations
        .iter()
        .map(|s| s.bending_stiffness)
        .fold(0.0, f64::max);
    let beta_l = 4.730_040_744_9_f64;
    let mass_per_length = mass_properties(vehicle).mass / core.length;
    beta_l.powi(4) * ei / (mass_per_length * core.length.powi(4))
}

/// The shortest element the mesh may have, m. A Hermite element of length h with consistent mass has
/// the largest eigenvalue 420 EI/(m h⁴) (its slope DOF); the bound keeps ε times the largest over the
/// vehicle's stations (dry mass, so liquid only lowers it) within
/// [`ROUNDING_SHARE_OF_FIRST_EIGENVALUE`] of λ₁. Breakpoints closer than this are merged and finer
/// meshes than this are not built: at 1000 elements per metre RV-1 is meshed at this size.
pub fn shortest_element(vehicle: &Vehicle) -> f64 {
    let ei_per_mass = vehicle
        .bodies
        .iter()
        .flat_map(|b| &b.stations)
        .map(|s| s.bending_stiffness / s.mass_per_length)
        .fold(0.0, f64::max);
    let budget = ROUNDING_SHARE_OF_FIRST_EIGENVALUE * first_eigenvalue_estimate(vehicle);
    (420.0 * f64::EPSILON * ei_per_mass / budget).powf(0.25)
}

/// Target element length of body `b` from the mesh settings, m.
pub fn element_target(vehicle: &Vehicle, b: usize) -> f64 {
    let mesh = vehicle.mesh;
    (1.0 / mesh.elements_per_metre)
        .min(vehicle.bodies[b].length / mesh.min_elements_per_body as f64)
}

/// Breakpoints closer than this (m) are one node: the shortest element (and at least 1e-6 of the body
/// length). A merged breakpoint moves by less than this: a point mass, a step of the station table or a
/// connection then sits at the node beside it.
fn merge_tolerance(vehicle: &Vehicle, b: usize) -> f64 {
    shortest_element(vehicle).max(1e-6 * vehicle.bodies[b].length)
}

/// Node stations of a body: every breakpoint (merged within [`merge_tolerance`]), then each interval
/// split evenly to at most the target size but no element shorter than the merge tolerance. The body's
/// ends and the `fixed` stations (the connections) are never moved: a breakpoint near one merges into
/// it, so that a rigid connection joins the two bodies at the same core station and the rigid-body
/// modes stay exact.
fn body_nodes(vehicle: &Vehicle, body_idx: usize, extra: &[f64], fixed: &[f64]) -> Vec<f64> {
    let body = &vehicle.bodies[body_idx];
    let mut pts: Vec<f64> = Vec::new();
    pts.extend(body.stations.iter().map(|s| s.x));
    pts.extend(body.point_masses.iter().map(|p| p.x));
    pts.extend(body.engines.iter().map(|e| e.x));
    pts.extend(body.aero.iter().flat_map(|a| [a.x0, a.x1]));
    for t in &body.tanks {
        pts.extend([t.top, t.bottom, t.liquid_surface_station()]);
    }
    pts.extend_from_slice(extra);
    let fixed = [0.0, body.length].into_iter().chain(fixed.iter().copied());
    let pts = merged(
        pts.into_iter()
            .map(|x| (x, false))
            .chain(fixed.map(|x| (x, true))),
        merge_tolerance(vehicle, body_idx),
    );
    let merge_tol = merge_tolerance(vehicle, body_idx);
    let target = element_target(vehicle, body_idx);
    let mut nodes = vec![pts[0]];
    for w in pts.windows(2) {
        let n_finest = ((w[1] - w[0]) / merge_tol).floor().max(1.0);
        let n = ((w[1] - w[0]) / target - 1e-9).ceil().clamp(1.0, n_finest) as usize;
        // The last node is the breakpoint itself, bit for bit: loads starting there must see it.
        nodes.extend((1..n).map(|k| w[0] + (w[1] - w[0]) * k as f64 / n as f64));
        nodes.push(w[1]);
    }
    nodes
}

/// Stations (x, fixed) sorted and merged: a station within `tol` of the one kept before it is dropped,
/// unless it is fixed, when it replaces a loose one (two distinct fixed stations both stay).
fn merged(points: impl Iterator<Item = (f64, bool)>, tol: f64) -> Vec<f64> {
    let mut points: Vec<(f64, bool)> = points.collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut kept: Vec<(f64, bool)> = Vec::with_capacity(points.len());
    for p in points {
        match kept.last_mut() {
            Some(last) if p.0 - last.0 < tol => {
                if p.1 && !last.1 {
                    *last = p;
                } else if p.1 && p.0 != last.0 {
                    kept.push(p);
                }
            }
            _ => kept.push(p),
        }
    }
    kept.into_iter().map(|(x, _)| x).collect()
}

pub(crate) fn node_index(nodes: &[f64], x: f64) -> usize {
    let (idx, _) = nodes
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
        .expect("a body has nodes");
    idx
}

/// Build the structure of `vehicle`.
pub fn build_structure(
    vehicle: &Vehicle,
    options: &StructureOptions,
) -> Result<BeamModel, StructureError> {
    let links = connection_links(vehicle, options)?;
    let meshes_nodes: Vec<Vec<f64>> = (0..vehicle.bodies.len())
        .map(|b| {
            let mut extra: Vec<f64> = options
                .liquid
                .iter()
                .filter(|l| l.body == b)
                .flat_map(|l| {
                    l.profile
                        .iter()
                        .map(|p| p.0)
                        .chain(l.point.map(|p| p.station))
                })
                .collect();
            if b == 0 {
                extra.extend([
                    vehicle.sensors.attitude_core_x,
                    vehicle.sensors.rate_gyro_core_x,
                ]);
            }
            let connection_points: Vec<f64> = vehicle
                .connections
                .iter()
                .filter_map(|c| match b {
                    0 => Some(c.core_x),
                    _ if c.booster == b => Some(c.booster_x),
                    _ => None,
                })
                .collect();
            body_nodes(vehicle, b, &extra, &connection_points)
        })
        .collect();
    let kinematics: Vec<BoosterKinematics> = vehicle
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| match options.kind {
            BeamModelKind::Multi if b > 0 => options.kinematics.unwrap_or(body.kinematics),
            _ => BoosterKinematics::Pin,
        })
        .collect();
    let (n_dof, bodies) = number_dofs(vehicle, options.kind, &meshes_nodes, &links, &kinematics)?;
    let mut model = BeamModel {
        kind: options.kind,
        n_dof,
        bodies,
        stiffness: Vec::new(),
        mass: Vec::new(),
        body_mass: vec![Vec::new(); vehicle.bodies.len()],
        body_stiffness: vec![Vec::new(); vehicle.bodies.len()],
        connections: links,
    };
    for b in 0..vehicle.bodies.len() {
        assemble_body(vehicle, options, &mut model, b);
    }
    assemble_connections(&mut model);
    model.mass = model.body_mass.concat();
    Ok(model)
}

fn connection_links(
    vehicle: &Vehicle,
    options: &StructureOptions,
) -> Result<Vec<ConnectionLink>, StructureError> {
    vehicle
        .connections
        .iter()
        .map(|c| {
            let kind = options.connection.unwrap_or(c.kind);
            let (k, damping) = match kind {
                ConnectionKind::Rigid => (0.0, 0.0),
                ConnectionKind::Elastic => {
                    let k =
                        c.lateral_stiffness
                            .ok_or_else(|| StructureError::MissingStiffness {
                                connection: c.name.clone(),
                            })?;
                    (k, c.lateral_damping)
                }
            };
            Ok(ConnectionLink {
                name: c.name.clone(),
                kind,
                booster: c.booster,
                core_x: c.core_x,
                booster_x: c.booster_x,
                lateral_stiffness: k,
                lateral_damping: damping,
                rotational_stiffness: c.rotational_stiffness,
            })
        })
        .collect()
}

/// Global numbering. The core's DOFs come first; then each elastic booster's, except lateral DOFs at rigid
/// connections, which map onto the core's, and, with chord kinematics, the slopes at B and H, which map
/// onto the chord ([`chord_slope_rows`]). A single-beam booster has no DOFs of its own.
fn number_dofs(
    vehicle: &Vehicle,
    kind: BeamModelKind,
    nodes: &[Vec<f64>],
    links: &[ConnectionLink],
    kinematics: &[BoosterKinematics],
) -> Result<(usize, Vec<BodyMesh>), StructureError> {
    let mut n_dof = 0;
    let mut meshes = Vec::new();
    let core_nodes = &nodes[0];
    for (b, body_nodes) in nodes.iter().enumerate() {
        let body = &vehicle.bodies[b];
        let single_follower = kind == BeamModelKind::Single && b > 0;
        let dofs: Vec<[DofRow; 2]> = if single_follower {
            follower_rows(vehicle, b, body_nodes, core_nodes, links)?
        } else {
            let chord = match kinematics[b] {
                BoosterKinematics::Pin => None,
                BoosterKinematics::Chord => Some(
                    chord_ends(links, b)
                        .map(|(fwd, aft)| {
                            (
                                node_index(body_nodes, fwd.booster_x),
                                node_index(body_nodes, aft.booster_x),
                            )
                        })
                        .ok_or_else(|| StructureError::ChordNeedsTwoPoints {
                            booster: body.name.clone(),
                        })?,
                ),
            };
            let shared: Vec<(usize, usize)> = links
                .iter()
                .filter(|l| b > 0 && l.booster == b && l.kind == ConnectionKind::Rigid)
                .map(|l| {
                    (
                        node_index(body_nodes, l.booster_x),
                        2 * node_index(core_nodes, l.core_x),
                    )
                })
                .collect();
            let mut dofs: Vec<[DofRow; 2]> = (0..body_nodes.len())
                .map(|i| {
                    let w = match shared.iter().find(|s| s.0 == i) {
                        Some(&(_, core_dof)) => vec![(core_dof, 1.0)],
                        None => {
                            n_dof += 1;
                            vec![(n_dof - 1, 1.0)]
                        }
                    };
                    let is_chord_end = chord.is_some_and(|(nb, nh)| i == nb || i == nh);
                    let slope = if is_chord_end {
                        Vec::new()
                    } else {
                        n_dof += 1;
                        vec![(n_dof - 1, 1.0)]
                    };
                    [w, slope]
                })
                .collect();
            if let Some((nb, nh)) = chord {
                chord_slope_rows(&mut dofs, body_nodes, nb, nh);
            }
            dofs
        };
        meshes.push(BodyMesh {
            body: b,
            name: body.name.clone(),
            nodes: body_nodes.clone(),
            dofs,
            elastic: !single_follower,
            kinematics: kinematics[b],
            mass_per_length: Vec::new(),
            concentrated: Vec::new(),
        });
    }
    Ok((n_dof, meshes))
}

/// A booster's forward- and aft-most connections (B and H), if at different booster stations.
fn chord_ends(links: &[ConnectionLink], b: usize) -> Option<(&ConnectionLink, &ConnectionLink)> {
    let mine = || links.iter().filter(move |l| l.booster == b);
    let fwd = mine().min_by(|a, c| a.booster_x.total_cmp(&c.booster_x))?;
    let aft = mine().max_by(|a, c| a.booster_x.total_cmp(&c.booster_x))?;
    (aft.booster_x > fwd.booster_x).then_some((fwd, aft))
}

/// Paper eq. (20): the booster's slope at B and at H is the chord's, θ = (w(H) − w(B))/(s_H − s_B), so
/// its deflection from the chord through B and H has zero displacement and zero slope at both (the
/// boundary conditions of the paper's booster modes Φ_pi). w(B) and w(H) are the booster's own
/// displacements there: the core's at a rigid connection (paper eqs. 2–3), the core's plus the
/// connection deflection at an elastic one (eqs. 28–29). An exact elimination of two DOFs, not a penalty.
fn chord_slope_rows(dofs: &mut [[DofRow; 2]], nodes: &[f64], node_b: usize, node_h: usize) {
    let span = nodes[node_h] - nodes[node_b];
    let chord_slope = difference(&dofs[node_h][0], &dofs[node_b][0])
        .into_iter()
        .map(|(d, c)| (d, c / span))
        .collect::<DofRow>();
    dofs[node_b][1] = chord_slope.clone();
    dofs[node_h][1] = chord_slope;
}

/// Paper eq. (2) without booster modes (the single-beam follower).
///
/// Rows of a rigid follower booster: w(s) = (1 − t) w_c(X_B) + t w_c(X_H), t = (s − s_B)/(s_H − s_B),
/// slope (w_c(X_H) − w_c(X_B))/(s_H − s_B), with B and H its forward- and aft-most connections
/// (paper eq. 2 without booster modes).
fn follower_rows(
    vehicle: &Vehicle,
    b: usize,
    body_nodes: &[f64],
    core_nodes: &[f64],
    links: &[ConnectionLink],
) -> Result<Vec<[DofRow; 2]>, StructureError> {
    let Some((fwd, aft)) = chord_ends(links, b) else {
        return Err(StructureError::SingleBeamNeedsTwoPoints {
            booster: vehicle.bodies[b].name.clone(),
        });
    };
    let span = aft.booster_x - fwd.booster_x;
    let dof_b = 2 * node_index(core_nodes, fwd.core_x);
    let dof_h = 2 * node_index(core_nodes, aft.core_x);
    Ok(body_nodes
        .iter()
        .map(|&s| {
            let t = (s - fwd.booster_x) / span;
            [
                vec![(dof_b, 1.0 - t), (dof_h, t)],
                vec![(dof_b, -1.0 / span), (dof_h, 1.0 / span)],
            ]
        })
        .collect())
}

/// Scatter a local matrix over local DOFs `rows` into triplets: out += Tᵀ m T.
fn scatter(out: &mut Triplets, rows: &[&DofRow], m: &[[f64; 4]; 4]) {
    // Every local DOF one global DOF (all but chord ends): the same triplets in the same order, from
    // fixed-size loops (the general loops over one-entry rows took 68 instructions per triplet, 4.9 M of
    // a 121 M-instruction 30-mode solve of RV-1 at 20 elements per metre, callgrind).
    if let &[ra, rb, rc, rd] = rows {
        if let ([a], [b], [c], [d]) = (&ra[..], &rb[..], &rc[..], &rd[..]) {
            scatter_singles(out, [a, b, c, d], m);
            return;
        }
    }
    for (i, ri) in rows.iter().enumerate() {
        for (j, rj) in rows.iter().enumerate() {
            if m[i][j] == 0.0 {
                continue;
            }
            for &(gi, ci) in ri.iter() {
                for &(gj, cj) in rj.iter() {
                    out.push((gi, gj, ci * cj * m[i][j]));
                }
            }
        }
    }
}

/// [`scatter`] with each local DOF one (global DOF, coefficient).
fn scatter_singles(out: &mut Triplets, single: [&(usize, f64); 4], m: &[[f64; 4]; 4]) {
    for (i, &&(gi, ci)) in single.iter().enumerate() {
        for (j, &&(gj, cj)) in single.iter().enumerate() {
            if m[i][j] != 0.0 {
                out.push((gi, gj, ci * cj * m[i][j]));
            }
        }
    }
}

/// Line density of liquid on `body` at station x, from each side (forward, aft). Profile ends within
/// `tol` (m) of a node count as at the node: a profile computed from another formula for the same
/// free surface may differ from the mesh's breakpoint in the last bits.
fn liquid_density(
    options: &StructureOptions,
    body: usize,
    x: f64,
    from_forward: bool,
    tol: f64,
) -> f64 {
    // A profile shorter than the tolerance is between nodes: it is carried as a point mass instead.
    options
        .liquid
        .iter()
        .filter(|l| l.body == body && profile_span(&l.profile) >= tol)
        .map(|l| profile_value(&l.profile, x, from_forward, tol))
        .sum()
}

fn profile_value(profile: &[(f64, f64)], x: f64, from_forward: bool, tol: f64) -> f64 {
    profile
        .windows(2)
        .find(|w| {
            if from_forward {
                x > w[0].0 + tol && x <= w[1].0 + tol
            } else {
                x >= w[0].0 - tol && x < w[1].0 - tol
            }
        })
        .map_or(0.0, |w| {
            let t = ((x - w[0].0) / (w[1].0 - w[0].0)).clamp(0.0, 1.0);
            w[0].1 + (w[1].1 - w[0].1) * t
        })
}

fn assemble_body(vehicle: &Vehicle, options: &StructureOptions, model: &mut BeamModel, b: usize) {
    let body = &vehicle.bodies[b];
    let mesh = &model.bodies[b];
    // Room for every element's 4 × 4 block at once (one entry per pair of DOFs, more only for a
    // chord-end slope, a combination of two displacements): grown by doubling instead, copying the
    // triplets took 2.5 M of the 137 M instructions of a 30-mode solve of RV-1 at 20 elements per metre.
    let room = 16 * (mesh.nodes.len() - 1);
    let mut mass = Vec::with_capacity(room);
    let mut stiffness = Vec::with_capacity(if mesh.elastic { room } else { 0 });
    let mut mass_per_length = Vec::new();
    let mut concentrated = Vec::new();
    let merge_tol = merge_tolerance(vehicle, b);
    for e in 0..mesh.nodes.len() - 1 {
        let (x1, x2) = (mesh.nodes[e], mesh.nodes[e + 1]);
        let h = x2 - x1;
        let s1 = body.section_at(x1).1;
        let s2 = body.section_at(x2).0;
        let m1 = s1.mass_per_length + liquid_density(options, b, x1, false, merge_tol);
        let m2 = s2.mass_per_length + liquid_density(options, b, x2, true, merge_tol);
        mass_per_length.push([m1, m2]);
        let rows = [
            &mesh.dofs[e][0],
            &mesh.dofs[e][1],
            &mesh.dofs[e + 1][0],
            &mesh.dofs[e + 1][1],
        ];
        scatter(&mut mass, &rows, &element::mass_matrix(h, m1, m2));
        if mesh.elastic {
            let k = element::stiffness_matrix(h, s1.bending_stiffness, s2.bending_stiffness);
            scatter(&mut stiffness, &rows, &k);
        }
    }
    // A concentrated mass on the Hermite interpolation at its station: at a node that is the node's
    // DOFs; between nodes (a breakpoint merged into a neighbour) the rigid-body fields, which Hermite
    // elements interpolate exactly, still give its exact m, m X and m X² + J.
    let mut point = |x: f64, m: f64, j: f64, mass: &mut Triplets| {
        let (w, slope) = model.point_rows(b, x);
        add_outer(mass, &w, m);
        add_outer(mass, &slope, j);
        concentrated.push(ConcentratedMass {
            station: x,
            mass: m,
            pitch_inertia: j,
        });
    };
    for p in &body.point_masses {
        point(p.x, p.mass, p.pitch_inertia, &mut mass);
    }
    for l in options.liquid.iter().filter(|l| l.body == b) {
        if let Some(p) = l.point {
            point(p.station, p.mass, p.pitch_inertia, &mut mass);
        }
        let short_mass = profile_mass(&l.profile);
        if profile_span(&l.profile) < merge_tol && short_mass > 0.0 {
            point(profile_centroid(&l.profile), short_mass, 0.0, &mut mass);
        }
    }
    model.body_mass[b] = mass;
    model.bodies[b].mass_per_length = mass_per_length;
    model.bodies[b].concentrated = concentrated;
    model.stiffness.extend_from_slice(&stiffness);
    model.body_stiffness[b] = stiffness;
}

/// out += value · row rowᵀ (a point mass on a displacement, a spring on a relative displacement).
fn add_outer(out: &mut Triplets, row: &DofRow, value: f64) {
    if value == 0.0 {
        return;
    }
    for &(i, ci) in row {
        for &(j, cj) in row {
            out.push((i, j, value * ci * cj));
        }
    }
}

/// Paper eq. (30): the connection springs.
///
/// Lateral and rotational springs of the connections: k (w_b − w_c)² / 2 and k_r (θ_b − θ_c)² / 2.
fn assemble_connections(model: &mut BeamModel) {
    if model.kind == BeamModelKind::Single {
        return;
    }
    let mut springs: Vec<(DofRow, f64)> = Vec::new();
    for l in &model.connections {
        let core = &model.bodies[0];
        let booster = &model.bodies[l.booster];
        let nc = node_index(&core.nodes, l.core_x);
        let nb = node_index(&booster.nodes, l.booster_x);
        if l.kind == ConnectionKind::Elastic {
            springs.push((
                difference(&booster.dofs[nb][0], &core.dofs[nc][0]),
                l.lateral_stiffness,
            ));
        }
        if l.rotational_stiffness > 0.0 {
            springs.push((
                difference(&booster.dofs[nb][1], &core.dofs[nc][1]),
                l.rotational_stiffness,
            ));
        }
    }
    for (row, k) in springs {
        add_outer(&mut model.stiffness, &row, k);
    }
}

/// a − b as a DOF row.
pub fn difference(a: &DofRow, b: &DofRow) -> DofRow {
    a.iter()
        .copied()
        .chain(b.iter().map(|&(d, c)| (d, -c)))
        .collect()
}

impl BeamModel {
    /// Rows of the lateral displacement w (m per unit DOF) and slope dw/dx at station `x` (m) of body `b`,
    /// by Hermite interpolation in the element holding `x`; `x` is clamped to the body.
    pub fn point_rows(&self, b: usize, x: f64) -> (DofRow, DofRow) {
        self.bodies[b].point_rows(x)
    }
}

impl BodyMesh {
    /// Rows of the lateral displacement w (m per unit DOF) and slope dw/dx at station `x` (m) of this
    /// body, by Hermite interpolation in the element holding `x`; `x` is clamped to the body.
    pub fn point_rows(&self, x: f64) -> (DofRow, DofRow) {
        let mesh = self;
        let n = mesh.nodes.len();
        let x = x.clamp(mesh.nodes[0], mesh.nodes[n - 1]);
        let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, n - 1) - 1;
        let h = mesh.nodes[e + 1] - mesh.nodes[e];
        let xi = (x - mesh.nodes[e]) / h;
        let local = [
            &mesh.dofs[e][0],
            &mesh.dofs[e][1],
            &mesh.dofs[e + 1][0],
            &mesh.dofs[e + 1][1],
        ];
        let combine = |coef: [f64; 4]| -> DofRow {
            let mut row: DofRow = Vec::new();
            for (r, c) in local.iter().zip(coef) {
                for &(d, v) in r.iter() {
                    if c * v != 0.0 {
                        row.push((d, c * v));
                    }
                }
            }
            row
        };
        (
            combine(element::shape(xi, h)),
            combine(element::shape_slope(xi, h)),
        )
    }
}

/// Evaluate a DOF row on a global vector.
pub fn eval_row(row: &DofRow, v: &[f64]) -> f64 {
    row.iter().map(|&(d, c)| c * v[d]).sum()
}

/// Quadratic form vᵀ A v of triplets.
pub fn quadratic_form(a: &Triplets, v: &[f64]) -> f64 {
    a.iter().map(|&(i, j, x)| v[i] * x * v[j]).sum()
}
