//! CSV text for numeric columns (the files under `data/`).

use std::fmt::Write;
use thiserror::Error;

/// Why a CSV table could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The header names a different number of columns than given.
    #[error(
        "CSV header has {n_header} names but {n_columns} columns are given; they must be equal"
    )]
    HeaderLength {
        /// Names in the header.
        n_header: usize,
        /// Columns given.
        n_columns: usize,
    },
    /// A column is longer or shorter than the first.
    #[error("CSV column {column_idx} ({name}) has {len} values; the first column has {expected}")]
    ColumnLength {
        /// Index of the column (0-based).
        column_idx: usize,
        /// Its header name.
        name: String,
        /// Its length.
        len: usize,
        /// Length of the first column.
        expected: usize,
    },
    /// The CSV writer failed.
    #[error("CSV writer failed: {0}")]
    Writer(#[from] csv::Error),
}

/// CSV text (RFC 4180, `\n` line ends): one header row, then one row per sample.
///
/// `header` has one name per column, with its unit (e.g. `"time_s"`); all `columns` have the same
/// length `n_rows`. Values are written in Rust's shortest round-trip form (exponent notation below
/// 1e-4 and from 1e16, e.g. `1e-7`); a non-finite value is written as an empty field.
pub fn csv_table<H: AsRef<str>, C: AsRef<[f64]>>(
    header: &[H],
    columns: &[C],
) -> Result<String, CsvError> {
    if header.len() != columns.len() {
        return Err(CsvError::HeaderLength {
            n_header: header.len(),
            n_columns: columns.len(),
        });
    }
    let n_rows = columns.first().map_or(0, |c| c.as_ref().len());
    for (column_idx, column) in columns.iter().enumerate() {
        if column.as_ref().len() != n_rows {
            return Err(CsvError::ColumnLength {
                column_idx,
                name: header[column_idx].as_ref().to_string(),
                len: column.as_ref().len(),
                expected: n_rows,
            });
        }
    }
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    writer.write_record(header.iter().map(|h| h.as_ref()))?;
    let mut field = String::new();
    let mut digits = ryu::Buffer::new();
    for row_idx in 0..n_rows {
        for column in columns {
            let value = column.as_ref()[row_idx];
            field.clear();
            if value.is_finite() {
                push_shortest(&mut field, &mut digits, value);
            }
            writer.write_field(&field)?;
        }
        writer.write_record(None::<&[u8]>)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| CsvError::Writer(e.into_error().into()))?;
    Ok(String::from_utf8(bytes)
        .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()))
}

/// Appends finite `value` to `field` as Rust's `{value:?}` writes it (the shortest digits that read
/// back to `value`; exponent notation below 1e-4 and from 1e16), by ryu where that gives the same
/// text several times faster. The two differ in two places, which go through `{:?}` itself:
/// magnitudes in [0.9e-5, 1e-4) (ryu writes positional digits down to 1e-5; the margin covers the
/// decimal rounding of the bound), and ties, a value exactly halfway between two shortest
/// candidates (ryu rounds the last digit to even, `{:?}` up: 1658206780088562.25 is
/// …562.2 against …562.3). A tie needs the value's exact decimal expansion to end one digit after
/// the shortest digits, so at most 18 significant digits; [`may_tie`] says when that can be.
fn push_shortest(field: &mut String, digits: &mut ryu::Buffer, value: f64) {
    if (0.9e-5..1e-4).contains(&value.abs()) || may_tie(value) {
        write!(field, "{value:?}").expect("writing to a String cannot fail");
    } else {
        field.push_str(digits.format_finite(value));
    }
}

/// Whether the exact decimal expansion of finite `value` = M 2^E (M odd) may have 18 significant
/// digits or fewer: said for every integer (E ≥ 0), else when (bits of M − 1) log10 2 + (−E) log10 5,
/// a lower bound of log10(M 5^−E) (its significant digits less one), is below 18.5.
fn may_tie(value: f64) -> bool {
    let bits = value.to_bits();
    let field = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1 << 52) - 1);
    let (mantissa, exponent) = if field == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), field - 1075)
    };
    if mantissa == 0 {
        return false;
    }
    let zeros = mantissa.trailing_zeros();
    let (odd, e) = (mantissa >> zeros, exponent + i64::from(zeros));
    let odd_bits = f64::from(64 - odd.leading_zeros());
    let log10_5 = 1.0 - std::f64::consts::LOG10_2;
    e >= 0 || (odd_bits - 1.0) * std::f64::consts::LOG10_2 + (-e) as f64 * log10_5 < 18.5
}
