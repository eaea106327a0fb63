//! Parquet results (the `parquet` feature): the rows of `results.csv` as typed columns
//! (float64, int64, string, bool; empty cells are nulls), Snappy-compressed, with the study's
//! hash, the locomech version, the command and the study file itself in the file's key–value
//! metadata. Written in row groups from a streamed read of the CSV, so memory stays bounded.

use super::eval::Type;
use super::file::Study;
use super::results::VERSION;
use anyhow::{Context, Result, anyhow};
use arrow_array::builder::{BooleanBuilder, Float64Builder, Int64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::path::Path;
use std::sync::Arc;

/// Rows per row group.
const ROW_GROUP: usize = 65_536;

enum Builder {
    F64(Float64Builder),
    I64(Int64Builder),
    Text(StringBuilder),
    Bool(BooleanBuilder),
}

impl Builder {
    fn new(ty: Type) -> Self {
        match ty {
            Type::F64 => Builder::F64(Float64Builder::with_capacity(ROW_GROUP)),
            Type::I64 => Builder::I64(Int64Builder::with_capacity(ROW_GROUP)),
            Type::Text => Builder::Text(StringBuilder::new()),
            Type::Bool => Builder::Bool(BooleanBuilder::with_capacity(ROW_GROUP)),
        }
    }

    fn push(&mut self, cell: &str) -> std::result::Result<(), String> {
        let bad = || format!("'{}' is not a value of this column", crate::output::excerpt(cell));
        match self {
            Builder::F64(b) if cell.is_empty() => b.append_null(),
            Builder::F64(b) => b.append_value(cell.parse::<f64>().map_err(|_| bad())?),
            Builder::I64(b) if cell.is_empty() => b.append_null(),
            Builder::I64(b) => b.append_value(cell.parse::<i64>().map_err(|_| bad())?),
            Builder::Text(b) if cell.is_empty() => b.append_null(),
            Builder::Text(b) => b.append_value(cell),
            Builder::Bool(b) if cell.is_empty() => b.append_null(),
            Builder::Bool(b) => b.append_value(cell.parse::<bool>().map_err(|_| bad())?),
        }
        Ok(())
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::F64(b) => Arc::new(b.finish()),
            Builder::I64(b) => Arc::new(b.finish()),
            Builder::Text(b) => Arc::new(b.finish()),
            Builder::Bool(b) => Arc::new(b.finish()),
        }
    }
}

fn data_type(ty: Type) -> DataType {
    match ty {
        Type::F64 => DataType::Float64,
        Type::I64 => DataType::Int64,
        Type::Text => DataType::Utf8,
        Type::Bool => DataType::Boolean,
    }
}

/// The key–value metadata of a study's Parquet file.
pub fn metadata(study: &Study) -> Vec<(String, String)> {
    vec![
        ("locomech.study_hash".into(), study.hash.clone()),
        ("locomech.version".into(), VERSION.into()),
        ("locomech.command".into(), study.evaluator.command().into()),
        (
            "locomech.study".into(),
            String::from_utf8_lossy(&study.bytes).into_owned(),
        ),
    ]
}

