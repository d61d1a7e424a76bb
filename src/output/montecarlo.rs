//! Tables of a monte-carlo study: `samples.parquet` (one row per design × occupant, streamed in
//! row groups, one per block) and `designs.parquet` (one row per design: robust statistics of every
//! objective).

use super::evaluate::provenance;
use super::parquet::{OutputError, temporary_path, write_parquet_atomic};
use crate::study::Study;
use crate::study::design::Design;
use crate::study::design::VARIABLES;
use crate::study::montecarlo::{DesignSummary, MonteCarloResult, OBJECTIVES, SampleRow, SampleSink};
use polars::prelude::*;
use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Percentiles reported per objective in `designs.parquet`.
pub const PERCENTILES: [(&str, f64); 3] = [("p5", 0.05), ("p50", 0.50), ("p95", 0.95)];

/// The samples table of one block (see the README for the columns).
pub fn samples_frame(design: &Design, rows: &[SampleRow], branches: usize) -> PolarsResult<DataFrame> {
    let n = rows.len();
    let col =
        |name: &str, f: &dyn Fn(&SampleRow) -> f64| Column::new(name.into(), rows.iter().map(f).collect::<Vec<_>>());
    let mut cols = vec![
        Column::new("design_id".into(), rows.iter().map(|r| r.design_id).collect::<Vec<_>>()),
        Column::new("sample_id".into(), rows.iter().map(|r| r.sample_id).collect::<Vec<_>>()),
    ];
    let values = design.values();
    for (j, name) in VARIABLES.iter().enumerate() {
        cols.push(Column::new((*name).into(), vec![values[j]; n]));
    }
    cols.push(col("body_mass_kg", &|r| r.occupant.body_mass_kg));
    cols.push(col("seat_load_fraction", &|r| r.occupant.seat_load_fraction));
    cols.push(col("seated_mass_kg", &|r| r.occupant.seated_mass_kg()));
    cols.push(col("frame_mass_kg", &|r| r.occupant.frame_mass_kg()));
    for p in 0..branches {
        let b = p + 1;
        cols.push(col(&format!("branch{b}_mass_fraction"), &|r| r.occupant.branches[p].0));
        cols.push(col(&format!("branch{b}_mass_kg"), &|r| {
            r.occupant.branches[p].0 * r.occupant.seated_mass_kg()
        }));
        cols.push(col(&format!("branch{b}_frequency_hz"), &|r| {
            r.occupant.branches[p].1 * r.frequency_factor
        }));
        cols.push(col(&format!("branch{b}_damping_ratio"), &|r| r.occupant.branches[p].2));
    }
    cols.push(col("frequency_factor", &|r| r.frequency_factor));
    cols.push(col("seat_stress_pa", &|r| r.operating_point.seat_stress_pa));
    cols.push(col("pre_strain", &|r| r.operating_point.pre_strain));
    cols.push(col("strain_amplitude", &|r| r.operating_point.strain_amplitude));
    cols.push(Column::new(
        "amplitude_iterations".into(),
        rows.iter()
            .map(|r| r.operating_point.amplitude_iterations)
            .collect::<Vec<_>>(),
    ));
    cols.push(col("k_pa", &|r| r.operating_point.k_pa));
    cols.push(col("alpha", &|r| r.operating_point.alpha));
    cols.push(col("b_s_alpha", &|r| r.operating_point.b_s_alpha));
    cols.push(col("c1_pa", &|r| r.operating_point.c1_pa));
    cols.push(col("c2_pa_s_alpha", &|r| r.operating_point.c2_pa_s_alpha));
    for (j, name) in OBJECTIVES.iter().enumerate() {
        if *name == "static_deflection_m" {
            continue; // written once, below, beside the operating point
        }
        cols.push(col(name, &|r| r.objectives[j]));
    }
    cols.push(col("static_deflection_m", &|r| r.objectives[6]));
    cols.push(Column::new(
        "status".into(),
        rows.iter().map(|r| r.status.as_str()).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "reason".into(),
        rows.iter().map(|r| r.reason.clone()).collect::<Vec<Option<String>>>(),
    ));
    DataFrame::new(n, cols)
}

