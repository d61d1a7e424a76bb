//! Atomic Parquet writing.

use polars::prelude::*;
pub use polars_parquet::parquet::metadata::ThriftFileMetadata;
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

pub use super::atomic::temporary_path;
use super::atomic::{Durability, write_atomic};

/// Write `df` to `path` as Parquet (zstd level 3), with optional key-value metadata, atomically
/// and on disk ([`encode_parquet`], then [`write_atomic`] synced).
pub fn write_parquet_atomic(path: &Path, df: &mut DataFrame, metadata: &[(String, String)]) -> Result<(), OutputError> {
    let level = polars_parquet::write::ZstdLevel::try_new(3).expect("zstd has a level 3");
    df.align_chunks();
    let bytes = encode_parquet(
        df,
        metadata,
        polars_parquet::write::CompressionOptions::Zstd(Some(level)),
        false,
    )
    .map_err(|e| OutputError::io(path, e))?;
    write_atomic(path, &bytes, Durability::Synced)
}

/// Rows per row group of [`encode_parquet`] (polars' own default).
pub const ROW_GROUP_ROWS: usize = 512 * 512;

/// `df` encoded as a Parquet file in memory, on the calling thread (no parallel column
/// encoding: callers that run beside a compute pool use this so as not to oversubscribe it).
///
/// Floating-point columns are written Plain. polars' own writer first tries a dictionary for every
/// numeric column, estimating its cardinality, which for sampled values (all distinct) is work
/// thrown away; other columns keep polars' encodings (dictionaries for strings and integers).
/// The Arrow schema is stored in the key-value metadata, as polars does, so readers get the same
/// column types; it is [`arrow_schema_key`]'s, with plain UTF-8 string columns and `metadata` as
/// the schema's own metadata.
///
/// With `raw_varying_floats`, a floating-point column chunk whose values are not all equal is
/// stored uncompressed (the codec is chosen per column chunk). On sampled values zstd saves about
/// 7 % of their bytes and took a third of the time spent encoding a samples block (0.057 against
/// 0.038 s per 10⁵ samples); constant columns (a design's variables, repeated on every row) and
/// every other type are still compressed.
pub fn encode_parquet(
    df: &DataFrame,
    metadata: &[(String, String)],
    compression: polars_parquet::write::CompressionOptions,
    raw_varying_floats: bool,
) -> PolarsResult<Vec<u8>> {
    encode_parquet_with_footer(df, metadata, compression, raw_varying_floats).map(|(bytes, _)| bytes)
}

