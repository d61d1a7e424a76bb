//! Robust statistics of an objective over a population, in memory that does not grow with the
//! number of samples.
//!
//! - count, mean and standard deviation (sample, n − 1) by Welford's update, max and min exactly;
//! - percentiles (p5, p50, p95, ...) from a logarithmic-bucket quantile sketch with relative
//!   accuracy [`RELATIVE_ACCURACY`]: a value x > 0 falls in bucket i = ⌈ln x / ln γ⌉,
//!   γ = (1 + a)/(1 − a), represented by 2γ^i/(γ + 1); so the reported p-quantile is within a
//!   relative 1e-4 of the exact nearest-rank sample quantile x₍⌈p·n⌉₎ (Masson, Rim & Lee, "DDSketch",
//!   VLDB 2019). Memory is bounded by the value range (about 11 500 buckets per decade actually
//!   occupied), not by n. Zeros and negative values have their own buckets.
//!
//! Sketches merge exactly (bucket counts add), so shards of a study combine into the same
//! percentiles as one run.

use serde::{Deserialize, Serialize};

/// Relative accuracy of reported percentiles.
pub const RELATIVE_ACCURACY: f64 = 1e-4;

/// Streaming summary of one objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectiveStats {
    count: u64,
    #[serde(with = "super::exact")]
    mean: f64,
    #[serde(with = "super::exact")]
    m2: f64,
    /// +∞ until the first value (so checkpoints must keep non-finite values: [`super::exact`]).
    #[serde(with = "super::exact")]
    min: f64,
    #[serde(with = "super::exact")]
    max: f64,
    /// Occupied buckets of the positive values, as (bucket, count) in increasing bucket order.
    positive: Buckets,
    /// The same for the absolute values of the negative ones.
    negative: Buckets,
    zeros: u64,
}

/// Occupied buckets as (bucket, count), sorted by bucket, each bucket once: a block of values is
/// added by one merge of two sorted lists, linear in their lengths.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
struct Buckets(Vec<(i32, u64)>);

impl Buckets {
    /// Add one value's bucket (binary search and insert: for rare values).
    fn add_one(&mut self, key: i32) {
        match self.0.binary_search_by_key(&key, |&(k, _)| k) {
            Ok(i) => self.0[i].1 += 1,
            Err(i) => self.0.insert(i, (key, 1)),
        }
    }

    /// Add sorted (bucket, count) runs, each bucket once.
    fn add_sorted(&mut self, runs: impl ExactSizeIterator<Item = (i32, u64)>) {
        if runs.len() == 0 {
            return;
        }
        let old = std::mem::take(&mut self.0);
        let mut merged = Vec::with_capacity(old.len() + runs.len());
        let mut old = old.into_iter().peekable();
        for (k, n) in runs {
            while let Some(&(ko, no)) = old.peek() {
                if ko >= k {
                    break;
                }
                merged.push((ko, no));
                old.next();
            }
            match old.peek() {
                Some(&(ko, no)) if ko == k => {
                    merged.push((k, no + n));
                    old.next();
                }
                _ => merged.push((k, n)),
            }
        }
        merged.extend(old);
        self.0 = merged;
    }

    fn iter(&self) -> std::slice::Iter<'_, (i32, u64)> {
        self.0.iter()
    }
}

impl Default for ObjectiveStats {
    fn default() -> Self {
        Self {
            count: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            positive: Buckets::default(),
            negative: Buckets::default(),
            zeros: 0,
        }
    }
}

/// Reusable buffers of [`ObjectiveStats::push_all`].
#[derive(Debug, Clone, Default)]
pub struct BucketScratch {
    keys: Vec<i32>,
    counts: Vec<u32>,
    runs: Vec<(i32, u64)>,
}

fn gamma_ln() -> f64 {
    ((1.0 + RELATIVE_ACCURACY) / (1.0 - RELATIVE_ACCURACY)).ln()
}

fn bucket(x: f64) -> i32 {
    (x.ln() / gamma_ln()).ceil() as i32
}

fn representative(i: i32) -> f64 {
    let g = gamma_ln().exp();
    2.0 * (f64::from(i) * gamma_ln()).exp() / (g + 1.0)
}

