//! The `slosh` job: every tank's equivalent mechanical model at the flight condition, and its products.

use clusterflex_liquid::{vehicle_slosh, LiquidError, TankSlosh};
use clusterflex_model::Vehicle;
use clusterflex_slosh::ParameterSource;
use serde_json::{json, Value};

/// Every tank's slosh model, with `n_modes` (if given) replacing each tank's own mode count.
pub fn run_slosh(vehicle: &Vehicle, n_modes: Option<usize>) -> Result<Vec<TankSlosh>, LiquidError> {
    let mut v = vehicle.clone();
    if let Some(n) = n_modes {
        v.bodies
            .iter_mut()
            .flat_map(|b| b.tanks.iter_mut())
            .for_each(|t| t.slosh.n_modes = n.max(t.slosh.modes.len()));
    }
    vehicle_slosh(&v)
}

fn word(source: ParameterSource) -> &'static str {
    match source {
        ParameterSource::Derived => "derived",
        ParameterSource::Given => "given",
    }
}

/// Where a mode's damping ratio comes from, in the same words in every product: the mode's own given
/// value, else the tank's damping model ("given (flight)", "smooth wall", …).
fn damping_word(ts: &TankSlosh, source: ParameterSource) -> &'static str {
    match source {
        ParameterSource::Given => "given (mode)",
        ParameterSource::Derived => ts.damping_source.name(),
    }
}

fn source_word(sources: &[ParameterSource]) -> &'static str {
    if sources.iter().all(|s| *s == ParameterSource::Derived) {
        "derived"
    } else if sources.iter().all(|s| *s == ParameterSource::Given) {
        "given"
    } else {
        "derived+given"
    }
}

/// One slosh mode of one tank, in the units every product shows.
struct ModeRow<'a> {
    tank: &'a str,
    body: &'a str,
    mode: usize,
    frequency_hz: f64,
    mass: f64,
    mass_fraction: f64,
    stiffness: f64,
    station: f64,
    pendulum_length: f64,
    damping_ratio: f64,
    source: &'static str,
    damping_source: &'static str,
}

fn mode_rows<'a>(
    vehicle: &'a Vehicle,
    ts: &'a TankSlosh,
) -> impl Iterator<Item = ModeRow<'a>> + 'a {
    ts.model.modes.iter().enumerate().map(move |(k, mode)| {
        let s = &mode.source;
        ModeRow {
            tank: &ts.tank,
            body: &vehicle.bodies[ts.body].name,
            mode: k + 1,
            frequency_hz: mode.angular_frequency / std::f64::consts::TAU,
            mass: mode.mass,
            mass_fraction: mode.mass / ts.model.liquid_mass,
            stiffness: mode.stiffness,
            station: ts.mode_station(k),
            pendulum_length: mode.pendulum_length,
            damping_ratio: mode.damping_ratio,
            source: source_word(&[s.angular_frequency, s.mass, s.height]),
            damping_source: damping_word(ts, s.damping_ratio),
        }
    })
}

/// A plain-text table, one row per tank and mode, then the tank's fixed part.
pub fn slosh_table(vehicle: &Vehicle, tanks: &[TankSlosh]) -> String {
    let mut out = format!(
        "{}: slosh at axial acceleration {} m/s²\n\n{:<14} {:<9} {:>4} {:>9} {:>11} {:>7} {:>12} {:>9} {:>7}  {}\n",
        vehicle.name,
        vehicle.flight.axial_acceleration,
        "tank",
        "body",
        "mode",
        "Hz",
        "mass kg",
        "share",
        "k N/m",
        "station m",
        "ζ",
        "source"
    );
    for ts in tanks {
        for r in mode_rows(vehicle, ts) {
            out += &format!(
                "{:<14} {:<9} {:>4} {:>9.4} {:>11.1} {:>6.1}% {:>12.4e} {:>9.3} {:>7.4}  {}, damping {}\n",
                r.tank,
                r.body,
                r.mode,
                r.frequency_hz,
                r.mass,
                100.0 * r.mass_fraction,
                r.stiffness,
                r.station,
                r.damping_ratio,
                r.source,
                r.damping_source
            );
        }
        let m = &ts.model;
        out += &format!(
            "{:<14} {:<9} {:>4} {:>9} {:>11.1} {:>6.1}% {:>12} {:>9.3} {:>7}  fixed part, inertia {:.4e} kg m²\n",
            "",
            "",
            "0",
            "",
            m.fixed.mass,
            100.0 * m.fixed.mass / m.liquid_mass,
            "",
            ts.bottom - m.fixed.cg_height,
            "",
            m.fixed.pitch_inertia
        );
    }
    out
}

/// The machine-readable result (`--json`): stations are body stations, m.
pub fn slosh_json(vehicle: &Vehicle, tanks: &[TankSlosh]) -> Value {
    let tanks: Vec<Value> = tanks
        .iter()
        .map(|ts| {
            let m = &ts.model;
            let modes: Vec<Value> = mode_rows(vehicle, ts)
                .zip(&m.modes)
                .map(|(r, mode)| {
                    json!({
                        "mode": r.mode,
                        "frequency_hz": r.frequency_hz,
                        "mass": r.mass,
                        "mass_fraction": r.mass_fraction,
                        "stiffness": r.stiffness,
                        "station": r.station,
                        "pendulum_length": r.pendulum_length,
                        "damping_ratio": r.damping_ratio,
                        "source": {
                            "angular_frequency": word(mode.source.angular_frequency),
                            "mass": word(mode.source.mass),
                            "height": word(mode.source.height),
                            "damping_ratio": r.damping_source,
                        },
                    })
                })
                .collect();
            json!({
                "name": ts.tank,
                "body": vehicle.bodies[ts.body].name,
                "liquid_mass": m.liquid_mass,
                "liquid_depth": m.liquid_depth,
                "damping_model": ts.damping_source.name(),
                "modes": modes,
                "fixed_mass": m.fixed.mass,
                "fixed_station": ts.bottom - m.fixed.cg_height,
                "fixed_inertia": m.fixed.pitch_inertia,
                "liquid_frozen_inertia": m.frozen_pitch_inertia,
                "liquid_effective_inertia": m.effective_pitch_inertia,
            })
        })
        .collect();
    json!({
        "vehicle": vehicle.name,
        "axial_acceleration": vehicle.flight.axial_acceleration,
        "tanks": tanks,
    })
}

/// `slosh.csv`: one row per tank and mode.
pub fn slosh_csv(vehicle: &Vehicle, tanks: &[TankSlosh]) -> String {
    let mut out = String::from(
        "tank,body,mode,frequency_hz,mass_kg,mass_fraction,stiffness_n_per_m,station_m,pendulum_length_m,damping_ratio\n",
    );
    for r in tanks.iter().flat_map(|ts| mode_rows(vehicle, ts)) {
        out += &format!(
            "\"{}\",\"{}\",{},{},{},{},{},{},{},{}\n",
            r.tank,
            r.body,
            r.mode,
            r.frequency_hz,
            r.mass,
            r.mass_fraction,
            r.stiffness,
            r.station,
            r.pendulum_length,
            r.damping_ratio
        );
    }
    out
}
