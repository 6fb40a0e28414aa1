//! One result row per run: every input and every metric, as Arrow columns written to Parquet.
//!
//! # Columns (in this order)
//!
//! | group | columns |
//! |---|---|
//! | identity | `run` (u64), `sample` (u64), `controller` (the entry's name), `law`, `setup` (the controller-side label), `seed` (u64, the run's noise seed), `profile`, `plant` |
//! | subject | `sex`, `height_percentile`, `bmi_percentile`, `height_m`, `mass_kg` |
//! | plant levels | `mass_rel`, `com_abs_m`, `inertia_rel`, `armature_rel`, `friction_scale`, `disturbance_scale`, `velocity_noise_std` (rad/s), `delay_samples` (i64), `encoder_counts_per_rev` (i64), `payload_kg` |
//! | controller side | `m_bar_scale` (NaN with the RNEA nominal), `tde_cutoff_hz`, `tde_delay_samples` (i64) |
//! | verdicts | `error` (empty, or why the run could not run), `stable` (srex-sim's [`srex_sim::Stability`]: no fault, finite, RMS and max error after the transient within 1.5° and 3°, saturation, no limit cycle, at least 1 s of samples after the transient: a run shorter than 2 s is not judged stable), `within_3deg` (max joint error after the transient ≤ 3°), `instability` (the failed conditions, `; `-separated), `fault` (the first controller fault), `fault_time_s`, `gain_conditions_hold` (mstfl-core's `check_gains` with σ = 1 at the controller's λ₁, λ₂, δ and `t_s`; null for laws without them), `tde_radius` and `tde_condition_holds` (the worst spectral radius of the delayed TDE loop over the run's true inertia, srex-sim's [`srex_sim::tde_mu_range`], at the run's plant delay, sensor and controller pairing; holds when `< 1`; null for laws without TDE) |
//! | metrics | every field of [`srex_sim::Metrics`] (units in its docs); per-joint fields as `name_0 … name_6` |
//!
//! Wall-clock time is not a column: rows depend only on the specification and the run number,
//! so a sweep gives the same rows on any executor (the sweep's progress log has the timing).

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use std::sync::Arc;

/// A cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// Unsigned integer.
    U64(u64),
    /// Signed integer.
    I64(i64),
    /// Float (NaN allowed).
    F64(f64),
    /// Boolean, or null (not applicable).
    Bool(Option<bool>),
    /// UTF-8 text.
    Str(String),
}

impl Cell {
    fn data_type(&self) -> DataType {
        match self {
            Cell::U64(_) => DataType::UInt64,
            Cell::I64(_) => DataType::Int64,
            Cell::F64(_) => DataType::Float64,
            Cell::Bool(_) => DataType::Boolean,
            Cell::Str(_) => DataType::Utf8,
        }
    }
}

/// One run's row: `(column, value)` in [column order](self).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Row {
    /// The cells.
    pub cells: Vec<(String, Cell)>,
}

impl Row {
    /// Appends a cell.
    pub fn push(&mut self, name: impl Into<String>, cell: Cell) {
        self.cells.push((name.into(), cell));
    }

    /// Appends a float.
    pub fn f(&mut self, name: &str, x: f64) {
        self.push(name, Cell::F64(x));
    }

    /// Appends `name_0 … name_{n−1}`.
    pub fn per_joint(&mut self, name: &str, xs: &[f64]) {
        for j in 0..7 {
            self.push(format!("{name}_{j}"), Cell::F64(xs.get(j).copied().unwrap_or(f64::NAN)));
        }
    }

    /// The value of column `name`.
    pub fn get(&self, name: &str) -> Option<&Cell> {
        self.cells.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// The run number.
    pub fn run(&self) -> Option<u64> {
        match self.get("run") {
            Some(Cell::U64(r)) => Some(*r),
            _ => None,
        }
    }
}

/// Rows as one Arrow record batch; every row must have the first row's columns and types
/// (they do: rows are built by one function), else the error names the column.
pub fn to_record_batch(rows: &[Row]) -> Result<RecordBatch, String> {
    let first = rows.first().ok_or("no rows")?;
    let fields: Vec<Field> = first.cells.iter().map(|(n, c)| Field::new(n, c.data_type(), matches!(c, Cell::Bool(_)))).collect();
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(fields.len());
    for (j, (name, cell)) in first.cells.iter().enumerate() {
        let col = |r: &Row| r.cells.get(j).filter(|(n, _)| n == name).map(|(_, c)| c.clone()).ok_or_else(|| format!("row {:?} has no column {name} at position {j}", r.run()));
        let mismatch = || format!("column {name}: mixed types");
        let arr: ArrayRef = match cell {
            Cell::U64(_) => Arc::new(UInt64Array::from(rows.iter().map(|r| match col(r)? { Cell::U64(x) => Ok(x), _ => Err(mismatch()) }).collect::<Result<Vec<_>, _>>()?)),
            Cell::I64(_) => Arc::new(Int64Array::from(rows.iter().map(|r| match col(r)? { Cell::I64(x) => Ok(x), _ => Err(mismatch()) }).collect::<Result<Vec<_>, _>>()?)),
            Cell::F64(_) => Arc::new(Float64Array::from(rows.iter().map(|r| match col(r)? { Cell::F64(x) => Ok(x), _ => Err(mismatch()) }).collect::<Result<Vec<_>, _>>()?)),
            Cell::Bool(_) => Arc::new(BooleanArray::from(rows.iter().map(|r| match col(r)? { Cell::Bool(x) => Ok(x), _ => Err(mismatch()) }).collect::<Result<Vec<_>, _>>()?)),
            Cell::Str(_) => Arc::new(StringArray::from(rows.iter().map(|r| match col(r)? { Cell::Str(x) => Ok(x), _ => Err(mismatch()) }).collect::<Result<Vec<_>, _>>()?)),
        };
        columns.push(arr);
    }
    if rows.iter().any(|r| r.cells.len() != first.cells.len()) {
        return Err("rows have different column counts".into());
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).map_err(|e| e.to_string())
}

/// Key of the Parquet key-value metadata holding the specification's fingerprint.
pub const FINGERPRINT_KEY: &str = "mstfl.sweep.fingerprint";

/// Rows as a Parquet file (snappy pages, one row group), with the specification's
/// `fingerprint` in the file's key-value metadata ([`FINGERPRINT_KEY`]).
pub fn to_parquet(rows: &[Row], fingerprint: &str) -> Result<Vec<u8>, String> {
    use parquet::arrow::ArrowWriter;
    use parquet::basic::Compression;
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    let batch = to_record_batch(rows)?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(vec![KeyValue::new(FINGERPRINT_KEY.to_string(), fingerprint.to_string())]))
        .build();
    let mut buf = Vec::new();
    let mut w = ArrowWriter::try_new(&mut buf, batch.schema(), Some(props)).map_err(|e| e.to_string())?;
    w.write(&batch).map_err(|e| e.to_string())?;
    w.close().map_err(|e| e.to_string())?;
    Ok(buf)
}

