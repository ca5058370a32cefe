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

fn source_word(sources: &[ParameterSource]) -> &'static str {
    if sources.iter().all(|s| *s == ParameterSource::Derived) {
        "derived"
    } else if sources.iter().all(|s| *s == ParameterSource::Given) {
        "given"
    } else {
        "derived+given"
    }
}

/// A plain-text table, one row per tank and mode.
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
        let m = &ts.model;
        for (k, mode) in m.modes.iter().enumerate() {
            let s = &mode.source;
            out += &format!(
                "{:<14} {:<9} {:>4} {:>9.4} {:>11.1} {:>6.1}% {:>12.4e} {:>9.3} {:>7.4}  {}, damping {}\n",
                ts.tank,
                vehicle.bodies[ts.body].name,
                k + 1,
                mode.angular_frequency / std::f64::consts::TAU,
                mode.mass,
                100.0 * mode.mass / m.liquid_mass,
                mode.stiffness,
                ts.mode_station(k),
                mode.damping_ratio,
                source_word(&[s.angular_frequency, s.mass, s.height]),
                ts.damping_source
            );
        }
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
            let modes: Vec<Value> = m
                .modes
                .iter()
                .enumerate()
                .map(|(k, mode)| {
                    json!({
                        "mode": k + 1,
                        "frequency_hz": mode.angular_frequency / std::f64::consts::TAU,
                        "mass": mode.mass,
                        "mass_fraction": mode.mass / m.liquid_mass,
                        "stiffness": mode.stiffness,
                        "station": ts.mode_station(k),
                        "pendulum_length": mode.pendulum_length,
                        "damping_ratio": mode.damping_ratio,
                        "source": mode.source,
                    })
                })
                .collect();
            json!({
                "name": ts.tank,
                "body": vehicle.bodies[ts.body].name,
                "liquid_mass": m.liquid_mass,
                "liquid_depth": m.liquid_depth,
                "damping_model": ts.damping_source,
                "modes": modes,
                "fixed_mass": m.fixed.mass,
                "fixed_station": ts.bottom - m.fixed.cg_height,
                "fixed_inertia": m.fixed.pitch_inertia,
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
    for ts in tanks {
        for (k, mode) in ts.model.modes.iter().enumerate() {
            out += &format!(
                "\"{}\",\"{}\",{},{},{},{},{},{},{},{}\n",
                ts.tank,
                vehicle.bodies[ts.body].name,
                k + 1,
                mode.angular_frequency / std::f64::consts::TAU,
                mode.mass,
                mode.mass / ts.model.liquid_mass,
                mode.stiffness,
                ts.mode_station(k),
                mode.pendulum_length,
                mode.damping_ratio
            );
        }
    }
    out
}
