//! metrics.json schema and CSV tables.
use clusterflex_report::metrics::{compare, signal_metrics};
use clusterflex_report::schema::{
    metrics_schema, output_record, validate_metrics, ComparisonRecord, MetricsDocument, ModeRecord,
    SchemaError,
};
use clusterflex_report::table::{csv_table, CsvError};
use serde_json::{json, Value};

fn document() -> Value {
    let t: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-2).collect();
    let baseline = signal_metrics(&t, &t.iter().map(|t| t.sin()).collect::<Vec<_>>()).unwrap();
    let flat = signal_metrics(&t, &vec![0.0; t.len()]).unwrap();
    let document = MetricsDocument {
        vehicle: "RV-1".into(),
        comparisons: vec![ComparisonRecord {
            figure: "fig5".into(),
            name: "single vs multi".into(),
            baseline: "single".into(),
            variant: "multi".into(),
            outputs: vec![
                output_record("core vertex", "m", &compare(&baseline, &baseline)),
                output_record("flat", "m", &compare(&flat, &baseline)),
            ],
        }],
        modes: vec![ModeRecord {
            mode: 1,
            frequency_hz: 2.5,
            description: "first bending".into(),
        }],
        excitations: vec![],
        paper_formulation: vec![],
    };
    serde_json::to_value(document).unwrap()
}

#[track_caller]
fn check_invalid(mut doc: Value, edit: impl FnOnce(&mut Value), expected_problem: &str) {
    edit(&mut doc);
    let Err(SchemaError::Invalid { problems }) = validate_metrics(&doc) else {
        panic!("accepted: {doc}")
    };
    assert!(
        problems.iter().any(|p| p.contains(expected_problem)),
        "{problems:?}"
    );
}

#[test]
fn schema_is_draft_2020_12_json() {
    let schema: Value = serde_json::from_str(&metrics_schema()).unwrap();
    assert_eq!(
        schema["$schema"],
        "https://json-schema.org/draft/2020-12/schema"
    );
    assert_eq!(
        schema["required"],
        json!(["vehicle", "comparisons", "modes"])
    );
}

#[test]
fn documents_from_the_records_validate() {
    let doc = document();
    assert_eq!(validate_metrics(&doc), Ok(()));
    // The flat baseline has no frequency and no per-cent changes: nulls are allowed.
    assert!(doc["comparisons"][0]["outputs"][1]["baseline"]["dominant_frequency_hz"].is_null());
}

#[test]
fn broken_documents_are_rejected_with_their_pointer() {
    check_invalid(
        document(),
        |d| drop(d.as_object_mut().unwrap().remove("vehicle")),
        ": missing property \"vehicle\"",
    );
    check_invalid(
        document(),
        |d| d["comparisons"][0]["name"] = json!(5),
        "/comparisons/0/name: expected string, found number",
    );
    check_invalid(
        document(),
        |d| d["comparisons"][0]["outputs"][0]["variant"]["peak_to_peak"] = json!(-1.0),
        "/comparisons/0/outputs/0/variant/peak_to_peak",
    );
    check_invalid(
        document(),
        |d| d["comparisons"][0]["outputs"][0]["extra"] = json!(1),
        "unexpected property \"extra\"",
    );
    check_invalid(
        document(),
        |d| d["modes"][0]["mode"] = json!(0),
        "/modes/0/mode",
    );
    check_invalid(
        document(),
        |d| d["modes"][0]["mode"] = json!(1.5),
        "expected integer",
    );
}

#[test]
fn csv_table_round_trips() {
    let text = csv_table(&["time_s", "q_m"], &[vec![0.0, 0.5], vec![1e-7, f64::NAN]]).unwrap();
    assert_eq!(text, "time_s,q_m\n0.0,1e-7\n0.5,\n");
    let error = csv_table(&["a", "b"], &[vec![1.0], vec![]]).unwrap_err();
    assert!(
        matches!(error, CsvError::ColumnLength { column_idx: 1, .. })
            && error.to_string().contains("(b)"),
        "{error}"
    );
    assert!(matches!(
        csv_table(&["a"], &[[1.0], [2.0]]),
        Err(CsvError::HeaderLength {
            n_header: 1,
            n_columns: 2
        })
    ));
}

/// The CSV's numbers are exactly Rust's `{:?}` text (shortest round-trip digits, exponent below
/// 1e-4 and from 1e16): over random bit patterns of every magnitude, the neighbours of the notation
/// bounds and of powers of ten, and signed zeros.
#[test]
fn csv_numbers_are_rusts_shortest_debug_text() {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut values: Vec<f64> = (0..400_000)
        .map(|_| f64::from_bits(next()))
        .filter(|v| v.is_finite())
        .collect();
    // Everyday magnitudes (loads, times, displacements): mantissas over 1e-8 to 1e8.
    values.extend((0..200_000).map(|k| {
        let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        sign * unit * 10f64.powi(k % 17 - 8)
    }));
    for e in -330..=310 {
        let p = 10f64.powi(e);
        let mut v = p;
        for _ in 0..3 {
            values.extend([v, -v]);
            v = v.next_up();
        }
        v = p;
        for _ in 0..3 {
            v = v.next_down();
            values.extend([v, -v]);
        }
    }
    // Short binary fractions, whose exact expansions are short enough to tie: 1 + k 2^-j, and
    // large values in quarters and halves.
    for j in 1..60 {
        for k in [1_u64, 3, 5, 7, 12_345] {
            let v = 1.0 + k as f64 * 2f64.powi(-j);
            values.extend([v, -v, v * 1e15, v * 1658206780088562.0]);
        }
    }
    values.extend((0..1000).map(|k| 1_658_206_780_088_562.0 + 0.25 + k as f64 * 0.5));
    values.extend((0..1000).map(|k| 2f64.powi(60) + k as f64 * 2f64.powi(8)));
    for bound in [1e-5_f64, 0.9e-5, 1e-4, 1e16] {
        values.extend([bound, bound.next_up(), bound.next_down()]);
    }
    values.extend([0.0, -0.0, f64::MIN_POSITIVE, f64::MAX, f64::MIN, 5e-324]);
    values.retain(|v| v.is_finite());
    let text = csv_table(&["v"], &[&values]).unwrap();
    for (line, v) in text.lines().skip(1).zip(&values) {
        assert_eq!(line, format!("{v:?}"), "bits {:#x}", v.to_bits());
    }
    assert_eq!(text.lines().count(), values.len() + 1);
}
