//! Sobol' low-discrepancy points, Saltelli sampling and variance-based sensitivity indices.
//!
//! # Sobol' sequence
//!
//! Dimension j of the sequence is a digital sequence in base 2 with direction numbers
//! v_{j,k} = m_{j,k} / 2^k (k = 1, 2, …). Dimension 1 has m_k = 1 (van der Corput). Every other
//! dimension has a primitive polynomial x^s + a₁x^{s−1} + … + a_{s−1}x + 1 over GF(2) and initial
//! odd m_1 … m_s (m_k < 2^k); further direction numbers follow the recurrence
//!
//! ```text
//!     v_k = a₁ v_{k−1} ⊕ a₂ v_{k−2} ⊕ … ⊕ a_{s−1} v_{k−s+1} ⊕ v_{k−s} ⊕ (v_{k−s} / 2^s)
//! ```
//!
//! Points are produced in Gray-code order (Antonov–Saleev): x_n = x_{n−1} ⊕ v_{c(n)}, c(n) = index
//! of the lowest set bit of n, x_0 = 0; point n equals the natural-order point gray(n) = n ⊕ (n ≫ 1).
//! Dimension 1 runs 0, 0.5, 0.75, 0.25, 0.375, …; dimension 2 runs 0, 0.5, 0.25, 0.75, 0.375, ….
//! Digits are 32 bits wide, so a sequence has at most 2³² points.
//!
//! Direction numbers: S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
//! two-dimensional projections", SIAM J. Sci. Comput. 30 (2008) 2635–2654, file
//! `new-joe-kuo-6.21201` (published at web.maths.unsw.edu.au/~fkuo/sobol/). The first 1024
//! dimensions are embedded verbatim (header plus lines d = 2 … 1024, upstream trailing spaces kept)
//! in `data/new-joe-kuo-6.21201-d1024.txt`.
//!
//! Randomisation ([`Scramble`], seeded, reproducible):
//! - digital shift: x ↦ x ⊕ e with a uniform random 32-bit e per dimension;
//! - random linear matrix scramble (Matoušek 1998, "On the L2-discrepancy for anchored boxes",
//!   J. Complexity 14) followed by a digital shift: each dimension's digit vector is multiplied by a
//!   random lower-triangular binary matrix with unit diagonal, applied to the direction numbers.
//!
//! Both keep the (t, m, s)-net structure of every block of 2^m points. Randomised points are
//! reported at the centre of their 2⁻³² cell, (x + ½)/2³², so they never hit 0 or 1 and are safe to
//! push through an inverse CDF; unrandomised points are x/2³² and include the origin.
//!
//! # Saltelli design and estimators
//!
//! From a 2k-dimensional sequence take N points: columns 1…k form matrix A, columns k+1…2k matrix
//! B (each N × k). A_B^(i) is A with column i taken from B. The model is evaluated on A, on every
//! A_B^(i) and on B: N (k + 2) runs. With f_A, f_B, f_ABi the outputs and V the variance of the
//! 2N outputs of A and B:
//!
//! ```text
//!     S1_i = (1/N) Σ_j f_B,j (f_ABi,j − f_A,j) / V          (Saltelli et al. 2010, Table 2 (b))
//!     ST_i = (1/2N) Σ_j (f_A,j − f_ABi,j)² / V              (Jansen 1999; Saltelli 2010 (f))
//! ```
//!
//! A. Saltelli, P. Annoni, I. Azzini, F. Campolongo, M. Ratto, S. Tarantola, "Variance based
//! sensitivity analysis of model output. Design and estimator for the total sensitivity index",
//! Comput. Phys. Commun. 181 (2010) 259–270.
//!
//! Confidence intervals: nonparametric bootstrap over the N base rows (each resample draws N rows
//! with replacement, keeping every row's A, A_B^(i), B together), percentile intervals at the
//! requested level (quantiles (1 − c)/2 and (1 + c)/2, linear interpolation). Resample b draws
//! from ChaCha12 seeded with the caller's seed on stream b, so the intervals do not depend on the
//! number of threads. The bootstrap treats the rows as independent; for a quasi-random design the
//! intervals are therefore conservative.
//!
//! Vector outputs (e.g. one value per frequency): [`analyse_vector`] shares each resample's row
//! draw across all output components and works through the components in blocks of
//! [`COMPONENT_BLOCK`], so the cost is O(B · N · k · m) arithmetic and the memory
//! O(B · k · COMPONENT_BLOCK) beyond the outputs themselves.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rayon::prelude::*;
use std::sync::OnceLock;
use thiserror::Error;

/// Bits per coordinate.
const BITS: usize = 32;
/// 2⁻³².
const SCALE: f64 = 1.0 / 4_294_967_296.0;

/// The embedded Joe–Kuo table (first 1024 dimensions of `new-joe-kuo-6.21201`).
const JOE_KUO_TABLE: &str = include_str!("data/new-joe-kuo-6.21201-d1024.txt");

/// Output components analysed together in [`analyse_vector`].
pub const COMPONENT_BLOCK: usize = 64;

