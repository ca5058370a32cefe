//! `[timeline]` → [`Timeline`]: points in time order, engines and tanks resolved, no tank drained below
//! empty, events inside the timeline (docs/timeline.md).

use super::{check_flight_state, limits, readable, AllowedRange, Checker};
use crate::spec::{FlightPointSpec, TimelineSpec};
use crate::timeline::{EngineFlow, EngineRef, FlightPoint, TankRef, TankTable, Timeline};
use crate::vehicle::Body;

/// Largest propellant mass flow of one engine entry, kg/s (ten times a cluster of F-1s).
const MASS_FLOW_MAX: f64 = 1.0e5;
/// Largest oxidizer-to-fuel ratio (LOX/LH2 runs at 5–6).
const MIXTURE_RATIO_MAX: f64 = 100.0;

/// Check the timeline against the validated `bodies`; `None` when any problem was found.
pub(super) fn check_timeline(
    ck: &mut Checker,
    spec: &TimelineSpec,
    bodies: &[Body],
) -> Option<Timeline> {
    let n_before = ck.problems.len();
    let (thrust_engines, points) = check_points(ck, &spec.points, bodies);
    let start = points.first().map_or(0.0, |p| p.time);
    let end = points.last().map_or(0.0, |p| p.time);
    let within = |ck: &mut Checker, path: &str, t: f64| {
        let inside = AllowedRange::closed(start, end).contains(t);
        if !inside {
            ck.fail(
                path,
                format!(
                    "time {} s is outside the timeline, whose points run from {} to {} s",
                    readable(t),
                    readable(start),
                    readable(end)
                ),
            );
        }
        inside
    };
    if let Some(ts) = spec.booster_separation {
        within(ck, "timeline.booster_separation", ts);
        if bodies.len() < 2 {
            ck.fail(
                "timeline.booster_separation",
                "the vehicle has no booster to separate",
            );
        }
    }
    let mut cutoffs: Vec<(EngineRef, f64)> = Vec::new();
    for (i, c) in spec.cutoffs.iter().enumerate() {
        let path = format!("timeline.cutoffs[{i}]");
        within(ck, &format!("{path}.time"), c.time);
        for e in engines_named(ck, bodies, &c.engine, c.body.as_deref(), &path) {
            if cutoffs.iter().any(|(other, _)| *other == e) {
                ck.fail(
                    format!("{path}.engine"),
                    format!(
                        "engine `{}` of `{}` is cut off twice",
                        c.engine, bodies[e.body].name
                    ),
                );
            }
            cutoffs.push((e, c.time));
        }
    }
    let tank_tables = check_tank_tables(ck, spec, bodies);
    let engine_flows = check_engine_flows(ck, spec, bodies, &tank_tables);
    let timeline = Timeline {
        points,
        thrust_engines,
        tank_tables,
        engine_flows,
        booster_separation: spec.booster_separation,
        cutoffs,
    };
    if !timeline.points.is_empty() {
        check_drained(ck, spec, bodies, &timeline);
    }
    (ck.problems.len() == n_before).then_some(timeline)
}

