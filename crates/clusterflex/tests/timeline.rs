//! The timeline: mode tracking on a synthetic crossing, the slices against closed forms, continuity, and
//! the core alone after separation.

use clusterflex::model::{parse_vehicle, vehicle_at, ConnectionKind, Vehicle};
use clusterflex::modes::{run_modes, ModesRequest, ModesRun};
use clusterflex::structure::{BeamModelKind, BoosterMotion, ModeCharacter};
use clusterflex::timeline::tracking::{mac_matrix, track_modes, ModeSlice, MAC_THRESHOLD};

const RV1: &str = include_str!("../../../examples/rv1.toml");

fn is_core_bending(character: &ModeCharacter) -> bool {
    matches!(
        character,
        ModeCharacter::CoreBending | ModeCharacter::CoreBendingWith(_)
    )
}

fn elastic_modes(vehicle: &Vehicle, n_modes: usize) -> ModesRun {
    let request = ModesRequest {
        kind: BeamModelKind::Multi,
        connection: Some(ConnectionKind::Elastic),
        kinematics: None,
        n_modes,
    };
    run_modes(vehicle, request).expect("modes")
}

fn slice(run: &ModesRun) -> ModeSlice<'_> {
    ModeSlice {
        bodies: &run.model.bodies,
        basis: &run.basis,
    }
}

#[test]
fn the_mac_of_a_slice_with_itself_is_the_identity() {
    let vehicle = parse_vehicle(RV1, "rv1.toml").unwrap();
    let run = elastic_modes(&vehicle, 6);
    let macs = mac_matrix(slice(&run), slice(&run), 6);
    // The sampled inner product reproduces the mass matrix (4-point Gauss is exact for its degree-7
    // integrand), and the modes are M-orthonormal: what is left is round-off on 1e5-kg sums.
    for (i, row) in macs.iter().enumerate() {
        for (j, &m) in row.iter().enumerate() {
            let expected = if i == j { 1.0 } else { 0.0 };
            assert!((m - expected).abs() < 1e-9, "MAC[{i}][{j}] = {m}");
        }
    }
}

/// RV-1 with a dense synthetic booster LOX (5000 kg/m³) drained from 100 t to 30 t per booster by a
/// table: the boosters' out-of-phase local mode rises from below the first core bending mode to above
/// it (2.83 → 4.21 Hz against 3.20 → 3.83 Hz, from `clusterflex modes` on the two end states).
fn crossing_vehicle() -> Vehicle {
    let text = RV1.replacen(
        "density = 1141.0, liquid_mass = 64300.0",
        "density = 5000.0, liquid_mass = 100000.0",
        1,
    ) + r#"
[timeline]
points = [
  { time = 0.0, dynamic_pressure = 35000.0, velocity = 480.0, mach = 1.6, axial_acceleration = 13.1 },
  { time = 10.0, dynamic_pressure = 35000.0, velocity = 480.0, mach = 1.6, axial_acceleration = 13.1 },
]
tanks = [ { tank = "booster LOX", liquid_mass = [[0.0, 100000.0], [10.0, 30000.0]] } ]
"#;
    parse_vehicle(&text, "crossing.toml").expect("valid")
}

#[test]
fn a_booster_local_mode_crosses_a_core_bending_mode_and_keeps_its_identity() {
    let vehicle = crossing_vehicle();
    let n_slices = 8;
    let runs: Vec<ModesRun> = (0..n_slices)
        .map(|k| {
            let t = 10.0 * k as f64 / (n_slices - 1) as f64;
            elastic_modes(&vehicle_at(&vehicle, t).unwrap(), 4)
        })
        .collect();
    let slices: Vec<ModeSlice> = runs.iter().map(slice).collect();
    let tracking = track_modes(&slices);
    let first = &runs[0].basis.modes;
    let last = &runs[n_slices - 1].basis.modes;
    assert!(matches!(
        first[0].character,
        ModeCharacter::BoosterLocal(BoosterMotion::Pair {
            in_phase: false,
            ..
        })
    ));
    assert!(is_core_bending(&first[1].character));
    // Track 0 starts as the booster-local mode below the core mode and ends above it.
    let (booster, core) = (0, 1);
    let frequency =
        |s: usize, track: usize| runs[s].basis.modes[tracking.mode[s][track]].frequency_hz;
    assert!(frequency(0, booster) < frequency(0, core));
    assert!(
        frequency(n_slices - 1, booster) > frequency(n_slices - 1, core),
        "the lines cross"
    );
    assert!(matches!(
        last[tracking.mode[n_slices - 1][booster]].character,
        ModeCharacter::BoosterLocal(_)
    ));
    assert!(is_core_bending(
        &last[tracking.mode[n_slices - 1][core]].character
    ));
    for s in 1..n_slices {
        for track in [booster, core] {
            let mac = tracking.mac_to_previous[s][track].unwrap();
            assert!(mac > 0.9, "slice {s}, track {track}: MAC {mac}");
            assert!(!tracking.flagged(s, track));
        }
    }
    const { assert!(MAC_THRESHOLD < 0.9) };
    // Signs: each signed shape continues the previous one (positive mass-weighted product).
    for s in 1..n_slices {
        for track in [booster, core] {
            let (i, j) = (tracking.mode[s - 1][track], tracking.mode[s][track]);
            let (products, _, _) =
                clusterflex::timeline::tracking::cross_products(slices[s - 1], slices[s], 4);
            let signed = products[i][j] * tracking.sign[s - 1][track] * tracking.sign[s][track];
            assert!(signed > 0.0, "slice {s}, track {track}: {signed}");
        }
    }
}