impl ObjectiveStats {
    /// Add one finite value (non-finite values are ignored: callers mark such samples failed).
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.add_moments(x);
        if x > 0.0 {
            self.positive.add_one(bucket(x));
        } else if x < 0.0 {
            self.negative.add_one(bucket(-x));
        } else {
            self.zeros += 1;
        }
    }

    /// [`ObjectiveStats::push`] of every value in order, with the same result (the moments are
    /// updated value by value in the same order). The positive values' buckets are gathered in
    /// `scratch`, counted, and merged into the store at once: linear in the store's size, instead
    /// of one search and insertion per value. A block's buckets usually span a few thousand
    /// indices (a 1e-4 sketch over a factor of 2 or 3), so they are counted in an array over that
    /// span; a wider spread is sorted instead.
    pub fn push_all(&mut self, values: impl IntoIterator<Item = f64>, scratch: &mut BucketScratch) {
        let keys = &mut scratch.keys;
        keys.clear();
        scratch.runs.clear();
        for x in values {
            if !x.is_finite() {
                continue;
            }
            self.add_moments(x);
            if x > 0.0 {
                keys.push(bucket(x));
            } else if x < 0.0 {
                // Rare (the objectives are magnitudes): counted directly.
                self.negative.add_one(bucket(-x));
            } else {
                self.zeros += 1;
            }
        }
        let (Some(&lo), Some(&hi)) = (keys.iter().min(), keys.iter().max()) else {
            return;
        };
        let span = (i64::from(hi) - i64::from(lo)) as usize + 1;
        if span <= 8 * keys.len() + 64 {
            let counts = &mut scratch.counts;
            counts.clear();
            counts.resize(span, 0);
            for &k in keys.iter() {
                counts[(k - lo) as usize] += 1;
            }
            scratch.runs.extend(
                counts
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .map(|(i, n)| (lo + i as i32, u64::from(*n))),
            );
        } else {
            keys.sort_unstable();
            scratch
                .runs
                .extend(keys.chunk_by(|a, b| a == b).map(|r| (r[0], r.len() as u64)));
        }
        self.positive.add_sorted(scratch.runs.drain(..));
    }

    /// Count, Welford's mean and M2, min and max of one more finite value.
    #[inline]
    fn add_moments(&mut self, x: f64) {
        self.count += 1;
        let d = x - self.mean;
        self.mean += d / self.count as f64;
        self.m2 += d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// Combine with the summary of another set of values (Chan et al.'s pairwise update).
    pub fn merge(&mut self, other: &ObjectiveStats) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = other.clone();
            return;
        }
        let (na, nb) = (self.count as f64, other.count as f64);
        let n = na + nb;
        let d = other.mean - self.mean;
        self.mean += d * nb / n;
        self.m2 += other.m2 + d * d * na * nb / n;
        self.count += other.count;
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
        self.positive.add_sorted(other.positive.iter().copied());
        self.negative.add_sorted(other.negative.iter().copied());
        self.zeros += other.zeros;
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// Mean; NaN when empty.
    pub fn mean(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.mean }
    }

    /// Sample standard deviation (n − 1); NaN with fewer than two values.
    pub fn sd(&self) -> f64 {
        if self.count < 2 {
            f64::NAN
        } else {
            (self.m2 / (self.count - 1) as f64).sqrt()
        }
    }

    pub fn min(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.min }
    }

    pub fn max(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.max }
    }

    /// The share of values above zero (exact: the positive buckets' counts over all); NaN when
    /// empty.
    pub fn share_positive(&self) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        self.positive.0.iter().map(|&(_, c)| c).sum::<u64>() as f64 / self.count as f64
    }

    /// The nearest-rank p-quantile (p in [0, 1]) to within [`RELATIVE_ACCURACY`]; NaN when empty.
    /// The extreme ranks return the exact min and max.
    pub fn quantile(&self, p: f64) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        let rank = ((p * self.count as f64).ceil() as u64).clamp(1, self.count);
        if rank == 1 {
            return self.min;
        }
        if rank == self.count {
            return self.max;
        }
        let mut seen = 0u64;
        // Negative values, most negative first (largest bucket of |x| first).
        for (k, v) in self.negative.iter().rev() {
            seen += v;
            if seen >= rank {
                return (-representative(*k)).clamp(self.min, self.max);
            }
        }
        seen += self.zeros;
        if seen >= rank {
            return 0.0;
        }
        for (k, v) in self.positive.iter() {
            seen += v;
            if seen >= rank {
                return representative(*k).clamp(self.min, self.max);
            }
        }
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn exact_quantile(sorted: &[f64], p: f64) -> f64 {
        let n = sorted.len();
        let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
        sorted[rank - 1]
    }

    #[test]
    fn quantiles_are_within_the_stated_relative_accuracy() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let values: Vec<f64> = (0..20_000).map(|_| rng.random_range(0.5..300.0)).collect();
        let mut s = ObjectiveStats::default();
        values.iter().for_each(|&v| s.push(v));
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        for p in [0.0, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0] {
            let exact = exact_quantile(&sorted, p);
            let got = s.quantile(p);
            assert!(
                (got - exact).abs() <= RELATIVE_ACCURACY * exact,
                "p {p}: {got} vs {exact}"
            );
        }
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
        assert!((s.mean() - mean).abs() < 1e-9 * mean);
        assert!((s.sd() - var.sqrt()).abs() < 1e-9 * var.sqrt());
        assert_eq!(s.max(), sorted[sorted.len() - 1]);
    }

    #[test]
    fn push_all_equals_pushing_one_by_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut values: Vec<f64> = (0..3000).map(|_| rng.random_range(-5.0..400.0)).collect();
        values.extend([0.0, f64::NAN, 7.25, 7.25, f64::INFINITY, -0.0]);
        let (mut one, mut all) = (ObjectiveStats::default(), ObjectiveStats::default());
        values.iter().for_each(|&v| one.push(v));
        let mut scratch = BucketScratch::default();
        all.push_all(values[..1000].iter().copied(), &mut scratch);
        all.push_all(values[1000..].iter().copied(), &mut scratch);
        // A block spread wider than its count (sorted, not counted) gives the same store too.
        let wide = [1e-30, 1e30, 3.0, 1e-30];
        wide.iter().for_each(|&v| one.push(v));
        all.push_all(wide.iter().copied(), &mut scratch);
        // Bit for bit: the moments in the same order, the same bucket counts.
        assert_eq!(one, all);
    }

    #[test]
    fn merged_bucket_runs_are_sorted_unique_and_count_everything() {
        let mut b = Buckets::default();
        b.add_sorted([(3, 1), (7, 2)].into_iter());
        b.add_sorted([(1, 1), (3, 4), (5, 1), (9, 1)].into_iter());
        b.add_one(7);
        b.add_one(0);
        b.add_sorted(std::iter::empty());
        assert_eq!(b.0, vec![(0, 1), (1, 1), (3, 5), (5, 1), (7, 3), (9, 1)]);
    }

    #[test]
    fn merging_two_halves_equals_one_pass() {
        let values: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 1000) as f64 / 10.0 - 20.0).collect();
        let (mut a, mut b, mut all) = (
            ObjectiveStats::default(),
            ObjectiveStats::default(),
            ObjectiveStats::default(),
        );
        values[..2000].iter().for_each(|&v| a.push(v));
        values[2000..].iter().for_each(|&v| b.push(v));
        values.iter().for_each(|&v| all.push(v));
        a.merge(&b);
        assert_eq!(a.count(), all.count());
        assert!((a.mean() - all.mean()).abs() < 1e-12);
        assert!((a.sd() - all.sd()).abs() < 1e-10);
        for p in [0.05, 0.5, 0.95] {
            assert_eq!(a.quantile(p), all.quantile(p));
        }
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        // Values include negatives and zero.
        for p in [0.05, 0.2, 0.5, 0.95] {
            let exact = exact_quantile(&sorted, p);
            assert!((all.quantile(p) - exact).abs() <= RELATIVE_ACCURACY * exact.abs() + 1e-300);
        }
    }
}
