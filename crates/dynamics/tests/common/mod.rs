//! Shared test vehicles and helpers.
#![allow(dead_code)]

use clusterflex_dynamics::*;
use clusterflex_model::{parse_vehicle, Gust, InitialConditions, Scenario, Vehicle};

pub fn rv1() -> Vehicle {
    parse_vehicle(include_str!("../../../../examples/rv1.toml"), "rv1.toml").expect("RV-1 is valid")
}

/// A uniform beam of length `L` (m), `M` kg/m, `EI` N m² — stiff enough that it is a rigid body when no
/// elastic mode is kept — with `extra` TOML appended to its body (tanks, engines, aero) and `flight`.
pub fn beam_vehicle(body_extra: &str, flight: &str, tail: &str) -> Vehicle {
    let text = format!(
        "name = \"beam\"\n[[bodies]]\nname = \"core\"\nlength = {L}\n\
         stations = [{{ x = 0.0, m = {M}, EI = 1.0e13 }}, {{ x = {L}, m = {M}, EI = 1.0e13 }}]\n{body_extra}\n\
         [flight]\n{flight}\n{tail}"
    );
    parse_vehicle(&text, "beam.toml").expect("valid test vehicle")
}

pub const L: f64 = 40.0;
pub const M: f64 = 1000.0;

/// Flight block: q (Pa), V (m/s), a (m/s²), zero damping unless given.
pub fn flight(q: f64, v: f64, a: f64, damping: f64) -> String {
    format!(
        "dynamic_pressure = {q}\nvelocity = {v}\nmach = 1.0\nreference_area = 10.0\naxial_acceleration = {a}\n\
         structural_damping_ratio = {damping}\nslosh_damping_ratio = {damping}\n"
    )
}

pub fn scenario(duration: f64, step: f64, gust: Option<Gust>) -> Scenario {
    Scenario {
        duration,
        output_step: step,
        gust,
        initial: InitialConditions::default(),
        gimbal_pulse: None,
        force_impulse: None,
        study: Default::default(),
    }
}

pub fn gust(peak: f64, start: f64, duration: f64) -> Option<Gust> {
    Some(Gust::OneMinusCosine {
        peak_velocity: peak,
        start,
        duration,
    })
}

pub fn values<'a>(r: &'a TimeResponse, name: &str) -> &'a [f64] {
    &r.channel(name)
        .unwrap_or_else(|| panic!("channel {name} exists"))
        .values
}

pub fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// max |a − b| / max |b|.
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    diff / peak(b)
}

/// RV-1 with a second-order low-pass bending filter in the loop and a moving engine mass on the core
/// engine (tail-wags-dog).
pub fn rv1_filtered_with_engine_mass() -> Vehicle {
    let mut vehicle = rv1();
    vehicle.control.filter = Some((vec![400.0], vec![1.0, 28.0, 400.0]));
    vehicle.bodies[0].engines[0].gimballed_mass = Some(clusterflex_model::GimballedMass {
        mass: 2000.0,
        inertia_about_gimbal: 3000.0,
        cg_offset: 1.0,
    });
    vehicle
}

/// Complex poles of a linear model, (re, im), sorted by imaginary part then real part.
pub fn sorted_poles(sys: &clusterflex_lti::StateSpace) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = clusterflex_lti::poles(sys)
        .expect("poles")
        .iter()
        .map(|p| (p.re, p.im))
        .collect();
    p.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    p
}

/// Roots of a real polynomial (coefficients highest power first) as the poles of 1/P(s).
pub fn roots(coefficients: &[f64]) -> Vec<(f64, f64)> {
    let sys = clusterflex_lti::StateSpace::from_transfer_function(&[1.0], coefficients, "u", "y")
        .expect("proper");
    sorted_poles(&sys)
}

/// Polynomial product, highest power first.
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Polynomial sum, highest power first.
pub fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let pad = |p: &[f64]| -> Vec<f64> {
        std::iter::repeat_n(0.0, n - p.len())
            .chain(p.iter().copied())
            .collect()
    };
    pad(a).iter().zip(pad(b)).map(|(x, y)| x + y).collect()
}

pub fn poly_scale(a: &[f64], c: f64) -> Vec<f64> {
    a.iter().map(|x| x * c).collect()
}

