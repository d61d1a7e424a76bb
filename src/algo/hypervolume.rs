//! Pareto tools for minimisation: dominance, Deb's fast non-dominated sort, crowding distance and the
//! exact hypervolume indicator.
//!
//! Dominance (minimisation): a ≺ b ⇔ aᵢ ≤ bᵢ for every objective i and aⱼ < bⱼ for some j.
//!
//! Hypervolume of a point set P with respect to a reference point r:
//!
//! ```text
//!     HV(P; r) = λ( ∪_{p ∈ P, p < r} [p₁, r₁] × … × [p_d, r_d] )      (λ = Lebesgue measure)
//! ```
//!
//! Points that do not strictly dominate r in every coordinate add nothing and are ignored. HV is in
//! the product of the objectives' units. Algorithms, all exact:
//!
//! - d = 1: r₁ − min p₁;
//! - d = 2: sort by the first objective and sweep the staircase, O(n log n);
//! - d = 3: slice along the third objective and keep the 2-D staircase of the points seen so far in a
//!   sorted vector; inserting a point updates the staircase area by the area it adds
//!   (Beume, Fonseca, López-Ibáñez, Paquete, Vahrenhold, "On the complexity of computing the
//!   hypervolume indicator", IEEE TEC 13(5), 2009). O(n log n) comparisons plus O(n²) worst-case
//!   element moves in the vector (memmove, negligible for n up to ~10⁴);
//! - d ≥ 4: hypervolume by slicing objectives (HSO; While, Hingston, Barone, Huband, "A faster
//!   algorithm for calculating hypervolume", IEEE TEC 10(1), 2006): slice along the last objective,
//!   keep the non-dominated projection of the points below the slice, recurse down to the 3-D case.
//!   Cost O(n^(d−2) log n) in the worst case: fine for a few hundred points in 4–5 objectives, not
//!   meant for large many-objective fronts.
//!
//! Fast non-dominated sort: Deb, Pratap, Agarwal, Meyarivan, "A fast and elitist multiobjective
//! genetic algorithm: NSGA-II", IEEE TEC 6(2), 2002, §III-A, O(M N²). Crowding distance: same
//! paper, §III-B.

use thiserror::Error;

/// Why a hypervolume cannot be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HypervolumeError {
    /// The reference point has no coordinates.
    #[error("the reference point must have at least one coordinate")]
    EmptyReference,
    /// A coordinate of the reference point is NaN or infinite.
    #[error("reference point coordinate {index} is not finite: {value}")]
    NonFiniteReference { index: usize, value: f64 },
    /// A point has a different number of objectives than the reference point.
    #[error("point {index} has {got} objectives, the reference point has {expected}")]
    DimensionMismatch { index: usize, expected: usize, got: usize },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} has a non-finite objective: {value}")]
    NonFinitePoint { index: usize, value: f64 },
}

/// Pareto dominance for minimisation: `a` is no worse than `b` in every objective and better in one.
/// Comparisons with NaN are false, so a NaN objective never dominates nor is dominated through that
/// objective.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    debug_assert_eq!(a.len(), b.len());
    let mut strictly = false;
    for (x, y) in a.iter().zip(b) {
        if x > y || x.is_nan() || y.is_nan() {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// Exact hypervolume of `points` (minimisation) with respect to `reference`.
///
/// Points that do not strictly dominate the reference point in every objective are ignored; an
/// empty set (or one with no such point) has hypervolume 0.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> Result<f64, HypervolumeError> {
    let d = reference.len();
    if d == 0 {
        return Err(HypervolumeError::EmptyReference);
    }
    if let Some((index, &value)) = reference.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(HypervolumeError::NonFiniteReference { index, value });
    }
    for (index, p) in points.iter().enumerate() {
        if p.len() != d {
            return Err(HypervolumeError::DimensionMismatch {
                index,
                expected: d,
                got: p.len(),
            });
        }
        if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
            return Err(HypervolumeError::NonFinitePoint { index, value });
        }
    }
    let inside = |p: &&Vec<f64>| p.iter().zip(reference).all(|(x, r)| x < r);
    Ok(match d {
        1 => points
            .iter()
            .filter(inside)
            .map(|p| reference[0] - p[0])
            .fold(0.0, f64::max),
        2 => {
            let mut pts: Vec<[f64; 2]> = points.iter().filter(inside).map(|p| [p[0], p[1]]).collect();
            hv2(&mut pts, [reference[0], reference[1]])
        }
        3 => {
            let mut pts: Vec<[f64; 3]> = points.iter().filter(inside).map(|p| [p[0], p[1], p[2]]).collect();
            hv3(&mut pts, [reference[0], reference[1], reference[2]])
        }
        _ => {
            let pts: Vec<Vec<f64>> = points.iter().filter(inside).cloned().collect();
            hv_slicing(pts, reference)
        }
    })
}

