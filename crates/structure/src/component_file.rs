//! Component modes exchanged as data (docs/component-modes.md): the beam model's own components written
//! out ([`component_modes_of`]), and the paper's coupled system assembled from component data alone
//! ([`system_from_component_modes`]), the route by which core and booster models from different
//! finite-element teams are coupled.

use crate::assembly::{eval_row, BeamModel, StructureError, Triplets};
use crate::component::{
    booster_modes, check_paper_kinematics, chord_ends, generalized_eigen, hz, own_dofs, set_chord,
};
use clusterflex_model::{
    BoosterComponentModes, ComponentModeTable, ComponentModes, ConnectionKind, Vehicle,
};
use faer::Mat;

/// The beam model's components as data, at its node stations: the core alone free–free (its own
/// elements and mass, no boosters; `n_core` modes, the two rigid-body modes first) and each booster
/// clamped at B and H (`n_booster` modes), with each booster's chord mass and chord coupling. Shapes
/// are mass-normalized (modal masses 1 kg). `model` is multi-beam with chord kinematics.
pub fn component_modes_of(
    model: &BeamModel,
    n_core: usize,
    n_booster: usize,
) -> Result<ComponentModes, StructureError> {
    check_paper_kinematics(model)?;
    let n = model.n_dof;
    let core_dofs = own_dofs(model, 0, |_| false);
    let mut is_core = vec![false; n];
    core_dofs.iter().for_each(|&d| is_core[d] = true);
    let (values, modes) =
        generalized_eigen(&model.body_stiffness[0], &model.body_mass[0], &core_dofs)?;
    let vectors = |dofs: &[usize], modes: &Mat<f64>, count: usize| -> Vec<Vec<f64>> {
        (0..count.min(dofs.len()))
            .map(|k| {
                let mut v = vec![0.0; n];
                dofs.iter()
                    .enumerate()
                    .for_each(|(i, &d)| v[d] = modes[(i, k)]);
                v
            })
            .collect()
    };
    let core = table(model, 0, &values, &vectors(&core_dofs, &modes, n_core));
    let mut boosters = Vec::new();
    for b in 1..model.bodies.len() {
        let mesh = &model.bodies[b];
        let end = chord_ends(model, mesh).expect("a chord booster has B and H");
        let (dofs, values, modes) = booster_modes(model, b, &end, &is_core)?;
        let shapes = vectors(&dofs, &modes, n_booster);
        // The chord's shape functions N_B, N_H over the booster's rows (its mass only is used).
        let chord: Vec<Vec<f64>> = [(1.0, 0.0), (0.0, 1.0)]
            .into_iter()
            .map(|(wb, wh)| {
                let mut v = vec![0.0; n];
                set_chord(mesh, &end, wb, wh, &vec![false; n], &mut v);
                v
            })
            .collect();
        let mass = &model.body_mass[b];
        let inner =
            |x: &[f64], y: &[f64]| -> f64 { mass.iter().map(|&(r, c, m)| x[r] * m * y[c]).sum() };
        boosters.push(BoosterComponentModes {
            name: mesh.name.clone(),
            modes: table(model, b, &values, &shapes),
            chord_mass: [
                [inner(&chord[0], &chord[0]), inner(&chord[0], &chord[1])],
                [inner(&chord[1], &chord[0]), inner(&chord[1], &chord[1])],
            ],
            chord_coupling: shapes
                .iter()
                .map(|phi| [inner(&chord[0], phi), inner(&chord[1], phi)])
                .collect(),
        });
    }
    Ok(ComponentModes { core, boosters })
}

/// Body `b`'s modes `vectors` (global DOFs, eigenvalues `values`) at its node stations.
fn table(model: &BeamModel, b: usize, values: &[f64], vectors: &[Vec<f64>]) -> ComponentModeTable {
    let mesh = &model.bodies[b];
    let at = |row: usize| -> Vec<Vec<f64>> {
        vectors
            .iter()
            .map(|v| mesh.dofs.iter().map(|d| eval_row(&d[row], v)).collect())
            .collect()
    };
    ComponentModeTable {
        stations: mesh.nodes.clone(),
        frequencies_hz: values[..vectors.len()].iter().map(|&l| hz(l)).collect(),
        modal_masses: vec![1.0; vectors.len()],
        shapes: at(0),
        slopes: at(1),
    }
}

/// One booster's place in the coupled system: its component modes, the index of its first coordinate,
/// and whether its connections at B and H are elastic (each then has a deflection coordinate).
struct BoosterPlace<'a> {
    modes: &'a BoosterComponentModes,
    first: usize,
    elastic: [bool; 2],
}