const FLIGHT: &str = include_str!("../../../examples/rv1-flight.toml");

fn rv1_flight() -> Vehicle {
    parse_vehicle(FLIGHT, "rv1-flight.toml").expect("valid")
}

/// ξ₁, the first root of J₁′ (NASA SP-106, ch. 6).
const XI_1: f64 = 1.841_183_781_3;

#[test]
fn tanks_at_each_slice_match_the_closed_forms_for_their_fill_level() {
    use clusterflex::model::mass_properties;
    use clusterflex::tanks::run_slosh;
    let file = rv1_flight();
    let full = mass_properties(&file);
    for t in [0.0, 47.5, 120.0, 171.0] {
        let slice = vehicle_at(&file, t).unwrap();
        let a = slice.flight.axial_acceleration;
        let (mut drained, mut moment_change) = (0.0, 0.0);
        for ts in run_slosh(&slice, None).unwrap() {
            let body = &slice.bodies[ts.body];
            let tank = body.tanks.iter().find(|k| k.name == ts.tank).unwrap();
            let start = file.bodies[ts.body]
                .tanks
                .iter()
                .find(|k| k.name == ts.tank)
                .unwrap();
            // The closed forms: constant engine flows (216 / 36 kg/s core, 240 / 92.3 kg/s per booster).
            let flow = match ts.tank.as_str() {
                "core LOX" => 216.0,
                "core LH2" => 36.0,
                "booster LOX" => 332.307_692_307_692_3 * 2.6 / 3.6,
                "booster RP-1" => 332.307_692_307_692_3 / 3.6,
                _ => 0.0,
            };
            let m = start.liquid_mass - flow * t;
            let area = std::f64::consts::PI * tank.radius.powi(2);
            let h = m / (tank.density * area);
            let r = tank.radius;
            let omega = (a * XI_1 / r * (XI_1 * h / r).tanh()).sqrt();
            let m1 = m * 2.0 * (XI_1 * h / r).tanh() / (XI_1 * (XI_1 * XI_1 - 1.0) * h / r);
            // Round-off of 1e5-kg differences, and of the slosh crate's own evaluation of the same forms.
            let close = |got: f64, want: f64, what: &str| {
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs(),
                    "{}/{} at {t} s: {what} {got} vs {want}",
                    body.name,
                    ts.tank
                );
            };
            close(ts.model.liquid_mass, m, "liquid mass");
            close(ts.model.liquid_depth, h, "depth");
            close(ts.model.modes[0].angular_frequency, omega, "slosh ω₁");
            close(ts.model.modes[0].mass, m1, "slosh m₁");
            // The liquid column's CG is half its depth above the tank bottom.
            let cg = |mass: f64, depth: f64| mass * body.core_station(tank.bottom - depth / 2.0);
            drained += start.liquid_mass - m;
            moment_change += cg(m, h) - cg(start.liquid_mass, start.liquid_depth());
        }
        let props = mass_properties(&slice);
        let mass = full.mass - drained;
        let cg = (full.mass * full.cg_core_x + moment_change) / mass;
        assert!((props.mass - mass).abs() < 1e-9 * mass, "mass at {t} s");
        assert!(
            (props.cg_core_x - cg).abs() < 1e-9 * cg,
            "CG at {t} s: {} vs {cg}",
            props.cg_core_x
        );
    }
}

fn frozen_frequencies(vehicle: &Vehicle, t: f64) -> Vec<f64> {
    let run = run_modes(
        &vehicle_at(vehicle, t).unwrap(),
        ModesRequest {
            kind: BeamModelKind::Multi,
            connection: None,
            kinematics: None,
            n_modes: 4,
        },
    )
    .unwrap();
    run.basis.modes.iter().map(|m| m.frequency_hz).collect()
}

