//! Physics invariants over random valid vehicles (proptest): a core with 2–5 stations, a tank and a point
//! mass, optionally two boosters on rigid or elastic connections, each with a tank, under a random flight
//! condition. Each vehicle is written as a file and validated like a user's: a refusal fails the test.
//! Case counts keep the file at a few seconds.

use clusterflex::dynamics::{
    coupled_model, simulate_linear, simulate_nonlinear, DynamicsOptions, NonlinearSettings,
};
use clusterflex::invariant::{check_input, Depth, Outcome};
use clusterflex::liquid::{fixed_liquid, frozen_liquid, vehicle_slosh};
use clusterflex::model::{parse_vehicle, Gust, Vehicle};
use clusterflex::structure::{
    build_structure, free_free_modes, quadratic_form, rigid_body, shortest_element, BeamModelKind,
    StructureOptions,
};
use proptest::prelude::*;

/// The random parameters of one vehicle (lengths in m, masses in kg, stiffness in N m²).
#[derive(Debug, Clone)]
struct Design {
    length: f64,
    stations: Vec<(f64, f64)>,
    tank: (f64, f64, f64, f64, f64),
    payload: (f64, f64),
    boosters: Option<(f64, f64, Option<f64>)>,
    flight: (f64, f64, f64, f64),
}

fn design() -> impl Strategy<Value = Design> {
    (
        20.0..70.0f64,
        prop::collection::vec((100.0..900.0f64, 1e9..5e10f64), 2..6),
        (
            0.1..0.5f64,
            0.05..0.3f64,
            1.0..3.0f64,
            70.0..1200.0f64,
            0.05..1.0f64,
        ),
        (0.0..1.0f64, 100.0..20_000.0f64),
        prop::option::of((0.3..0.55f64, 0.3..0.4f64, prop::option::of(1e7..1e9f64))),
        (1e3..5e4f64, 100.0..800.0f64, 5.0..40.0f64, 0.005..0.02f64),
    )
        .prop_map(
            |(length, stations, tank, payload, boosters, flight)| Design {
                length,
                stations,
                tank,
                payload,
                boosters,
                flight,
            },
        )
}

impl Design {
    fn toml(&self) -> String {
        let l = self.length;
        let n = self.stations.len();
        let stations: Vec<String> = self
            .stations
            .iter()
            .enumerate()
            .map(|(i, (m, ei))| {
                let x = if i == n - 1 {
                    l
                } else {
                    l * i as f64 / (n - 1) as f64
                };
                format!("{{ x = {x:?}, m = {m:?}, EI = {ei:?} }}")
            })
            .collect();
        let (top, span, radius, density, fill) = self.tank;
        let mut text = format!(
            "name = \"random\"\n[[bodies]]\nname = \"core\"\nlength = {l:?}\nstations = [{}]\n\
             point_masses = [{{ name = \"payload\", x = {:?}, m = {:?} }}]\n\
             tanks = [{{ name = \"core tank\", top = {:?}, bottom = {:?}, radius = {radius:?}, \
             density = {density:?}, fill_fraction = {fill:?} }}]\n\
             engines = [{{ name = \"core engine\", x = {:?}, thrust = 2.0e6, gimbaled = true }}]\n\
             aero_normal_force_slope = [{{ x0 = 0.0, x1 = {:?}, dCNa_dx = 0.3 }}, {{ x0 = {:?}, x1 = {l:?}, dCNa_dx = 0.01 }}]\n",
            stations.join(", "),
            self.payload.0 * l,
            self.payload.1,
            top * l,
            (top + span) * l,
            0.97 * l,
            0.1 * l,
            0.1 * l,
        );
        if let Some((share, nose, stiffness)) = self.boosters {
            let lb = share * l;
            let nose_x = nose * l;
            for (name, side) in [("b1", 1), ("b2", -1)] {
                text += &format!(
                    "[[bodies]]\nname = \"{name}\"\nside = {side}\nnose_at_core_x = {nose_x:?}\nlength = {lb:?}\n\
                     stations = [{{ x = 0.0, m = 300.0, EI = 8.0e9 }}, {{ x = {lb:?}, m = 400.0, EI = 8.0e9 }}]\n\
                     tanks = [{{ name = \"{name} tank\", top = {:?}, bottom = {:?}, radius = 1.5, density = 1141.0, fill_fraction = 0.7 }}]\n\
                     engines = [{{ name = \"{name} engine\", x = {lb:?}, thrust = 1.0e6 }}]\n",
                    0.15 * lb,
                    0.6 * lb
                );
                for (c, at) in [("fwd", 0.1), ("aft", 0.9)] {
                    let kind = match stiffness {
                        Some(k) => format!("type = \"elastic\"\nlateral_stiffness = {k:?}\n"),
                        None => String::new(),
                    };
                    text += &format!(
                        "[[connections]]\nname = \"{name}-{c}\"\ncore_x = {:?}\nbooster = \"{name}\"\nbooster_x = {:?}\n{kind}",
                        nose_x + at * lb,
                        at * lb
                    );
                }
            }
        }
        let (q, v, a, zeta) = self.flight;
        text + &format!(
            "[flight]\ndynamic_pressure = {q:?}\nvelocity = {v:?}\nmach = 1.0\nreference_area = 10.0\n\
             axial_acceleration = {a:?}\nstructural_damping_ratio = {zeta:?}\nslosh_damping_ratio = 0.005\n\
             [sensors]\nimu_core_x = {:?}\n\
             [scenario]\nduration = 1.0\noutput_step = 0.01\n\
             gust = {{ shape = \"1-cosine\", peak_velocity = 5.0, start = 0.1, duration = 0.5 }}\n",
            0.4 * l
        )
    }