/// Paper eqs. (1)–(21), (27)–(31) from component data: the coupled system's elastic free–free
/// frequencies, Hz, increasing. Coordinates: the core modes S_i, then per booster its connection
/// deflections at B and H (elastic connections, eqs. 28–29) and its modes K_pk. Kinetic energy: the core
/// modes' modal masses, each booster's chord mass on (w_B, w_H) = (f_i(B) S_i + δ_B, f_i(H) S_i + δ_H),
/// the chord coupling between those and K_pk, and the booster modes' modal masses. Potential energy: the
/// modal stiffnesses m ω², the lateral springs on δ, and the rotational springs on the chord slope less
/// the core's slope. B and H are each booster's forward- and aft-most connections of `vehicle`, with
/// `connection` overriding every connection's kind; a booster with other connections is refused.
pub fn system_from_component_modes(
    vehicle: &Vehicle,
    connection: Option<ConnectionKind>,
    modes: &ComponentModes,
) -> Result<Vec<f64>, StructureError> {
    let mismatch =
        |field: String, cause: String| StructureError::ComponentModesMismatch { field, cause };
    for (i, b) in modes.boosters.iter().enumerate() {
        if vehicle.body_index(&b.name).is_none_or(|idx| idx == 0) {
            return Err(mismatch(
                format!("boosters[{i}].name"),
                format!("the vehicle has no booster `{}`", b.name),
            ));
        }
    }
    let core = &modes.core;
    let n_core = core.frequencies_hz.len();
    let mut n = n_core;
    let mut places = Vec::new();
    for b in vehicle.booster_indices() {
        let name = &vehicle.bodies[b].name;
        let booster = modes
            .boosters
            .iter()
            .find(|m| &m.name == name)
            .ok_or_else(|| {
                mismatch(
                    "boosters".into(),
                    format!("no modes for the vehicle's booster `{name}`"),
                )
            })?;
        let links = chord_links(vehicle, b)?;
        let elastic = links.map(|l| connection.unwrap_or(l.kind) == ConnectionKind::Elastic);
        places.push(BoosterPlace {
            modes: booster,
            first: n,
            elastic,
        });
        n += elastic.iter().filter(|&&e| e).count() + booster.modes.frequencies_hz.len();
    }
    let mut mass = Mat::<f64>::zeros(n, n);
    let mut stiffness = Mat::<f64>::zeros(n, n);
    add_modal(&mut mass, &mut stiffness, 0, core);
    for (place, b) in places.iter().zip(vehicle.booster_indices()) {
        add_booster(
            vehicle,
            b,
            place,
            core,
            connection,
            &mut mass,
            &mut stiffness,
        )?;
    }
    let to_triplets = |a: &Mat<f64>| -> Triplets {
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j, a[(i, j)])))
            .collect()
    };
    let all: Vec<usize> = (0..n).collect();
    let (values, _) = generalized_eigen(&to_triplets(&stiffness), &to_triplets(&mass), &all)?;
    // A third zero is a mechanism; the shifted inverse computes a zero to about ε s⁻².
    let n_zero = values.iter().take_while(|&&l| l < 1e-6).count();
    if n_zero > 2 {
        return Err(StructureError::Mechanism { found: n_zero });
    }
    Ok(values.iter().skip(2).map(|&l| hz(l)).collect())
}

/// Booster `b`'s two connections B and H (forward first), refusing any other.
fn chord_links(
    vehicle: &Vehicle,
    b: usize,
) -> Result<[&clusterflex_model::Connection; 2], StructureError> {
    let mine: Vec<_> = vehicle
        .connections
        .iter()
        .filter(|c| c.booster == b)
        .collect();
    let name = &vehicle.bodies[b].name;
    match mine[..] {
        [x, y] if x.booster_x != y.booster_x => Ok(if x.booster_x < y.booster_x { [x, y] } else { [y, x] }),
        _ => Err(StructureError::ComponentModesMismatch {
            field: format!("boosters `{name}`"),
            cause: format!(
                "component modes from data take exactly two connections per booster, at different stations \
                 (B and H); `{name}` has {}",
                mine.len()
            ),
        }),
    }
}