/// Writes `out` (atomically) from the results CSV of `study`.
pub fn write(study: &Study, columns: &[(String, Type)], csv_path: &Path, out: &Path) -> Result<()> {
    let fields: Vec<Field> = columns
        .iter()
        .map(|(n, t)| Field::new(n, data_type(*t), n != "index"))
        .collect();
    let kv = metadata(study);
    let schema = Arc::new(
        Schema::new(fields).with_metadata(
            kv.iter()
                .cloned()
                .collect::<std::collections::BTreeMap<String, String>>(),
        ),
    );
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(ROW_GROUP))
        .set_key_value_metadata(Some(kv.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect()))
        .build();
    let mut pending = crate::output::Pending::create(out)?;
    let shown = csv_path.display().to_string();
    {
        let mut writer = ArrowWriter::try_new(pending.writer(), schema.clone(), Some(props))
            .with_context(|| format!("cannot write {}", out.display()))?;
        let f = std::fs::File::open(csv_path).with_context(|| format!("cannot read {shown}"))?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(std::io::BufReader::new(f));
        let mut builders: Vec<Builder> = columns.iter().map(|(_, t)| Builder::new(*t)).collect();
        let mut rows = 0usize;
        let flush = |builders: &mut Vec<Builder>, writer: &mut ArrowWriter<_>| -> Result<()> {
            let arrays: Vec<ArrayRef> = builders.iter_mut().map(Builder::finish).collect();
            let batch = RecordBatch::try_new(schema.clone(), arrays)?;
            writer.write(&batch)?;
            Ok(())
        };
        let mut rec = csv::StringRecord::new();
        let mut line = 1usize;
        while reader
            .read_record(&mut rec)
            .with_context(|| format!("cannot read {shown}"))?
        {
            line += 1;
            if rec.len() != builders.len() {
                return Err(anyhow!(
                    "{shown}:{line}: {} cells, expected {}",
                    rec.len(),
                    builders.len()
                ));
            }
            for (b, cell) in builders.iter_mut().zip(rec.iter()) {
                b.push(cell).map_err(|e| anyhow!("{shown}:{line}: {e}"))?;
            }
            rows += 1;
            if rows.is_multiple_of(ROW_GROUP) {
                flush(&mut builders, &mut writer)?;
            }
        }
        if !rows.is_multiple_of(ROW_GROUP) {
            flush(&mut builders, &mut writer)?;
        }
        writer
            .close()
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    pending.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Array, Float64Array, Int64Array, StringArray};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    /// A results CSV written as Parquet reads back cell for cell (numbers bit for bit, empty
    /// cells as nulls), with the study's metadata.
    #[test]
    fn parquet_reads_back_as_the_csv() {
        let dir = tempfile::tempdir().unwrap();
        let study = Study::parse_with(
            Path::new("s.toml"),
            b"command = \"beanie sweep\"\nformats = [\"parquet\"]\n[params]\nt_end = 60\n[[axes]]\nname = \"frequency\"\nvalues = [1.1, 0.1]\n"
                .to_vec(),
            None,
        )
        .unwrap();
        let cols = super::super::results::columns(&study);
        let csv_path = dir.path().join("r.csv");
        let mut text = super::super::results::header(&study).unwrap() + "\n";
        text += "0,1.1,0.30000000000000004,123,1e-300,2.5e21,\n";
        text += "1,0.1,,,,,\"invalid t_end 60.0: shorter, than three periods\"\n";
        std::fs::write(&csv_path, &text).unwrap();
        let out = dir.path().join("r.parquet");
        write(&study, &cols, &csv_path, &out).unwrap();
        let builder = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&out).unwrap()).unwrap();
        let kv = builder.metadata().file_metadata().key_value_metadata().unwrap().clone();
        let get = |k: &str| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone());
        assert_eq!(get("locomech.study_hash").unwrap(), study.hash);
        assert_eq!(get("locomech.version").unwrap(), VERSION);
        let batches: Vec<RecordBatch> = builder.build().unwrap().map(|b| b.unwrap()).collect();
        assert_eq!(batches.len(), 1);
        let b = &batches[0];
        assert_eq!(b.num_rows(), 2);
        let names: Vec<&str> = b.schema_ref().fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(
            names,
            [
                "index",
                "frequency",
                "mean_J_LT",
                "rhs_evals",
                "omega_nat",
                "omega_mod",
                "error"
            ]
        );
        let f = |c: usize| b.column(c).as_any().downcast_ref::<Float64Array>().unwrap().clone();
        assert_eq!(f(2).value(0).to_bits(), 0.30000000000000004f64.to_bits());
        assert_eq!(f(4).value(0), 1e-300);
        assert!(f(2).is_null(1));
        let ints = b.column(3).as_any().downcast_ref::<Int64Array>().unwrap();
        assert_eq!(ints.value(0), 123);
        let err = b.column(6).as_any().downcast_ref::<StringArray>().unwrap();
        assert!(err.is_null(0));
        assert_eq!(err.value(1), "invalid t_end 60.0: shorter, than three periods");
        // a cell of the wrong type is an error naming its line
        std::fs::write(&csv_path, text.replace(",123,", ",12.5,")).unwrap();
        let e = write(&study, &cols, &csv_path, &out).unwrap_err().to_string();
        assert!(e.contains("r.csv:2"), "{e}");
    }
}