/// Why a Sobol' sequence, a Saltelli design or an analysis cannot be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SobolError {
    /// A sequence or design needs at least one dimension.
    #[error("at least one dimension is needed")]
    NoDimensions,
    /// More dimensions than the embedded direction numbers provide.
    #[error("{requested} dimensions requested, the embedded Joe–Kuo table has {max}")]
    TooManyDimensions { requested: usize, max: usize },
    /// Too few base samples for a Saltelli design.
    #[error("a Saltelli design needs at least 2 base samples, got {0}")]
    TooFewSamples(usize),
    /// More base samples than a 32-bit Sobol' sequence holds.
    #[error("a Saltelli design holds at most 2^32 base samples, got {0}")]
    TooManySamples(usize),
    /// The number of outputs is not the number of design rows.
    #[error("the design has {expected} rows, got {got} outputs")]
    WrongOutputCount { expected: usize, got: usize },
    /// Rows of a vector output have different lengths.
    #[error("output row {row} has {got} components, row 0 has {expected}")]
    RaggedOutputs { row: usize, expected: usize, got: usize },
    /// An output is NaN or infinite (a failed run must be re-run or imputed before analysis).
    #[error("output row {row}, component {component} is not finite: {value}")]
    NonFiniteOutput { row: usize, component: usize, value: f64 },
    /// The output does not vary over the design, so the indices are undefined.
    #[error("output component {component} has zero variance over the design")]
    ZeroVariance { component: usize },
    /// The confidence level is not in (0, 1).
    #[error("the confidence level must be in (0, 1), got {0}")]
    InvalidConfidence(f64),
    /// Too few bootstrap resamples.
    #[error("at least 2 bootstrap resamples are needed, got {0}")]
    TooFewResamples(usize),
}

/// One line of the Joe–Kuo table: degree s, coefficients a (a₁ … a_{s−1} as bits, a₁ highest),
/// initial m_1 … m_s.
#[derive(Debug, Clone)]
struct Primitive {
    degree: usize,
    coefficients: u32,
    initial: Vec<u32>,
}

/// The parsed table, checked once. The table is part of the source, so a malformed line is a
/// programming error (and the unit tests parse it).
fn joe_kuo() -> &'static [Primitive] {
    static TABLE: OnceLock<Vec<Primitive>> = OnceLock::new();
    TABLE.get_or_init(|| parse_table(JOE_KUO_TABLE).expect("embedded Joe–Kuo table is well formed"))
}

fn parse_table(text: &str) -> Result<Vec<Primitive>, String> {
    let mut out = Vec::new();
    for (line_no, line) in text.lines().enumerate().skip(1) {
        let fields: Vec<u64> = line
            .split_whitespace()
            .map(|f| f.parse::<u64>().map_err(|e| format!("line {}: {e}", line_no + 1)))
            .collect::<Result<_, _>>()?;
        if fields.is_empty() {
            continue;
        }
        let bad = |why: &str| Err(format!("line {}: {why}", line_no + 1));
        if fields.len() < 3 {
            return bad("fewer than 3 fields");
        }
        let (d, s, a) = (fields[0] as usize, fields[1] as usize, fields[2]);
        if d != out.len() + 2 {
            return bad("dimensions are not consecutive from 2");
        }
        if s == 0 || s >= BITS || fields.len() != 3 + s {
            return bad("degree does not match the number of initial direction numbers");
        }
        if a >= 1 << (s - 1) {
            return bad("coefficient bits exceed the degree");
        }
        let initial: Vec<u32> = fields[3..].iter().map(|&m| m as u32).collect();
        for (k, &m) in initial.iter().enumerate() {
            if m % 2 == 0 || u64::from(m) >= 1u64 << (k + 1) {
                return bad("initial direction numbers must be odd with m_k < 2^k");
            }
        }
        out.push(Primitive {
            degree: s,
            coefficients: a as u32,
            initial,
        });
    }
    Ok(out)
}

/// Direction numbers of dimension `j` (0-based), scaled by 2³²: entry k is v_{k+1} · 2³².
fn direction_numbers(j: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if j == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (BITS - 1 - k);
        }
        return v;
    }
    let p = &joe_kuo()[j - 1];
    let s = p.degree;
    for (k, (vk, m)) in v.iter_mut().zip(&p.initial).enumerate() {
        *vk = m << (BITS - 1 - k);
    }
    for k in s..BITS {
        let mut x = v[k - s] ^ (v[k - s] >> s);
        for i in 1..s {
            if (p.coefficients >> (s - 1 - i)) & 1 == 1 {
                x ^= v[k - i];
            }
        }
        v[k] = x;
    }
    v
}

/// How a Sobol' sequence is randomised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scramble {
    /// The plain Joe–Kuo sequence (starts at the origin).
    None,
    /// Random digital shift: each coordinate XOR a random 32-bit word per dimension.
    DigitalShift,
    /// Random linear matrix scramble (Matoušek) followed by a random digital shift.
    LinearMatrixAndShift,
}

/// A Sobol' sequence in up to [`Sobol::MAX_DIMENSIONS`] dimensions, in Gray-code order.
///
/// As an [`Iterator`] it yields points 0, 1, 2, … (2³² points in all); [`Sobol::point`] gives any
/// point directly.
#[derive(Debug, Clone)]
pub struct Sobol {
    directions: Vec<[u32; BITS]>,
    shift: Vec<u32>,
    randomised: bool,
    /// Index of the point the iterator yields next (2³² when exhausted).
    next_index: u64,
    /// Digits of the point before `next_index` (unshifted).
    state: Vec<u32>,
}

impl Sobol {
    /// Dimensions available from the embedded table.
    pub const MAX_DIMENSIONS: usize = 1024;

    /// The plain (unrandomised) sequence in `dims` dimensions.
    pub fn new(dims: usize) -> Result<Self, SobolError> {
        Self::with_scramble(dims, Scramble::None, 0)
    }

