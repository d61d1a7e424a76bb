//! `kind = "monte-carlo"`: every design × every occupant of the population, in parallel, with
//! robust statistics per design.
//!
//! A sample is evaluated as [`super::sample`] says. Work is split into [`Block`]s of `block_size`
//! samples, design after design; the executor ([`crate::exec`]) evaluates a block in parallel
//! (rayon) while the one before is folded into the statistics and stored in `samples.parquet`.
//! Since every draw depends only on (seed, sample index) and blocks are reduced in index order,
//! results are bit-identical for any thread count, and memory is bounded by a few blocks, whatever
//! the sample count.

use super::design::Design;
use super::sample::PopulationSetup;

pub use super::sample::{
    DesignContext, DesignSummary, SampleOperatingPoint, SampleRow, Scratch, Status, accumulate, evaluate_block,
    evaluate_occupant, evaluate_sample,
};

/// The monte-carlo part of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloSpec {
    /// Population, constraints, operating-point rules, block size.
    pub setup: PopulationSetup,
    /// The designs, in order (a DOE, a list, or the `[seat]` alone).
    pub designs: Vec<Design>,
    /// Whether samples.parquet is written (designs.parquet always is).
    pub write_samples: bool,
}

impl MonteCarloSpec {
    /// Samples of the whole study: designs × occupants.
    pub fn sample_count(&self) -> u64 {
        self.designs.len() as u64 * self.setup.population.size
    }
}

/// The result of a monte-carlo study.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    pub designs: Vec<DesignSummary>,
}

/// One unit of work: samples `start..end` of design `design` (index into the study's designs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// Position in the study's global block order (design-major).
    pub index: u64,
    pub design: usize,
    pub start: u64,
    pub end: u64,
}

/// Every block of a study, in the order a single process evaluates them.
pub fn blocks(spec: &MonteCarloSpec) -> Vec<Block> {
    let (size, block_size) = (spec.setup.population.size, spec.setup.block_size);
    let mut out = Vec::new();
    for design in 0..spec.designs.len() {
        let mut start = 0;
        while start < size {
            let end = (start + block_size).min(size);
            out.push(Block {
                index: out.len() as u64,
                design,
                start,
                end,
            });
            start = end;
        }
    }
    out
}