/// Streams blocks into `samples.parquet` (temporary file until [`ParquetSamples::finish`]).
pub struct ParquetSamples {
    path: PathBuf,
    tmp: PathBuf,
    branches: usize,
    writer: Option<polars::io::parquet::write::BatchedWriter<File>>,
    metadata: Vec<(String, String)>,
}

impl ParquetSamples {
    pub fn new(path: &Path, branches: usize, metadata: Vec<(String, String)>) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
        Ok(Self {
            path: path.to_owned(),
            tmp: temporary_path(path),
            branches,
            writer: None,
            metadata,
        })
    }

    /// Close the file and move it into place.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        match self.writer.take() {
            Some(w) => {
                w.finish().map_err(|e| OutputError::io(&self.path, e))?;
            }
            None => {
                // No rows at all: still write a valid, empty table.
                return Err(OutputError::io(&self.path, "no samples were evaluated"));
            }
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::io(&self.path, e))?;
        Ok(self.path.clone())
    }
}

impl Drop for ParquetSamples {
    fn drop(&mut self) {
        // An unfinished file never takes the final name.
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl SampleSink for ParquetSamples {
    fn block(&mut self, design: &Design, rows: &[SampleRow]) -> Result<(), String> {
        let df = samples_frame(design, rows, self.branches).map_err(|e| e.to_string())?;
        if self.writer.is_none() {
            let file = File::create(&self.tmp).map_err(|e| format!("{}: {e}", self.tmp.display()))?;
            let kv = KeyValueMetadata::from_static(self.metadata.clone());
            let w = ParquetWriter::new(file)
                .with_compression(ParquetCompression::Zstd(None))
                .with_key_value_metadata(Some(kv))
                .batched(df.schema())
                .map_err(|e| e.to_string())?;
            self.writer = Some(w);
        }
        self.writer
            .as_mut()
            .expect("created above")
            .write_batch(&df)
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}

/// The designs table: one row per design.
pub fn designs_frame(result: &MonteCarloResult) -> PolarsResult<DataFrame> {
    let d = &result.designs;
    let n = d.len();
    let mut cols = vec![
        Column::new("design_id".into(), d.iter().map(|s| s.design.id).collect::<Vec<_>>()),
        Column::new(
            "design".into(),
            d.iter().map(|s| s.design.name.clone()).collect::<Vec<_>>(),
        ),
    ];
    for (j, name) in VARIABLES.iter().enumerate() {
        cols.push(Column::new(
            (*name).into(),
            d.iter().map(|s| s.design.values()[j]).collect::<Vec<_>>(),
        ));
    }
    cols.push(Column::new(
        "samples".into(),
        d.iter().map(|s| s.samples).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "feasible".into(),
        d.iter().map(|s| s.feasible).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "failed".into(),
        d.iter().map(|s| s.failed).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "feasible_share".into(),
        d.iter().map(DesignSummary::feasible_share).collect::<Vec<_>>(),
    ));
    for (j, name) in OBJECTIVES.iter().enumerate() {
        let stat = |f: &dyn Fn(&crate::study::stats::ObjectiveStats) -> f64| -> Vec<f64> {
            d.iter().map(|s| f(&s.stats[j])).collect()
        };
        cols.push(Column::new(format!("{name}_mean").into(), stat(&|s| s.mean())));
        cols.push(Column::new(format!("{name}_sd").into(), stat(&|s| s.sd())));
        for (label, p) in PERCENTILES {
            cols.push(Column::new(format!("{name}_{label}").into(), stat(&|s| s.quantile(p))));
        }
        cols.push(Column::new(format!("{name}_max").into(), stat(&|s| s.max())));
    }
    cols.push(Column::new(
        "top_reason".into(),
        d.iter()
            .map(|s| s.top_reason.as_ref().map(|(r, c)| format!("{r} ({c} samples)")))
            .collect::<Vec<Option<String>>>(),
    ));
    DataFrame::new(n, cols)
}

/// Provenance of a monte-carlo study: the evaluate provenance plus the seed.
pub fn metadata(study: &Study) -> Vec<(String, String)> {
    let mut m = provenance(study);
    m.push(("seatopt.seed".into(), study.seed.to_string()));
    m
}

/// Write `designs.parquet`.
pub fn write_designs(study: &Study, result: &MonteCarloResult, dir: &Path) -> Result<PathBuf, OutputError> {
    let path = dir.join("designs.parquet");
    let mut df = designs_frame(result).map_err(|e| OutputError::Table {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    write_parquet_atomic(&path, &mut df, &metadata(study))?;
    Ok(path)
}

/// A short human summary of each design (the best few when there are many).
pub fn summary_text(result: &MonteCarloResult) -> String {
    let mut s = String::new();
    let shown = 12;
    let _ = writeln!(
        s,
        "{:<12} {:>9} {:>9} {:>9} {:>8} {:>8}   {:>8} {:>8} {:>8}   {:>7} {:>7}",
        "design",
        "thick mm",
        "rho",
        "area m2",
        "plate kg",
        "feas %",
        "|M| p50",
        "|M| p95",
        "f p50",
        "SEAT p50",
        "SEAT p95"
    );
    for d in result.designs.iter().take(shown) {
        let x = &d.design;
        let _ = writeln!(
            s,
            "{:<12} {:>9.1} {:>9.1} {:>9.4} {:>8.2} {:>8.1}   {:>8.2} {:>8.2} {:>8.3}   {:>7.3} {:>7.3}",
            x.name,
            x.thickness_m * 1e3,
            x.density_kg_per_m3,
            x.contact_area_m2,
            x.plate_mass_kg,
            100.0 * d.feasible_share(),
            d.stats[0].quantile(0.5),
            d.stats[0].quantile(0.95),
            d.stats[1].quantile(0.5),
            d.stats[5].quantile(0.5),
            d.stats[5].quantile(0.95),
        );
        if let Some((why, n)) = &d.top_reason {
            let _ = writeln!(s, "{:<12} most common problem: {why} ({n} samples)", "");
        }
    }
    if result.designs.len() > shown {
        let _ = writeln!(
            s,
            "... {} more designs in designs.parquet",
            result.designs.len() - shown
        );
    }
    let total: u64 = result.designs.iter().map(|d| d.samples).sum();
    let failed: u64 = result.designs.iter().map(|d| d.failed).sum();
    let feasible: u64 = result.designs.iter().map(|d| d.feasible).sum();
    let _ = writeln!(
        s,
        "{total} samples: {feasible} feasible, {} infeasible, {failed} failed",
        total - feasible - failed
    );
    s
}

/// Compression of `samples.parquet`: zstd at level 1, which on these tables compresses as well as
/// the default level 3 at less cost (zstd prepares smaller tables for every page). Part files are
/// written with it too, so that joining them copies their compressed pages unchanged
/// ([`SamplesAppender`]).
pub fn samples_compression() -> polars_parquet::write::CompressionOptions {
    polars_parquet::write::CompressionOptions::Zstd(Some(
        polars_parquet::write::ZstdLevel::try_new(1).expect("zstd has a level 1"),
    ))
}

/// One block of samples encoded as a Parquet file in memory (a part file's content), on the
/// calling thread.
pub fn encode_part(
    design: &Design,
    rows: &[SampleRow],
    branches: usize,
    meta: &[(String, String)],
) -> Result<Vec<u8>, String> {
    let df = samples_frame(design, rows, branches).map_err(|e| format!("building the samples table: {e}"))?;
    super::parquet::encode_parquet(&df, meta, samples_compression(), true)
        .map_err(|e| format!("encoding the samples: {e}"))
}

/// A Parquet file assembled from Parquet files with the same schema, appended one at a time:
/// every row group of every input, in order, with its compressed pages copied byte for byte
/// (nothing is decoded or re-encoded), and the key-value metadata of the first input (which holds
/// the Arrow schema that polars and pyarrow read the column types from). It is written to a
/// hidden sibling of its path (`.NAME.partial`), renamed into place by
/// [`SamplesAppender::finish`], and removed if it is dropped unfinished. The Monte Carlo driver
/// appends each part as soon as it is stored, so samples.parquet is complete when the last block
/// is.
pub struct SamplesAppender {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<polars_parquet::parquet::write::FileWriter<std::io::BufWriter<File>>>,
    /// A second handle on the file, to flush what is written so far to disk after every append
    /// (so that [`SamplesAppender::finish`] has little left to wait for).
    file: Option<File>,
    key_value: Option<Vec<polars_parquet::parquet::metadata::KeyValue>>,
}

impl SamplesAppender {
    /// Start `path` (its folder is created).
    pub fn new(path: &Path) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
        // A fixed name, not a per-process one: a run killed outright leaves it behind, and the next
        // run (resumed or not) starts it afresh instead of leaving one more.
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Self {
            path: path.to_owned(),
            tmp: path.with_file_name(format!(".{name}.partial")),
            writer: None,
            file: None,
            key_value: None,
        })
    }

    /// Append the row groups of one Parquet file given as its bytes (`part` names it in errors).
    pub fn append(&mut self, part: &Path, bytes: Vec<u8>) -> Result<(), OutputError> {
        use polars_parquet::parquet::read::{get_page_iterator, read_metadata};
        use polars_parquet::parquet::write::{DynIter, DynStreamingIterator, FileWriter, Version, WriteOptions};
        use std::io::{BufWriter, Cursor};
        let buffer = polars_buffer::Buffer::from(bytes);
        let metadata = read_metadata(&mut Cursor::new(buffer.clone())).map_err(|e| OutputError::io(part, e))?;
        let writer = match &mut self.writer {
            Some(w) => {
                if w.schema().columns().len() != metadata.schema().columns().len()
                    || w.schema().fields() != metadata.schema().fields()
                {
                    return Err(OutputError::io(part, "its schema differs from the first part's"));
                }
                w
            }
            None => {
                self.key_value = metadata.key_value_metadata().clone();
                let out = File::create(&self.tmp).map_err(|e| OutputError::io(&self.tmp, e))?;
                self.file = Some(out.try_clone().map_err(|e| OutputError::io(&self.tmp, e))?);
                let options = WriteOptions {
                    write_statistics: true,
                    version: Version::V1,
                };
                self.writer.insert(FileWriter::new(
                    BufWriter::new(out),
                    metadata.schema().clone(),
                    options,
                    Some("seatopt (polars-parquet)".to_owned()),
                ))
            }
        };
        for group in &metadata.row_groups {
            let columns: Vec<_> = group
                .parquet_columns()
                .iter()
                .map(|column| {
                    get_page_iterator(column, Cursor::new(buffer.clone()), Vec::new(), usize::MAX).map(|pages| {
                        DynStreamingIterator::new(OwnedPages {
                            pages,
                            current: None,
                            flat: column.descriptor().descriptor.max_rep_level == 0,
                        })
                    })
                })
                .collect();
            writer
                .write(group.num_rows() as u64, DynIter::new(columns.into_iter()))
                .map_err(|e| OutputError::io(part, e))?;
        }
        if let Some(file) = &self.file {
            file.sync_data().map_err(|e| OutputError::io(&self.tmp, e))?;
        }
        Ok(())
    }

    /// Write the footer, flush to disk and rename the file into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        let Some(mut w) = self.writer.take() else {
            return Err(OutputError::io(&self.path, "no parts to concatenate"));
        };
        let result = (|| {
            w.end(self.key_value.take())
                .map_err(|e| OutputError::io(&self.path, e))?;
            let file = w
                .into_inner()
                .into_inner()
                .map_err(|e| OutputError::io(&self.tmp, e.error()))?;
            file.sync_all().map_err(|e| OutputError::io(&self.tmp, e))?;
            std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::io(&self.path, e))
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }
}

impl Drop for SamplesAppender {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The pages of one column chunk as the writer takes them (a fallible streaming iterator that
/// owns the page it lends).
struct OwnedPages {
    pages: polars_parquet::parquet::read::PageReader,
    current: Option<polars_parquet::parquet::page::CompressedPage>,
    /// No repetition levels: one value per row.
    flat: bool,
}

impl polars_parquet::parquet::FallibleStreamingIterator for OwnedPages {
    type Item = polars_parquet::parquet::page::CompressedPage;
    type Error = polars_parquet::parquet::error::ParquetError;

    fn advance(&mut self) -> Result<(), Self::Error> {
        use polars_parquet::parquet::page::CompressedPage;
        self.current = self.pages.next().transpose()?;
        // A page read back does not know its row count, which the writer records; in a flat
        // column (every samples column) each value is one row.
        if let Some(CompressedPage::Data(page)) = &mut self.current
            && page.num_rows.is_none()
        {
            if self.flat {
                page.num_rows = Some(page.num_values());
            } else {
                return Err(polars_parquet::parquet::error::ParquetError::FeatureNotSupported(
                    "copying the pages of a nested column".to_owned(),
                ));
            }
        }
        Ok(())
    }

    fn get(&self) -> Option<&Self::Item> {
        self.current.as_ref()
    }
}

/// Recompute the statistics of every design from samples tables read in order (what
/// `seatopt merge` does with the parts of a sharded run): the same values, pushed in the same
/// order, as the single-process run.
pub fn summaries_from_samples(study: &Study, parts: &[PathBuf]) -> Result<MonteCarloResult, OutputError> {
    use crate::study::montecarlo::Status;
    let spec = study.monte_carlo.as_ref().expect("a monte-carlo study");
    let mut summaries: Vec<DesignSummary> = spec.designs.iter().cloned().map(DesignSummary::new).collect();
    let mut reasons = vec![std::collections::BTreeMap::<String, u64>::new(); spec.designs.len()];
    for part in parts {
        let file = File::open(part).map_err(|e| OutputError::io(part, e))?;
        let df = ParquetReader::new(file)
            .finish()
            .map_err(|e| OutputError::io(part, e))?;
        let bad = |e: PolarsError| OutputError::Table {
            path: part.clone(),
            reason: e.to_string(),
        };
        let ids = df.column("design_id").map_err(bad)?.u64().map_err(bad)?.clone();
        let status = df.column("status").map_err(bad)?.str().map_err(bad)?.clone();
        let reason = df.column("reason").map_err(bad)?.str().map_err(bad)?.clone();
        let objectives: Vec<Float64Chunked> = OBJECTIVES
            .iter()
            .map(|o| df.column(o).and_then(|c| c.f64().cloned()))
            .collect::<PolarsResult<_>>()
            .map_err(bad)?;
        for i in 0..df.height() {
            let d = ids.get(i).unwrap_or(u64::MAX) as usize;
            let Some(summary) = summaries.get_mut(d) else {
                return Err(OutputError::Table {
                    path: part.clone(),
                    reason: format!("row {i}: design_id {d} is not a design of the study"),
                });
            };
            let st = match status.get(i) {
                Some("ok") => Status::Ok,
                Some("infeasible") => Status::Infeasible,
                _ => Status::Failed,
            };
            let row = SampleRow {
                design_id: d as u64,
                sample_id: 0,
                occupant: crate::study::population::OccupantSample {
                    body_mass_kg: f64::NAN,
                    seat_load_fraction: f64::NAN,
                    branches: Vec::new(),
                },
                frequency_factor: f64::NAN,
                operating_point: Default::default(),
                objectives: std::array::from_fn(|j| objectives[j].get(i).unwrap_or(f64::NAN)),
                status: st,
                reason: reason.get(i).map(str::to_owned),
            };
            crate::study::montecarlo::accumulate(summary, std::slice::from_ref(&row), &mut reasons[d]);
        }
    }
    Ok(MonteCarloResult { designs: summaries })
}