/// The points in time order, each in the ranges of `[flight]`, every point giving the thrust of the same
/// engines.
fn check_points(
    ck: &mut Checker,
    points: &[FlightPointSpec],
    bodies: &[Body],
) -> (Vec<EngineRef>, Vec<FlightPoint>) {
    if points.len() < 2 {
        ck.fail(
            "timeline.points",
            format!(
                "{} point(s) given; a timeline needs at least two times",
                points.len()
            ),
        );
        return (vec![], vec![]);
    }
    let names: Vec<&String> = points[0].thrust.keys().collect();
    let engines: Vec<(usize, EngineRef)> = names
        .iter()
        .enumerate()
        .flat_map(|(k, name)| {
            engines_named(ck, bodies, name, None, "timeline.points[0].thrust")
                .into_iter()
                .map(move |e| (k, e))
        })
        .collect();
    let mut out = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let path = format!("timeline.points[{i}]");
        ck.range(
            &format!("{path}.time"),
            p.time,
            AllowedRange::closed(0.0, limits::DURATION),
            "s",
        );
        check_flight_state(
            ck,
            &path,
            p.dynamic_pressure,
            p.velocity,
            p.mach,
            p.axial_acceleration,
        );
        if i > 0 && p.time < points[i - 1].time {
            ck.fail(
                format!("{path}.time"),
                format!(
                    "times out of order: {} s comes after {} s",
                    readable(p.time),
                    readable(points[i - 1].time)
                ),
            );
        }
        if i > 1 && p.time == points[i - 1].time && p.time == points[i - 2].time {
            ck.fail(
                format!("{path}.time"),
                format!(
                    "time {} s appears three times; a step repeats it once",
                    readable(p.time)
                ),
            );
        }
        let these: Vec<&String> = p.thrust.keys().collect();
        if these != names {
            ck.fail(
                format!("{path}.thrust"),
                format!(
                    "gives the thrust of {these:?}, the first point of {names:?}: every point names the same engines"
                ),
            );
        }
        for (name, &thrust) in &p.thrust {
            ck.non_negative(
                &format!("{path}.thrust.{name}"),
                thrust,
                limits::THRUST,
                "N",
            );
        }
        let thrust = engines
            .iter()
            .map(|&(k, _)| p.thrust.get(names[k]).copied().unwrap_or(0.0))
            .collect();
        out.push(FlightPoint {
            time: p.time,
            dynamic_pressure: p.dynamic_pressure,
            velocity: p.velocity,
            mach: p.mach,
            axial_acceleration: p.axial_acceleration,
            thrust,
        });
    }
    let first = points[0].time;
    if points.iter().all(|p| p.time == first) {
        ck.fail(
            "timeline.points",
            "every point has the same time; a timeline spans an interval",
        );
    }
    (engines.into_iter().map(|(_, e)| e).collect(), out)
}

/// The bodies an entry names: `body` alone when given, else every body.
fn bodies_named(ck: &mut Checker, bodies: &[Body], body: Option<&str>, path: &str) -> Vec<usize> {
    match body {
        None => (0..bodies.len()).collect(),
        Some(name) => match bodies.iter().position(|b| b.name == name) {
            Some(idx) => vec![idx],
            None => {
                ck.fail(format!("{path}.body"), format!("no body named `{name}`"));
                vec![]
            }
        },
    }
}

/// Every engine called `name` (on `body` when given); a problem at `path` when there is none.
fn engines_named(
    ck: &mut Checker,
    bodies: &[Body],
    name: &str,
    body: Option<&str>,
    path: &str,
) -> Vec<EngineRef> {
    let found: Vec<EngineRef> = bodies_named(ck, bodies, body, path)
        .into_iter()
        .filter_map(|b| {
            let engine = bodies[b].engines.iter().position(|e| e.name == name)?;
            Some(EngineRef { body: b, engine })
        })
        .collect();
    if found.is_empty() {
        ck.fail(
            path,
            format!(
                "no engine named `{name}`{}",
                body.map_or(String::new(), |b| format!(" on body `{b}`"))
            ),
        );
    }
    found
}

/// The tank called `name` on body `body`, or a problem at `path`.
fn tank_on(
    ck: &mut Checker,
    bodies: &[Body],
    body: usize,
    name: &str,
    path: &str,
) -> Option<TankRef> {
    let tank = bodies[body].tanks.iter().position(|t| t.name == name);
    if tank.is_none() {
        ck.fail(
            path,
            format!("body `{}` has no tank named `{name}`", bodies[body].name),
        );
    }
    tank.map(|tank| TankRef { body, tank })
}

