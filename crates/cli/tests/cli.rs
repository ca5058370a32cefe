//! The command as a user runs it: outputs, exit codes and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/rv1.toml")
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clusterflex"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterflex-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Run a command that must succeed and print JSON on stdout.
#[track_caller]
fn run_json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

#[test]
fn modes_json_lists_rigid_and_elastic_modes_with_energy_shares() {
    let v = run_json(&[
        "modes",
        example().to_str().unwrap(),
        "--modes",
        "4",
        "--json",
    ]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    assert_eq!(modes[0]["kind"], "rigid");
    assert_eq!(modes[0]["frequency_hz"], 0.0);
    // In translation each body's share of the kinetic energy is its share of the mass. RV-1's core by hand:
    // dry 27 875 kg (its station table), point masses 20 600 kg, liquid 170 100 kg: 218 575 of 425 935 kg.
    let core_share = modes[0]["energy_share"]["core"].as_f64().unwrap();
    assert!(
        (core_share - 218_575.0 / 425_935.0).abs() < 1e-12,
        "{core_share}"
    );
    assert_eq!(modes[2]["kind"], "elastic");
    let share = modes[2]["energy_share"].as_object().unwrap();
    let total: f64 = share.values().map(|s| s.as_f64().unwrap()).sum();
    // Shares of one mode's kinetic energy: they sum to one up to round-off.
    assert!((total - 1.0).abs() < 1e-12);
    assert!(share.contains_key("booster2"));
}

/// `--kinematics chord` reaches the structure and `modes --json` reports it; a file's own
/// `kinematics = "chord"` gives the same modes as the flag.
#[test]
fn the_kinematics_flag_is_reported_and_matches_the_file_field() {
    let modes = |path: &Path, extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["modes", path.to_str().unwrap(), "--modes", "3", "--json"];
        args.extend_from_slice(extra);
        run_json(&args)
    };
    let pin = modes(&example(), &[]);
    let chord = modes(&example(), &["--kinematics", "chord"]);
    assert_eq!(pin["kinematics"], "as given");
    assert_eq!(pin["booster_kinematics"]["booster1"], "pin");
    assert_eq!(chord["kinematics"], "chord");
    assert_eq!(chord["booster_kinematics"]["booster2"], "chord");
    let frequency =
        |v: &serde_json::Value, k: usize| v["modes"][k]["frequency_hz"].as_f64().unwrap();
    // The second elastic mode (booster-local, out of phase) is 4.895 Hz with pins, 8.495 Hz with the chord.
    assert!(frequency(&chord, 3) > 1.5 * frequency(&pin, 3));
    let dir = temp("kinematics");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(example()).unwrap();
    let with_field = text.replacen(
        "name = \"booster1\"\n",
        "name = \"booster1\"\nkinematics = \"chord\"\n",
        1,
    );
    assert_ne!(with_field, text);
    let file = dir.join("rv1-chord.toml");
    std::fs::write(&file, with_field).unwrap();
    // booster2 is `same_as = "booster1"`: it copies the kinematics.
    let from_file = modes(&file, &[]);
    assert_eq!(from_file["booster_kinematics"]["booster2"], "chord");
    for k in 2..5 {
        assert_eq!(frequency(&from_file, k), frequency(&chord, k));
    }
    // `poles` takes the flag too (a variant command); its JSON parses.
    run_json(&[
        "poles",
        example().to_str().unwrap(),
        "--kinematics",
        "chord",
        "--json",
    ]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--model core-only` is the paper's traditional model: the core alone, named so in the output.
#[test]
fn the_core_only_model_has_only_the_core() {
    let v = run_json(&[
        "modes",
        example().to_str().unwrap(),
        "--model",
        "core-only",
        "--modes",
        "2",
        "--json",
    ]);
    assert_eq!(v["vehicle"], "RV-1 (core only)");
    // RV-1's core by hand: 218 575 kg (see the energy-share test above).
    let mass = v["rigid_body"]["mass"].as_f64().unwrap();
    assert!((mass - 218_575.0).abs() < 1e-6 * mass, "{mass}");
    assert_eq!(v["modes"][2]["energy_share"].as_object().unwrap().len(), 1);
}

#[test]
fn every_csv_header_is_ascii() {
    let dir = temp("ascii");
    let vehicle = example();
    for command in [
        &["modes", "--out"][..],
        &["slosh", "--out"],
        &["simulate", "--nonlinear", "--duration", "0.2", "--out"],
        &["linearize", "--out"],
        &["margins", "--out"],
    ] {
        let out_dir = dir.join(command[0]);
        let mut args = vec![command[0], vehicle.to_str().unwrap()];
        args.extend(&command[1..]);
        args.push(out_dir.to_str().unwrap());
        let out = run(&args);
        assert!(
            out.status.success(),
            "{command:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut n_csv = 0;
        for entry in std::fs::read_dir(&out_dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "csv") {
                let text = std::fs::read_to_string(&path).unwrap();
                let header = text.lines().next().unwrap_or_default();
                assert!(header.is_ascii(), "{}: {header}", path.display());
                n_csv += 1;
            }
        }
        assert!(n_csv > 0, "{command:?} wrote no CSV");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_study_report_records_file_hash_version_and_command_line() {
    let dir = temp("provenance");
    let vehicle = example();
    let out = run(&[
        "study",
        vehicle.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sha = Command::new("sha256sum")
        .arg(&vehicle)
        .output()
        .expect("sha256sum runs");
    let sha = String::from_utf8_lossy(&sha.stdout);
    let sha = sha.split_whitespace().next().unwrap();
    assert_eq!(sha.len(), 64);
    for file in ["report.md", "report.html"] {
        let report = std::fs::read_to_string(dir.join(file)).unwrap();
        for want in [
            sha,
            vehicle.to_str().unwrap(),
            &format!("clusterflex {}", env!("CARGO_PKG_VERSION")),
            &format!("study {} --out {}", vehicle.display(), dir.display()),
        ] {
            assert!(report.contains(want), "{file} lacks {want}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_output_pipe_ends_the_program_quietly() {
    use std::process::Stdio;
    // `clusterflex … --json | head`: the reader goes away before the program writes.
    for args in [["simulate", "--json"], ["modes", "--json"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_clusterflex"))
            .args([args[0], example().to_str().unwrap(), args[1]])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {:?} {stderr}", out.status);
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
}

#[test]
fn modes_out_writes_csv_and_svg_and_refuses_to_overwrite() {
    let dir = temp("modes");
    let vehicle = example();
    let args = [
        "modes",
        vehicle.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    assert!(run(&args).status.success());
    for f in ["modes.csv", "mode_shapes.csv", "mode_shapes.svg"] {
        assert!(dir.join(f).metadata().unwrap().len() > 100, "{f}");
    }
    let again = run(&args);
    assert!(!again.status.success());
    let message = String::from_utf8_lossy(&again.stderr);
    assert!(
        message.contains("not empty") && message.contains("--force"),
        "{message}"
    );
    assert!(!message.contains("exists exists"), "{message}");
    // The directory is checked before computing: no table is printed before the refusal.
    assert!(
        again.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&again.stdout)
    );
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(run(&forced).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_names_file_field_and_range_and_exits_non_zero() {
    let dir = temp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let text =
        std::fs::read_to_string(example())
            .unwrap()
            .replacen("radius = 2.5", "radius = -2.5", 1);
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out = run(&["modes", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "bad.toml: bodies[0].tanks[0].radius: -2.5 is outside the allowed range (0, 50] m"
        ),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    let out = run(&["simulate", example().to_str().unwrap(), "--duration=-3"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("--duration = -3 is outside the allowed range"));
    let out = run(&[
        "simulate",
        example().to_str().unwrap(),
        "--nonlinear",
        "--tolerance",
        "1e-30",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("--tolerance 1e-30 is outside the allowed range [1e-12, 1e-2]"));
    let out = run(&[
        "simulate",
        example().to_str().unwrap(),
        "--tolerance",
        "1e-3",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("applies to --nonlinear only"));
    let out = run(&["simulate", example().to_str().unwrap(), "--method", "bdf"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--method applies to --nonlinear only"));
    let out = run(&["modes", dir.join("missing.toml").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read vehicle file"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn slosh_json_has_the_documented_shape() {
    let out = run(&[
        "slosh",
        example().to_str().unwrap(),
        "--modes",
        "2",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tanks = v["tanks"].as_array().unwrap();
    assert_eq!(
        tanks.len(),
        8,
        "six tank descriptions, the booster's two copied to booster2"
    );
    for t in tanks {
        assert_eq!(t["modes"].as_array().unwrap().len(), 2);
        for key in ["fixed_mass", "fixed_station", "fixed_inertia"] {
            assert!(t[key].as_f64().unwrap() > 0.0, "{key}");
        }
        let m = &t["modes"][0];
        for key in [
            "frequency_hz",
            "mass",
            "stiffness",
            "station",
            "damping_ratio",
        ] {
            assert!(m[key].as_f64().unwrap() > 0.0, "{key}");
        }
        // One truth for the damping source: the JSON says what the table says (RV-1: the flight's ratio).
        assert_eq!(t["damping_model"], "given (flight)");
        assert_eq!(m["source"]["damping_ratio"], "given (flight)");
        assert_eq!(m["source"]["mass"], "derived");
    }
    let table = run(&["slosh", example().to_str().unwrap()]);
    let table = String::from_utf8_lossy(&table.stdout);
    assert_eq!(
        table.matches("damping given (flight)").count(),
        8,
        "{table}"
    );
}

#[test]
fn a_nested_error_is_reported_once() {
    let out = run(&["simulate", example().to_str().unwrap(), "--modes", "500"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.matches("500 elastic modes asked for").count(),
        1,
        "{err}"
    );
}

#[test]
fn the_nonlinear_method_can_be_chosen_and_the_methods_agree() {
    let summary = |method: &str| -> serde_json::Value {
        let out = run(&[
            "simulate",
            example().to_str().unwrap(),
            "--nonlinear",
            "--method",
            method,
            "--duration",
            "1.5",
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{method}");
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let (rk4, tsit5) = (summary("rk4"), summary("tsit5"));
    assert!(rk4["solver"]["method"]
        .as_str()
        .unwrap()
        .contains("3/8 rule"));
    assert!(tsit5["solver"]["method"]
        .as_str()
        .unwrap()
        .contains("Tsitouras"));
    let peak = |run: &serde_json::Value, name: &str| -> f64 {
        let outputs = run["outputs"].as_array().unwrap();
        let output = outputs.iter().find(|o| o["output"] == name).unwrap();
        output["max"].as_f64().unwrap()
    };
    // both at the default tolerances (rtol 1e-6, 1e-9 m): the core vertex peak (~5 mm) agrees
    // to a few 1e-6 (docs/dynamics.md §9: 4.5e-6 of the peak at most over 10 s)
    let (a, b) = (peak(&rk4, "vertex_core"), peak(&tsit5, "vertex_core"));
    assert!(a > 1e-3 && ((a - b) / b).abs() < 1e-5, "{a} vs {b}");
}

/// A matrix file of `linearize --out` (`A.csv` …: rows of comma-separated numbers, no header).
fn read_matrix(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// The names of a `states.csv`, `inputs.csv` or `outputs.csv` (`name,unit` per line), with their units.
fn read_names(path: &Path) -> Vec<(String, String)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let (name, unit) = l.split_once(',').expect("name,unit");
            (name.to_string(), unit.to_string())
        })
        .collect()
}

/// A user rebuilds the attitude loop from the exported A, B, C, D alone: the open-loop model's
/// `gimbal_command` input, its `attitude_sensor` and `rate_gyro` outputs, and the documented PD law
/// δ_c = K_p θ_s + K_d θ̇_s give L = −(K_p P_att + K_d P_gyro), which must equal `margins`' loop response.
#[test]
fn the_exported_linear_model_rebuilds_the_attitude_loop_of_margins() {
    use nalgebra::{Complex, DMatrix, DVector};
    let dir = temp("rebuild");
    let vehicle = example();
    let (lin, mar) = (dir.join("linear"), dir.join("margins"));
    for args in [
        vec![
            "linearize",
            vehicle.to_str().unwrap(),
            "--control",
            "off",
            "--out",
            lin.to_str().unwrap(),
        ],
        vec![
            "margins",
            vehicle.to_str().unwrap(),
            "--out",
            mar.to_str().unwrap(),
        ],
    ] {
        let out = run(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (a, b, c, d) = (
        read_matrix(&lin.join("A.csv")),
        read_matrix(&lin.join("B.csv")),
        read_matrix(&lin.join("C.csv")),
        read_matrix(&lin.join("D.csv")),
    );
    let states = read_names(&lin.join("states.csv"));
    let inputs = read_names(&lin.join("inputs.csv"));
    let outputs = read_names(&lin.join("outputs.csv"));
    assert_eq!(states.len(), a.len());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(lin.join("linear_model.json")).unwrap())
            .unwrap();
    for (key, names) in [
        ("state_units", &states),
        ("input_units", &inputs),
        ("output_units", &outputs),
    ] {
        let units: Vec<&str> = json[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|u| u.as_str().unwrap())
            .collect();
        assert_eq!(
            units,
            names.iter().map(|n| n.1.as_str()).collect::<Vec<_>>(),
            "{key}"
        );
    }
    let index = |list: &[(String, String)], name: &str, unit: &str| {
        let idx = list
            .iter()
            .position(|n| n.0 == name)
            .unwrap_or_else(|| panic!("no {name}"));
        assert_eq!(list[idx].1, unit, "{name}");
        idx
    };
    let command = index(&inputs, "gimbal_command", "rad");
    let (att, gyro) = (
        index(&outputs, "attitude_sensor", "rad"),
        index(&outputs, "rate_gyro", "rad/s"),
    );
    let margins: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(mar.join("margins.json")).unwrap()).unwrap();
    assert_eq!(
        margins["control"]["filter"], false,
        "RV-1's default law has no bending filter"
    );
    let kp = margins["control"]["attitude_gain"].as_f64().unwrap();
    let kd = margins["control"]["rate_gain"].as_f64().unwrap();
    let n = a.len();
    let csv = std::fs::read_to_string(mar.join("loop_response.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    for fraction in [0.1, 0.3, 0.5, 0.7, 0.9] {
        let row = &rows[(fraction * rows.len() as f64) as usize];
        let omega = row[0];
        let jw_minus_a = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(-a[i][j], if i == j { omega } else { 0.0 })
        });
        let x = jw_minus_a
            .lu()
            .solve(&DVector::from_fn(n, |i, _| {
                Complex::new(b[i][command], 0.0)
            }))
            .expect("jω is not a pole");
        let p =
            |out: usize| (0..n).map(|j| x[j] * c[out][j]).sum::<Complex<f64>>() + d[out][command];
        let rebuilt = -(p(att) * kp + p(gyro) * kd);
        let reported = Complex::new(row[2], row[3]);
        println!(
            "ω = {omega:.4} rad/s: |L| = {:.4e}, relative difference {:.1e}",
            reported.norm(),
            (rebuilt - reported).norm() / reported.norm()
        );
        // Both evaluate the same rational function at the same ω by different solvers: agreement to the
        // round-off of a 61-state complex solve, scaled by |L|.
        assert!(
            (rebuilt - reported).norm() <= 1e-8 * reported.norm(),
            "ω = {omega}: rebuilt {rebuilt}, margins {reported}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every file under `dir` with its bytes, by relative path.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            }
        }
    }
    out
}

/// A real `simulate --out DIR --force` over a `modes` output set, killed (SIGKILL) while it writes — at
/// the moment its staging directory appears and 1 to 32 ms later — leaves DIR holding exactly the old
/// set or exactly the new one, never a mix; the next run removes the killed run's staging directory, and
/// `--force` leaves exactly the new run's files (it used to add them beside the stale ones).
#[test]
fn a_killed_run_leaves_the_old_output_set_or_the_new_one() {
    let parent = temp("killed");
    std::fs::create_dir_all(&parent).unwrap();
    let out = parent.join("out");
    let (vehicle, out_str) = (example(), out.to_str().unwrap().to_string());
    let modes = [
        "modes",
        vehicle.to_str().unwrap(),
        "--out",
        &out_str,
        "--force",
    ];
    let simulate = [
        "simulate",
        vehicle.to_str().unwrap(),
        "--out",
        &out_str,
        "--force",
    ];
    assert!(run(&simulate).status.success());
    let new_set = snapshot(&out);
    assert!(run(&modes).status.success());
    let old_set = snapshot(&out);
    assert_eq!(
        old_set.keys().collect::<Vec<_>>(),
        snapshot(&out).keys().collect::<Vec<_>>()
    );
    assert!(
        old_set.keys().all(|k| !new_set.contains_key(k)),
        "the two sets have different files"
    );
    let mut n_killed_while_writing = 0;
    for delay_ms in [0, 1, 2, 4, 8, 16, 32] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_clusterflex"))
            .args(simulate)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let staging_seen = loop {
            let staging = std::fs::read_dir(&parent)
                .unwrap()
                .flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with(".out.staging."));
            if staging {
                break true;
            }
            if child.try_wait().unwrap().is_some() {
                break false;
            }
        };
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let killed = child.try_wait().unwrap().is_none();
        child.kill().unwrap_or(());
        child.wait().unwrap();
        n_killed_while_writing += usize::from(staging_seen && killed);
        let now = snapshot(&out);
        assert!(
            now == old_set || now == new_set,
            "killed {delay_ms} ms after staging: a mix of {:?}",
            now.keys().collect::<Vec<_>>()
        );
        // Back to the old set; this run also removes the killed run's staging directory.
        assert!(run(&modes).status.success());
        let leftovers: Vec<String> = std::fs::read_dir(&parent)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(leftovers, ["out"], "after the kill at {delay_ms} ms");
        assert_eq!(snapshot(&out), old_set);
    }
    assert!(
        n_killed_while_writing >= 3,
        "only {n_killed_while_writing} kills landed while writing"
    );
    let _ = std::fs::remove_dir_all(&parent);
}

/// `--duration` is checked like the file's duration, against the file's output step, and the message
/// names the flag (`--nonlinear --duration 1e4` was refused as `scenario: output_step`); an analysis
/// error names the file that caused it.
#[test]
fn duration_flag_and_analysis_errors_name_their_cause() {
    let vehicle = example();
    let out = run(&[
        "simulate",
        vehicle.to_str().unwrap(),
        "--nonlinear",
        "--duration",
        "1e4",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--duration = 10000") && err.contains("1e7 output samples"),
        "{err}"
    );
    let out = run(&["modes", vehicle.to_str().unwrap(), "--modes", "100000"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("rv1.toml: modal analysis failed"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `flight.gravity` reaches the nonlinear equations through `--gravity` (the hand check of the
/// gravity-turn term is crates/dynamics/tests/rv1.rs); the linear model refuses the flag.
#[test]
fn gravity_flag_uses_the_files_gravity_in_the_nonlinear_simulation() {
    let dir = temp("gravity");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(example()).unwrap();
    let weightless = dir.join("weightless.toml");
    std::fs::write(
        &weightless,
        text.replace("[flight]\n", "[flight]\ngravity = 0.0\n"),
    )
    .unwrap();
    let summary = |file: &Path, gravity: bool| -> serde_json::Value {
        let mut args = vec![
            "simulate",
            file.to_str().unwrap(),
            "--nonlinear",
            "--duration",
            "1.5",
            "--json",
        ];
        if gravity {
            args.push("--gravity");
        }
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let pitch = |run: &serde_json::Value| -> (f64, f64) {
        let outputs = run["outputs"].as_array().unwrap();
        let o = outputs.iter().find(|o| o["output"] == "pitch").unwrap();
        (o["max"].as_f64().unwrap(), o["min"].as_f64().unwrap())
    };
    let (off, on, zero) = (
        summary(&example(), false),
        summary(&example(), true),
        summary(&weightless, true),
    );
    assert_eq!(off["gravity_m_s2"], 0.0);
    assert_eq!(on["gravity_m_s2"], 9.80665);
    // g = 0 in the file is the run without gravity, to the bit; the file's g changes the attitude
    // by more than the solver's tolerance (1e-6 relative) could.
    assert_eq!(pitch(&zero), pitch(&off));
    let ((a, _), (b, _)) = (pitch(&on), pitch(&off));
    assert!(
        (a - b).abs() > 1e-3 * b.abs(),
        "pitch max {a:e} with gravity, {b:e} without"
    );
    let out = run(&["simulate", example().to_str().unwrap(), "--gravity"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gravity applies to --nonlinear only"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn flight_example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/rv1-flight.toml")
}

#[test]
fn time_picks_a_slice_of_the_timeline_and_bad_times_name_the_file() {
    let flight = flight_example();
    let at_65 = run(&[
        "modes",
        flight.to_str().unwrap(),
        "--time",
        "65",
        "--modes",
        "4",
    ]);
    let rv1 = run(&["modes", example().to_str().unwrap(), "--modes", "4"]);
    assert!(
        at_65.status.success(),
        "{}",
        String::from_utf8_lossy(&at_65.stderr)
    );
    // The flight file is built so that its 65 s slice is RV-1: the same table, to the printed digits.
    assert_eq!(at_65.stdout, rv1.stdout);
    let late = run(&["margins", flight.to_str().unwrap(), "--time", "300"]);
    let message = String::from_utf8_lossy(&late.stderr);
    assert!(!late.status.success());
    assert!(
        message.contains("rv1-flight.toml: --time 300")
            && message.contains("outside the timeline, which runs from 0 to 250 s"),
        "{message}"
    );
    let none = run(&["slosh", example().to_str().unwrap(), "--time", "10"]);
    assert!(String::from_utf8_lossy(&none.stderr).contains("has no [timeline]"));
}

#[test]
fn timeline_writes_the_mode_table_and_report() {
    let dir = temp("timeline");
    let flight = flight_example();
    let out = run(&[
        "timeline",
        flight.to_str().unwrap(),
        "--times",
        "0,171.9,172",
        "--modes",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let modes = std::fs::read_to_string(dir.join("modes.csv")).unwrap();
    assert_eq!(modes.lines().count(), 1 + 3 * 3);
    let slices = std::fs::read_to_string(dir.join("slices.csv")).unwrap();
    assert!(slices
        .lines()
        .nth(3)
        .unwrap()
        .starts_with("172,core alone,"));
    assert!(dir.join("report.html").exists() && dir.join("figures/frequencies.svg").exists());
    let unordered = run(&[
        "timeline",
        flight.to_str().unwrap(),
        "--times",
        "5,1",
        "--out",
        temp("unordered").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&unordered.stderr).contains("--times must increase"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_control_authority_names_the_control_flag() {
    // Without gimballed engines there are no default gains: the library says so in the file's terms,
    // the CLI adds the flag that opens the loop.
    let text = std::fs::read_to_string(example())
        .unwrap()
        .replace("gimbaled = true", "gimbaled = false");
    let dir = temp("no-authority");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("ungimballed.toml");
    std::fs::write(&file, text).unwrap();
    let out = run(&["simulate", file.to_str().unwrap(), "--duration", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no gimballed thrust")
            && stderr.contains("leave the attitude loop open")
            && stderr.contains("(--control off)"),
        "{stderr}"
    );
    let open = run(&[
        "simulate",
        file.to_str().unwrap(),
        "--duration",
        "1",
        "--control",
        "off",
    ]);
    assert!(
        open.status.success(),
        "{}",
        String::from_utf8_lossy(&open.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_refused_time_varying_run_names_the_flags_it_is_about() {
    // The library speaks of the run's start and end time; the CLI adds the flags that set them.
    let flight = example().with_file_name("rv1-flight.toml");
    let flight = flight.to_str().unwrap();
    let reversed = run(&["simulate", flight, "--from", "50", "--to", "40"]);
    let stderr = String::from_utf8_lossy(&reversed.stderr);
    assert_eq!(reversed.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("start time 50 s must be before its end time 40 s (--from, --to)"),
        "{stderr}"
    );
    let frozen = run(&[
        "simulate",
        example().to_str().unwrap(),
        "--from",
        "0",
        "--to",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&frozen.stderr);
    assert_eq!(frozen.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("has no [timeline]") && stderr.ends_with("(--from/--to)\n"),
        "{stderr}"
    );
}