    /// A randomised sequence; the same `seed` gives the same points.
    pub fn with_scramble(dims: usize, scramble: Scramble, seed: u64) -> Result<Self, SobolError> {
        if dims == 0 {
            return Err(SobolError::NoDimensions);
        }
        let max = (joe_kuo().len() + 1).min(Self::MAX_DIMENSIONS);
        if dims > max {
            return Err(SobolError::TooManyDimensions { requested: dims, max });
        }
        let mut directions: Vec<[u32; BITS]> = (0..dims).map(direction_numbers).collect();
        let mut shift = vec![0u32; dims];
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        match scramble {
            Scramble::None => {}
            Scramble::DigitalShift => {
                for e in shift.iter_mut() {
                    *e = rng.random();
                }
            }
            Scramble::LinearMatrixAndShift => {
                for (v, e) in directions.iter_mut().zip(shift.iter_mut()) {
                    linear_scramble(v, &mut rng);
                    *e = rng.random();
                }
            }
        }
        Ok(Sobol {
            directions,
            shift,
            randomised: scramble != Scramble::None,
            next_index: 0,
            state: vec![0; dims],
        })
    }

    /// Number of dimensions.
    pub fn dimensions(&self) -> usize {
        self.directions.len()
    }

    /// Point `index` of the sequence (Gray-code order), coordinates in [0, 1).
    pub fn point(&self, index: u32) -> Vec<f64> {
        let mut out = vec![0.0; self.dimensions()];
        self.fill_point(index, &mut out);
        out
    }

    /// Writes point `index` into `out`.
    ///
    /// # Panics
    /// If `out.len()` is not [`Sobol::dimensions`].
    pub fn fill_point(&self, index: u32, out: &mut [f64]) {
        assert_eq!(out.len(), self.dimensions(), "output slice length");
        let gray = index ^ (index >> 1);
        for ((o, v), e) in out.iter_mut().zip(&self.directions).zip(&self.shift) {
            let mut x = 0u32;
            let mut bits = gray;
            while bits != 0 {
                x ^= v[bits.trailing_zeros() as usize];
                bits &= bits - 1;
            }
            *o = self.to_unit(x ^ e);
        }
    }

    fn to_unit(&self, x: u32) -> f64 {
        if self.randomised {
            (f64::from(x) + 0.5) * SCALE
        } else {
            f64::from(x) * SCALE
        }
    }
}

impl Iterator for Sobol {
    type Item = Vec<f64>;

    fn next(&mut self) -> Option<Vec<f64>> {
        let n = self.next_index;
        if n > u64::from(u32::MAX) {
            return None;
        }
        if n > 0 {
            let c = n.trailing_zeros() as usize;
            for (x, v) in self.state.iter_mut().zip(&self.directions) {
                *x ^= v[c];
            }
        }
        self.next_index = n + 1;
        Some(
            self.state
                .iter()
                .zip(&self.shift)
                .map(|(x, e)| self.to_unit(x ^ e))
                .collect(),
        )
    }
}

/// Multiplies every direction number's digit vector (digit i = bit 31 − i, most significant first)
/// by a random lower-triangular binary matrix with unit diagonal.
fn linear_scramble(v: &mut [u32; BITS], rng: &mut ChaCha12Rng) {
    // Row i of the matrix as a mask in the same bit layout: digit i itself plus random earlier
    // (more significant) digits.
    let rows: Vec<u32> = (0..BITS)
        .map(|i| {
            let own = 1u32 << (BITS - 1 - i);
            let earlier = if i == 0 { 0 } else { !0u32 << (BITS - i) };
            own | (rng.random::<u32>() & earlier)
        })
        .collect();
    for vk in v.iter_mut() {
        let mut y = 0u32;
        for (i, row) in rows.iter().enumerate() {
            if (row & *vk).count_ones() % 2 == 1 {
                y |= 1 << (BITS - 1 - i);
            }
        }
        *vk = y;
    }
}

/// Which matrix a row of a [`SaltelliDesign`] comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// Row j of A.
    A,
    /// Row j of A with column `i` taken from B.
    AB(usize),
    /// Row j of B.
    B,
}

/// A Saltelli design for k inputs and N base samples: N (k + 2) rows in [0, 1)^k.
///
/// Rows come in blocks of k + 2 per base sample j: A_j, A_B^(1)_j, …, A_B^(k)_j, B_j. The caller
/// maps each coordinate to its input distribution (inverse CDF), evaluates the model on every row
/// and passes the outputs, in row order, to [`analyse`] or [`analyse_vector`]. Rows are built on
/// demand from A and B, so the design holds only 2 N k numbers.
#[derive(Debug, Clone)]
pub struct SaltelliDesign {
    k: usize,
    n_base: usize,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl SaltelliDesign {
    /// A design from a linearly scrambled, digitally shifted Sobol' sequence in 2k dimensions
    /// (k ≤ 512). `n_base` is best a power of two: the estimators then average over complete nets.
    pub fn new(k: usize, n_base: usize, seed: u64) -> Result<Self, SobolError> {
        Self::with_scramble(k, n_base, Scramble::LinearMatrixAndShift, seed)
    }

    /// A design with the given randomisation ([`Scramble::None`] starts at the origin).
    pub fn with_scramble(k: usize, n_base: usize, scramble: Scramble, seed: u64) -> Result<Self, SobolError> {
        if k == 0 {
            return Err(SobolError::NoDimensions);
        }
        if n_base < 2 {
            return Err(SobolError::TooFewSamples(n_base));
        }
        if n_base as u64 > 1u64 << 32 {
            return Err(SobolError::TooManySamples(n_base));
        }
        let seq = Sobol::with_scramble(2 * k, scramble, seed)?;
        let mut a = Vec::with_capacity(n_base * k);
        let mut b = Vec::with_capacity(n_base * k);
        for p in seq.take(n_base) {
            a.extend_from_slice(&p[..k]);
            b.extend_from_slice(&p[k..]);
        }
        Ok(SaltelliDesign { k, n_base, a, b })
    }

    /// Number of inputs k.
    pub fn inputs(&self) -> usize {
        self.k
    }

    /// Number of base samples N.
    pub fn base_samples(&self) -> usize {
        self.n_base
    }

    /// Number of model runs N (k + 2).
    pub fn rows(&self) -> usize {
        self.n_base * (self.k + 2)
    }

    /// Which matrix row `r` comes from, with its base-sample index j.
    pub fn row_kind(&self, r: usize) -> (RowKind, usize) {
        let j = r / (self.k + 2);
        let kind = match r % (self.k + 2) {
            0 => RowKind::A,
            x if x == self.k + 1 => RowKind::B,
            x => RowKind::AB(x - 1),
        };
        (kind, j)
    }

    /// Row `r` of the design.
    ///
    /// # Panics
    /// If `r` is not below [`SaltelliDesign::rows`].
    pub fn row(&self, r: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.k];
        self.fill_row(r, &mut out);
        out
    }

