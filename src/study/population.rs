//! `[population]`: the occupants a seat is designed for, as distributions of body parameters.
//!
//! Each occupant is drawn independently from its index: sample i uses a ChaCha8 stream seeded with
//! (study seed, i) only, so a sample is the same whatever the thread count, the evaluation order,
//! the shard, or the design it is evaluated on (common random numbers: every design sees the same
//! occupants, so differences between designs are not sampling noise).
//!
//! Per sample: body mass m and seat-load fraction λ; seated mass ms = λ·m = H(0); every branch p
//! in modal form with mass fraction φp (mp = φp·ms), natural frequency fp and damping ratio ζp; the
//! frame mass is the rest, m0 = ms·(1 − Σ φp) (a sample with Σ φp ≥ 1 fails with that reason).
//!
//! Random inputs are drawn as x = F⁻¹(Φ(z)) with z = L·ξ, ξ independent standard normals and L the
//! Cholesky factor of `[population.correlation]` (a Gaussian copula; inputs not named there are
//! independent). See [`crate::algo::distribution`] for the laws.
//!
//! Excitation-magnitude dependence (`[population.softening]`): the body's resonances soften as
//! the vibration grows (Fairley & Griffin 1989: about 6 → 4 Hz for 0.25 → 2.0 m/s² r.m.s.). seatopt
//! models it as a power law on every branch frequency,
//!
//! ```text
//!     fp(a) = fp · (a / a_ref)^n,     n = ln(4/6)/ln(8) ≈ −0.195 by default,
//! ```
//!
//! with a the unweighted floor r.m.s. of the design's excitation over its band and a_ref =
//! `reference_rms_ms2` (default 1 m/s², the magnitude at which the drawn fp hold).

use super::spec::{RawDist, RawPopulation};
use super::{Checker, KeyPath, Occupant, StudyError};
use crate::algo::distribution::{Bounds, Distribution};
use crate::body::{Branch, ParallelBody};
use crate::csv_text;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};

/// A population branch (modal form; mass as a fraction of the seated mass).
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationBranch {
    pub mass_fraction: Distribution,
    pub frequency_hz: Distribution,
    pub damping_ratio: Distribution,
}

/// Power-law softening of body resonances with excitation magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Softening {
    pub reference_rms_m_per_s2: f64,
    pub exponent: f64,
}

impl Softening {
    /// Factor on every branch frequency at floor r.m.s. `a` (m/s²).
    pub fn factor(&self, a_m_per_s2: f64) -> f64 {
        (a_m_per_s2 / self.reference_rms_m_per_s2).powf(self.exponent)
    }
}

/// A checked population.
#[derive(Debug, Clone, PartialEq)]
pub struct Population {
    pub size: u64,
    pub body_mass_kg: Distribution,
    pub seat_load_fraction: Distribution,
    pub branches: Vec<PopulationBranch>,
    /// Lower-triangular Cholesky factor over the random inputs, in [`Population::input_names`]
    /// order restricted to random inputs; `None`: independent.
    pub cholesky: Option<Vec<Vec<f64>>>,
    pub softening: Option<Softening>,
    /// Measured subjects resampled by bootstrap (uniformly, with replacement); when set, the
    /// distributions above hold the subjects' medians and are not sampled.
    pub subjects: Option<Vec<OccupantSample>>,
    /// What every draw shares (truncation ranges, random inputs, medians), computed on first use.
    pub prepared: Prepared,
    /// Every occupant of a small population, drawn once for studies that evaluate the same
    /// occupants on many designs (DOE, Pareto search); see [`Population::sample_shared`].
    pub shared: SharedSamples,
}

/// Largest population whose occupants [`Population::sample_shared`] keeps in memory.
pub const SHARED_SAMPLES_LIMIT: u64 = 200_000;

/// A lazily drawn copy of a population's occupants (for one seed); takes no part in comparisons.
#[derive(Debug, Clone, Default)]
pub struct SharedSamples(std::sync::OnceLock<(u64, Vec<OccupantSample>)>);