/// What a results directory needs of a Parquet part without decoding every column: its run
/// numbers, the fingerprint in its key-value metadata, and how many of its runs failed
/// (`error` not empty) or were not stable.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PartSummary {
    /// The `run` column.
    pub runs: Vec<u64>,
    /// The [`FINGERPRINT_KEY`] metadata, if present.
    pub fingerprint: Option<String>,
    /// Runs with an error.
    pub errors: usize,
    /// Runs without an error that are not stable.
    pub unstable: usize,
}

/// Reads a part's [`PartSummary`] (the columns `run`, `error` and `stable` only).
pub fn read_part_summary(bytes: bytes::Bytes) -> Result<PartSummary, String> {
    use arrow_array::Array;
    use parquet::arrow::ProjectionMask;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let b = ParquetRecordBatchReaderBuilder::try_new(bytes).map_err(|e| e.to_string())?;
    let fingerprint = b.metadata().file_metadata().key_value_metadata().and_then(|kv| kv.iter().find(|k| k.key == FINGERPRINT_KEY).and_then(|k| k.value.clone()));
    let mask = ProjectionMask::columns(b.parquet_schema(), ["run", "error", "stable"]);
    let reader = b.with_projection(mask).build().map_err(|e| e.to_string())?;
    let mut out = PartSummary { fingerprint, ..PartSummary::default() };
    for batch in reader {
        let batch = batch.map_err(|e| e.to_string())?;
        let run = batch.column_by_name("run").ok_or("no `run` column")?;
        let run = run.as_any().downcast_ref::<UInt64Array>().ok_or("`run` is not u64")?;
        let error = batch.column_by_name("error").ok_or("no `error` column")?;
        let error = error.as_any().downcast_ref::<StringArray>().ok_or("`error` is not a string")?;
        let stable = batch.column_by_name("stable").ok_or("no `stable` column")?;
        let stable = stable.as_any().downcast_ref::<BooleanArray>().ok_or("`stable` is not a boolean")?;
        out.runs.extend(run.values().iter().copied());
        for i in 0..batch.num_rows() {
            if !error.value(i).is_empty() {
                out.errors += 1;
            } else if !stable.is_null(i) && !stable.value(i) {
                out.unstable += 1;
            }
        }
    }
    Ok(out)
}

/// Every row of a Parquet part, back as [`Row`]s (tests, and merging).
pub fn read_part_rows(bytes: bytes::Bytes) -> Result<Vec<Row>, String> {
    use arrow_array::Array;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let reader = ParquetRecordBatchReaderBuilder::try_new(bytes).and_then(|b| b.build()).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| e.to_string())?;
        let schema = batch.schema();
        for i in 0..batch.num_rows() {
            let mut row = Row::default();
            for (f, col) in schema.fields().iter().zip(batch.columns()) {
                let any = col.as_any();
                let cell = match f.data_type() {
                    DataType::UInt64 => any.downcast_ref::<UInt64Array>().map(|a| Cell::U64(a.value(i))),
                    DataType::Int64 => any.downcast_ref::<Int64Array>().map(|a| Cell::I64(a.value(i))),
                    DataType::Float64 => any.downcast_ref::<Float64Array>().map(|a| Cell::F64(a.value(i))),
                    DataType::Boolean => any.downcast_ref::<BooleanArray>().map(|a| Cell::Bool(if a.is_null(i) { None } else { Some(a.value(i)) })),
                    DataType::Utf8 => any.downcast_ref::<StringArray>().map(|a| Cell::Str(a.value(i).to_string())),
                    other => return Err(format!("column {}: unexpected type {other}", f.name())),
                };
                row.push(f.name().clone(), cell.ok_or_else(|| format!("column {}: bad array", f.name()))?);
            }
            rows.push(row);
        }
    }
    Ok(rows)
}
