//! The results table of `sweep collect` and its files: `results.csv`, `results.parquet`
//! (the same table, text columns UTF-8, integer columns INT64, other numbers double) and
//! `failed.csv` (every point not in it, and why).

use std::path::Path;
use std::sync::Arc;

use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

use crate::error::Error;

/// A results table: text columns first (index, scene), then numbers.
#[derive(Clone, Debug, Default)]
pub struct Results {
    /// Column names.
    pub columns: Vec<String>,
    /// Per column whether it holds text (else f64).
    pub text: Vec<bool>,
    /// Rows of cells, as JSON values (numbers or strings).
    pub rows: Vec<Vec<serde_json::Value>>,
    /// Points not done (index, why).
    pub skipped: Vec<(usize, String)>,
}

impl Results {
    /// What `sweep collect` prints for the sweep in `dir` (`plot`: a results.png was drawn).
    pub fn summary(&self, dir: &std::path::Path, plot: bool) -> Result<String, Error> {
        Ok(format!(
            "sweep collect: {} rows from {} points ({} not done, listed in failed.csv) → {}/results.csv, results.parquet{}",
            self.rows.len(),
            super::read_manifest(dir)?.len() - self.skipped.len(),
            self.skipped.len(),
            dir.display(),
            if plot { ", results.png" } else { "" }
        ))
    }
}

/// A cell as the CSV writes it: text as it is, a number as Rust prints an f64, null empty.
pub(super) fn cell_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Number(n) => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::Null => String::new(),
        other => other.to_string(),
    }
}

/// `results.csv`: the header, then a line per row.
pub(super) fn write_csv(path: &Path, r: &Results) -> Result<(), Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::Argument(format!("{}: {e}", path.display()));
    w.write_record(&r.columns).map_err(err)?;
    for row in &r.rows {
        w.write_record(row.iter().map(cell_text)).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Argument(format!("{}: {e}", path.display())))?;
    crate::output::write_atomic(path, &bytes)
}

/// `failed.csv`: every point not in the results, with why (`failed: …` with the run's
/// one-line error, or `missing`: not run yet). Written on every collect, so an empty table
/// says every point is in.
pub(super) fn write_failed(path: &Path, r: &Results) -> Result<(), Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::Argument(format!("{}: {e}", path.display()));
    w.write_record(["index", "state", "reason"]).map_err(err)?;
    for (i, why) in &r.skipped {
        let (state, reason) = match why.strip_prefix("failed: ") {
            Some(rest) => ("failed", rest),
            None => (why.as_str(), ""),
        };
        w.write_record([i.to_string().as_str(), state, reason])
            .map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Argument(format!("{}: {e}", path.display())))?;
    crate::output::write_atomic(path, &bytes)
}

/// `results.parquet`: one row group, a column per result column, typed as its cells are.
pub(super) fn write_parquet(path: &Path, r: &Results) -> Result<(), Error> {
    let pq = |e: parquet::errors::ParquetError| {
        Error::Argument(format!("{}: parquet: {e}", path.display()))
    };
    // A number column is an integer column when every value in it is a JSON integer
    // (the point index, integer axis values).
    let int: Vec<bool> = (0..r.columns.len())
        .map(|k| !r.text[k] && !r.rows.is_empty() && r.rows.iter().all(|row| row[k].is_i64()))
        .collect();
    let fields: Vec<String> = r
        .columns
        .iter()
        .zip(&r.text)
        .zip(&int)
        .map(|((c, t), i)| {
            // Parquet names may not hold the schema language's punctuation: quote-free,
            // the dots of key paths kept as they are part of the name.
            let name = c.replace(['(', ')', ';', ' ', ','], "_");
            if *t {
                format!("REQUIRED BYTE_ARRAY {name} (UTF8);")
            } else if *i {
                format!("REQUIRED INT64 {name};")
            } else {
                format!("REQUIRED DOUBLE {name};")
            }
        })
        .collect();
    let schema = format!("message results {{ {} }}", fields.join(" "));
    let schema = Arc::new(parse_message_type(&schema).map_err(pq)?);
    // Built in memory and written like every other output (a unique temp file, renamed),
    // so two collects of one folder never share a temp file.
    let mut bytes: Vec<u8> = Vec::new();
    let mut w = SerializedFileWriter::new(
        &mut bytes,
        schema,
        Arc::new(WriterProperties::builder().build()),
    )
    .map_err(pq)?;
    let mut rg = w.next_row_group().map_err(pq)?;
    let mut col = 0;
    while let Some(mut c) = rg.next_column().map_err(pq)? {
        if r.text[col] {
            let v: Vec<ByteArray> = r
                .rows
                .iter()
                .map(|row| ByteArray::from(cell_text(&row[col]).as_str()))
                .collect();
            c.typed::<ByteArrayType>()
                .write_batch(&v, None, None)
                .map_err(pq)?;
        } else if int[col] {
            let v: Vec<i64> = r
                .rows
                .iter()
                .map(|row| row[col].as_i64().unwrap_or_default())
                .collect();
            c.typed::<Int64Type>()
                .write_batch(&v, None, None)
                .map_err(pq)?;
        } else {
            let v: Vec<f64> = r
                .rows
                .iter()
                .map(|row| row[col].as_f64().unwrap_or(f64::NAN))
                .collect();
            c.typed::<DoubleType>()
                .write_batch(&v, None, None)
                .map_err(pq)?;
        }
        c.close().map_err(pq)?;
        col += 1;
    }
    rg.close().map_err(pq)?;
    w.close().map_err(pq)?;
    crate::output::write_atomic(path, &bytes)
}