/// [`encode_parquet`], also returning the file's footer as written (its row groups' offsets count
/// from the start of the returned bytes).
pub fn encode_parquet_with_footer(
    df: &DataFrame,
    metadata: &[(String, String)],
    compression: polars_parquet::write::CompressionOptions,
    raw_varying_floats: bool,
) -> PolarsResult<(Vec<u8>, ThriftFileMetadata)> {
    use polars_parquet::write::{
        DynIter, DynStreamingIterator, Encoding, FileWriter, KeyValue, StatisticsOptions, Version, WriteOptions,
        array_to_columns, get_dtype_encoding, to_parquet_schema,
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
    // Every page is encoded and compressed first, so that the file's buffer is allocated once at
    // its final size.
    let mut groups = Vec::new();
    let batches = (0..df.height().max(1)).step_by(ROW_GROUP_ROWS).flat_map(|start| {
        df.slice(start as i64, ROW_GROUP_ROWS)
            .iter_chunks(CompatLevel::newest(), false)
            .collect::<Vec<_>>()
    });
    let mut size = 0;
    for batch in batches.filter(|b| !b.is_empty()) {
        let mut columns = Vec::with_capacity(batch.columns().len());
        for ((array, type_), encoding) in batch.columns().iter().zip(parquet_schema.fields()).zip(&encodings) {
            let compression = if raw_varying_floats && varying_floats(array.as_ref()) {
                polars_parquet::write::CompressionOptions::Uncompressed
            } else {
                compression
            };
            for pages in array_to_columns(array, type_.clone(), options, encoding)? {
                let compressed = pages
                    .map(|page| compress_page(page?, compression))
                    .collect::<PolarsResult<Vec<_>>>()?;
                size += compressed.iter().map(compressed_len).sum::<usize>();
                columns.push(compressed);
            }
        }
        groups.push((batch.len() as u64, columns));
    }
    let mut key_value = vec![arrow_schema_key(&schema, metadata)];
    key_value.extend(metadata.iter().map(|(k, v)| KeyValue {
        key: k.clone(),
        value: Some(v.clone()),
    }));
    // Page headers, column and row-group metadata: a few hundred bytes per column chunk.
    let footer: usize = key_value
        .iter()
        .map(|kv| kv.key.len() + kv.value.as_ref().map_or(0, String::len))
        .sum::<usize>()
        + groups.iter().map(|(_, c)| 512 * c.len()).sum::<usize>();
    let mut bytes = Vec::with_capacity(size + footer + 16384);
    let mut writer = FileWriter::new_with_parquet_schema(&mut bytes, schema.clone(), parquet_schema.clone(), options);
    for (rows, columns) in groups {
        let columns = columns
            .into_iter()
            .map(|pages| Ok(DynStreamingIterator::new(PageList::new(pages))));
        writer.write(rows, DynIter::new(columns))?;
    }
    writer.end(Some(key_value))?;
    let footer = writer.into_inner_and_metadata().1;
    Ok((bytes, footer))
}

/// The `ARROW:schema` key-value entry: the Arrow IPC schema message, behind the legacy
/// continuation marker and its length, in base64 (the layout Arrow's Parquet readers expect).
///
/// Two things differ from the schema of the frame's arrays:
/// - string and binary columns are declared `string` / `binary` rather than polars'
///   `string_view` / `binary_view`. The Parquet pages are the same (BYTE_ARRAY, UTF-8); only the
///   type readers build differs, and pyarrow's compute kernels, pandas' pyarrow backend and
///   dataset filters have no kernels for the view types;
/// - `metadata` is also the schema's custom metadata, so `pyarrow.parquet.read_table(f).schema.metadata`
///   shows the study beside the file's key-value metadata.
pub fn arrow_schema_key(
    schema: &polars_arrow::datatypes::ArrowSchema,
    metadata: &[(String, String)],
) -> polars_parquet::write::KeyValue {
    use base64::Engine as _;
    use polars_arrow::datatypes::{ArrowSchema, Field, Metadata};
    use polars_arrow::io::ipc::write::{default_ipc_fields, schema_to_bytes};
    fn plain(dtype: ArrowDataType) -> ArrowDataType {
        match dtype {
            ArrowDataType::Utf8View => ArrowDataType::Utf8,
            ArrowDataType::BinaryView => ArrowDataType::Binary,
            ArrowDataType::LargeList(f) => ArrowDataType::LargeList(Box::new(plain_field(*f))),
            ArrowDataType::List(f) => ArrowDataType::List(Box::new(plain_field(*f))),
            ArrowDataType::FixedSizeList(f, n) => ArrowDataType::FixedSizeList(Box::new(plain_field(*f)), n),
            ArrowDataType::Struct(fields) => ArrowDataType::Struct(fields.into_iter().map(plain_field).collect()),
            other => other,
        }
    }
    fn plain_field(field: Field) -> Field {
        Field {
            dtype: plain(field.dtype),
            ..field
        }
    }
    let schema: ArrowSchema = schema
        .iter_values()
        .map(|f| plain_field(f.clone()))
        .map(|f| (f.name.clone(), f))
        .collect();
    let custom: Metadata = metadata
        .iter()
        .map(|(k, v)| (k.as_str().into(), v.as_str().into()))
        .collect();
    let message = schema_to_bytes(&schema, &default_ipc_fields(schema.iter_values()), Some(&custom));
    let mut framed = Vec::with_capacity(message.len() + 8);
    framed.extend_from_slice(&[0xff; 4]);
    framed.extend_from_slice(&(message.len() as u32).to_le_bytes());
    framed.extend_from_slice(&message);
    polars_parquet::write::KeyValue {
        key: "ARROW:schema".to_string(),
        value: Some(base64::engine::general_purpose::STANDARD.encode(&framed)),
    }
}

/// A Float64 array whose values (nulls aside) are not all bitwise equal.
fn varying_floats(array: &dyn polars_arrow::array::Array) -> bool {
    use polars_arrow::array::PrimitiveArray;
    let Some(a) = array.as_any().downcast_ref::<PrimitiveArray<f64>>() else {
        return false;
    };
    let mut values = a.iter().flatten().map(|v| v.to_bits());
    match values.next() {
        Some(first) => values.any(|v| v != first),
        None => false,
    }
}

/// One page compressed as `compression` says. zstd goes through one compression context per
/// thread, kept between pages (polars-parquet's own path creates and zeroes a fresh context for
/// every page, which on the samples' many small pages cost more than the compression itself); the
/// frames are the same.
fn compress_page(
    page: polars_parquet::parquet::page::Page,
    compression: polars_parquet::write::CompressionOptions,
) -> PolarsResult<polars_parquet::parquet::page::CompressedPage> {
    use polars_parquet::parquet::CowBuffer;
    use polars_parquet::parquet::compression::Compression;
    use polars_parquet::parquet::page::{CompressedDataPage, CompressedDictPage, CompressedPage, DataPageHeader, Page};
    use polars_parquet::write::CompressionOptions;
    let CompressionOptions::Zstd(level) = compression else {
        return Ok(polars_parquet::parquet::write::compress(page, Vec::new(), compression)?);
    };
    let level = level
        .map(|l| l.compression_level())
        .unwrap_or(zstd::DEFAULT_COMPRESSION_LEVEL);
    thread_local! {
        static ZSTD: std::cell::RefCell<Option<(i32, zstd::bulk::Compressor<'static>)>> =
            const { std::cell::RefCell::new(None) };
    }
    let zstd = |input: &[u8]| -> PolarsResult<Vec<u8>> {
        ZSTD.with_borrow_mut(|slot| {
            if slot.as_ref().is_none_or(|(l, _)| *l != level) {
                let c = zstd::bulk::Compressor::new(level).map_err(|e| polars_err!(ComputeError: "zstd: {e}"))?;
                *slot = Some((level, c));
            }
            let (_, c) = slot.as_mut().expect("set above");
            c.compress(input).map_err(|e| polars_err!(ComputeError: "zstd: {e}"))
        })
    };
    Ok(match page {
        Page::Data(page) => {
            if !matches!(page.header(), DataPageHeader::V1(_)) {
                return Ok(polars_parquet::parquet::write::compress(
                    Page::Data(page),
                    Vec::new(),
                    compression,
                )?);
            }
            let num_rows = page.num_rows.expect("a page being written knows its rows");
            CompressedPage::Data(CompressedDataPage::new(
                page.header().clone(),
                CowBuffer::Owned(zstd(page.buffer())?),
                Compression::Zstd,
                page.buffer().len(),
                page.descriptor.clone(),
                num_rows,
            ))
        }
        Page::Dict(page) => CompressedPage::Dict(CompressedDictPage::new(
            CowBuffer::Owned(zstd(&page.buffer)?),
            Compression::Zstd,
            page.buffer.len(),
            page.num_values,
            page.is_sorted,
        )),
    })
}

/// Bytes of a compressed data page's data (dictionary pages, small, are left to the slack).
fn compressed_len(page: &polars_parquet::parquet::page::CompressedPage) -> usize {
    use polars_parquet::parquet::page::CompressedPage;
    match page {
        CompressedPage::Data(p) => p.compressed_size(),
        CompressedPage::Dict(_) => 0,
    }
}

/// Compressed pages handed to the writer one at a time (the fallible streaming iterator it takes).
struct PageList {
    pages: std::vec::IntoIter<polars_parquet::parquet::page::CompressedPage>,
    current: Option<polars_parquet::parquet::page::CompressedPage>,
}

impl PageList {
    fn new(pages: Vec<polars_parquet::parquet::page::CompressedPage>) -> Self {
        Self {
            pages: pages.into_iter(),
            current: None,
        }
    }
}

impl polars_parquet::parquet::FallibleStreamingIterator for PageList {
    type Item = polars_parquet::parquet::page::CompressedPage;
    type Error = PolarsError;

    fn advance(&mut self) -> Result<(), Self::Error> {
        self.current = self.pages.next();
        Ok(())
    }

    fn get(&self) -> Option<&Self::Item> {
        self.current.as_ref()
    }
}

/// The key-value metadata of a Parquet file's footer.
pub fn key_value_metadata(path: &Path) -> Result<Vec<(String, String)>, OutputError> {
    use polars::prelude::SerReader as _;
    let file = std::fs::File::open(path).map_err(|e| OutputError::io(path, e))?;
    let mut reader = polars::prelude::ParquetReader::new(file);
    let md = reader.get_metadata().map_err(|e| OutputError::io(path, e))?;
    Ok(md
        .key_value_metadata()
        .as_ref()
        .map(|kv| {
            kv.iter()
                .filter_map(|x| Some((x.key.clone(), x.value.clone()?)))
                .collect()
        })
        .unwrap_or_default())
}

/// The Arrow schema a Parquet file stores under `ARROW:schema`: the column types Arrow readers
/// build, and the schema's own metadata.
#[derive(Debug, Clone)]
pub struct StoredArrowSchema {
    pub schema: polars_arrow::datatypes::ArrowSchema,
    pub metadata: std::collections::BTreeMap<String, String>,
}

/// The file's [`StoredArrowSchema`]; `None` when it stores none.
pub fn stored_arrow_schema(path: &Path) -> Result<Option<StoredArrowSchema>, OutputError> {
    use base64::Engine as _;
    let Some((_, encoded)) = key_value_metadata(path)?.into_iter().find(|(k, _)| k == "ARROW:schema") else {
        return Ok(None);
    };
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(encoded)
        .map_err(|e| OutputError::io(path, format!("ARROW:schema is not base64: {e}")))?;
    // The legacy framing: continuation marker and length before the IPC message.
    let message = match bytes.as_slice() {
        [0xff, 0xff, 0xff, 0xff, _, _, _, _, rest @ ..] => rest,
        [_, _, _, _, rest @ ..] => rest,
        _ => return Err(OutputError::io(path, "ARROW:schema is truncated")),
    };
    let (schema, _, custom) = polars_arrow::io::ipc::read::deserialize_schema(message)
        .map_err(|e| OutputError::io(path, format!("ARROW:schema: {e}")))?;
    let metadata = custom
        .unwrap_or_default()
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Ok(Some(StoredArrowSchema { schema, metadata }))
}

/// The SHA-256 of the study a seatopt Parquet file was written for (`None`: no such file, or not
/// one of seatopt's).
pub fn study_sha256_of(path: &Path) -> Option<String> {
    key_value_metadata(path)
        .ok()?
        .into_iter()
        .find(|(k, _)| k == "seatopt.study_sha256")
        .map(|(_, v)| v)
}

/// Write a text file atomically (flushed, not synced: reports and small text outputs).
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), OutputError> {
    write_atomic(path, text.as_bytes(), Durability::Flushed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The zstd path with a kept context writes the same file bytes as polars-parquet's own.
    #[test]
    fn kept_zstd_context_compresses_like_polars_parquet() {
        use polars_parquet::write::{
            CompressionOptions, DynIter, DynStreamingIterator, Encoding, FileWriter, StatisticsOptions, Version,
            WriteOptions, ZstdLevel, array_to_columns, to_parquet_schema,
        };
        let n = 5000;
        let df = DataFrame::new(
            n,
            vec![
                Column::new(
                    "x".into(),
                    (0..n).map(|i| (i as f64 * 0.37).sin()).collect::<Vec<f64>>(),
                ),
                Column::new(
                    "s".into(),
                    (0..n).map(|i| ["ok", "infeasible"][i % 3 / 2]).collect::<Vec<_>>(),
                ),
            ],
        )
        .unwrap();
        let schema = df.schema().to_arrow(CompatLevel::newest());
        let parquet_schema = to_parquet_schema(&schema).unwrap();
        for level in [1, 3] {
            let compression = CompressionOptions::Zstd(Some(ZstdLevel::try_new(level).unwrap()));
            let options = WriteOptions {
                statistics: StatisticsOptions::default(),
                compression,
                version: Version::V1,
                data_page_size: Some(4096),
            };
            let file = |ours: bool| -> Vec<u8> {
                let batch = df.iter_chunks(CompatLevel::newest(), false).next().unwrap();
                let mut columns = Vec::new();
                for ((array, type_), encoding) in batch
                    .columns()
                    .iter()
                    .zip(parquet_schema.fields())
                    .zip([vec![Encoding::Plain], vec![Encoding::RleDictionary]])
                {
                    let pages: Vec<_> = array_to_columns(array, type_.clone(), options, &encoding)
                        .unwrap()
                        .into_iter()
                        .flatten()
                        .map(|p| {
                            let p = p.unwrap();
                            if ours {
                                compress_page(p, compression).unwrap()
                            } else {
                                polars_parquet::parquet::write::compress(p, Vec::new(), compression).unwrap()
                            }
                        })
                        .collect();
                    assert!(pages.len() > 1, "several pages per column");
                    columns.push(Ok(DynStreamingIterator::new(PageList::new(pages))));
                }
                let mut bytes = Vec::new();
                let mut w =
                    FileWriter::new_with_parquet_schema(&mut bytes, schema.clone(), parquet_schema.clone(), options);
                w.write(n as u64, DynIter::new(columns.into_iter())).unwrap();
                w.end(None).unwrap();
                bytes
            };
            assert_eq!(file(true), file(false), "zstd level {level}");
        }
    }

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
        assert_eq!(back.column("b").unwrap().dtype(), &DataType::String);
        // Arrow readers get a plain `string` column and the metadata in the schema too.
        let stored = stored_arrow_schema(&path).unwrap().expect("an ARROW:schema entry");
        let types: Vec<_> = stored.schema.iter_values().map(|f| f.dtype.clone()).collect();
        assert_eq!(types, [ArrowDataType::Float64, ArrowDataType::Utf8]);
        assert_eq!(stored.metadata.get("k").map(String::as_str), Some("v"));
        assert!(key_value_metadata(&path).unwrap().contains(&("k".into(), "v".into())));
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}