/// Diagonal modal mass m and stiffness m ω² of `table`'s modes at coordinates `first`….
fn add_modal(
    mass: &mut Mat<f64>,
    stiffness: &mut Mat<f64>,
    first: usize,
    table: &ComponentModeTable,
) {
    for (k, (&m, &f)) in table
        .modal_masses
        .iter()
        .zip(&table.frequencies_hz)
        .enumerate()
    {
        let omega = std::f64::consts::TAU * f;
        mass[(first + k, first + k)] += m;
        stiffness[(first + k, first + k)] += m * omega * omega;
    }
}

/// A ← A + c r rᵀ for a sparse row r of (coordinate, coefficient).
fn add_outer(a: &mut Mat<f64>, row: &[(usize, f64)], c: f64) {
    for &(i, x) in row {
        for &(j, y) in row {
            a[(i, j)] += c * x * y;
        }
    }
}

/// The index of `x` in `stations` (within 1e-6 m, the vehicle file's station match), or a mismatch
/// naming `field`.
fn station_index(stations: &[f64], x: f64, field: &str) -> Result<usize, StructureError> {
    stations
        .iter()
        .position(|&s| (s - x).abs() <= 1e-6)
        .ok_or_else(|| StructureError::ComponentModesMismatch {
            field: field.to_string(),
            cause: format!("no station at {x} m (within 1e-6 m), where a connection is"),
        })
}

/// Paper eqs. (2)–(3), (20), (28)–(31): one booster's kinetic and potential energy in the coordinates.
fn add_booster(
    vehicle: &Vehicle,
    b: usize,
    place: &BoosterPlace,
    core: &ComponentModeTable,
    connection: Option<ConnectionKind>,
    mass: &mut Mat<f64>,
    stiffness: &mut Mat<f64>,
) -> Result<(), StructureError> {
    let links = chord_links(vehicle, b)?;
    let booster = &place.modes;
    let name = &booster.name;
    let span = links[1].booster_x - links[0].booster_x;
    let mut next = place.first;
    let mut deflection = [None, None];
    for (end, &elastic) in place.elastic.iter().enumerate() {
        if elastic {
            deflection[end] = Some(next);
            next += 1;
        }
    }
    let first_mode = next;
    // Rows of (w_B, w_H), the booster's displacements at B and H, over the coordinates.
    let mut ends: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut core_slopes: Vec<Vec<(usize, f64)>> = Vec::new();
    for (end, link) in links.iter().enumerate() {
        let i = station_index(&core.stations, link.core_x, "core.stations")?;
        let mut row: Vec<(usize, f64)> = core
            .shapes
            .iter()
            .enumerate()
            .map(|(k, s)| (k, s[i]))
            .collect();
        row.extend(deflection[end].map(|d| (d, 1.0)));
        ends.push(row);
        core_slopes.push(
            core.slopes
                .iter()
                .enumerate()
                .map(|(k, s)| (k, -s[i]))
                .collect(),
        );
    }
    let j = booster.chord_mass;
    for a in 0..2 {
        for c in 0..2 {
            for &(p, x) in &ends[a] {
                for &(q, y) in &ends[c] {
                    mass[(p, q)] += j[a][c] * x * y;
                }
            }
        }
    }
    for (k, pair) in booster.chord_coupling.iter().enumerate() {
        for (a, &l) in pair.iter().enumerate() {
            for &(p, x) in &ends[a] {
                mass[(p, first_mode + k)] += l * x;
                mass[(first_mode + k, p)] += l * x;
            }
        }
    }
    add_modal(mass, stiffness, first_mode, &booster.modes);
    for (end, link) in links.iter().enumerate() {
        let kind = connection.unwrap_or(link.kind);
        if let (ConnectionKind::Elastic, Some(d)) = (kind, deflection[end]) {
            let k = link
                .lateral_stiffness
                .ok_or_else(|| StructureError::MissingStiffness {
                    connection: link.name.clone(),
                })?;
            add_outer(stiffness, &[(d, 1.0)], k);
        }
        if link.rotational_stiffness > 0.0 {
            let i = station_index(
                &booster.modes.stations,
                link.booster_x,
                &format!("boosters `{name}` stations"),
            )?;
            let mut row: Vec<(usize, f64)> = ends[1].iter().map(|&(p, x)| (p, x / span)).collect();
            row.extend(ends[0].iter().map(|&(p, x)| (p, -x / span)));
            row.extend(
                booster
                    .modes
                    .slopes
                    .iter()
                    .enumerate()
                    .map(|(k, s)| (first_mode + k, s[i])),
            );
            row.extend(core_slopes[end].iter().copied());
            add_outer(stiffness, &row, link.rotational_stiffness);
        }
    }
    Ok(())
}