impl PartialEq for SharedSamples {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A lazily computed cache that takes no part in comparisons: what every draw of a population
/// shares (the inputs' truncation ranges, which inputs are random, every input's median).
#[derive(Debug, Clone, Default)]
pub struct Prepared(std::sync::OnceLock<PreparedInputs>);

/// See [`Prepared`].
#[derive(Debug, Clone)]
pub struct PreparedInputs {
    /// [F(min), F(max)] per input.
    ranges: Vec<(f64, f64)>,
    /// Indices of the random inputs.
    random: Vec<usize>,
    /// Value at u = 1/2 per input (what a fixed input always takes).
    medians: Vec<f64>,
}

impl Prepared {
    fn get_or_init(&self, inputs: &[&Distribution]) -> &PreparedInputs {
        self.0.get_or_init(|| PreparedInputs {
            ranges: inputs.iter().map(|d| d.u_range()).collect(),
            random: (0..inputs.len()).filter(|&i| inputs[i].is_random()).collect(),
            medians: inputs.iter().map(|d| d.inverse_cdf(0.5)).collect(),
        })
    }
}

impl PartialEq for Prepared {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// One drawn occupant (parameters as drawn, before softening).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OccupantSample {
    pub body_mass_kg: f64,
    pub seat_load_fraction: f64,
    /// (mass fraction, frequency Hz, damping ratio) per branch.
    pub branches: Vec<(f64, f64, f64)>,
}

impl OccupantSample {
    /// Seated mass λ·m = H(0), kg.
    pub fn seated_mass_kg(&self) -> f64 {
        self.seat_load_fraction * self.body_mass_kg
    }

    /// Frame mass m0 = ms (1 − Σ φp), kg (negative when the fractions overflow).
    pub fn frame_mass_kg(&self) -> f64 {
        self.seated_mass_kg() * (1.0 - self.branches.iter().map(|b| b.0).sum::<f64>())
    }

    /// Static seat load λ·m·g, N.
    pub fn seat_load_n(&self) -> f64 {
        self.seated_mass_kg() * crate::seat::STANDARD_GRAVITY_M_PER_S2
    }

    /// The body model with branch frequencies multiplied by `frequency_factor` (softening).
    pub fn body(&self, frequency_factor: f64) -> Result<ParallelBody, String> {
        let ms = self.seated_mass_kg();
        let frame = self.frame_mass_kg();
        if frame.is_nan() || frame < 0.0 {
            let sum: f64 = self.branches.iter().map(|b| b.0).sum();
            return Err(format!("branch mass fractions sum to {sum:.4} >= 1"));
        }
        let branches = self
            .branches
            .iter()
            .enumerate()
            .map(|(i, &(phi, f, z))| {
                Branch::modal(phi * ms, f * frequency_factor, z).map_err(|e| format!("branch {}: {e}", i + 1))
            })
            .collect::<Result<Vec<_>, _>>()?;
        ParallelBody::new(frame, branches).map_err(|e| e.to_string())
    }
}

impl Population {
    /// Names of the inputs, in draw order: body_mass_kg, seat_load_fraction, then
    /// branch{p}_mass_fraction, branch{p}_frequency_hz, branch{p}_damping_ratio for p = 1..
    pub fn input_names(&self) -> Vec<String> {
        let mut v = vec!["body_mass_kg".to_owned(), "seat_load_fraction".to_owned()];
        for p in 1..=self.branches.len() {
            v.push(format!("branch{p}_mass_fraction"));
            v.push(format!("branch{p}_frequency_hz"));
            v.push(format!("branch{p}_damping_ratio"));
        }
        v
    }

    /// The inputs' distributions, in [`Population::input_names`] order.
    pub fn inputs(&self) -> Vec<&Distribution> {
        let mut v = vec![&self.body_mass_kg, &self.seat_load_fraction];
        for b in &self.branches {
            v.extend([&b.mass_fraction, &b.frequency_hz, &b.damping_ratio]);
        }
        v
    }

