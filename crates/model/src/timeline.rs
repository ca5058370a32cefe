//! The validated flight timeline, and the vehicle at a flight time ([`vehicle_at`]).
//!
//! Every quantity of the timeline is linear in time between table points (a time given twice in
//! `points` is a step, right-continuous: the later row holds at that time); events (booster separation,
//! engine cut-offs) hold from their time on. Equations and conventions: docs/timeline.md.

use crate::vehicle::{interpolate_table, Body, Placement, Vehicle};

/// An engine of the vehicle: `bodies[body].engines[engine]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EngineRef {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Engine index in that body's `engines`.
    pub engine: usize,
}

/// A tank of the vehicle: `bodies[body].tanks[tank]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TankRef {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Tank index in that body's `tanks`.
    pub tank: usize,
}

/// The flight condition at one table time.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightPoint {
    /// Flight time, s.
    pub time: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure: f64,
    /// Airspeed, m/s.
    pub velocity: f64,
    /// Mach number.
    pub mach: f64,
    /// Non-gravitational axial acceleration, m/s².
    pub axial_acceleration: f64,
    /// Thrust, N, of each engine of [`Timeline::thrust_engines`], in that order.
    pub thrust: Vec<f64>,
}

/// A tank's liquid mass given as a table.
#[derive(Debug, Clone, PartialEq)]
pub struct TankTable {
    /// The tank.
    pub tank: TankRef,
    /// (time s, liquid mass kg), times increasing; constant outside.
    pub rows: Vec<(f64, f64)>,
}

/// An engine's propellant flow, split by the mixture ratio between the two tanks it drains.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineFlow {
    /// The engine.
    pub engine: EngineRef,
    /// Oxidizer tank (on the engine's body).
    pub oxidizer: TankRef,
    /// Fuel tank (on the engine's body).
    pub fuel: TankRef,
    /// Oxidizer mass flow, kg/s: ṁ r / (1 + r).
    pub oxidizer_flow: f64,
    /// Fuel mass flow, kg/s: ṁ / (1 + r).
    pub fuel_flow: f64,
}

/// The validated `[timeline]` of a vehicle file.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Flight conditions, times non-decreasing, a time at most twice (a step); at least two distinct times.
    pub points: Vec<FlightPoint>,
    /// The engines whose thrust the points give.
    pub thrust_engines: Vec<EngineRef>,
    /// Tanks with a liquid-mass table.
    pub tank_tables: Vec<TankTable>,
    /// Engines draining tanks.
    pub engine_flows: Vec<EngineFlow>,
    /// Booster separation time, s.
    pub booster_separation: Option<f64>,
    /// Engine cut-offs: (engine, time s).
    pub cutoffs: Vec<(EngineRef, f64)>,
}

/// Why there is no vehicle at a flight time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimelineError {
    /// The file has no `[timeline]`.
    #[error(
        "the vehicle file has no [timeline], so it has no flight time {time} s (docs/timeline.md)"
    )]
    NoTimeline {
        /// The asked time, s.
        time: f64,
    },
    /// The time is outside the timeline's table.
    #[error("flight time {time} s is outside the timeline, which runs from {start} to {end} s")]
    OutsideTimeline {
        /// The asked time, s.
        time: f64,
        /// First table time, s.
        start: f64,
        /// Last table time, s.
        end: f64,
    },
}

impl Timeline {
    /// First table time, s.
    pub fn start(&self) -> f64 {
        self.points[0].time
    }

    /// Last table time, s.
    pub fn end(&self) -> f64 {
        self.points[self.points.len() - 1].time
    }

    /// Whether the boosters are still attached at `t` (separation holds from its time on).
    pub fn boosters_attached(&self, t: f64) -> bool {
        self.booster_separation.is_none_or(|ts| t < ts)
    }

    /// The flight condition at `t` (clamped to the table): linear between the rows around `t`, the later
    /// row of a step at its time.
    pub fn flight_at(&self, t: f64) -> FlightPoint {
        let pts = &self.points;
        let i = pts.partition_point(|p| p.time <= t).max(1) - 1;
        if i + 1 == pts.len() {
            return FlightPoint {
                time: t,
                ..pts[i].clone()
            };
        }
        let (a, b) = (&pts[i], &pts[i + 1]);
        let s = ((t - a.time) / (b.time - a.time)).clamp(0.0, 1.0);
        let lerp = |x: f64, y: f64| x + s * (y - x);
        FlightPoint {
            time: t,
            dynamic_pressure: lerp(a.dynamic_pressure, b.dynamic_pressure),
            velocity: lerp(a.velocity, b.velocity),
            mach: lerp(a.mach, b.mach),
            axial_acceleration: lerp(a.axial_acceleration, b.axial_acceleration),
            thrust: a
                .thrust
                .iter()
                .zip(&b.thrust)
                .map(|(&x, &y)| lerp(x, y))
                .collect(),
        }
    }