#[test]
fn frequencies_are_continuous_except_at_events() {
    use clusterflex::tanks::run_slosh;
    let v = rv1_flight();
    // 0.01 s of flow is about 9 kg of 486 t: the frequencies move by about 1e-5 of themselves; a jump
    // would be of the order of the fill level's effect over the flight (tens of per cent).
    for t in [30.0, 65.0, 110.0, 171.5] {
        let (a, b) = (
            frozen_frequencies(&v, t - 0.01),
            frozen_frequencies(&v, t + 0.01),
        );
        for (fa, fb) in a.iter().zip(&b) {
            assert!((fa - fb).abs() < 1e-3 * fa, "jump at {t} s: {fa} → {fb}");
        }
    }
    // The booster cut-off at 171.5 s steps the axial acceleration: the slosh frequencies jump (as √a).
    let slosh_hz = |t: f64| {
        run_slosh(&vehicle_at(&v, t).unwrap(), None).unwrap()[3]
            .model
            .modes[0]
            .angular_frequency
    };
    let (before, after) = (slosh_hz(171.49), slosh_hz(171.5));
    assert!(
        (after / before - (3.96_f64 / 20.08).sqrt()).abs() < 1e-3,
        "{before} → {after}"
    );
    // The separation at 172 s: the structure changes.
    let (a, b) = (
        frozen_frequencies(&v, 171.99),
        frozen_frequencies(&v, 172.0),
    );
    assert!(
        (a[0] - b[0]).abs() > 0.1 * a[0],
        "no jump at separation: {} → {}",
        a[0],
        b[0]
    );
}

#[test]
fn after_separation_the_core_alone_equals_modes_on_a_core_only_file() {
    let v = rv1_flight();
    let separated = frozen_frequencies(&v, 172.0);
    // The core of the file, its tanks at their 172 s closed forms, no boosters, no connections.
    let core_body = &FLIGHT[FLIGHT.find("[[bodies]]").unwrap()
        ..FLIGHT.find("[[bodies]]\nname = \"booster1\"").unwrap()];
    let core_body = core_body
        .replace(
            "liquid_mass = 137540.0",
            &format!("liquid_mass = {}", 137_540.0 - 216.0 * 172.0),
        )
        .replace(
            "liquid_mass = 22940.0",
            &format!("liquid_mass = {}", 22_940.0 - 36.0 * 172.0),
        );
    let rest =
        &FLIGHT[FLIGHT.find("\n[flight]\n").unwrap()..FLIGHT.find("\n[timeline]\n").unwrap()];
    let text = format!("name = \"RV-1 core\"\n{core_body}{rest}");
    let core_only = parse_vehicle(&text, "core.toml").expect("valid");
    let alone = run_modes(
        &core_only,
        ModesRequest {
            kind: BeamModelKind::Multi,
            connection: None,
            kinematics: None,
            n_modes: 4,
        },
    )
    .unwrap();
    for (a, b) in separated.iter().zip(&alone.basis.modes) {
        // Same structure, same mesh, liquid masses equal to round-off (216 = 252 · 6/7 in floating point).
        assert!(
            (a - b.frequency_hz).abs() < 1e-9 * a,
            "{a} vs {}",
            b.frequency_hz
        );
    }
}