fn check_tank_tables(ck: &mut Checker, spec: &TimelineSpec, bodies: &[Body]) -> Vec<TankTable> {
    let mut out: Vec<TankTable> = Vec::new();
    for (i, t) in spec.tanks.iter().enumerate() {
        let path = format!("timeline.tanks[{i}]");
        let refs: Vec<TankRef> = bodies_named(ck, bodies, t.body.as_deref(), &path)
            .into_iter()
            .filter_map(|b| {
                let tank = bodies[b].tanks.iter().position(|k| k.name == t.tank)?;
                Some(TankRef { body: b, tank })
            })
            .collect();
        if refs.is_empty() {
            ck.fail(
                format!("{path}.tank"),
                format!("no tank named `{}`", t.tank),
            );
        }
        if t.liquid_mass.is_empty() {
            ck.fail(format!("{path}.liquid_mass"), "the table has no rows");
        }
        for (k, &[time, _]) in t.liquid_mass.iter().enumerate() {
            let row = format!("{path}.liquid_mass[{k}][0]");
            ck.range(&row, time, AllowedRange::closed(0.0, limits::DURATION), "s");
            let previous = k.checked_sub(1).map(|j| t.liquid_mass[j][0]);
            if let Some(previous) = previous.filter(|&p| time <= p) {
                ck.fail(
                    row,
                    format!(
                        "times out of order: {} s comes after {} s",
                        readable(time),
                        readable(previous)
                    ),
                );
            }
        }
        for r in &refs {
            let tank = &bodies[r.body].tanks[r.tank];
            let capacity = tank.capacity_volume() * tank.density;
            let least = limits::FILL_FRACTION_MIN * capacity;
            for (k, &[_, mass]) in t.liquid_mass.iter().enumerate() {
                ck.range(
                    &format!("{path}.liquid_mass[{k}][1]"),
                    mass,
                    AllowedRange::closed(least, capacity),
                    &format!(
                        "kg (tank `{}` of `{}`: from empty to its capacity)",
                        tank.name, bodies[r.body].name
                    ),
                );
            }
            if out.iter().any(|o| o.tank == *r) {
                ck.fail(
                    format!("{path}.tank"),
                    format!(
                        "tank `{}` of `{}` has two tables",
                        tank.name, bodies[r.body].name
                    ),
                );
            }
            out.push(TankTable {
                tank: *r,
                rows: t.liquid_mass.iter().map(|&[a, b]| (a, b)).collect(),
            });
        }
    }
    out
}

fn check_engine_flows(
    ck: &mut Checker,
    spec: &TimelineSpec,
    bodies: &[Body],
    tables: &[TankTable],
) -> Vec<EngineFlow> {
    let mut out: Vec<EngineFlow> = Vec::new();
    for (i, f) in spec.engines.iter().enumerate() {
        let path = format!("timeline.engines[{i}]");
        let flow_ok = ck.positive(
            &format!("{path}.mass_flow"),
            f.mass_flow,
            MASS_FLOW_MAX,
            "kg/s",
        );
        let ratio_ok = ck.positive(
            &format!("{path}.mixture_ratio"),
            f.mixture_ratio,
            MIXTURE_RATIO_MAX,
            "",
        );
        if f.oxidizer == f.fuel {
            ck.fail(
                format!("{path}.fuel"),
                format!("oxidizer and fuel are the same tank `{}`", f.fuel),
            );
        }
        for e in engines_named(
            ck,
            bodies,
            &f.engine,
            f.body.as_deref(),
            &format!("{path}.engine"),
        ) {
            let oxidizer = tank_on(ck, bodies, e.body, &f.oxidizer, &format!("{path}.oxidizer"));
            let fuel = tank_on(ck, bodies, e.body, &f.fuel, &format!("{path}.fuel"));
            if out.iter().any(|o| o.engine == e) {
                ck.fail(
                    format!("{path}.engine"),
                    format!(
                        "engine `{}` of `{}` has two flow entries",
                        f.engine, bodies[e.body].name
                    ),
                );
            }
            for (field, tank) in [("oxidizer", oxidizer), ("fuel", fuel)] {
                if let Some(t) = tank.filter(|t| tables.iter().any(|tt| tt.tank == *t)) {
                    ck.fail(
                        format!("{path}.{field}"),
                        format!(
                            "tank `{}` of `{}` has a liquid_mass table in timeline.tanks too: give one source",
                            bodies[t.body].tanks[t.tank].name, bodies[t.body].name
                        ),
                    );
                }
            }
            let (Some(oxidizer), Some(fuel), true, true) = (oxidizer, fuel, flow_ok, ratio_ok)
            else {
                continue;
            };
            let r = f.mixture_ratio;
            out.push(EngineFlow {
                engine: e,
                oxidizer,
                fuel,
                oxidizer_flow: f.mass_flow * r / (1.0 + r),
                fuel_flow: f.mass_flow / (1.0 + r),
            });
        }
    }
    out
}