/// Determinant of a 3×3 matrix of polynomials.
pub fn det3(m: &[[Vec<f64>; 3]; 3]) -> Vec<f64> {
    let minor = |r1: usize, r2: usize, c1: usize, c2: usize| {
        poly_add(
            &poly_mul(&m[r1][c1], &m[r2][c2]),
            &poly_scale(&poly_mul(&m[r1][c2], &m[r2][c1]), -1.0),
        )
    };
    let t0 = poly_mul(&m[0][0], &minor(1, 2, 1, 2));
    let t1 = poly_scale(&poly_mul(&m[0][1], &minor(1, 2, 0, 2)), -1.0);
    let t2 = poly_mul(&m[0][2], &minor(1, 2, 0, 1));
    poly_add(&poly_add(&t0, &t1), &t2)
}

/// Strip leading zeros (|c| below `tiny` × the largest coefficient).
pub fn trim(p: &[f64]) -> Vec<f64> {
    let big = p.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let start = p
        .iter()
        .position(|x| x.abs() > 1e-14 * big)
        .unwrap_or(p.len() - 1);
    p[start..].to_vec()
}

pub fn rigid_options(
    control: ControlKind,
    slosh: bool,
    aero: bool,
    thrust: bool,
) -> DynamicsOptions {
    DynamicsOptions {
        n_modes: 0,
        control,
        slosh,
        aero,
        thrust,
        ..DynamicsOptions::default()
    }
}

/// A small cluster: 30 m core and two 15 m boosters on elastic connections, a tank with slosh in every
/// body, a coarse mesh (fast), the given flight block and extra TOML.
pub fn cluster_vehicle(flight: &str, tail: &str) -> Vehicle {
    let booster = |name: &str, side: i32| {
        format!(
            "[[bodies]]\nname = \"{name}\"\nside = {side}\nnose_at_core_x = 12.0\nlength = 15.0\n\
             stations = [{{ x = 0.0, m = 200.0, EI = 2.0e9 }}, {{ x = 15.0, m = 200.0, EI = 2.0e9 }}]\n\
             point_masses = [{{ name = \"{name} engine\", x = 14.5, m = 800.0, J = 300.0 }}]\n\
             tanks = [{{ name = \"tank\", top = 2.0, bottom = 12.0, radius = 1.0, density = 1141.0, liquid_mass = 15000.0 }}]\n\
             engines = [{{ name = \"{name} engine\", x = 14.5, thrust = 300000.0, gimbaled = false }}]\n\
             aero_normal_force_slope = [{{ x0 = 0.0, x1 = 2.0, dCNa_dx = 0.3 }}]\n"
        )
    };
    let connection = |name: &str, booster: &str, core_x: f64, booster_x: f64| {
        format!(
            "[[connections]]\nname = \"{name}\"\ncore_x = {core_x}\nbooster = \"{booster}\"\nbooster_x = {booster_x}\n\
             lateral_stiffness = 2.0e7\nlateral_damping = 5.0e4\n"
        )
    };
    let text = format!(
        "name = \"cluster\"\n[mesh]\nelements_per_metre = 0.5\nmin_elements_per_body = 8\n\
         [[bodies]]\nname = \"core\"\nlength = 30.0\n\
         stations = [{{ x = 0.0, m = 300.0, EI = 5.0e9 }}, {{ x = 30.0, m = 400.0, EI = 8.0e9 }}]\n\
         point_masses = [{{ name = \"payload\", x = 4.0, m = 3000.0, J = 2000.0 }}]\n\
         tanks = [{{ name = \"lox\", top = 8.0, bottom = 20.0, radius = 1.5, density = 1141.0, liquid_mass = 50000.0, slosh = {{ n_modes = 2 }} }}]\n\
         engines = [{{ name = \"main\", x = 29.0, thrust = 600000.0, gimbaled = true }}]\n\
         aero_normal_force_slope = [{{ x0 = 0.0, x1 = 4.0, dCNa_dx = 0.4 }}, {{ x0 = 4.0, x1 = 30.0, dCNa_dx = 0.01 }}]\n\
         {}{}{}{}{}{}\n[flight]\n{flight}\n[sensors]\nimu_core_x = 12.0\n{tail}",
        booster("b1", 1),
        booster("b2", -1),
        connection("B1", "b1", 13.0, 1.0),
        connection("H1", "b1", 26.0, 14.0),
        connection("B2", "b2", 13.0, 1.0),
        connection("H2", "b2", 26.0, 14.0),
    );
    parse_vehicle(&text, "cluster.toml").expect("valid cluster")
}