    /// Writes row `r` into `out`.
    ///
    /// # Panics
    /// If `r` is not below [`SaltelliDesign::rows`] or `out.len()` is not k.
    pub fn fill_row(&self, r: usize, out: &mut [f64]) {
        assert!(r < self.rows(), "row {r} of a design with {} rows", self.rows());
        let k = self.k;
        let (kind, j) = self.row_kind(r);
        let a = &self.a[j * k..(j + 1) * k];
        let b = &self.b[j * k..(j + 1) * k];
        match kind {
            RowKind::A => out.copy_from_slice(a),
            RowKind::B => out.copy_from_slice(b),
            RowKind::AB(i) => {
                out.copy_from_slice(a);
                out[i] = b[i];
            }
        }
    }

    /// All rows, in order (N (k + 2) × k numbers: for large designs prefer [`SaltelliDesign::row`]).
    pub fn samples(&self) -> Vec<Vec<f64>> {
        (0..self.rows()).map(|r| self.row(r)).collect()
    }
}

/// A percentile bootstrap confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfidenceInterval {
    pub lo: f64,
    pub hi: f64,
}

impl ConfidenceInterval {
    /// Whether `x` lies in the closed interval.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// Sobol' indices of one input for one output component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indices {
    /// First-order index (Saltelli 2010 estimator).
    pub s1: f64,
    /// Bootstrap percentile interval for `s1`.
    pub s1_conf: ConfidenceInterval,
    /// Total-effect index (Jansen estimator).
    pub st: f64,
    /// Bootstrap percentile interval for `st`.
    pub st_conf: ConfidenceInterval,
}