/// 2-D sweep. Every point is strictly inside the reference box.
fn hv2(points: &mut [[f64; 2]], r: [f64; 2]) -> f64 {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut best_y = r[1];
    for p in points.iter() {
        if p[1] < best_y {
            area += (r[0] - p[0]) * (best_y - p[1]);
            best_y = p[1];
        }
    }
    area
}

/// A 2-D staircase (x strictly increasing, y strictly decreasing) with its dominated area inside
/// the reference box, updated point by point.
struct Staircase {
    r: [f64; 2],
    steps: Vec<[f64; 2]>,
    area: f64,
}

impl Staircase {
    fn new(r: [f64; 2]) -> Self {
        Staircase {
            r,
            steps: Vec::new(),
            area: 0.0,
        }
    }

    /// Adds a point strictly inside the box; a weakly dominated point changes nothing.
    fn insert(&mut self, x: f64, y: f64) {
        let idx = self.steps.partition_point(|q| q[0] < x);
        if idx > 0 && self.steps[idx - 1][1] <= y {
            return;
        }
        if idx < self.steps.len() && self.steps[idx][0] == x && self.steps[idx][1] <= y {
            return;
        }
        // Level of the staircase just right of x before the insertion.
        let mut level = if idx > 0 { self.steps[idx - 1][1] } else { self.r[1] };
        let mut from_x = x;
        let mut end = idx;
        while end < self.steps.len() {
            let s = self.steps[end];
            self.area += (level - y) * (s[0] - from_x);
            if s[1] > y {
                // Now dominated by (x, y): its step is taken over.
                level = s[1];
                from_x = s[0];
                end += 1;
            } else {
                break;
            }
        }
        if end == self.steps.len() {
            self.area += (level - y) * (self.r[0] - from_x);
        }
        self.steps.splice(idx..end, std::iter::once([x, y]));
    }
}

/// 3-D slice-and-sweep. Every point is strictly inside the reference box.
fn hv3(points: &mut [[f64; 3]], r: [f64; 3]) -> f64 {
    points.sort_by(|a, b| a[2].total_cmp(&b[2]));
    let mut stairs = Staircase::new([r[0], r[1]]);
    let mut volume = 0.0;
    for i in 0..points.len() {
        let p = points[i];
        stairs.insert(p[0], p[1]);
        let next_z = if i + 1 < points.len() { points[i + 1][2] } else { r[2] };
        volume += stairs.area * (next_z - p[2]);
    }
    volume
}

/// HSO for d ≥ 4: slice along the last objective. Every point is strictly inside the box.
fn hv_slicing(mut points: Vec<Vec<f64>>, r: &[f64]) -> f64 {
    let d = r.len();
    match d {
        2 => {
            let mut pts: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
            return hv2(&mut pts, [r[0], r[1]]);
        }
        3 => {
            let mut pts: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], p[2]]).collect();
            return hv3(&mut pts, [r[0], r[1], r[2]]);
        }
        _ => {}
    }
    points.sort_by(|a, b| a[d - 1].total_cmp(&b[d - 1]));
    let lower = &r[..d - 1];
    let mut active: Vec<Vec<f64>> = Vec::new();
    let mut volume = 0.0;
    for i in 0..points.len() {
        let projected = &points[i][..d - 1];
        let weakly_dominated = active.iter().any(|a| a.iter().zip(projected).all(|(x, y)| x <= y));
        if !weakly_dominated {
            active.retain(|a| !dominates(projected, a));
            active.push(projected.to_vec());
        }
        let next_z = if i + 1 < points.len() {
            points[i + 1][d - 1]
        } else {
            r[d - 1]
        };
        let dz = next_z - points[i][d - 1];
        if dz > 0.0 {
            volume += hv_slicing(active.clone(), lower) * dz;
        }
    }
    volume
}