    /// Draw occupant `index` of the population seeded by `seed`.
    pub fn sample(&self, seed: u64, index: u64) -> OccupantSample {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Independent stream per sample: ChaCha's 64-bit stream id carries the index.
        rng.set_stream(index);
        if let Some(subjects) = &self.subjects {
            use rand::Rng as _;
            return subjects[rng.random_range(0..subjects.len())].clone();
        }
        let inputs = self.inputs();
        let prepared = self.prepared.get_or_init(&inputs);
        let random = &prepared.random;
        let xi: Vec<f64> = random.iter().map(|_| StandardNormal.sample(&mut rng)).collect();
        let z: Vec<f64> = match &self.cholesky {
            None => xi,
            Some(l) => (0..xi.len()).map(|r| (0..=r).map(|c| l[r][c] * xi[c]).sum()).collect(),
        };
        let mut values = prepared.medians.clone();
        for (k, &i) in random.iter().enumerate() {
            values[i] = inputs[i].inverse_cdf_in(crate::algo::distribution::normal_cdf(z[k]), prepared.ranges[i]);
        }
        OccupantSample {
            body_mass_kg: values[0],
            seat_load_fraction: values[1],
            branches: values[2..].chunks(3).map(|c| (c[0], c[1], c[2])).collect(),
        }
    }

    /// Occupant `index` as [`Population::sample`] draws it, from a copy of the whole population
    /// drawn once on first use (sequentially: a parallel fill inside a rayon task could re-enter
    /// this initialisation from a stolen task). Designs evaluated on the same occupants then skip the
    /// sampling; populations above [`SHARED_SAMPLES_LIMIT`] are drawn per call instead.
    pub fn sample_shared(&self, seed: u64, index: u64) -> OccupantSample {
        if self.size > SHARED_SAMPLES_LIMIT {
            return self.sample(seed, index);
        }
        let (s, all) = self
            .shared
            .0
            .get_or_init(|| (seed, (0..self.size).map(|i| self.sample(seed, i)).collect()));
        if *s == seed {
            all[index as usize].clone()
        } else {
            self.sample(seed, index)
        }
    }