/// First-order and total indices of every input for a scalar output, with bootstrap percentile
/// intervals at level `confidence` (e.g. 0.95) from `resamples` resamples seeded by `seed`.
///
/// `outputs[r]` is the model output on design row r.
pub fn analyse(
    design: &SaltelliDesign,
    outputs: &[f64],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Result<Vec<Indices>, SobolError> {
    let rows: Vec<&[f64]> = outputs.iter().map(std::slice::from_ref).collect();
    let mut per_component = analyse_rows(design.k, design.n_base, &rows, resamples, confidence, seed, &|_| {})?;
    let indices = per_component.pop().unwrap_or_default();
    if indices.iter().any(|x| x.s1.is_nan()) {
        return Err(SobolError::ZeroVariance { component: 0 });
    }
    Ok(indices)
}

/// Indices for a vector output: `outputs[r]` holds the m components (e.g. one per frequency) of
/// the output on design row r. Returns `[component][input]`. A component with zero variance over
/// the design has undefined indices, reported as NaN (values and intervals) rather than an error,
/// so that one flat component does not stop a spectrum's analysis.
///
/// Every component sees the same bootstrap resamples, so component c of the result is identical to
/// [`analyse`] on component c alone with the same seed.
pub fn analyse_vector(
    design: &SaltelliDesign,
    outputs: &[Vec<f64>],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Result<Vec<Vec<Indices>>, SobolError> {
    let rows: Vec<&[f64]> = outputs.iter().map(Vec::as_slice).collect();
    analyse_rows(design.k, design.n_base, &rows, resamples, confidence, seed, &|_| {})
}

/// [`analyse_vector`] for outputs of whole base-sample groups of a Saltelli design of `k` inputs
/// (each group the k + 2 rows A_j, A_B^(1)_j, …, A_B^(k)_j, B_j, in that order): the estimators
/// over the N' = rows / (k + 2) groups given, e.g. a design's groups with the ones where the model
/// had no answer left out.
pub fn analyse_groups(
    k: usize,
    outputs: &[Vec<f64>],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Result<Vec<Vec<Indices>>, SobolError> {
    analyse_groups_observed(k, outputs, resamples, confidence, seed, &|_| {})
}

/// [`analyse_groups`], calling `progress(c)` from any thread each time one bootstrap resample of
/// c components is done (m × resamples in all, for m components), for a progress bar.
pub fn analyse_groups_observed(
    k: usize,
    outputs: &[Vec<f64>],
    resamples: usize,
    confidence: f64,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Vec<Indices>>, SobolError> {
    let stride = k + 2;
    let n_base = outputs.len() / stride;
    if n_base < 2 {
        return Err(SobolError::TooFewSamples(n_base));
    }
    let rows: Vec<&[f64]> = outputs.iter().map(Vec::as_slice).collect();
    analyse_rows(k, n_base, &rows, resamples, confidence, seed, progress)
}

fn analyse_rows(
    k: usize,
    n_base: usize,
    rows: &[&[f64]],
    resamples: usize,
    confidence: f64,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Vec<Indices>>, SobolError> {
    if rows.len() != n_base * (k + 2) {
        return Err(SobolError::WrongOutputCount {
            expected: n_base * (k + 2),
            got: rows.len(),
        });
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(SobolError::InvalidConfidence(confidence));
    }
    if resamples < 2 {
        return Err(SobolError::TooFewResamples(resamples));
    }
    let m = rows[0].len();
    for (row, r) in rows.iter().enumerate() {
        if r.len() != m {
            return Err(SobolError::RaggedOutputs {
                row,
                expected: m,
                got: r.len(),
            });
        }
        if let Some((component, &value)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SobolError::NonFiniteOutput { row, component, value });
        }
    }
    let mut result = Vec::with_capacity(m);
    let mut c0 = 0;
    while c0 < m {
        let c1 = (c0 + COMPONENT_BLOCK).min(m);
        let resampling = Resampling {
            resamples,
            confidence,
            seed,
            progress,
        };
        result.extend(analyse_block(k, n_base, rows, c0..c1, &resampling));
        c0 = c1;
    }
    Ok(result)
}

/// Outputs of one block of components, laid out for the estimators: `fa[c][j]`, `fb[c][j]`,
/// `fab[i][c][j]` (flattened, j fastest).
struct Block {
    n: usize,
    k: usize,
    comps: usize,
    fa: Vec<f64>,
    fb: Vec<f64>,
    fab: Vec<f64>,
}

impl Block {
    /// (S1, ST) for every (component, input), flattened `[c * k + i]`, over the base rows `idx`
    /// (`None`: all rows once).
    fn estimate(&self, idx: Option<&[usize]>) -> Vec<(f64, f64)> {
        let (n, k) = (self.n, self.k);
        let all: Vec<usize>;
        let idx = match idx {
            Some(i) => i,
            None => {
                all = (0..n).collect();
                &all
            }
        };
        let count = idx.len() as f64;
        let mut out = Vec::with_capacity(self.comps * k);
        for c in 0..self.comps {
            let fa = &self.fa[c * n..(c + 1) * n];
            let fb = &self.fb[c * n..(c + 1) * n];
            let mean = idx.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * count);
            let var = idx
                .iter()
                .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
                .sum::<f64>()
                / (2.0 * count);
            for i in 0..k {
                let fab = &self.fab[(i * self.comps + c) * n..(i * self.comps + c + 1) * n];
                let mut first = 0.0;
                let mut total = 0.0;
                // Saltelli (2010) on outputs centred by their sample mean: the indices do not change
                // when a constant is added to f, but the uncentred estimator's variance grows with
                // mean²/variance (a peak frequency of 4 ± 0.3 Hz made its intervals ±0.5 wide).
                for &j in idx {
                    first += (fb[j] - mean) * (fab[j] - fa[j]);
                    total += (fa[j] - fab[j]).powi(2);
                }
                if var > 0.0 {
                    out.push((first / count / var, total / (2.0 * count) / var));
                } else {
                    out.push((f64::NAN, f64::NAN));
                }
            }
        }
        out
    }
}

/// How the bootstrap intervals are drawn, and whom to tell.
#[derive(Clone, Copy)]
struct Resampling<'a> {
    resamples: usize,
    confidence: f64,
    seed: u64,
    progress: &'a (dyn Fn(u64) + Sync),
}

fn analyse_block(
    k: usize,
    n: usize,
    rows: &[&[f64]],
    comps: std::ops::Range<usize>,
    resampling: &Resampling,
) -> Vec<Vec<Indices>> {
    let Resampling {
        resamples,
        confidence,
        seed,
        progress,
    } = *resampling;
    let cn = comps.len();
    let stride = k + 2;
    let mut block = Block {
        n,
        k,
        comps: cn,
        fa: vec![0.0; cn * n],
        fb: vec![0.0; cn * n],
        fab: vec![0.0; k * cn * n],
    };
    for j in 0..n {
        for (c, comp) in comps.clone().enumerate() {
            block.fa[c * n + j] = rows[j * stride][comp];
            block.fb[c * n + j] = rows[j * stride + k + 1][comp];
            for i in 0..k {
                block.fab[(i * cn + c) * n + j] = rows[j * stride + 1 + i][comp];
            }
        }
    }
    let point = block.estimate(None);
    let boot: Vec<Vec<(f64, f64)>> = (0..resamples)
        .into_par_iter()
        .map(|b| {
            let mut rng = ChaCha12Rng::seed_from_u64(seed);
            rng.set_stream(b as u64);
            let idx: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            let estimate = block.estimate(Some(&idx));
            progress(cn as u64);
            estimate
        })
        .collect();
    let lo_q = (1.0 - confidence) / 2.0;
    let hi_q = (1.0 + confidence) / 2.0;
    (0..cn)
        .map(|c| {
            (0..k)
                .map(|i| {
                    let at = c * k + i;
                    let (s1, st) = point[at];
                    let mut s1s: Vec<f64> = boot.iter().map(|e| e[at].0).collect();
                    let mut sts: Vec<f64> = boot.iter().map(|e| e[at].1).collect();
                    Indices {
                        s1,
                        s1_conf: percentile_interval(&mut s1s, lo_q, hi_q),
                        st,
                        st_conf: percentile_interval(&mut sts, lo_q, hi_q),
                    }
                })
                .collect()
        })
        .collect()
}

/// Quantiles `lo_q` and `hi_q` of `values` (linear interpolation between order statistics,
/// Hyndman–Fan type 7). NaN if any value is NaN.
fn percentile_interval(values: &mut [f64], lo_q: f64, hi_q: f64) -> ConfidenceInterval {
    if values.iter().any(|v| v.is_nan()) {
        return ConfidenceInterval {
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    values.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = (values.len() - 1) as f64 * p;
        let below = h.floor() as usize;
        let above = (below + 1).min(values.len() - 1);
        values[below] + (h - below as f64) * (values[above] - values[below])
    };
    ConfidenceInterval {
        lo: q(lo_q),
        hi: q(hi_q),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use std::f64::consts::PI;

    #[test]
    fn embedded_table_is_the_published_subset() {
        let table = parse_table(JOE_KUO_TABLE).unwrap();
        assert_eq!(table.len(), 1023, "dimensions 2..=1024");
        assert!(JOE_KUO_TABLE.starts_with("d       s       a       m_i"));
        // First and last lines of the subset, as published.
        assert_eq!(
            (table[0].degree, table[0].coefficients, table[0].initial.clone()),
            (1, 0, vec![1])
        );
        let last = &table[1022];
        assert_eq!((last.degree, last.coefficients), (13, 3538));
        assert_eq!(
            last.initial,
            vec![1, 1, 5, 11, 11, 33, 37, 29, 263, 1019, 657, 1453, 7807]
        );
        assert!(parse_table("header\n2 1 0 2\n").is_err(), "even m is rejected");
        assert!(parse_table("header\n3 1 0 1\n").is_err(), "dimensions must start at 2");
    }

    /// Published first points of the unscrambled Joe–Kuo sequence (dimensions 1–3, Gray-code
    /// order, as printed by e.g. Joe–Kuo's own `sobol.cc` and SciPy's `Sobol(scramble=False)`).
    #[test]
    fn first_points_match_the_published_sequence() {
        let expected = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        let seq = Sobol::new(3).unwrap();
        for (n, (p, e)) in seq.clone().zip(expected.iter()).enumerate() {
            for d in 0..3 {
                assert_abs_diff_eq!(p[d], e[d], epsilon = 1e-15);
            }
            assert_eq!(seq.point(n as u32), p);
        }
    }

    /// Independent construction: the integer recurrence on m_k (Bratley–Fox form,
    /// m_k = 2a₁m_{k−1} ⊕ 4a₂m_{k−2} ⊕ … ⊕ 2^s m_{k−s} ⊕ m_{k−s}) and the natural-order definition
    /// x_n = ⊕ b_k(n) v_k, with Gray-code point i = natural point gray(i).
    #[test]
    fn agrees_with_the_m_recurrence_and_natural_order() {
        let table = parse_table(JOE_KUO_TABLE).unwrap();
        for dim in (0..60).chain([200, 511, 1023]) {
            let mut m: Vec<u64> = vec![0; BITS + 1]; // 1-based
            if dim == 0 {
                m.iter_mut().skip(1).for_each(|x| *x = 1);
            } else {
                let p = &table[dim - 1];
                let s = p.degree;
                for (mk, &init) in m[1..=s].iter_mut().zip(&p.initial) {
                    *mk = u64::from(init);
                }
                for k in (s + 1)..=BITS {
                    let mut x = (m[k - s] << s) ^ m[k - s];
                    for i in 1..s {
                        let a_i = (p.coefficients >> (s - 1 - i)) & 1;
                        if a_i == 1 {
                            x ^= m[k - i] << i;
                        }
                    }
                    m[k] = x;
                }
            }
            let seq = Sobol::new(dim + 1).unwrap();
            for n in (0u32..2048).chain([123_456_789, u32::MAX]) {
                let g = n ^ (n >> 1);
                let mut x = 0u64;
                for (k, mk) in m.iter().enumerate().skip(1) {
                    if (g >> (k - 1)) & 1 == 1 {
                        x ^= mk << (BITS - k);
                    }
                }
                let expected = x as f64 * SCALE;
                assert_eq!(seq.point(n)[dim].to_bits(), expected.to_bits(), "dim {dim} n {n}");
            }
        }
    }

    /// Every block of 2^m points is stratified in every single dimension, for the plain and both
    /// randomised sequences (scrambling must keep the net structure).
    #[test]
    fn one_dimensional_projections_are_stratified() {
        for scramble in [Scramble::None, Scramble::DigitalShift, Scramble::LinearMatrixAndShift] {
            let seq = Sobol::with_scramble(Sobol::MAX_DIMENSIONS, scramble, 11).unwrap();
            let pts: Vec<Vec<f64>> = seq.take(1024).collect();
            for m in [1usize, 4, 10] {
                let cells = 1usize << m;
                for dim in 0..Sobol::MAX_DIMENSIONS {
                    let mut seen = vec![false; cells];
                    for p in &pts[..cells] {
                        let c = (p[dim] * cells as f64) as usize;
                        assert!(!seen[c], "{scramble:?} dim {dim} m {m}");
                        seen[c] = true;
                    }
                }
            }
        }
    }

    /// Dimensions 1 and 2 form a (0, m, 2)-net: every elementary box of area 2^−m holds one point.
    #[test]
    fn first_two_dimensions_are_a_zero_m_two_net() {
        for scramble in [Scramble::None, Scramble::LinearMatrixAndShift] {
            let m = 8;
            let pts: Vec<Vec<f64>> = Sobol::with_scramble(2, scramble, 5).unwrap().take(1 << m).collect();
            for a in 0..=m {
                let (nx, ny) = (1usize << a, 1usize << (m - a));
                let mut seen = vec![false; nx * ny];
                for p in &pts {
                    let cell = (p[0] * nx as f64) as usize * ny + (p[1] * ny as f64) as usize;
                    assert!(!seen[cell], "{scramble:?} a {a}");
                    seen[cell] = true;
                }
            }
        }
    }

    #[test]
    fn randomisation_is_seeded_and_stays_inside() {
        let a: Vec<Vec<f64>> = Sobol::with_scramble(5, Scramble::LinearMatrixAndShift, 3)
            .unwrap()
            .take(64)
            .collect();
        let b: Vec<Vec<f64>> = Sobol::with_scramble(5, Scramble::LinearMatrixAndShift, 3)
            .unwrap()
            .take(64)
            .collect();
        let c: Vec<Vec<f64>> = Sobol::with_scramble(5, Scramble::LinearMatrixAndShift, 4)
            .unwrap()
            .take(64)
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.iter().flatten().all(|&x| x > 0.0 && x < 1.0));
        let seq = Sobol::with_scramble(5, Scramble::LinearMatrixAndShift, 3).unwrap();
        for (n, p) in a.iter().enumerate() {
            assert_eq!(&seq.point(n as u32), p, "iterator and random access agree");
        }
        assert_eq!(Sobol::new(0).unwrap_err(), SobolError::NoDimensions);
        assert!(matches!(
            Sobol::new(1025),
            Err(SobolError::TooManyDimensions { requested: 1025, .. })
        ));
    }

    #[test]
    fn design_layout() {
        let d = SaltelliDesign::new(3, 8, 1).unwrap();
        assert_eq!(d.rows(), 40);
        let s = d.samples();
        for j in 0..8 {
            let a = &s[j * 5];
            let b = &s[j * 5 + 4];
            assert_eq!(d.row_kind(j * 5), (RowKind::A, j));
            assert_eq!(d.row_kind(j * 5 + 4), (RowKind::B, j));
            for i in 0..3 {
                let ab = &s[j * 5 + 1 + i];
                assert_eq!(d.row_kind(j * 5 + 1 + i), (RowKind::AB(i), j));
                for c in 0..3 {
                    assert_eq!(ab[c], if c == i { b[c] } else { a[c] });
                }
            }
        }
    }

    fn ishigami(x: &[f64]) -> f64 {
        let (a, b) = (7.0, 0.1);
        x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
    }

    /// Analytic Ishigami indices (a = 7, b = 0.1, inputs U(−π, π)); model.md §6 gives them to 4
    /// decimals: S1 = (0.3139, 0.4424, 0), ST = (0.5576, 0.4424, 0.2437).
    fn ishigami_analytic() -> ([f64; 3], [f64; 3]) {
        let (a, b) = (7.0f64, 0.1f64);
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
    }

    fn ishigami_outputs(design: &SaltelliDesign) -> Vec<f64> {
        (0..design.rows())
            .map(|r| {
                let x: Vec<f64> = design.row(r).iter().map(|u| -PI + 2.0 * PI * u).collect();
                ishigami(&x)
            })
            .collect()
    }

    #[test]
    fn ishigami_indices_and_intervals() {
        let (s1_true, st_true) = ishigami_analytic();
        assert_abs_diff_eq!(s1_true[0], 0.3139, epsilon = 5e-5);
        assert_abs_diff_eq!(st_true[2], 0.2437, epsilon = 5e-5);
        for seed in [1u64, 2] {
            let design = SaltelliDesign::new(3, 1 << 13, seed).unwrap();
            let y = ishigami_outputs(&design);
            let idx = analyse(&design, &y, 1000, 0.95, 99).unwrap();
            for i in 0..3 {
                let e = idx[i];
                eprintln!(
                    "ishigami seed {seed} x{}: S1 {:.4} [{:.4}, {:.4}] (true {:.4}), ST {:.4} [{:.4}, {:.4}] (true {:.4})",
                    i + 1,
                    e.s1,
                    e.s1_conf.lo,
                    e.s1_conf.hi,
                    s1_true[i],
                    e.st,
                    e.st_conf.lo,
                    e.st_conf.hi,
                    st_true[i]
                );
                assert_abs_diff_eq!(e.s1, s1_true[i], epsilon = 0.02);
                assert_abs_diff_eq!(e.st, st_true[i], epsilon = 0.02);
                assert!(e.s1_conf.contains(s1_true[i]), "S1 interval of x{}", i + 1);
                assert!(e.st_conf.contains(st_true[i]), "ST interval of x{}", i + 1);
                assert!(e.s1_conf.contains(e.s1) && e.st_conf.contains(e.st));
            }
        }
    }

    /// The analytic Ishigami indices (model.md §6) from whole groups of a design with every
    /// fifth group left out at random, as a study drops the groups where its model has no answer
    /// (the kept groups are still a Sobol' sample, so the indices stay within 0.02); with every
    /// group kept, `analyse_groups` is `analyse_vector` bit for bit.
    #[test]
    fn groups_left_out_still_estimate_the_ishigami_indices() {
        let (s1_true, st_true) = ishigami_analytic();
        let design = SaltelliDesign::new(3, 1 << 13, 5).unwrap();
        let y: Vec<Vec<f64>> = ishigami_outputs(&design).into_iter().map(|v| vec![v]).collect();
        let all = analyse_groups(3, &y, 200, 0.95, 11).unwrap();
        assert_eq!(
            format!("{all:?}"),
            format!("{:?}", analyse_vector(&design, &y, 200, 0.95, 11).unwrap())
        );
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let kept: Vec<Vec<f64>> = y
            .chunks(5)
            .filter(|_| rng.random_range(0..5) != 0)
            .flatten()
            .cloned()
            .collect();
        assert!(kept.len() < y.len() * 9 / 10 && kept.len().is_multiple_of(5));
        let idx = &analyse_groups(3, &kept, 200, 0.95, 11).unwrap()[0];
        for i in 0..3 {
            assert_abs_diff_eq!(idx[i].s1, s1_true[i], epsilon = 0.02);
            assert_abs_diff_eq!(idx[i].st, st_true[i], epsilon = 0.02);
        }
        assert!(matches!(
            analyse_groups(3, &y[..5], 200, 0.95, 11),
            Err(SobolError::TooFewSamples(1))
        ));
    }

    /// Y = Σ cᵢ Xᵢ with independent U(0, 1) inputs: S1ᵢ = STᵢ = cᵢ² / Σ cⱼ².
    #[test]
    fn linear_model_has_known_indices() {
        let c = [1.0, 2.0, 3.0, 0.5, 0.0];
        let total: f64 = c.iter().map(|x| x * x).sum();
        let design = SaltelliDesign::new(5, 1 << 12, 7).unwrap();
        let y: Vec<f64> = (0..design.rows())
            .map(|r| design.row(r).iter().zip(&c).map(|(x, ci)| x * ci).sum())
            .collect();
        let idx = analyse(&design, &y, 200, 0.9, 1).unwrap();
        for (e, ci) in idx.iter().zip(&c) {
            let s = ci * ci / total;
            assert_abs_diff_eq!(e.s1, s, epsilon = 0.01);
            assert_abs_diff_eq!(e.st, s, epsilon = 0.01);
        }
    }

    /// A spectrum-like output: component f is Σ cᵢ(f) Xᵢ with weights changing with f, over more
    /// components than one block. Each component gets its own analytic indices, and equals the
    /// scalar analysis of that component bit for bit (same resamples).
    #[test]
    fn vector_output_per_component() {
        let k = 3;
        let m = COMPONENT_BLOCK + 37;
        let weights = |f: usize| {
            let t = f as f64 / m as f64;
            [1.0 + t, 2.0 * (1.0 - t), 0.5 + (3.0 * t).sin().abs()]
        };
        let design = SaltelliDesign::new(k, 1 << 11, 5).unwrap();
        let outputs: Vec<Vec<f64>> = (0..design.rows())
            .map(|r| {
                let x = design.row(r);
                (0..m)
                    .map(|f| weights(f).iter().zip(&x).map(|(w, xi)| w * xi).sum())
                    .collect()
            })
            .collect();
        let all = analyse_vector(&design, &outputs, 100, 0.95, 3).unwrap();
        assert_eq!(all.len(), m);
        for f in [0, 1, COMPONENT_BLOCK - 1, COMPONENT_BLOCK, m - 1] {
            let w = weights(f);
            let total: f64 = w.iter().map(|x| x * x).sum();
            for i in 0..k {
                assert_abs_diff_eq!(all[f][i].s1, w[i] * w[i] / total, epsilon = 0.01);
                assert_abs_diff_eq!(all[f][i].st, w[i] * w[i] / total, epsilon = 0.01);
            }
            let column: Vec<f64> = outputs.iter().map(|o| o[f]).collect();
            let alone = analyse(&design, &column, 100, 0.95, 3).unwrap();
            // Same arithmetic in the same order: identical, not merely close.
            assert_eq!(alone, all[f]);
        }
    }

    #[test]
    fn zero_variance_and_bad_input() {
        let design = SaltelliDesign::new(2, 16, 1).unwrap();
        let flat = vec![1.0; design.rows()];
        assert_eq!(
            analyse(&design, &flat, 10, 0.95, 1),
            Err(SobolError::ZeroVariance { component: 0 })
        );
        let two: Vec<Vec<f64>> = (0..design.rows()).map(|r| vec![1.0, design.row(r)[0]]).collect();
        let v = analyse_vector(&design, &two, 10, 0.95, 1).unwrap();
        assert!(v[0][0].s1.is_nan() && v[0][1].st_conf.lo.is_nan());
        assert!(v[1][0].s1.is_finite());
        assert!(matches!(
            analyse(&design, &flat[1..], 10, 0.95, 1),
            Err(SobolError::WrongOutputCount { .. })
        ));
        let mut bad = flat.clone();
        bad[5] = f64::NAN;
        assert!(matches!(
            analyse(&design, &bad, 10, 0.95, 1),
            Err(SobolError::NonFiniteOutput { row: 5, .. })
        ));
        assert_eq!(
            analyse(&design, &flat, 10, 1.0, 1),
            Err(SobolError::InvalidConfidence(1.0))
        );
        assert_eq!(analyse(&design, &flat, 1, 0.9, 1), Err(SobolError::TooFewResamples(1)));
        assert_eq!(
            SaltelliDesign::new(513, 8, 1).unwrap_err(),
            SobolError::TooManyDimensions {
                requested: 1026,
                max: 1024
            }
        );
    }
}