#[test]
fn the_timeline_job_writes_its_products_and_the_report_renders() {
    use clusterflex::dynamics::DynamicsOptions;
    use clusterflex::report::write::write_tree;
    use clusterflex::timeline::{run_timeline, slice_times, timeline_files, TimelineRequest};
    use clusterflex_test_support::browser::{
        non_white_fraction, screenshot_html, ScreenshotOptions,
    };
    let v = rv1_flight();
    let times = slice_times(&v, v.timeline.as_ref().unwrap(), 3);
    assert_eq!(
        times,
        vec![0.0, 125.0, 171.5, 172.0, 250.0],
        "even slices and the events"
    );
    let request = TimelineRequest {
        options: DynamicsOptions {
            n_modes: 4,
            ..DynamicsOptions::for_vehicle(&v)
        },
        criteria: Default::default(),
        times: vec![60.0, 65.0, 171.9, 172.0],
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let run = run_timeline(&v, &request, &|_, total| {
        assert_eq!(total, 4);
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), 4);
    assert_eq!(run.slices[3].configuration(), "core alone");
    assert_eq!(run.slices[2].configuration(), "core and boosters");
    let files = timeline_files(&v, &run);
    let get = |name: &str| {
        let bytes = &files
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .1;
        String::from_utf8(bytes.clone()).unwrap()
    };
    let modes = get("modes.csv");
    let mut lines = modes.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,track,frequency_hz,damping_ratio,mac_to_previous,character")
    );
    assert_eq!(lines.count(), 4 * 4);
    assert!(modes.lines().nth(1).unwrap().starts_with("60,1,"));
    for name in [
        "figures/frequencies.svg",
        "figures/slosh.svg",
        "figures/damping.svg",
        "figures/margins.svg",
        "figures/mass.svg",
    ] {
        assert!(get(name).starts_with("<svg"), "{name}");
    }
    let json: serde_json::Value = serde_json::from_str(&get("timeline.json")).unwrap();
    assert_eq!(json["slices"].as_array().unwrap().len(), 4);
    let dir =
        std::env::temp_dir().join(format!("clusterflex-test-timeline-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write_tree(&dir, &files, false).unwrap();
    let png = dir.join("screenshot.png");
    screenshot_html(
        &dir.join("report.html"),
        &png,
        &ScreenshotOptions::default(),
    )
    .expect("headless Chromium renders the report");
    let ink = non_white_fraction(&png).unwrap();
    // A blank page measures below 1e-4 (the report crate's test); text, tables and plots cover a few per cent.
    assert!(ink > 0.01, "screenshot is nearly blank: {ink}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn booster_tracks_end_at_separation_and_the_core_modes_start_their_own() {
    use clusterflex::dynamics::{ControlKind, DynamicsOptions};
    use clusterflex::timeline::{
        modes_csv, run_timeline, timeline_json, track_ends, TimelineRequest,
    };
    let v = rv1_flight();
    let request = TimelineRequest {
        options: DynamicsOptions {
            n_modes: 8,
            control: ControlKind::Off,
            ..DynamicsOptions::for_vehicle(&v)
        },
        criteria: Default::default(),
        times: vec![160.0, 171.9, 172.0, 180.0],
    };
    let run = run_timeline(&v, &request, &|_, _| {}).unwrap();
    let tr = &run.tracking;
    let ends = track_ends(&run);
    let ended: Vec<usize> = ends.iter().map(|e| e.track).collect();
    for e in &ends {
        assert_eq!((e.last_time, e.ended_at), (171.9, 172.0));
    }
    for k in 0..tr.n_tracks() {
        let before = &run.slices[1].basis.modes[tr.mode[1][k]].character;
        if matches!(before, ModeCharacter::BoosterLocal(_)) {
            assert!(
                ended.contains(&(k + 1)),
                "booster-local track {} goes on",
                k + 1
            );
        }
        if !ended.contains(&(k + 1)) {
            // A track that goes on through the separation is the same mode.
            assert!(
                !tr.flagged(2, k),
                "track {} MAC {:?}",
                k + 1,
                tr.mac_to_previous[2][k]
            );
        }
    }
    assert!(
        ended.len() >= 2,
        "RV-1 has booster-local modes among 8: {ended:?}"
    );
    // modes.csv: an ended track has no row from the separation on; the mode in its place starts a new
    // track (no MAC at its first slice, a real match after it).
    let csv = modes_csv(&run);
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    for e in &ends {
        let track = e.track.to_string();
        assert!(rows
            .iter()
            .all(|r| r[1] != track || r[0].parse::<f64>().unwrap() < 172.0));
        let new = e.replaced_by.to_string();
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[1] == new).collect();
        assert_eq!(mine.len(), 2, "track {new} at 172 and 180 s");
        assert_eq!((mine[0][0], mine[0][4]), ("172", ""));
        assert!(mine[1][4].parse::<f64>().unwrap() > MAC_THRESHOLD);
    }
    assert_eq!(rows.len(), 4 * 8);
    let json = timeline_json(&v, &run);
    assert_eq!(json["track_ends"].as_array().unwrap().len(), ends.len());
    assert_eq!(json["track_ends"][0]["ended_at_s"], 172.0);
    // shapes.csv: the sign-aligned shapes. From 160 to 171.9 s every track's shape continues the last
    // one's sign (their product over every body's nodes, matched to the nearest station, is positive).
    let shapes = clusterflex::timeline::shapes::shapes_csv(&run);
    let rows: Vec<Vec<&str>> = shapes
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[0].len(), 6);
    let shape = |time: &str, track: usize| -> Vec<(&str, f64, f64)> {
        rows.iter()
            .filter(|r| r[0] == time && r[1] == track.to_string())
            .map(|r| (r[2], r[3].parse().unwrap(), r[4].parse().unwrap()))
            .collect()
    };
    for track in 1..=8 {
        let (a, b) = (shape("160", track), shape("171.9", track));
        assert!(a.len() > 30 && b.len() > 30);
        let product: f64 = a
            .iter()
            .map(|&(body, x, w)| {
                let nearest = b
                    .iter()
                    .filter(|p| p.0 == body)
                    .min_by(|p, q| (p.1 - x).abs().total_cmp(&(q.1 - x).abs()))
                    .unwrap();
                w * nearest.2
            })
            .sum();
        let norm: f64 = a.iter().map(|p| p.2 * p.2).sum();
        assert!(
            product > 0.5 * norm,
            "track {track}: {product} against {norm}"
        );
    }
}