    /// The population's median occupant (every input at u = 0.5).
    pub fn median(&self) -> OccupantSample {
        let v: Vec<f64> = self.inputs().iter().map(|d| d.median()).collect();
        OccupantSample {
            body_mass_kg: v[0],
            seat_load_fraction: v[1],
            branches: v[2..].chunks(3).map(|c| (c[0], c[1], c[2])).collect(),
        }
    }
}

/// Lower Cholesky factor of a symmetric positive-definite matrix, or the index of the failing pivot.
pub fn cholesky(a: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, usize> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if d.is_nan() || d <= 1e-12 {
                    return Err(i);
                }
                l[i][j] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    Ok(l)
}

impl Population {
    /// The median occupant as a study [`Occupant`] (what `seatopt check` describes).
    pub fn median_occupant(&self) -> Occupant {
        let m = self.median();
        let body = m.body(1.0).unwrap_or_else(|_| {
            ParallelBody::new(m.seated_mass_kg().max(0.0), Vec::new()).expect("a non-negative frame mass is valid")
        });
        Occupant {
            body_mass_kg: m.body_mass_kg,
            seat_load_fraction: m.seat_load_fraction,
            body,
        }
    }
}

impl Checker<'_> {
    fn distribution(&self, raw: &RawDist, at: &KeyPath, rule: Rule) -> Result<Distribution, StudyError> {
        let in_range = |key: &KeyPath, x: f64| -> Result<f64, StudyError> {
            let ok = x.is_finite()
                && match rule {
                    Rule::Positive => x > 0.0,
                    Rule::NonNegative => x >= 0.0,
                    Rule::Fraction => x > 0.0 && x <= 1.0,
                };
            if ok {
                Ok(x)
            } else {
                Err(self.error(key, format!("must be {}, got {x}", rule.describe())))
            }
        };
        let t = match raw {
            RawDist::Value(x) => return Ok(Distribution::Fixed(in_range(at, *x)?)),
            RawDist::Table(t) => t,
        };
        let need = |v: Option<f64>, key: &str| -> Result<f64, StudyError> {
            v.ok_or_else(|| {
                self.error(
                    &at.key(key),
                    format!("is required with distribution = \"{}\"", t.distribution),
                )
            })
        };
        let unused = |keys: &[(&str, bool)]| -> Result<(), StudyError> {
            for (k, set) in keys {
                if *set {
                    return Err(self.error(
                        &at.key(k),
                        format!("has no meaning with distribution = \"{}\"", t.distribution),
                    ));
                }
            }
            Ok(())
        };
        let bounds = || -> Result<Bounds, StudyError> {
            let min = t.min.map(|x| in_range(&at.key("min"), x)).transpose()?;
            let max = t.max.map(|x| in_range(&at.key("max"), x)).transpose()?;
            if let (Some(a), Some(b)) = (min, max)
                && b <= a
            {
                return Err(self.error(&at.key("max"), format!("must be above min ({a}), got {b}")));
            }
            Ok(Bounds { min, max })
        };
        let d = match t.distribution.as_str() {
            "normal" | "lognormal" => {
                unused(&[("percent", t.percent.is_some()), ("value", t.value.is_some())])?;
                let mean = in_range(&at.key("mean"), need(t.mean, "mean")?)?;
                let sd = self.positive(&at.key("sd"), need(t.sd, "sd")?)?;
                let bounds = bounds()?;
                if t.distribution == "normal" {
                    Distribution::Normal { mean, sd, bounds }
                } else {
                    let s2 = (1.0 + (sd / mean).powi(2)).ln();
                    Distribution::LogNormal {
                        mu_ln: mean.ln() - s2 / 2.0,
                        sigma_ln: s2.sqrt(),
                        bounds,
                    }
                }
            }
            "uniform" => {
                unused(&[
                    ("mean", t.mean.is_some()),
                    ("sd", t.sd.is_some()),
                    ("percent", t.percent.is_some()),
                    ("value", t.value.is_some()),
                ])?;
                let min = in_range(&at.key("min"), need(t.min, "min")?)?;
                let max = in_range(&at.key("max"), need(t.max, "max")?)?;
                if max <= min {
                    return Err(self.error(&at.key("max"), format!("must be above min ({min}), got {max}")));
                }
                Distribution::Uniform { min, max }
            }
            "percentiles" => {
                unused(&[("mean", t.mean.is_some()), ("sd", t.sd.is_some())])?;
                let (Some(pc), Some(val)) = (&t.percent, &t.value) else {
                    return Err(self.error(
                        at,
                        "distribution = \"percentiles\" needs percent = [..] and value = [..]",
                    ));
                };
                if pc.len() != val.len() || pc.is_empty() {
                    return Err(self.error(
                        &at.key("value"),
                        format!(
                            "needs one value per percent ({} percents, {} values)",
                            pc.len(),
                            val.len()
                        ),
                    ));
                }
                let mut points = Vec::new();
                if let Some(m) = t.min {
                    points.push((0.0, in_range(&at.key("min"), m)?));
                }
                for (p, v) in pc.iter().zip(val) {
                    if !(p.is_finite() && *p > 0.0 && *p < 100.0) {
                        return Err(self.error(
                            &at.key("percent"),
                            format!("every percent must be in (0, 100), got {p}"),
                        ));
                    }
                    points.push((p / 100.0, in_range(&at.key("value"), *v)?));
                }
                if let Some(m) = t.max {
                    points.push((1.0, in_range(&at.key("max"), m)?));
                }
                if points.windows(2).any(|w| !(w[1].0 > w[0].0 && w[1].1 >= w[0].1)) {
                    return Err(self.error(
                        &at.key("percent"),
                        "percents must increase strictly and values must not decrease (with min and max at the ends)",
                    ));
                }
                Distribution::Percentiles { points }
            }
            other => {
                return Err(self.error(
                    &at.key("distribution"),
                    format!("unknown distribution \"{other}\"; expected \"normal\", \"lognormal\", \"uniform\" or \"percentiles\""),
                ));
            }
        };
        Ok(d)
    }

