//! Atomic Parquet writing.

use polars::prelude::*;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A result that could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    #[error("{path}: building the table failed: {reason}")]
    Table { path: PathBuf, reason: String },
}

impl OutputError {
    pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        OutputError::Io {
            path: path.to_owned(),
            reason: e.to_string(),
        }
    }
}

/// Temporary sibling of `path` (same folder, so the rename is atomic on one file system).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Write `df` to `path` as Parquet (zstd), with optional key-value metadata, atomically.
pub fn write_parquet_atomic(path: &Path, df: &mut DataFrame, metadata: &[(String, String)]) -> Result<(), OutputError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    }
    let tmp = temporary_path(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| OutputError::io(&tmp, e))?;
        let kv = (!metadata.is_empty()).then(|| KeyValueMetadata::from_static(metadata.to_vec()));
        ParquetWriter::new(&file)
            .with_compression(ParquetCompression::Zstd(None))
            .with_key_value_metadata(kv)
            .finish(df)
            .map_err(|e| OutputError::io(path, e))?;
        file.sync_all().map_err(|e| OutputError::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| OutputError::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `df` encoded as a Parquet file in memory, on the calling thread (no parallel column
/// encoding: callers that run beside a compute pool use this so as not to oversubscribe it).
///
/// Floating-point columns are written Plain. polars' own writer first tries a dictionary for every
/// numeric column, estimating its cardinality, which for sampled values (all distinct) is work
/// thrown away; other columns keep polars' encodings (dictionaries for strings and integers).
/// The Arrow schema is stored in the key-value metadata, as polars does, so readers get the same
/// column types.
pub fn encode_parquet(
    df: &DataFrame,
    metadata: &[(String, String)],
    compression: polars_parquet::write::CompressionOptions,
) -> PolarsResult<Vec<u8>> {
    use polars_parquet::write::FallibleStreamingIterator as _;
    use polars_parquet::write::{
        DynIter, DynStreamingIterator, Encoding, FileWriter, KeyValue, StatisticsOptions, Version, WriteOptions,
        array_to_columns, get_dtype_encoding, schema_to_metadata_key, to_parquet_schema,
    };
    let schema = df.schema().to_arrow(CompatLevel::newest());
    let parquet_schema = to_parquet_schema(&schema)?;
    let encodings: Vec<Vec<Encoding>> = schema
        .iter_values()
        .map(|f| match f.dtype {
            ArrowDataType::Float64 | ArrowDataType::Float32 => vec![Encoding::Plain],
            ref other => get_dtype_encoding(other),
        })
        .collect();
    let options = WriteOptions {
        statistics: StatisticsOptions::default(),
        compression,
        version: Version::V1,
        data_page_size: None,
    };
    let mut bytes = Vec::new();
    let mut writer = FileWriter::new_with_parquet_schema(&mut bytes, schema.clone(), parquet_schema.clone(), options);
    for batch in df.iter_chunks(CompatLevel::newest(), false) {
        if batch.is_empty() {
            continue;
        }
        let mut columns = Vec::with_capacity(batch.columns().len());
        for ((array, type_), encoding) in batch.columns().iter().zip(parquet_schema.fields()).zip(&encodings) {
            for pages in array_to_columns(array, type_.clone(), options, encoding)? {
                let compressed = polars_parquet::write::Compressor::new_from_vec(
                    pages.map(|page| {
                        page.map_err(|e| {
                            polars_parquet::parquet::error::ParquetError::FeatureNotSupported(e.to_string())
                        })
                    }),
                    options.compression,
                    Vec::new(),
                )
                .map_err(PolarsError::from);
                columns.push(Ok(DynStreamingIterator::new(compressed)));
            }
        }
        writer.write(batch.len() as u64, DynIter::new(columns.into_iter()))?;
    }
    let mut key_value = vec![schema_to_metadata_key(&schema)];
    key_value.extend(metadata.iter().map(|(k, v)| KeyValue {
        key: k.clone(),
        value: Some(v.clone()),
    }));
    writer.end(Some(key_value))?;
    Ok(bytes)
}

/// Write bytes to `path` atomically (a temporary sibling renamed into place), flushed to disk
/// first when `durable`.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8], durable: bool) -> Result<(), OutputError> {
    use std::io::Write as _;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    }
    let tmp = temporary_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp).map_err(|e| OutputError::io(&tmp, e))?;
        file.write_all(bytes).map_err(|e| OutputError::io(&tmp, e))?;
        if durable {
            file.sync_all().map_err(|e| OutputError::io(&tmp, e))?;
        }
        std::fs::rename(&tmp, path).map_err(|e| OutputError::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Write a text file atomically (same rule as Parquet files).
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), OutputError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    }
    let tmp = temporary_path(path);
    std::fs::write(&tmp, text).map_err(|e| OutputError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_readable_parquet_with_metadata_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("t.parquet");
        let mut df = DataFrame::new(
            2,
            vec![
                Column::new("a".into(), [1.0f64, 2.0]),
                Column::new("b".into(), ["x", "y"]),
            ],
        )
        .unwrap();
        write_parquet_atomic(&path, &mut df, &[("k".into(), "v".into())]).unwrap();
        let back = ParquetReader::new(std::fs::File::open(&path).unwrap())
            .finish()
            .unwrap();
        assert!(back.equals(&df));
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}