    /// When `engine` stops burning, s: its cut-off, or the booster separation for an engine on a booster;
    /// infinity when neither.
    pub fn burn_end(&self, bodies: &[Body], engine: EngineRef) -> f64 {
        let cutoff = self
            .cutoffs
            .iter()
            .filter(|(e, _)| *e == engine)
            .map(|&(_, t)| t)
            .fold(f64::INFINITY, f64::min);
        match (bodies[engine.body].placement, self.booster_separation) {
            (Placement::Booster { .. }, Some(ts)) => cutoff.min(ts),
            _ => cutoff,
        }
    }

    /// Thrust of `engine` at `t`, N: from the points when they give it, else the engine's own; zero from
    /// its cut-off on.
    pub fn thrust_at(&self, bodies: &[Body], engine: EngineRef, t: f64) -> f64 {
        if t >= self.burn_end(bodies, engine) {
            return 0.0;
        }
        match self.thrust_engines.iter().position(|e| *e == engine) {
            Some(k) => self.flight_at(t).thrust[k],
            None => bodies[engine.body].engines[engine.engine].thrust,
        }
    }

    /// Liquid mass of `tank` at `t`, kg. A tank with a table: linear in it, constant outside. A tank fed
    /// by engines: its liquid mass in the file (the mass at [`Timeline::start`]) less each feeding
    /// engine's flow times its burn time up to `t`. Any other tank keeps its liquid mass.
    pub fn liquid_mass(&self, bodies: &[Body], tank: TankRef, t: f64) -> f64 {
        if let Some(table) = self.tank_tables.iter().find(|tt| tt.tank == tank) {
            return interpolate_table(&table.rows, t);
        }
        let initial = bodies[tank.body].tanks[tank.tank].liquid_mass;
        let drawn: f64 = self
            .engine_flows
            .iter()
            .map(|f| {
                let flow = f64::from(f.oxidizer == tank) * f.oxidizer_flow
                    + f64::from(f.fuel == tank) * f.fuel_flow;
                let burned = (t.min(self.burn_end(bodies, f.engine)) - self.start()).max(0.0);
                flow * burned
            })
            .sum();
        initial - drawn
    }

    /// The events in time order: (time s, what), e.g. (172, "booster separation").
    pub fn events(&self, vehicle: &Vehicle) -> Vec<(f64, String)> {
        let mut events: Vec<(f64, String)> = self
            .cutoffs
            .iter()
            .map(|&(e, t)| {
                let body = &vehicle.bodies[e.body];
                (
                    t,
                    format!("cut-off of {}/{}", body.name, body.engines[e.engine].name),
                )
            })
            .chain(
                self.booster_separation
                    .map(|t| (t, "booster separation".to_string())),
            )
            .collect();
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        events
    }
}

/// The vehicle at flight time `t` (s) of its timeline: the timeline's flight condition (dynamic pressure,
/// velocity, Mach, axial acceleration; the rest of `[flight]` as in the file), every tank's liquid mass,
/// every engine's thrust, and from the booster separation on the core alone (no boosters, no
/// connections, no initial condition on a booster's tank). The result has no timeline of its own.
pub fn vehicle_at(vehicle: &Vehicle, t: f64) -> Result<Vehicle, TimelineError> {
    let timeline = vehicle
        .timeline
        .as_ref()
        .ok_or(TimelineError::NoTimeline { time: t })?;
    let (start, end) = (timeline.start(), timeline.end());
    if !(t.is_finite() && (start..=end).contains(&t)) {
        return Err(TimelineError::OutsideTimeline {
            time: t,
            start,
            end,
        });
    }
    let mut slice = vehicle.clone();
    slice.timeline = None;
    let point = timeline.flight_at(t);
    slice.flight.dynamic_pressure = point.dynamic_pressure;
    slice.flight.velocity = point.velocity;
    slice.flight.mach = point.mach;
    slice.flight.axial_acceleration = point.axial_acceleration;
    for (body_idx, body) in slice.bodies.iter_mut().enumerate() {
        for (tank_idx, tank) in body.tanks.iter_mut().enumerate() {
            let at = TankRef {
                body: body_idx,
                tank: tank_idx,
            };
            tank.liquid_mass = timeline.liquid_mass(&vehicle.bodies, at, t);
        }
        for (engine_idx, engine) in body.engines.iter_mut().enumerate() {
            let at = EngineRef {
                body: body_idx,
                engine: engine_idx,
            };
            engine.thrust = timeline.thrust_at(&vehicle.bodies, at, t);
        }
    }
    if !timeline.boosters_attached(t) {
        slice.bodies.truncate(1);
        slice.connections.clear();
        if let Some(scenario) = slice.scenario.as_mut() {
            let core_tanks = &slice.bodies[0].tanks;
            scenario
                .initial
                .slosh
                .retain(|s| core_tanks.iter().any(|t| t.name == s.tank));
        }
    }
    Ok(slice)
}