/// No tank fed by an engine runs below the least liquid a tank may hold, and none holds less than a slosh
/// mode's given mass, before its engines stop (the mass only falls, so its least is at the end).
fn check_drained(ck: &mut Checker, spec: &TimelineSpec, bodies: &[Body], timeline: &Timeline) {
    let end = timeline.end();
    for (b, body) in bodies.iter().enumerate() {
        for (k, tank) in body.tanks.iter().enumerate() {
            let at = TankRef { body: b, tank: k };
            let least_in_flight = match timeline.tank_tables.iter().find(|t| t.tank == at) {
                Some(table) => table.rows.iter().map(|r| r.1).fold(f64::INFINITY, f64::min),
                None => timeline.liquid_mass(bodies, at, end),
            };
            let capacity = tank.capacity_volume() * tank.density;
            let least = limits::FILL_FRACTION_MIN * capacity;
            let feeding = timeline
                .engine_flows
                .iter()
                .position(|f| f.oxidizer == at || f.fuel == at)
                .map(|i| spec_engine_index(spec, bodies, &timeline.engine_flows[i]));
            let path = feeding.map_or("timeline".to_string(), |i| {
                format!("timeline.engines[{i}].mass_flow")
            });
            if least_in_flight < least {
                ck.fail(
                    &path,
                    format!(
                        "tank `{}` of `{}` is drained below empty: {} kg left at {} s (it starts with {} kg; \
                         at least {} kg must stay, or cut the engine off earlier)",
                        tank.name,
                        body.name,
                        readable(least_in_flight),
                        readable(end.min(drain_end(timeline, bodies, at))),
                        readable(tank.liquid_mass),
                        readable(least)
                    ),
                );
                continue;
            }
            if let Some(m) = tank
                .slosh
                .modes
                .iter()
                .filter_map(|m| m.mass)
                .find(|&m| m > least_in_flight)
            {
                ck.fail(
                    &path,
                    format!(
                        "tank `{}` of `{}` holds only {} kg during the flight, less than a slosh mode's given \
                         mass {} kg",
                        tank.name,
                        body.name,
                        readable(least_in_flight),
                        readable(m)
                    ),
                );
            }
        }
    }
}

/// When a tank's last feeding engine stops, s.
fn drain_end(timeline: &Timeline, bodies: &[Body], tank: TankRef) -> f64 {
    timeline
        .engine_flows
        .iter()
        .filter(|f| f.oxidizer == tank || f.fuel == tank)
        .map(|f| timeline.burn_end(bodies, f.engine))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The index in `spec.engines` of the entry a resolved flow came from.
fn spec_engine_index(spec: &TimelineSpec, bodies: &[Body], flow: &EngineFlow) -> usize {
    let name = &bodies[flow.engine.body].engines[flow.engine.engine].name;
    spec.engines
        .iter()
        .position(|f| {
            &f.engine == name
                && f.body
                    .as_ref()
                    .is_none_or(|b| *b == bodies[flow.engine.body].name)
        })
        .unwrap_or(0)
}