    /// Check `[population]`.
    pub(crate) fn population(&self, raw: &RawPopulation, at: &KeyPath) -> Result<Population, StudyError> {
        if !(1..=1_000_000_000).contains(&raw.size) {
            return Err(self.error(&at.key("size"), format!("must be between 1 and 10^9, got {}", raw.size)));
        }
        if let Some(file) = &raw.subjects {
            return self.bootstrap_population(raw, file, at);
        }
        let required = |v: &Option<RawDist>, key: &str| -> Result<RawDist, StudyError> {
            v.clone().ok_or_else(|| {
                self.error(
                    &at.key(key),
                    "is required (a distribution), unless subjects = \"file.csv\" gives measured subjects",
                )
            })
        };
        let body_mass_kg = self.distribution(
            &required(&raw.body_mass_kg, "body_mass_kg")?,
            &at.key("body_mass_kg"),
            Rule::Positive,
        )?;
        let seat_load_fraction = self.distribution(
            &required(&raw.seat_load_fraction, "seat_load_fraction")?,
            &at.key("seat_load_fraction"),
            Rule::Fraction,
        )?;
        let mut branches = Vec::new();
        for (i, b) in raw.branch.iter().enumerate() {
            let bp = at.key("branch").index(i);
            branches.push(PopulationBranch {
                mass_fraction: self.distribution(&b.mass_fraction, &bp.key("mass_fraction"), Rule::Fraction)?,
                frequency_hz: self.distribution(&b.frequency_hz, &bp.key("frequency_hz"), Rule::Positive)?,
                damping_ratio: self.distribution(&b.damping_ratio, &bp.key("damping_ratio"), Rule::NonNegative)?,
            });
        }
        let mut population = Population {
            size: raw.size as u64,
            body_mass_kg,
            seat_load_fraction,
            branches,
            cholesky: None,
            softening: None,
            subjects: None,
            prepared: Prepared::default(),
            shared: SharedSamples::default(),
        };
        if let Some(c) = &raw.correlation {
            let ck = at.key("correlation");
            let names = population.input_names();
            let inputs = population.inputs();
            let random: Vec<&String> = names
                .iter()
                .zip(&inputs)
                .filter(|(_, d)| d.is_random())
                .map(|(n, _)| n)
                .collect();
            let mut index = Vec::new();
            for name in &c.inputs {
                match random.iter().position(|n| *n == name) {
                    Some(i) if !index.contains(&i) => index.push(i),
                    Some(_) => return Err(self.error(&ck.key("inputs"), format!("\"{name}\" is named twice"))),
                    None => {
                        let list: Vec<String> = random.iter().map(|n| format!("\"{n}\"")).collect();
                        return Err(self.error(
                            &ck.key("inputs"),
                            format!(
                                "\"{name}\" is not a random input of this population; random inputs: {}",
                                list.join(", ")
                            ),
                        ));
                    }
                }
            }
            let n = index.len();
            if c.matrix.len() != n || c.matrix.iter().any(|r| r.len() != n) {
                return Err(self.error(
                    &ck.key("matrix"),
                    format!("must be {n} × {n}, one row and column per input"),
                ));
            }
            for i in 0..n {
                if (c.matrix[i][i] - 1.0).abs() > 1e-12 {
                    return Err(self.error(
                        &ck.key("matrix"),
                        format!("diagonal entries must be 1, row {} has {}", i + 1, c.matrix[i][i]),
                    ));
                }
                for j in 0..n {
                    let v = c.matrix[i][j];
                    if !(v.is_finite() && v.abs() <= 1.0) || (v - c.matrix[j][i]).abs() > 1e-12 {
                        return Err(self.error(&ck.key("matrix"), "must be symmetric with entries in [-1, 1]"));
                    }
                }
            }
            // Full matrix over all random inputs: identity outside the named block.
            let m = random.len();
            let mut full = vec![vec![0.0; m]; m];
            for (i, row) in full.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            for a in 0..n {
                for b in 0..n {
                    full[index[a]][index[b]] = c.matrix[a][b];
                }
            }
            let l = cholesky(&full).map_err(|_| {
                self.error(
                    &ck.key("matrix"),
                    "is not positive definite (not a valid correlation matrix)",
                )
            })?;
            population.cholesky = Some(l);
        }
        self.softening(raw, at, &mut population)?;
        Ok(population)
    }

    fn softening(&self, raw: &RawPopulation, at: &KeyPath, population: &mut Population) -> Result<(), StudyError> {
        if let Some(s) = &raw.softening {
            let sk = at.key("softening");
            let reference = self.positive(&sk.key("reference_rms_ms2"), s.reference_rms_ms2)?;
            if !(s.exponent.is_finite() && s.exponent.abs() <= 2.0) {
                return Err(self.error(
                    &sk.key("exponent"),
                    format!("must be a finite number in [-2, 2], got {}", s.exponent),
                ));
            }
            population.softening = Some(Softening {
                reference_rms_m_per_s2: reference,
                exponent: s.exponent,
            });
        }
        Ok(())
    }