/// Deb's fast non-dominated sort (minimisation): fronts of indices into `objs`, best first, each
/// front in increasing index order. Front 0 holds the points no other point dominates; front k the
/// points dominated only by points of fronts < k.
pub fn non_dominated_sort(objs: &[Vec<f64>]) -> Vec<Vec<usize>> {
    non_dominated_sort_by(objs.len(), |a, b| dominates(&objs[a], &objs[b]))
}

/// Deb's fast non-dominated sort for any strict partial order: `dominates(a, b)` tells whether item
/// `a` dominates item `b` (used with constraint-domination in NSGA-II). O(n²) calls.
pub fn non_dominated_sort_by(n: usize, dominates: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let mut dominated_by_me: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count_dominating_me = vec![0usize; n];
    for p in 0..n {
        for q in (p + 1)..n {
            if dominates(p, q) {
                dominated_by_me[p].push(q);
                count_dominating_me[q] += 1;
            } else if dominates(q, p) {
                dominated_by_me[q].push(p);
                count_dominating_me[p] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&p| count_dominating_me[p] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            for &q in &dominated_by_me[p] {
                count_dominating_me[q] -= 1;
                if count_dominating_me[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Crowding distance of the members of one front (Deb et al. 2002, §III-B), in the order of
/// `front`: for each objective, sort the front, give the two extremes +∞ and every other member the
/// normalised gap between its neighbours, (f_{next} − f_{prev}) / (f_max − f_min); sum over
/// objectives. An objective on which the whole front is equal carries no information and is
/// skipped (it gives no member +∞). Fronts of one or two members are all +∞. Ties are ordered by
/// index, so the result is deterministic.
pub fn crowding_distance(objs: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = objs[front[0]].len();
    let mut distance = vec![0.0; n];
    let mut order: Vec<usize> = (0..n).collect();
    let columns = (0..m).map(|k| front.iter().map(|&i| objs[i][k]).collect::<Vec<f64>>());
    for column in columns {
        order.sort_by(|&a, &b| column[a].total_cmp(&column[b]).then(front[a].cmp(&front[b])));
        let range = column[order[n - 1]] - column[order[0]];
        if !(range > 0.0 && range.is_finite()) {
            continue;
        }
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        for w in order.windows(3) {
            distance[w[1]] += (column[w[2]] - column[w[0]]) / range;
        }
    }
    distance
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Independent check 1: inclusion–exclusion over all 2ⁿ − 1 subsets (the volume of an
    /// intersection of boxes [p, r] is Π (rᵢ − max pᵢ)). For n ≤ ~14.
    fn hv_inclusion_exclusion(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let pts: Vec<&Vec<f64>> = points.iter().filter(|p| p.iter().zip(r).all(|(x, y)| x < y)).collect();
        let n = pts.len();
        let mut total = 0.0;
        for mask in 1u32..(1 << n) {
            let mut corner = vec![f64::NEG_INFINITY; r.len()];
            for (i, p) in pts.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    for (c, x) in corner.iter_mut().zip(p.iter()) {
                        *c = c.max(*x);
                    }
                }
            }
            let vol: f64 = corner.iter().zip(r).map(|(c, ri)| ri - c).product();
            if mask.count_ones() % 2 == 1 {
                total += vol;
            } else {
                total -= vol;
            }
        }
        total
    }

    /// Independent check 2: exact union of boxes on the grid of all distinct coordinates: a grid
    /// cell is covered iff some point is ≤ its lower corner. O(nᵈ · n).
    fn hv_grid(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let d = r.len();
        let pts: Vec<&Vec<f64>> = points.iter().filter(|p| p.iter().zip(r).all(|(x, y)| x < y)).collect();
        let axes: Vec<Vec<f64>> = (0..d)
            .map(|k| {
                let mut a: Vec<f64> = pts.iter().map(|p| p[k]).chain(std::iter::once(r[k])).collect();
                a.sort_by(f64::total_cmp);
                a.dedup();
                a
            })
            .collect();
        let mut idx = vec![0usize; d];
        let mut total = 0.0;
        if axes.iter().any(|a| a.len() < 2) {
            return 0.0;
        }
        loop {
            let lower: Vec<f64> = (0..d).map(|k| axes[k][idx[k]]).collect();
            if pts.iter().any(|p| p.iter().zip(&lower).all(|(x, l)| x <= l)) {
                total += (0..d).map(|k| axes[k][idx[k] + 1] - axes[k][idx[k]]).product::<f64>();
            }
            let mut k = 0;
            loop {
                idx[k] += 1;
                if idx[k] + 1 < axes[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
                if k == d {
                    return total;
                }
            }
        }
    }

    fn random_points(rng: &mut ChaCha8Rng, n: usize, d: usize, grid: bool) -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| {
                (0..d)
                    .map(|_| {
                        if grid {
                            // Coarse values so ties and duplicates occur.
                            f64::from(rng.random_range(0..6u8)) * 0.2
                        } else {
                            rng.random::<f64>() * 1.2 - 0.1
                        }
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn known_values() {
        // Two boxes [0,2]x[1,2] ∪ [1,2]x[0,2] with reference (2,2): 2 + 2 − 1 = 3.
        let pts = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        assert_relative_eq!(hypervolume(&pts, &[2.0, 2.0]).unwrap(), 3.0, epsilon = 1e-15);
        // One point: the box volume, in every dimension.
        for d in 1..=6 {
            let p = vec![vec![0.5; d]];
            let r = vec![1.0; d];
            assert_relative_eq!(hypervolume(&p, &r).unwrap(), 0.5f64.powi(d as i32), epsilon = 1e-15);
        }
        // Points on or beyond the reference contribute nothing.
        let pts = vec![vec![1.0, 0.0], vec![0.0, 3.0], vec![0.5, 0.5]];
        assert_relative_eq!(hypervolume(&pts, &[1.0, 1.0]).unwrap(), 0.25, epsilon = 1e-15);
        assert_eq!(hypervolume(&[], &[1.0, 1.0]).unwrap(), 0.0);
    }

    #[test]
    fn errors_name_the_offender() {
        assert_eq!(hypervolume(&[], &[]), Err(HypervolumeError::EmptyReference));
        assert!(matches!(
            hypervolume(&[vec![0.0, 0.0], vec![0.0]], &[1.0, 1.0]),
            Err(HypervolumeError::DimensionMismatch {
                index: 1,
                expected: 2,
                got: 1
            })
        ));
        assert!(matches!(
            hypervolume(&[vec![0.0, f64::NAN]], &[1.0, 1.0]),
            Err(HypervolumeError::NonFinitePoint { index: 0, .. })
        ));
        assert!(matches!(
            hypervolume(&[vec![0.0, 0.0]], &[1.0, f64::INFINITY]),
            Err(HypervolumeError::NonFiniteReference { index: 1, .. })
        ));
    }

    /// Every exact algorithm (2-D sweep, 3-D slice-and-sweep, HSO for 4–5 objectives) agrees with
    /// inclusion–exclusion and the grid union on random sets, continuous and with ties.
    /// Tolerance 1e-12 relative: both sides are exact up to rounding.
    #[test]
    fn matches_brute_force_on_random_sets() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for d in 2..=5 {
            for trial in 0..60 {
                let n = 1 + trial % 11;
                let grid = trial % 3 == 0;
                let pts = random_points(&mut rng, n, d, grid);
                let r = vec![1.0; d];
                let hv = hypervolume(&pts, &r).unwrap();
                let ie = hv_inclusion_exclusion(&pts, &r);
                let gr = hv_grid(&pts, &r);
                assert_relative_eq!(hv, ie, epsilon = 1e-12, max_relative = 1e-12);
                assert_relative_eq!(hv, gr, epsilon = 1e-12, max_relative = 1e-12);
            }
        }
        // Larger 3-D sets against the grid union only (inclusion–exclusion is 2ⁿ).
        for _ in 0..10 {
            let pts = random_points(&mut rng, 40, 3, false);
            let r = [1.0, 1.0, 1.0];
            assert_relative_eq!(hypervolume(&pts, &r).unwrap(), hv_grid(&pts, &r), max_relative = 1e-12);
        }
    }

    /// The 3-D sweep and the HSO recursion are independent; check them against each other on a
    /// bigger set by embedding it in 4-D with a constant fourth objective.
    #[test]
    fn three_d_sweep_agrees_with_slicing() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let pts = random_points(&mut rng, 200, 3, false);
        let hv3 = hypervolume(&pts, &[1.1, 1.1, 1.1]).unwrap();
        let lifted: Vec<Vec<f64>> = pts.iter().map(|p| [p.as_slice(), &[0.0]].concat()).collect();
        let hv4 = hypervolume(&lifted, &[1.1, 1.1, 1.1, 1.0]).unwrap();
        assert_relative_eq!(hv3, hv4, max_relative = 1e-12);
    }

    /// The definition of the fronts, checked directly: front k is the set of points not dominated
    /// by any point outside fronts 0..k (peeling, O(n³)).
    fn fronts_by_peeling(objs: &[Vec<f64>]) -> Vec<Vec<usize>> {
        let mut left: Vec<usize> = (0..objs.len()).collect();
        let mut fronts = Vec::new();
        while !left.is_empty() {
            let front: Vec<usize> = left
                .iter()
                .copied()
                .filter(|&p| !left.iter().any(|&q| dominates(&objs[q], &objs[p])))
                .collect();
            left.retain(|p| !front.contains(p));
            fronts.push(front);
        }
        fronts
    }

    #[test]
    fn sort_matches_definition() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for trial in 0..200 {
            let d = 1 + trial % 4;
            let n = trial % 40;
            let pts = random_points(&mut rng, n, d, trial % 2 == 0);
            let fronts = non_dominated_sort(&pts);
            assert_eq!(fronts, fronts_by_peeling(&pts));
            // Every member of front k > 0 is dominated by a member of front k − 1.
            for k in 1..fronts.len() {
                for &p in &fronts[k] {
                    assert!(fronts[k - 1].iter().any(|&q| dominates(&pts[q], &pts[p])));
                }
            }
        }
    }

    #[test]
    fn crowding_distance_by_hand() {
        // Four points on the line f2 = 3 − f1, given out of order: the extremes are infinite; each
        // interior point has a neighbour gap of 2 (range 3) in both objectives: 2/3 + 2/3.
        let objs = vec![vec![0.0, 3.0], vec![1.0, 2.0], vec![2.0, 1.0], vec![3.0, 0.0]];
        let cd = crowding_distance(&objs, &[2, 0, 3, 1]);
        assert!(cd[1].is_infinite() && cd[2].is_infinite());
        assert_relative_eq!(cd[0], 4.0 / 3.0, epsilon = 1e-15);
        assert_relative_eq!(cd[3], 4.0 / 3.0, epsilon = 1e-15);
        assert!(crowding_distance(&objs, &[0, 1]).iter().all(|d| d.is_infinite()));
        // A constant objective is skipped: only the first objective gives infinities.
        let flat = vec![vec![0.0, 1.0], vec![1.0, 1.0], vec![3.0, 1.0]];
        let cd = crowding_distance(&flat, &[0, 1, 2]);
        assert!(cd[0].is_infinite() && cd[2].is_infinite());
        assert_relative_eq!(cd[1], 1.0, epsilon = 1e-15);
    }

    fn point_set(d: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        prop::collection::vec(prop::collection::vec(0.0f64..1.0, d), 0..25)
    }

    proptest! {
        /// Adding a point dominated by one already in the set leaves HV unchanged.
        #[test]
        fn dominated_point_changes_nothing(
            d in 2usize..5, seed in any::<u64>(), pick in any::<prop::sample::Index>(),
            bump in prop::collection::vec(0.0f64..0.3, 4),
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let pts = random_points(&mut rng, 1 + (seed % 20) as usize, d, false);
            let r = vec![1.2; d];
            let before = hypervolume(&pts, &r).unwrap();
            let base = &pts[pick.index(pts.len())];
            let worse: Vec<f64> = base.iter().zip(&bump).map(|(x, b)| x + b).collect();
            let mut more = pts.clone();
            more.push(worse);
            let after = hypervolume(&more, &r).unwrap();
            prop_assert!((after - before).abs() <= 1e-12 * (1.0 + before));
        }

        /// HV is monotone: adding any point never decreases it, and it never exceeds the box.
        #[test]
        fn monotone_and_bounded(pts in point_set(3), extra in prop::collection::vec(0.0f64..1.2, 3)) {
            let r = [1.1, 1.1, 1.1];
            let before = hypervolume(&pts, &r).unwrap();
            let mut more = pts.clone();
            more.push(extra);
            let after = hypervolume(&more, &r).unwrap();
            prop_assert!(after >= before - 1e-12);
            prop_assert!(after <= 1.1f64.powi(3) + 1e-12);
        }

        /// Order of the points does not matter (2-D).
        #[test]
        fn permutation_invariant(mut pts in point_set(2)) {
            let r = [1.0, 1.0];
            let a = hypervolume(&pts, &r).unwrap();
            pts.reverse();
            let b = hypervolume(&pts, &r).unwrap();
            prop_assert!((a - b).abs() <= 1e-12);
        }
    }
}