    fn vehicle(&self) -> Vehicle {
        parse_vehicle(&self.toml(), "random.toml")
            .unwrap_or_else(|e| panic!("a valid random vehicle was refused:\n{e}\n{}", self.toml()))
    }
}

fn mat_vec(a: &[(usize, usize, f64)], v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for &(i, j, x) in a {
        out[i] += x * v[j];
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// ΦᵀMΦ = I to 1e-9 (the eigensolver's M-orthonormal basis), every frequency finite and positive,
    /// and both rigid modes strain-free: tᵀKt and rᵀKr vanish to the round-off of their evaluation.
    #[test]
    fn modes_are_mass_orthonormal_and_rigid_modes_strain_free(d in design()) {
        let v = d.vehicle();
        let model = build_structure(&v, &StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v))).unwrap();
        let basis = free_free_modes(&v, &model, 6).unwrap();
        let images: Vec<Vec<f64>> = basis.modes.iter().map(|m| mat_vec(&model.mass, &m.shape)).collect();
        for (i, mi) in basis.modes.iter().enumerate() {
            prop_assert!(mi.frequency_hz.is_finite() && mi.frequency_hz > 0.0);
            for (j, mj) in images.iter().enumerate() {
                let g = dot(&mi.shape, mj);
                let expected = if i == j { 1.0 } else { 0.0 };
                prop_assert!((g - expected).abs() < 1e-9, "φ{i}ᵀMφ{j} = {g}");
            }
        }
        let omega1 = basis.modes[0].angular_frequency;
        for r in [&basis.rigid.translation, &basis.rigid.rotation] {
            let strain = quadratic_form(&model.stiffness, r);
            let kinetic = quadratic_form(&model.mass, r);
            // Zero up to the round-off of evaluating rᵀKr from K's large entries (a few ε Σ|K_ij r_i r_j|),
            // which must itself be negligible against the elastic energy scale ω₁² rᵀMr.
            let round_off = 8.0 * f64::EPSILON * model.stiffness.iter().map(|&(i, j, k)| (k * r[i] * r[j]).abs()).sum::<f64>();
            prop_assert!(round_off < 1e-3 * omega1 * omega1 * kinetic, "round-off {round_off:e}");
            prop_assert!(strain.abs() <= round_off, "rigid strain {strain:e}, round-off {round_off:e}");
        }
    }

    /// The slosh split keeps the frozen vehicle's mass, CG and pitch inertia: the structure with the fixed
    /// liquid plus each slosh mass as a point. The integrations are exact (1e-9 relative, as the liquid
    /// tests) when every liquid profile end is a node; a profile end merged into a neighbouring breakpoint
    /// (closer than the shortest element h_min) moves up to ρπR² h_min of liquid by up to h_min, so the
    /// bound adds two such ends per tank (found by this test: 0.08 kg of 56 t with a 1.3 cm merge).
    #[test]
    fn the_slosh_split_preserves_mass_cg_and_inertia(d in design()) {
        let v = d.vehicle();
        let frozen = rigid_body(&v, &build_structure(&v, &StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v))).unwrap());
        let slosh = vehicle_slosh(&v).unwrap();
        let options = StructureOptions {
            kind: BeamModelKind::Multi,
            connection: None,
            kinematics: None,
            liquid: fixed_liquid(&v, &slosh).unwrap(),
        };
        let fixed = rigid_body(&v, &build_structure(&v, &options).unwrap());
        let (mut m0, mut m1) = (fixed.mass, fixed.mass * fixed.cg_core_x);
        let mut m2 = fixed.pitch_inertia + fixed.mass * fixed.cg_core_x.powi(2);
        for ts in &slosh {
            for (k, mode) in ts.model.modes.iter().enumerate() {
                let x = v.bodies[ts.body].core_station(ts.mode_station(k));
                m0 += mode.mass;
                m1 += mode.mass * x;
                m2 += mode.mass * x * x;
            }
        }
        let cg = m1 / m0;
        let h_min = shortest_element(&v);
        let merged_mass: f64 = v
            .tanks()
            .map(|(_, t)| 2.0 * t.density * std::f64::consts::PI * t.radius.powi(2) * h_min)
            .sum();
        let mass_bound = 1e-9 * frozen.mass + merged_mass;
        prop_assert!((m0 - frozen.mass).abs() < mass_bound, "mass {m0} vs {}", frozen.mass);
        let cg_bound = 1e-9 * d.length + 2.0 * merged_mass * d.length / frozen.mass;
        prop_assert!((cg - frozen.cg_core_x).abs() < cg_bound, "CG {cg} vs {}", frozen.cg_core_x);
        let inertia = m2 - m0 * cg * cg;
        // Potential flow lowers each tank's inertia about its own CG (docs/slosh.md); its CG stays.
        let reduction: f64 = slosh
            .iter()
            .map(|ts| ts.model.frozen_pitch_inertia - ts.model.effective_pitch_inertia)
            .sum();
        let expected = frozen.pitch_inertia - reduction;
        let inertia_bound = 1e-9 * frozen.pitch_inertia + 4.0 * merged_mass * d.length.powi(2);
        prop_assert!((inertia - expected).abs() < inertia_bound, "inertia {inertia} vs {expected}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// The whole pipeline on a random valid vehicle keeps the fuzzer's invariant (finite outputs) and no
    /// analysis refuses it.
    #[test]
    fn every_analysis_of_a_random_vehicle_succeeds_with_finite_outputs(d in design()) {
        let outcome = check_input(d.toml().as_bytes(), "random.toml", Depth::Pipeline);
        prop_assert_eq!(outcome, Ok(Outcome::Accepted { refusals: vec![] }));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3))]

    /// The linear model is the small-motion limit of the nonlinear equations: for a 0.01 m/s gust the two
    /// pitch responses agree to 1e-3 of their peak (the dynamics tests' bound for RV-1: ODE tolerances
    /// 1e-9, input interpolation ≈ 1e-5).
    #[test]
    fn linear_and_nonlinear_agree_for_a_small_gust(d in design()) {
        let mut v = d.vehicle();
        let mut scenario = v.scenario.clone().unwrap();
        scenario.duration = 1.0;
        scenario.output_step = 0.005;
        scenario.gust = Some(Gust::OneMinusCosine { peak_velocity: 0.01, start: 0.1, duration: 0.5 });
        v.scenario = Some(scenario.clone());
        let options = DynamicsOptions { n_modes: 4, ..DynamicsOptions::for_vehicle(&v) };
        let cm = coupled_model(&v, &options).unwrap();
        let linear = simulate_linear(&cm, &scenario).unwrap();
        let settings = NonlinearSettings { absolute_tolerance: 1e-14, ..NonlinearSettings::with_tolerance(1e-9) };
        let nonlinear = simulate_nonlinear(&cm, &scenario, &settings).unwrap();
        let channel = |r: &clusterflex::dynamics::TimeResponse| r.channel("pitch").unwrap().values.clone();
        let (a, b) = (channel(&nonlinear), channel(&linear));
        let peak = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        prop_assert!(peak > 0.0 && diff < 1e-3 * peak, "difference {diff:e} of peak {peak:e}");
    }
}