    /// A population of measured subjects from a CSV file (bootstrap).
    fn bootstrap_population(&self, raw: &RawPopulation, file: &str, at: &KeyPath) -> Result<Population, StudyError> {
        let key = at.key("subjects");
        for (k, set) in [
            ("body_mass_kg", raw.body_mass_kg.is_some()),
            ("seat_load_fraction", raw.seat_load_fraction.is_some()),
            ("branch", !raw.branch.is_empty()),
            ("correlation", raw.correlation.is_some()),
        ] {
            if set {
                return Err(self.error(
                    &at.key(k),
                    "has no meaning with subjects = \"file.csv\" (the file gives every occupant parameter)",
                ));
            }
        }
        let (path, text) = self.read_input(&key, file)?;
        let shown = path.display().to_string();
        let dialect = csv_text::Dialect::detect(&text).map_err(|e| self.error(&key, format!("{shown}: {e}")))?;
        let mut lines = csv_text::data_lines(&text);
        let Some((_, header)) = lines.next() else {
            return Err(self.error(&key, format!("{shown} is empty")));
        };
        let names = dialect.cells(header);
        let col = |n: &str| names.iter().position(|x| *x == n);
        let mut branches = 0;
        while col(&format!("branch{}_mass_fraction", branches + 1)).is_some() {
            branches += 1;
        }
        let mut wanted = vec!["body_mass_kg".to_owned(), "seat_load_fraction".to_owned()];
        for p in 1..=branches {
            wanted.push(format!("branch{p}_mass_fraction"));
            wanted.push(format!("branch{p}_frequency_hz"));
            wanted.push(format!("branch{p}_damping_ratio"));
        }
        let mut index = Vec::new();
        for w in &wanted {
            match col(w) {
                Some(i) => index.push(i),
                None => {
                    return Err(self.error(
                        &key,
                        format!("{shown}:1: missing column {w} (columns: body_mass_kg, seat_load_fraction, branch1_mass_fraction, branch1_frequency_hz, branch1_damping_ratio, ...)"),
                    ));
                }
            }
        }
        let mut subjects = Vec::new();
        for (line, l) in lines {
            let fields = dialect.cells(l);
            let mut v = Vec::with_capacity(index.len());
            for (w, &i) in wanted.iter().zip(&index) {
                let x: f64 = fields
                    .get(i)
                    .and_then(|f| f.parse().ok())
                    .filter(|x: &f64| x.is_finite())
                    .ok_or_else(|| self.error(&key, format!("{shown}:{line}: {w} is not a finite number")))?;
                let ok = match w.as_str() {
                    "seat_load_fraction" => x > 0.0 && x <= 1.0,
                    n if n.ends_with("_mass_fraction") => x > 0.0 && x <= 1.0,
                    n if n.ends_with("_damping_ratio") => x >= 0.0,
                    _ => x > 0.0,
                };
                if !ok {
                    return Err(self.error(&key, format!("{shown}:{line}: {w} = {x} is out of range")));
                }
                v.push(x);
            }
            let s = OccupantSample {
                body_mass_kg: v[0],
                seat_load_fraction: v[1],
                branches: v[2..].chunks(3).map(|c| (c[0], c[1], c[2])).collect(),
            };
            if s.frame_mass_kg() < 0.0 {
                return Err(self.error(
                    &key,
                    format!("{shown}:{line}: branch mass fractions sum to more than 1"),
                ));
            }
            subjects.push(s);
        }
        if subjects.is_empty() {
            return Err(self.error(&key, format!("{shown} has a header but no subjects")));
        }
        let median = |f: &dyn Fn(&OccupantSample) -> f64| {
            let mut v: Vec<f64> = subjects.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            Distribution::Fixed(v[(v.len() - 1) / 2])
        };
        let mut population = Population {
            size: raw.size as u64,
            body_mass_kg: median(&|s| s.body_mass_kg),
            seat_load_fraction: median(&|s| s.seat_load_fraction),
            branches: (0..branches)
                .map(|p| PopulationBranch {
                    mass_fraction: median(&|s: &OccupantSample| s.branches[p].0),
                    frequency_hz: median(&|s: &OccupantSample| s.branches[p].1),
                    damping_ratio: median(&|s: &OccupantSample| s.branches[p].2),
                })
                .collect(),
            cholesky: None,
            softening: None,
            subjects: Some(subjects),
            prepared: Prepared::default(),
            shared: SharedSamples::default(),
        };
        self.softening(raw, at, &mut population)?;
        Ok(population)
    }
}

