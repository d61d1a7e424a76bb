//! Tables of a monte-carlo study: `samples.parquet` (one row per design × occupant, streamed in
//! row groups, one per block) and `designs.parquet` (one row per design: robust statistics of every
//! objective).

use super::evaluate::provenance;
use super::parquet::{OutputError, ThriftFileMetadata, write_parquet_atomic};
use crate::study::Study;
use crate::study::design::{Design, DesignVariable};
use crate::study::montecarlo::{DesignSummary, MonteCarloResult, MonteCarloSpec, SampleRow};
use crate::study::objectives::{Measured, Objective, Objectives, Statistic};
use polars::prelude::*;
use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The samples table of one block (see the README for the columns).
pub fn samples_frame(
    design: &Design,
    rows: &[SampleRow],
    branches: usize,
    measured: Measured,
) -> PolarsResult<DataFrame> {
    let n = rows.len();
    let col =
        |name: &str, f: &dyn Fn(&SampleRow) -> f64| Column::new(name.into(), rows.iter().map(f).collect::<Vec<_>>());
    let mut cols = vec![
        Column::new("design_id".into(), rows.iter().map(|r| r.design_id).collect::<Vec<_>>()),
        Column::new("sample_id".into(), rows.iter().map(|r| r.sample_id).collect::<Vec<_>>()),
    ];
    for variable in DesignVariable::columns(design.suspension_stiffness_n_per_m.is_some()) {
        cols.push(Column::new(
            variable.column().into(),
            vec![design.column_value(variable); n],
        ));
    }
    if let Some(foam) = &design.foam {
        cols.push(Column::new("foam".into(), vec![foam.name.clone(); n]));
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
    for objective in Objective::measured_in(measured) {
        if objective == Objective::StaticDeflection {
            continue; // written once, below, beside the operating point
        }
        cols.push(col(objective.column(), &|r| r.objectives.get(objective)));
    }
    if measured.exposure && !measured.time_domain {
        // No record, no VDV: null, and the file's metadata says why (exposure_metadata).
        cols.push(Column::new(Objective::DailyVdv.column().into(), vec![None::<f64>; n]));
    }
    cols.push(col(Objective::StaticDeflection.column(), &|r| {
        r.objectives.static_deflection_m
    }));
    cols.push(Column::new(
        "status".into(),
        rows.iter().map(|r| r.status.as_str()).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "reason".into(),
        rows.iter().map(|r| r.reason.clone()).collect::<Vec<Option<String>>>(),
    ));
    cols.push(Column::new(
        "reason_code".into(),
        rows.iter()
            .map(|r| r.reason_code.column_text())
            .collect::<Vec<Option<String>>>(),
    ));
    cols.push(Column::new(
        "clamped".into(),
        rows.iter().map(|r| r.clamped).collect::<Vec<bool>>(),
    ));
    cols.push(Column::new(
        "extrapolated".into(),
        rows.iter().map(|r| r.extrapolated).collect::<Vec<bool>>(),
    ));
    cols.push(col("table_distance", &|r| r.table_distance));
    DataFrame::new(n, cols)
}

/// The designs table: one row per design.
pub fn designs_frame(
    result: &MonteCarloResult,
    measured: Measured,
    setup: &crate::study::sample::PopulationSetup,
) -> PolarsResult<DataFrame> {
    let d = &result.designs;
    let n = d.len();
    let mut cols = vec![
        Column::new("design_id".into(), d.iter().map(|s| s.design.id).collect::<Vec<_>>()),
        Column::new(
            "design".into(),
            d.iter().map(|s| s.design.name.clone()).collect::<Vec<_>>(),
        ),
    ];
    for variable in DesignVariable::columns(d.iter().any(|s| s.design.suspension_stiffness_n_per_m.is_some())) {
        cols.push(Column::new(
            variable.column().into(),
            d.iter().map(|s| s.design.column_value(variable)).collect::<Vec<_>>(),
        ));
    }
    if d.iter().all(|s| s.design.foam.is_some()) {
        cols.push(Column::new(
            "foam".into(),
            d.iter()
                .map(|s| s.design.foam.as_ref().map(|f| f.name.clone()))
                .collect::<Vec<_>>(),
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
    cols.push(Column::new(
        "clamped".into(),
        d.iter().map(|s| s.clamped).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "clamped_share".into(),
        d.iter().map(DesignSummary::clamped_share).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "extrapolated".into(),
        d.iter().map(|s| s.extrapolated).collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "extrapolated_share".into(),
        d.iter().map(DesignSummary::extrapolated_share).collect::<Vec<_>>(),
    ));
    for objective in Objective::measured_in(measured) {
        for statistic in Statistic::DESIGN_COLUMNS {
            cols.push(Column::new(
                format!("{}_{statistic}", objective.column()).into(),
                d.iter().map(|s| statistic.of(&s.stats[objective])).collect::<Vec<_>>(),
            ));
        }
    }
    cols.push(Column::new(
        "top_reason".into(),
        d.iter()
            .map(|s| s.top_reason.as_ref().map(|(r, c)| format!("{r} ({c} samples)")))
            .collect::<Vec<Option<String>>>(),
    ));
    if measured.exposure {
        cols.extend(exposure_share_columns(d.iter()));
    }
    if setup.has_design_limits() {
        // The study's per-design limits (share limits, [[constraints.bound]]) each design breaks.
        cols.push(Column::new(
            "design_limits_broken".into(),
            d.iter()
                .map(|s| {
                    let broken = setup.design_limits_broken(s);
                    (!broken.is_empty()).then(|| broken.join("; "))
                })
                .collect::<Vec<Option<String>>>(),
        ));
    }
    DataFrame::new(n, cols)
}

/// Per design, the shares of its occupants above the Directive 2002/44/EC values
/// ([`crate::study::exposure::SHARE_COLUMNS`]): null where no sample of the design has the quantity
/// (no daily VDV without a `[signal]`, no A(8) when every sample failed).
pub fn exposure_share_columns<'a>(summaries: impl Iterator<Item = &'a DesignSummary> + Clone) -> Vec<Column> {
    use crate::study::exposure::SHARE_COLUMNS;
    SHARE_COLUMNS
        .iter()
        .enumerate()
        .map(|(k, name)| {
            Column::new(
                (*name).into(),
                summaries
                    .clone()
                    .map(|s| Some(s.exposure_shares()[k]).filter(|v| v.is_finite()))
                    .collect::<Vec<Option<f64>>>(),
            )
        })
        .collect()
}

/// Provenance of a monte-carlo study: the evaluate provenance plus the seed.
pub fn metadata(study: &Study) -> Vec<(String, String)> {
    let mut m = provenance(study);
    m.push(("seatopt.seed".into(), study.seed.to_string()));
    m.extend(exposure_metadata(study));
    m
}

/// With `[exposure]`: `seatopt.exposure` (the day's tasks and hours) and, where the study cannot
/// give a daily VDV (no `[signal]`), `seatopt.exposure_note` saying so. Nothing without it.
pub fn exposure_metadata(study: &Study) -> Vec<(String, String)> {
    let Some(e) = &study.exposure else {
        return Vec::new();
    };
    let mut m = vec![("seatopt.exposure".into(), crate::study::exposure::describe_day(e))];
    if !Measured::of(study).time_domain {
        m.push((
            "seatopt.exposure_note".into(),
            crate::study::exposure::NO_VDV_NOTE.into(),
        ));
    }
    m
}

/// Write `designs.parquet`.
pub fn write_designs(
    study: &Study,
    setup: &crate::study::sample::PopulationSetup,
    result: &MonteCarloResult,
    dir: &Path,
) -> Result<PathBuf, OutputError> {
    let path = dir.join("designs.parquet");
    let mut df = designs_frame(result, Measured::of(study), setup).map_err(|e| OutputError::Table {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    write_parquet_atomic(&path, &mut df, &metadata(study))?;
    Ok(path)
}

/// A short human summary of each design (the best few when there are many).
pub fn summary_text(result: &MonteCarloResult, setup: &crate::study::sample::PopulationSetup) -> String {
    let mut s = String::new();
    let shown = 12;
    let first_foam = result.designs.first().and_then(|d| d.design.foam.as_ref());
    let foams_vary = result.designs.iter().any(|d| d.design.foam.as_ref() != first_foam);
    let _ = write!(
        s,
        "{:<12} {:>9} {:>9} {:>9} {:>8} {:>8}   {:>8} {:>8} {:>8}   {:>7} {:>7}",
        "design",
        "thick mm",
        "ρ kg/m³",
        "area m²",
        "plate kg",
        "feas %",
        "|M| p50 kg",
        "|M| p95 kg",
        "f p50 Hz",
        "SEAT p50",
        "SEAT p95"
    );
    let _ = writeln!(s, "{}", if foams_vary { "   foam" } else { "" });
    for d in result.designs.iter().take(shown) {
        let x = &d.design;
        let _ = write!(
            s,
            "{:<12} {:>9.1} {:>9.1} {:>9.4} {:>8.2} {:>8.1}   {:>8.2} {:>8.2} {:>8.3}   {:>7.3} {:>7.3}",
            x.name,
            x.thickness_m * 1e3,
            x.density_kg_per_m3,
            x.contact_area_m2,
            x.plate_mass_kg,
            100.0 * d.feasible_share(),
            d.stats[Objective::PeakApparentMass].quantile(0.5),
            d.stats[Objective::PeakApparentMass].quantile(0.95),
            d.stats[Objective::PeakFrequency].quantile(0.5),
            d.stats[Objective::SeatValue].quantile(0.5),
            d.stats[Objective::SeatValue].quantile(0.95),
        );
        let foam = x.foam.as_ref().filter(|_| foams_vary).map(|f| format!("   {}", f.name));
        let _ = writeln!(s, "{}", foam.unwrap_or_default());
        if let (Some(k), Some(c), Some(t)) = (
            x.suspension_stiffness_n_per_m,
            x.suspension_damping_n_s_per_m,
            x.suspension_travel_m,
        ) {
            let _ = writeln!(
                s,
                "{:<12} suspension k {k:.0} N/m, c {c:.0} N·s/m, travel {:.0} mm",
                "",
                t * 1e3
            );
        }
        if d.stats[Objective::EndStopImpacts].count() > 0 {
            let impacts = &d.stats[Objective::EndStopImpacts];
            let _ = writeln!(
                s,
                "{:<12} end-stop impacts p50 {:.0}, p95 {:.0}, max {:.0}; largest travel p95 {:.1} mm",
                "",
                impacts.quantile(0.5),
                impacts.quantile(0.95),
                impacts.max(),
                d.stats[Objective::MaxSuspensionTravel].quantile(0.95) * 1e3
            );
        }
        if d.stats[Objective::SeatVdv].count() > 0 {
            let q = |o: Objective, p: f64| d.stats[o].quantile(p);
            let _ = writeln!(
                s,
                "{:<12} in time: seat VDV p50 {:.3}, p95 {:.3} m/s^1.75; MTVV p95 {:.3} m/s²; crest factor p95 {:.2}; \
                 largest cushion strain p95 {:.3}; lift-off p95 {:.3} s; bottoming p95 {:.3} s",
                "",
                q(Objective::SeatVdv, 0.5),
                q(Objective::SeatVdv, 0.95),
                q(Objective::SeatMtvv, 0.95),
                q(Objective::SeatCrestFactor, 0.95),
                q(Objective::MaxCushionStrain, 0.95),
                q(Objective::LiftOff, 0.95),
                q(Objective::Bottoming, 0.95),
            );
        }
        if let Some((why, n)) = &d.top_reason {
            let _ = writeln!(s, "{:<12} most common problem: {why} ({n} samples)", "");
        }
        if let Some(line) = crate::study::exposure::design_line(d) {
            let _ = writeln!(s, "{:<12} {line}", "");
        }
        if d.clamped > 0 {
            let _ = writeln!(
                s,
                "{:<12} clamped to the foam table's edge: {} of {} samples ({:.1} %), whose foam constants are the edge's, not their operating point's",
                "",
                d.clamped,
                d.samples,
                100.0 * d.clamped_share()
            );
        }
        if d.extrapolated > 0 {
            let _ = writeln!(
                s,
                "{:<12} outside the foam table: {} of {} samples ({:.1} %), whose foam constants come from the continuation law, not measured rows",
                "",
                d.extrapolated,
                d.samples,
                100.0 * d.extrapolated_share()
            );
        }
        let broken = setup.design_limits_broken(d);
        if !broken.is_empty() {
            let _ = writeln!(s, "{:<12} breaks {}", "", broken.join(" and "));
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
    let clamped: u64 = result.designs.iter().map(|d| d.clamped).sum();
    let extrapolated: u64 = result.designs.iter().map(|d| d.extrapolated).sum();
    let _ = write!(
        s,
        "{total} samples: {feasible} feasible, {} infeasible, {failed} failed",
        total - feasible - failed
    );
    if clamped > 0 {
        let _ = write!(s, "; {clamped} clamped to the foam table's edge");
    }
    if extrapolated > 0 {
        let _ = write!(
            s,
            "; {extrapolated} outside the foam table ({:.1} %, constants continued)",
            100.0 * extrapolated as f64 / total.max(1) as f64
        );
    }
    let _ = writeln!(s);
    s
}

/// Compression of `samples.parquet`'s compressed columns: zstd at level 1, which on these tables
/// compresses as well as the default level 3 at less cost (zstd prepares smaller tables for every
/// page).
pub fn samples_compression() -> polars_parquet::write::CompressionOptions {
    polars_parquet::write::CompressionOptions::Zstd(Some(
        polars_parquet::write::ZstdLevel::try_new(1).expect("zstd has a level 1"),
    ))
}

/// One block of samples encoded as a Parquet file in memory, with its footer (a part of
/// samples.parquet, [`SamplesFile::append`]), on the calling thread.
pub fn encode_part(
    design: &Design,
    rows: &[SampleRow],
    branches: usize,
    measured: Measured,
    meta: &[(String, String)],
) -> PolarsResult<EncodedPart> {
    let df = samples_frame(design, rows, branches, measured)?;
    let (bytes, footer) = super::parquet::encode_parquet_with_footer(&df, meta, samples_compression(), true)?;
    Ok(EncodedPart { bytes, footer })
}

/// A block's samples as a complete Parquet file, and that file's footer.
pub struct EncodedPart {
    pub bytes: Vec<u8>,
    pub footer: ThriftFileMetadata,
}

/// samples.parquet, written part by part: each part (a block's Parquet file, [`encode_part`]) is
/// appended whole, unchanged, and the file's own footer, written by [`SamplesFile::finish`], lists
/// the row groups of every part with their offsets moved to where the part sits in the file.
///
/// ```text
///     PAR1 | groups₁ | footer₁ | PAR1 | groups₂ | footer₂ | … | PAR1 | footer (all groups) | len | PAR1
///     └──────── part 1 ───────┘└──────── part 2 ───────┘
/// ```
///
/// A reader starts from the last footer and follows its offsets; the parts' own footers and magic
/// numbers are bytes it never visits (about 1 % of the file). What they buy: the file up to the end
/// of any part is, read from that part's start, a complete Parquet file, so a run that was stopped
/// (Ctrl-C, kill -9) resumes from the file itself ([`SamplesFile::resume`] reads back the parts'
/// footers), and every sample is written to disk once.
///
/// While the run goes the file is `.NAME.partial` beside `path`; [`SamplesFile::finish`] renames it
/// into place. It is kept when the run stops (it is what `--resume` continues) and started afresh by
/// a run that does not resume.
pub struct SamplesFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<File>,
    /// Bytes of the parts appended so far.
    len: u64,
    /// The first part's footer, with the row groups of every part appended so far (their offsets
    /// counted from the start of the file): schema, key-value metadata and writer are the first
    /// part's.
    footer: Option<ThriftFileMetadata>,
    /// Whether parts were appended since the last [`SamplesFile::sync`].
    unsynced: bool,
}

impl SamplesFile {
    /// Start `path` afresh (its folder is created; a `.partial` left by an earlier run is replaced
    /// when the first part is appended).
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
        // A fixed name, not a per-process one: it is what a resumed run continues.
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Self {
            path: path.to_owned(),
            tmp: path.with_file_name(format!(".{name}.partial")),
            file: None,
            len: 0,
            footer: None,
            unsynced: false,
        })
    }

    /// Continue the `.partial` of `path` after the parts of `part_bytes` (the sizes a checkpoint
    /// recorded, in order): anything after them (a part appended after the checkpoint) is cut off,
    /// and the parts' row groups are read back from their own footers. When there is no `.partial`
    /// but `path` exists (the run was killed just after finishing it), `path` is taken back.
    pub fn resume(path: &Path, part_bytes: &[u64]) -> Result<Self, OutputError> {
        use std::io::{Read as _, Seek as _, SeekFrom};
        let mut s = Self::create(path)?;
        if part_bytes.is_empty() {
            return Ok(s);
        }
        let tmp = s.tmp.clone();
        // A run killed after its file was renamed into place, before its checkpoint was removed:
        // the finished file holds the same parts, followed by its footer.
        if !tmp.exists() && path.exists() {
            std::fs::rename(path, &tmp).map_err(|e| OutputError::io(path, e))?;
        }
        let bad = |reason: String| OutputError::io(&tmp, format!("{reason} (cannot resume from it)"));
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&tmp)
            .map_err(|e| bad(e.to_string()))?;
        let total: u64 = part_bytes.iter().sum();
        let found = file.metadata().map_err(|e| bad(e.to_string()))?.len();
        if found < total {
            return Err(bad(format!(
                "{found} bytes, but the checkpoint names {} parts of {total} bytes",
                part_bytes.len()
            )));
        }
        let mut start = 0;
        for (k, &size) in part_bytes.iter().enumerate() {
            // A part ends with its footer's length and the magic number.
            let mut tail = [0u8; 8];
            file.seek(SeekFrom::Start(start + size - 8))
                .and_then(|_| file.read_exact(&mut tail))
                .map_err(|e| bad(e.to_string()))?;
            let footer_len = u32::from_le_bytes(tail[..4].try_into().expect("4 bytes")) as u64;
            if &tail[4..] != b"PAR1" || footer_len + 12 > size {
                return Err(bad(format!(
                    "part {k} (at byte {start}) does not end in a Parquet footer"
                )));
            }
            let mut bytes = vec![0u8; footer_len as usize];
            file.seek(SeekFrom::Start(start + size - 8 - footer_len))
                .and_then(|_| file.read_exact(&mut bytes))
                .map_err(|e| bad(e.to_string()))?;
            let footer = read_footer(&bytes).map_err(|e| bad(format!("part {k} (at byte {start}): {e}")))?;
            s.add_part(start, footer);
            start += size;
        }
        // Only now that every named part checked out: drop what came after them.
        file.set_len(total).map_err(|e| bad(e.to_string()))?;
        file.seek(SeekFrom::Start(total)).map_err(|e| bad(e.to_string()))?;
        s.file = Some(file);
        s.len = total;
        Ok(s)
    }

    /// Append one part (its bytes are written as they are).
    pub fn append(&mut self, part: EncodedPart) -> Result<(), OutputError> {
        use std::io::Write as _;
        if let Some(first) = &self.footer
            && (first.schema != part.footer.schema || first.version != part.footer.version)
        {
            return Err(OutputError::io(
                &self.tmp,
                "a part's schema differs from the first part's",
            ));
        }
        let file = match &mut self.file {
            Some(f) => f,
            None => self
                .file
                .insert(File::create(&self.tmp).map_err(|e| OutputError::io(&self.tmp, e))?),
        };
        file.write_all(&part.bytes).map_err(|e| OutputError::io(&self.tmp, e))?;
        self.add_part(self.len, part.footer);
        self.len += part.bytes.len() as u64;
        self.unsynced = true;
        Ok(())
    }

    /// The row groups of a part that starts at byte `start`, added to the file's footer.
    fn add_part(&mut self, start: u64, mut part: ThriftFileMetadata) {
        let shift = start as i64;
        for group in &mut part.row_groups {
            group.file_offset = group.file_offset.map(|o| o + shift);
            for column in &mut group.columns {
                column.file_offset += shift;
                column.offset_index_offset = column.offset_index_offset.map(|o| o + shift);
                column.column_index_offset = column.column_index_offset.map(|o| o + shift);
                if let Some(meta) = &mut column.meta_data {
                    meta.data_page_offset += shift;
                    meta.index_page_offset = meta.index_page_offset.map(|o| o + shift);
                    meta.dictionary_page_offset = meta.dictionary_page_offset.map(|o| o + shift);
                    meta.bloom_filter_offset = meta.bloom_filter_offset.map(|o| o + shift);
                }
            }
        }
        match &mut self.footer {
            None => self.footer = Some(part),
            Some(footer) => {
                footer.num_rows += part.num_rows;
                footer.row_groups.append(&mut part.row_groups);
            }
        }
    }

    /// Flush what is appended to disk (before a checkpoint names it).
    pub fn sync(&mut self) -> Result<(), OutputError> {
        if self.unsynced
            && let Some(file) = &self.file
        {
            file.sync_data().map_err(|e| OutputError::io(&self.tmp, e))?;
        }
        self.unsynced = false;
        Ok(())
    }

    /// Write the footer of every part's row groups, flush to disk and rename the file into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        use std::io::Write as _;
        let (Some(mut footer), Some(file)) = (self.footer.take(), self.file.take()) else {
            return Err(OutputError::io(&self.path, "no samples were written"));
        };
        for (ordinal, group) in footer.row_groups.iter_mut().enumerate() {
            group.ordinal = i16::try_from(ordinal).ok();
        }
        let mut out = std::io::BufWriter::new(file);
        // write_metadata_sidecar writes a magic number, the footer, its length and the magic number:
        // the first magic number is one more unvisited word.
        polars_parquet::parquet::write::write_metadata_sidecar(&mut out, &footer)
            .map_err(|e| OutputError::io(&self.tmp, e))?;
        out.flush().map_err(|e| OutputError::io(&self.tmp, e))?;
        let file = out.into_inner().map_err(|e| OutputError::io(&self.tmp, e.error()))?;
        file.sync_all().map_err(|e| OutputError::io(&self.tmp, e))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::io(&self.path, e))
    }
}

/// A Parquet footer (Thrift compact FileMetaData) from its bytes.
fn read_footer(bytes: &[u8]) -> Result<ThriftFileMetadata, String> {
    use polars_parquet_format::thrift::protocol::TCompactInputProtocol;
    let mut protocol = TCompactInputProtocol::new(bytes, bytes.len() * 4 + 1024);
    ThriftFileMetadata::read_from_in_protocol(&mut protocol).map_err(|e| e.to_string())
}

/// Recompute the statistics of every design from samples tables read in order (what
/// `seatopt merge` does with the parts of a sharded run): the same values, pushed in the same
/// order, as the single-process run.
pub fn summaries_from_samples(
    spec: &MonteCarloSpec,
    measured: Measured,
    parts: &[PathBuf],
) -> Result<MonteCarloResult, OutputError> {
    use crate::study::montecarlo::Status;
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
        // Parts written before these columns existed have neither: no codes, nothing clamped.
        let reason_code = df.column("reason_code").ok().and_then(|c| c.str().ok().cloned());
        let clamped = df.column("clamped").ok().and_then(|c| c.bool().ok().cloned());
        let extrapolated = df.column("extrapolated").ok().and_then(|c| c.bool().ok().cloned());
        // Columns of objectives the study does not measure (time domain without a [signal],
        // exposure without [exposure]) are not in the file: NaN.
        let objectives: Vec<Float64Chunked> = Objective::ALL
            .iter()
            .map(|o| {
                if measured.has(*o) {
                    df.column(o.column()).and_then(|c| c.f64().cloned())
                } else {
                    Ok(Float64Chunked::full(o.column().into(), f64::NAN, df.height()))
                }
            })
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
                objectives: Objectives::from_array(std::array::from_fn(|j| objectives[j].get(i).unwrap_or(f64::NAN))),
                status: st,
                reason: reason.get(i).map(str::to_owned),
                reason_code: reason_code
                    .as_ref()
                    .and_then(|c| c.get(i))
                    .map(crate::study::sample::Reasons::parse)
                    .unwrap_or_default(),
                clamped: clamped.as_ref().and_then(|c| c.get(i)).unwrap_or(false),
                extrapolated: extrapolated.as_ref().and_then(|c| c.get(i)).unwrap_or(false),
                table_distance: f64::NAN,
            };
            crate::study::montecarlo::accumulate(summary, std::slice::from_ref(&row), &mut reasons[d]);
        }
    }
    Ok(MonteCarloResult { designs: summaries })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::parquet::encode_parquet_with_footer;

    /// A part of `rows` rows starting at sample `first` (a float, an integer and a string column).
    fn part(first: u32, rows: u32) -> (DataFrame, EncodedPart) {
        let ids: Vec<u32> = (first..first + rows).collect();
        let df = df!(
            "sample_id" => &ids,
            "value" => ids.iter().map(|&i| (i as f64).sqrt()).collect::<Vec<_>>(),
            "status" => ids.iter().map(|&i| if i % 3 == 0 { "ok" } else { "infeasible" }).collect::<Vec<_>>(),
        )
        .unwrap();
        let meta = [("seatopt.seed".to_owned(), "7".to_owned())];
        let (bytes, footer) = encode_parquet_with_footer(&df, &meta, samples_compression(), true).unwrap();
        (df, EncodedPart { bytes, footer })
    }

    fn read(path: &Path) -> DataFrame {
        ParquetReader::new(File::open(path).unwrap()).finish().unwrap()
    }

    #[test]
    fn parts_appended_read_as_one_table_with_the_first_parts_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("samples.parquet");
        let mut file = SamplesFile::create(&path).unwrap();
        let mut expected: Option<DataFrame> = None;
        for (first, rows) in [(0, 5), (5, 700), (705, 1)] {
            let (df, p) = part(first, rows);
            file.append(p).unwrap();
            match &mut expected {
                None => expected = Some(df),
                Some(e) => {
                    e.vstack_mut(&df).unwrap();
                }
            }
        }
        file.finish().unwrap();
        assert!(!dir.path().join(".samples.parquet.partial").exists());
        assert!(read(&path).equals_missing(&expected.unwrap()));
        let mut reader = ParquetReader::new(File::open(&path).unwrap());
        let kv = reader.get_metadata().unwrap().key_value_metadata().clone().unwrap();
        assert!(
            kv.iter()
                .any(|k| k.key == "seatopt.seed" && k.value.as_deref() == Some("7"))
        );
        assert_eq!(reader.get_metadata().unwrap().row_groups.len(), 3);
    }

    #[test]
    fn a_resumed_file_is_byte_identical_to_one_written_straight() {
        let dir = tempfile::tempdir().unwrap();
        let parts: Vec<EncodedPart> = [(0, 40), (40, 40), (80, 13)].map(|(f, r)| part(f, r).1).into();
        let straight = dir.path().join("straight.parquet");
        let mut file = SamplesFile::create(&straight).unwrap();
        for (_, p) in [(0, 40), (40, 40), (80, 13)].map(|(f, r)| part(f, r)) {
            file.append(p).unwrap();
        }
        file.finish().unwrap();
        // Two parts in and checkpointed, half of the third written when the run is killed.
        let path = dir.path().join("samples.parquet");
        let mut file = SamplesFile::create(&path).unwrap();
        let mut sizes = Vec::new();
        let mut parts = parts.into_iter();
        for p in parts.by_ref().take(2) {
            sizes.push(p.bytes.len() as u64);
            file.append(p).unwrap();
        }
        file.sync().unwrap();
        let third = parts.next().unwrap();
        {
            use std::io::Write as _;
            let mut f = std::fs::OpenOptions::new()
                .append(true)
                .open(dir.path().join(".samples.parquet.partial"))
                .unwrap();
            f.write_all(&third.bytes[..third.bytes.len() / 2]).unwrap();
        }
        drop(file);
        let mut file = SamplesFile::resume(&path, &sizes).unwrap();
        let partial = dir.path().join(".samples.parquet.partial");
        // The half-written third part is cut off.
        assert_eq!(std::fs::metadata(&partial).unwrap().len(), sizes.iter().sum::<u64>());
        file.append(third).unwrap();
        file.finish().unwrap();
        assert_eq!(std::fs::read(&straight).unwrap(), std::fs::read(&path).unwrap());
        // Killed after the finished file was renamed into place, before the checkpoint went: the
        // resume takes the finished file back.
        let mut file = SamplesFile::resume(&path, &sizes).unwrap();
        assert!(!path.exists());
        file.append(part(80, 13).1).unwrap();
        file.finish().unwrap();
        assert_eq!(std::fs::read(&straight).unwrap(), std::fs::read(&path).unwrap());
    }

    #[test]
    fn resuming_past_what_the_file_holds_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("samples.parquet");
        let mut file = SamplesFile::create(&path).unwrap();
        let p = part(0, 10).1;
        let size = p.bytes.len() as u64;
        file.append(p).unwrap();
        file.sync().unwrap();
        drop(file);
        let err = SamplesFile::resume(&path, &[size, 100]).err().unwrap().to_string();
        assert!(
            err.contains(".samples.parquet.partial") && err.contains("cannot resume"),
            "{err}"
        );
        // A size that does not end on a part's footer.
        let err = SamplesFile::resume(&path, &[size - 1]).err().unwrap().to_string();
        assert!(err.contains("does not end in a Parquet footer"), "{err}");
    }
}
