//! Validation of a component-modes file (docs/component-modes.md).

use super::range::AllowedRange;
use super::Checker;
use crate::component_modes::*;
use crate::ModelError;

/// Largest frequency accepted, Hz (a finite-element model's highest mesh modes reach ~3e5 Hz on RV-1),
/// and largest modal or chord mass, kg: beyond any launch vehicle, so only unit mistakes are caught.
const MAX_FREQUENCY_HZ: f64 = 1.0e7;
const MAX_MASS: f64 = 1.0e12;
/// Largest |station| and |shape|, |slope| entry (m, rad per unit modal coordinate).
const MAX_ENTRY: f64 = 1.0e12;

pub(crate) fn check_component_modes(
    spec: &ComponentModesSpec,
    file: &str,
) -> Result<ComponentModes, ModelError> {
    let mut ck = Checker { problems: vec![] };
    let c = &spec.core;
    let core = check_table(
        &mut ck,
        "core",
        (
            &c.stations,
            &c.frequencies_hz,
            &c.modal_masses,
            &c.shapes,
            &c.slopes,
        ),
        true,
    );
    if c.frequencies_hz.len() < 2 {
        ck.fail(
            "core.frequencies_hz",
            format!(
                "{} mode(s): the core's free–free modes need at least its two rigid-body modes",
                c.frequencies_hz.len()
            ),
        );
    }
    let boosters: Vec<BoosterComponentModes> = spec
        .boosters
        .iter()
        .enumerate()
        .map(|(i, b)| check_booster(&mut ck, &format!("boosters[{i}]"), b))
        .collect();
    ck.unique(
        |i| format!("boosters[{i}].name"),
        spec.boosters.iter().map(|b| b.name.as_str()),
        "booster",
    );
    if !ck.problems.is_empty() {
        return Err(ModelError {
            file: file.to_string(),
            problems: ck.problems,
        });
    }
    Ok(ComponentModes { core, boosters })
}

fn check_booster(ck: &mut Checker, path: &str, b: &BoosterComponentSpec) -> BoosterComponentModes {
    let modes = check_table(
        ck,
        path,
        (
            &b.stations,
            &b.frequencies_hz,
            &b.modal_masses,
            &b.shapes,
            &b.slopes,
        ),
        false,
    );
    let m = b.chord_mass;
    let scale = m[0][0].abs().max(m[1][1].abs());
    for (i, row) in m.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            ck.range(
                &format!("{path}.chord_mass[{i}][{j}]"),
                x,
                AllowedRange::symmetric(MAX_MASS),
                "kg",
            );
        }
    }
    // Symmetric to the rounding of a sum of products of a few thousand terms.
    if (m[0][1] - m[1][0]).abs() > 1e-9 * scale {
        ck.fail(
            format!("{path}.chord_mass"),
            format!(
                "is not symmetric: [0][1] = {} but [1][0] = {}",
                m[0][1], m[1][0]
            ),
        );
    } else if !(m[0][0] > 0.0 && m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0.0) {
        ck.fail(
            format!("{path}.chord_mass"),
            "is not positive definite: the booster's mass over (w_B, w_H) needs m_BB > 0 and a positive determinant",
        );
    }
    if b.chord_coupling.len() != b.frequencies_hz.len() {
        ck.fail(
            format!("{path}.chord_coupling"),
            format!(
                "has {} entries but the booster has {} modes (frequencies_hz)",
                b.chord_coupling.len(),
                b.frequencies_hz.len()
            ),
        );
    }
    for (k, pair) in b.chord_coupling.iter().enumerate() {
        for (a, &x) in pair.iter().enumerate() {
            ck.range(
                &format!("{path}.chord_coupling[{k}][{a}]"),
                x,
                AllowedRange::symmetric(MAX_MASS),
                "kg",
            );
        }
    }
    BoosterComponentModes {
        name: b.name.clone(),
        modes,
        chord_mass: m,
        chord_coupling: b.chord_coupling.clone(),
    }
}

type TableFields<'a> = (
    &'a [f64],
    &'a [f64],
    &'a [f64],
    &'a [Vec<f64>],
    &'a [Vec<f64>],
);

/// Stations strictly increasing; per mode a frequency (≥ 0 for the core, whose rigid modes are zero;
/// > 0 for a clamped booster), a positive modal mass, and a shape and a slope per station.
fn check_table(
    ck: &mut Checker,
    path: &str,
    (stations, frequencies, masses, shapes, slopes): TableFields<'_>,
    zero_frequency_allowed: bool,
) -> ComponentModeTable {
    for (i, &x) in stations.iter().enumerate() {
        ck.range(
            &format!("{path}.stations[{i}]"),
            x,
            AllowedRange::symmetric(MAX_ENTRY),
            "m",
        );
    }
    if let Some(i) = stations.windows(2).position(|w| w[1] <= w[0]) {
        ck.fail(
            format!("{path}.stations[{}]", i + 1),
            format!(
                "{} does not increase from {}: stations must be strictly increasing",
                stations[i + 1],
                stations[i]
            ),
        );
    }
    if stations.is_empty() {
        ck.fail(format!("{path}.stations"), "is empty");
    }
    for (k, &f) in frequencies.iter().enumerate() {
        ck.range(
            &format!("{path}.frequencies_hz[{k}]"),
            f,
            if zero_frequency_allowed {
                AllowedRange::closed(0.0, MAX_FREQUENCY_HZ)
            } else {
                AllowedRange::open_closed(0.0, MAX_FREQUENCY_HZ)
            },
            "Hz",
        );
    }
    let n_modes = frequencies.len();
    for (name, len) in [
        ("modal_masses", masses.len()),
        ("shapes", shapes.len()),
        ("slopes", slopes.len()),
    ] {
        if len != n_modes {
            ck.fail(
                format!("{path}.{name}"),
                format!("has {len} entries but frequencies_hz has {n_modes} modes"),
            );
        }
    }
    for (k, &m) in masses.iter().enumerate() {
        ck.positive(&format!("{path}.modal_masses[{k}]"), m, MAX_MASS, "kg");
    }
    for (name, rows) in [("shapes", shapes), ("slopes", slopes)] {
        for (k, row) in rows.iter().enumerate() {
            if row.len() != stations.len() {
                ck.fail(
                    format!("{path}.{name}[{k}]"),
                    format!(
                        "has {} values but there are {} stations",
                        row.len(),
                        stations.len()
                    ),
                );
            }
            if let Some(i) = row
                .iter()
                .position(|x| !(x.is_finite() && x.abs() <= MAX_ENTRY))
            {
                ck.fail(
                    format!("{path}.{name}[{k}][{i}]"),
                    format!("{} is outside the allowed range [-1e12, 1e12]", row[i]),
                );
            }
        }
    }
    ComponentModeTable {
        stations: stations.to_vec(),
        frequencies_hz: frequencies.to_vec(),
        modal_masses: masses.to_vec(),
        shapes: shapes.to_vec(),
        slopes: slopes.to_vec(),
    }
}