/// What a population input must satisfy.
#[derive(Debug, Clone, Copy)]
enum Rule {
    Positive,
    NonNegative,
    Fraction,
}

impl Rule {
    fn describe(self) -> &'static str {
        match self {
            Rule::Positive => "a finite number > 0",
            Rule::NonNegative => "a finite number >= 0",
            Rule::Fraction => "in (0, 1]",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn population(correlated: bool) -> Population {
        let normal = |mean, sd| Distribution::Normal {
            mean,
            sd,
            bounds: Bounds::default(),
        };
        let mut p = Population {
            size: 10,
            body_mass_kg: normal(75.0, 12.0),
            seat_load_fraction: Distribution::Fixed(0.8),
            branches: vec![PopulationBranch {
                mass_fraction: Distribution::Fixed(0.7),
                frequency_hz: normal(5.0, 0.5),
                damping_ratio: Distribution::Fixed(0.4),
            }],
            cholesky: None,
            softening: None,
            subjects: None,
            prepared: Prepared::default(),
            shared: SharedSamples::default(),
        };
        if correlated {
            // Random inputs: body mass, branch-1 frequency.
            p.cholesky = Some(cholesky(&[vec![1.0, -0.6], vec![-0.6, 1.0]]).unwrap());
        }
        p
    }

    #[test]
    fn samples_depend_only_on_seed_and_index() {
        let p = population(false);
        assert_eq!(p.sample(42, 17), p.sample(42, 17));
        assert_ne!(p.sample(42, 17), p.sample(42, 18));
        assert_ne!(p.sample(42, 17), p.sample(43, 17));
        let s = p.sample(1, 0);
        assert_eq!(s.seat_load_fraction, 0.8);
        assert!((s.frame_mass_kg() - 0.3 * s.seated_mass_kg()).abs() < 1e-12);
        let body = s.body(1.0).unwrap();
        assert!((crate::body::BodyModel::static_mass_kg(&body) - s.seated_mass_kg()).abs() < 1e-9);
    }

    #[test]
    fn copula_gives_the_requested_correlation() {
        let p = population(true);
        let n = 20_000;
        let xs: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let s = p.sample(7, i);
                (s.body_mass_kg, s.branches[0].1)
            })
            .collect();
        let (mx, my) = (
            xs.iter().map(|v| v.0).sum::<f64>() / n as f64,
            xs.iter().map(|v| v.1).sum::<f64>() / n as f64,
        );
        let cov: f64 = xs.iter().map(|v| (v.0 - mx) * (v.1 - my)).sum::<f64>() / n as f64;
        let sx = (xs.iter().map(|v| (v.0 - mx).powi(2)).sum::<f64>() / n as f64).sqrt();
        let sy = (xs.iter().map(|v| (v.1 - my).powi(2)).sum::<f64>() / n as f64).sqrt();
        let r = cov / (sx * sy);
        // Normal marginals: Pearson correlation = copula correlation; 3 standard errors ≈ 0.02.
        assert!((r + 0.6).abs() < 0.02, "r = {r}");
        assert!((mx - 75.0).abs() < 0.3 && (sx - 12.0).abs() < 0.3);
    }

    #[test]
    fn overflowing_mass_fractions_are_a_reason_not_a_panic() {
        let mut p = population(false);
        p.branches[0].mass_fraction = Distribution::Fixed(1.2);
        let err = p.sample(1, 0).body(1.0).unwrap_err();
        assert!(err.contains("sum to 1.2"), "{err}");
    }

    #[test]
    fn cholesky_rejects_a_non_positive_definite_matrix() {
        assert!(cholesky(&[vec![1.0, 1.2], vec![1.2, 1.0]]).is_err());
    }
}
