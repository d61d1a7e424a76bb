//! Fitting a foam's continuation law ([`crate::foam::continuation`]) to its dynamic table.
//!
//! For each modulus q ∈ {k, C1, e = C2 − b·C1}, over the table's rows (ε_i, a_j, q_ij > 0):
//!
//! - **Pre-strain exponent β** by linear least squares on
//!   `ln q_ij = c_j + β · ln E_t(ε_i)`, one intercept c_j per amplitude, E_t the tangent of the
//!   smooth static curve. Standard error from s² (XᵀX)⁻¹, s² = SSR/(n − p). Where the table's
//!   pre-strains give fewer than two distinct tangents, β = 1 (the modulus proportional to the
//!   tangent) and the fit says so.
//! - **Kraus shape** K(a) = r + (1 − r)/(1 + (a/a_c)^{2m}) on
//!   `ln q_ij = s_i + ln K(a_j)`, one scale s_i per pre-strain (profiled out: for given (a_c, m, r)
//!   the best s_i is the mean of ln q_ij − ln K(a_j)). The three shape parameters are found by a
//!   grid over ln a_c ∈ [ln(a_min/100), ln(100·a_max)], m ∈ [0.1, 3], r ∈ [0, 1], refined by a
//!   compass search that halves its steps (bounded, derivative-free, deterministic). Standard
//!   errors from s² (JᵀJ)⁻¹ with the Jacobian of the profiled residuals by central differences,
//!   s² = SSR/(n − 3 − number of pre-strains); a parameter at a bound has none. With fewer than
//!   three distinct amplitudes the shape is not fitted: the amplitude dependence is held.
//!
//! Rows whose modulus is not positive (C1 = 0, or C2 on the boundary b·C1) carry no logarithm and
//! are left out of that modulus's fit; the fit says how many rows each law rests on.

use crate::foam::{AmplitudeLaw, Continuation, Kraus, ModulusLaw, OperatingTable, SmoothCurve, StaticCurve};
use nalgebra::{DMatrix, DVector};

/// A parameter and its standard error (`None` where the data do not determine it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub standard_error: Option<f64>,
}

/// The fitted Kraus shape of one modulus with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrausFit {
    pub critical_amplitude: Estimate,
    pub exponent: Estimate,
    pub plateau_ratio: Estimate,
    /// RMS of the residuals of ln q (≈ relative error of the law at the rows).
    pub rms_log_residual: f64,
}

/// The fit of one modulus's law.
#[derive(Debug, Clone, PartialEq)]
pub struct ModulusFit {
    /// "k", "c1" or "excess".
    pub name: &'static str,
    pub law: ModulusLaw,
    /// β with its standard error; `None` when β = 1 was assumed.
    pub pre_strain_exponent: Option<Estimate>,
    /// RMS of the residuals of ln q in the β regression.
    pub pre_strain_rms_log_residual: Option<f64>,
    pub kraus: Option<KrausFit>,
    /// Rows with a positive value of this modulus (the ones the fit rests on).
    pub rows_used: usize,
    /// Why a part was not fitted.
    pub notes: Vec<String>,
}

/// The continuation law fitted to a table, with the fit of each modulus.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationFit {
    pub law: Continuation,
    pub moduli: Vec<ModulusFit>,
}

/// Fits the continuation of every modulus of `table`, with `curve` (reference density) for the
/// tangent. Never fails: what cannot be fitted falls back as the module docs say, with a note.
pub fn fit_continuation(table: &OperatingTable, curve: &StaticCurve) -> ContinuationFit {
    let smooth = SmoothCurve::new(curve, 1.0);
    let pre = table.pre_strains();
    let amp = table.amplitudes();
    let tangent: Vec<f64> = pre.iter().map(|&e| smooth.stress_and_slope_pa(e).1).collect();
    let value = |name: &str, i: usize, j: usize| {
        let c = table.cell(i, j);
        match name {
            "k" => c.k_pa(),
            "c1" => c.c1_pa(),
            _ => c.c2_pa_s_alpha() - c.b_s_alpha() * c.c1_pa(),
        }
    };
    let moduli: Vec<ModulusFit> = ["k", "c1", "excess"]
        .into_iter()
        .map(|name| {
            // (i, j, ln q) of the rows with q > 0.
            let rows: Vec<(usize, usize, f64)> = (0..pre.len())
                .flat_map(|i| (0..amp.len()).map(move |j| (i, j)))
                .filter_map(|(i, j)| {
                    let q = value(name, i, j);
                    (q > 0.0 && q.is_finite()).then(|| (i, j, q.ln()))
                })
                .collect();
            fit_modulus(name, &rows, &tangent, amp)
        })
        .collect();
    let law = Continuation {
        k: moduli[0].law,
        c1: moduli[1].law,
        excess: moduli[2].law,
    };
    ContinuationFit { law, moduli }
}

impl Estimate {
    /// "0.608 ± 0.024", or "0.608 (no standard error)".
    pub fn text(&self) -> String {
        match self.standard_error {
            Some(e) => format!("{:.4} ± {:.4}", self.value, e),
            None => format!("{:.4} (no standard error: at a bound or too few rows)", self.value),
        }
    }
}

impl ContinuationFit {
    /// One line per modulus and part, for reports.
    pub fn report_lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        for m in &self.moduli {
            let what = match m.name {
                "k" => "k",
                "c1" => "C1",
                _ => "C2 - b*C1",
            };
            match (&m.pre_strain_exponent, m.pre_strain_rms_log_residual) {
                (Some(b), Some(rms)) => out.push(format!(
                    "{what}: pre-strain exponent beta {} (RMS log residual {:.4}, {} rows)",
                    b.text(),
                    rms,
                    m.rows_used
                )),
                _ => out.push(format!("{what}: pre-strain exponent beta = 1 (assumed)")),
            }
            if let Some(k) = &m.kraus {
                out.push(format!(
                    "{what}: Kraus critical amplitude {}, exponent m {}, plateau ratio r {} (RMS log residual {:.4})",
                    k.critical_amplitude.text(),
                    k.exponent.text(),
                    k.plateau_ratio.text(),
                    k.rms_log_residual
                ));
            } else {
                out.push(format!("{what}: amplitude held at the table's edge"));
            }
            out.extend(m.notes.iter().cloned());
        }
        out
    }

    /// (modulus, parameter, value, standard error) rows, for a table.
    pub fn parameters(&self) -> Vec<(&'static str, &'static str, Estimate)> {
        let mut out = Vec::new();
        for m in &self.moduli {
            out.push((
                m.name,
                "pre_strain_exponent",
                m.pre_strain_exponent.unwrap_or(Estimate {
                    value: m.law.pre_strain_exponent,
                    standard_error: None,
                }),
            ));
            if let Some(k) = &m.kraus {
                out.push((m.name, "kraus_critical_amplitude", k.critical_amplitude));
                out.push((m.name, "kraus_exponent", k.exponent));
                out.push((m.name, "kraus_plateau_ratio", k.plateau_ratio));
            }
        }
        out
    }
}

fn fit_modulus(name: &'static str, rows: &[(usize, usize, f64)], tangent: &[f64], amp: &[f64]) -> ModulusFit {
    let mut notes = Vec::new();
    let (beta, beta_rms) = match pre_strain_exponent(rows, tangent) {
        Some((est, rms)) => (Some(est), Some(rms)),
        None => {
            notes.push(format!(
                "{name}: fewer than two pre-strains with distinct static-curve tangents; β = 1 (proportional to the tangent) assumed"
            ));
            (None, None)
        }
    };
    let kraus = kraus_shape(rows, amp);
    if kraus.is_none() {
        notes.push(format!(
            "{name}: fewer than three amplitudes with a positive value; the amplitude dependence is held at the table's edge"
        ));
    }
    let amplitude = match &kraus {
        Some(k) => Kraus::new(k.critical_amplitude.value, k.exponent.value, k.plateau_ratio.value)
            .map_or(AmplitudeLaw::Held, AmplitudeLaw::Kraus),
        None => AmplitudeLaw::Held,
    };
    let law = ModulusLaw {
        pre_strain_exponent: beta.map_or(1.0, |b| b.value),
        amplitude,
    };
    ModulusFit {
        name,
        law,
        pre_strain_exponent: beta,
        pre_strain_rms_log_residual: beta_rms,
        kraus,
        rows_used: rows.len(),
        notes,
    }
}

/// β of ln q = c_j + β ln E_t(ε_i) with its standard error and the RMS residual.
fn pre_strain_exponent(rows: &[(usize, usize, f64)], tangent: &[f64]) -> Option<(Estimate, f64)> {
    let usable: Vec<&(usize, usize, f64)> = rows.iter().filter(|(i, _, _)| tangent[*i] > 0.0).collect();
    let mut columns: Vec<usize> = usable.iter().map(|(_, j, _)| *j).collect();
    columns.sort_unstable();
    columns.dedup();
    let p = columns.len() + 1;
    let n = usable.len();
    if n < p {
        return None;
    }
    let x = DMatrix::from_fn(n, p, |r, c| {
        let (i, j, _) = usable[r];
        if c == p - 1 {
            tangent[*i].ln()
        } else if columns[c] == *j {
            1.0
        } else {
            0.0
        }
    });
    let y = DVector::from_iterator(n, usable.iter().map(|(_, _, lq)| *lq));
    // β is determined only if ln E_t varies within some amplitude's column.
    let xtx = x.transpose() * &x;
    let inv = xtx.clone().try_inverse()?;
    let theta = &inv * (x.transpose() * &y);
    if !theta.iter().all(|v| v.is_finite()) || inv[(p - 1, p - 1)] > 1e12 {
        return None;
    }
    let resid = &y - &x * &theta;
    let ssr = resid.norm_squared();
    let se = (n > p).then(|| (ssr / (n - p) as f64 * inv[(p - 1, p - 1)]).max(0.0).sqrt());
    Some((
        Estimate {
            value: theta[p - 1],
            standard_error: se,
        },
        (ssr / n as f64).sqrt(),
    ))
}

/// The profiled residuals of ln q_ij − s_i − ln K(a_j) at shape θ = (ln a_c, m, r). K is formed
/// once per amplitude of the table, not per row: the fit evaluates this some 10⁴ times at every
/// study load.
fn kraus_residuals(rows: &[(usize, usize, f64)], amp: &[f64], theta: [f64; 3]) -> Vec<f64> {
    let shape = Kraus {
        critical_amplitude: theta[0].exp(),
        exponent: theta[1],
        plateau_ratio: theta[2],
    };
    let ln_k: Vec<f64> = amp.iter().map(|&a| shape.shape(a).ln()).collect();
    let groups = rows.iter().map(|r| r.0).max().map_or(0, |m| m + 1);
    let mut sum = vec![0.0; groups];
    let mut count = vec![0usize; groups];
    for &(i, j, lq) in rows {
        sum[i] += lq - ln_k[j];
        count[i] += 1;
    }
    rows.iter()
        .map(|&(i, j, lq)| lq - ln_k[j] - sum[i] / count[i] as f64)
        .collect()
}

fn kraus_shape(rows: &[(usize, usize, f64)], amp: &[f64]) -> Option<KrausFit> {
    let mut used: Vec<usize> = rows.iter().map(|r| r.1).collect();
    used.sort_unstable();
    used.dedup();
    if used.len() < 3 {
        return None;
    }
    let (a_min, a_max) = (amp[used[0]], amp[used[used.len() - 1]]);
    let lo = [(a_min / 100.0).ln(), 0.1, 0.0];
    let hi = [(a_max * 100.0).ln(), 3.0, 1.0];
    let cost = |t: [f64; 3]| kraus_residuals(rows, amp, t).iter().map(|r| r * r).sum::<f64>();
    // Grid, then a compass search from the best node.
    let steps = [30usize, 20, 10];
    let node = |d: usize, k: usize| lo[d] + (hi[d] - lo[d]) * k as f64 / steps[d] as f64;
    let mut best = ([lo[0], lo[1], lo[2]], f64::INFINITY);
    for a in 0..=steps[0] {
        for m in 0..=steps[1] {
            for r in 0..=steps[2] {
                let t = [node(0, a), node(1, m), node(2, r)];
                let c = cost(t);
                if c < best.1 {
                    best = (t, c);
                }
            }
        }
    }
    let mut step: [f64; 3] = std::array::from_fn(|d| (hi[d] - lo[d]) / steps[d] as f64);
    for _ in 0..5000 {
        let mut moved = false;
        for d in 0..3 {
            for sign in [1.0, -1.0] {
                let mut t = best.0;
                t[d] = (t[d] + sign * step[d]).clamp(lo[d], hi[d]);
                let c = cost(t);
                if c < best.1 {
                    best = (t, c);
                    moved = true;
                }
            }
        }
        if !moved {
            step.iter_mut().for_each(|s| *s *= 0.5);
            if step
                .iter()
                .zip(hi.iter().zip(lo))
                .all(|(s, (h, l))| *s < 1e-10 * (h - l))
            {
                break;
            }
        }
    }
    let theta = best.0;
    let n = rows.len();
    let groups = {
        let mut g: Vec<usize> = rows.iter().map(|r| r.0).collect();
        g.sort_unstable();
        g.dedup();
        g.len()
    };
    let dof = n as i64 - 3 - groups as i64;
    let at_bound: [bool; 3] = std::array::from_fn(|d| {
        let tol = 1e-6 * (hi[d] - lo[d]);
        theta[d] - lo[d] < tol || hi[d] - theta[d] < tol
    });
    // Jacobian of the profiled residuals by central differences, in the free parameters.
    let free: Vec<usize> = (0..3).filter(|&d| !at_bound[d]).collect();
    let mut se = [None; 3];
    if dof > 0 && !free.is_empty() {
        let j = DMatrix::from_fn(n, free.len(), |_, _| 0.0);
        let mut j = j;
        for (c, &d) in free.iter().enumerate() {
            let h = 1e-6 * (hi[d] - lo[d]);
            let (mut tp, mut tm) = (theta, theta);
            tp[d] += h;
            tm[d] -= h;
            let (rp, rm) = (kraus_residuals(rows, amp, tp), kraus_residuals(rows, amp, tm));
            for r in 0..n {
                j[(r, c)] = (rp[r] - rm[r]) / (2.0 * h);
            }
        }
        if let Some(inv) = (j.transpose() * &j).try_inverse() {
            let s2 = best.1 / dof as f64;
            for (c, &d) in free.iter().enumerate() {
                let v = s2 * inv[(c, c)];
                if v.is_finite() && v >= 0.0 {
                    se[d] = Some(v.sqrt());
                }
            }
        }
    }
    let a_c = theta[0].exp();
    Some(KrausFit {
        critical_amplitude: Estimate {
            value: a_c,
            // Delta method: se(a_c) = a_c · se(ln a_c).
            standard_error: se[0].map(|s| a_c * s),
        },
        exponent: Estimate {
            value: theta[1],
            standard_error: se[1],
        },
        plateau_ratio: Estimate {
            value: theta[2],
            standard_error: se[2],
        },
        rms_log_residual: (best.1 / n as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foam::{FractionalZener, TableRow};
    use approx::assert_relative_eq;

    use crate::foam::static_curve::representative as curve;

    /// A table generated by a known continuation law (β = 0.7, Kraus a_c 0.04, m 0.6, r 0.35 on
    /// k; C1 and the excess scaled alike) is fitted back to its own parameters.
    #[test]
    fn recovers_the_law_a_table_was_made_from() {
        let smooth = SmoothCurve::new(&curve(), 1.0);
        let shape = Kraus::new(0.04, 0.6, 0.35).unwrap();
        let pre = [0.3, 0.4, 0.5, 0.6];
        let amp = [0.005, 0.02, 0.06, 0.1, 0.2];
        let mut rows = Vec::new();
        for &e in &pre {
            for &a in &amp {
                let f = smooth.stress_and_slope_pa(e).1.powf(0.7) * shape.shape(a);
                rows.push(TableRow {
                    pre_strain: e,
                    strain_amplitude: a,
                    constants: FractionalZener::new(50.0 * f, 0.4, 0.02, 20.0 * f, 0.02 * 20.0 * f + 8.0 * f).unwrap(),
                });
            }
        }
        let table = OperatingTable::new(rows).unwrap();
        let fit = fit_continuation(&table, &curve());
        for m in &fit.moduli {
            let beta = m.pre_strain_exponent.unwrap();
            assert_relative_eq!(beta.value, 0.7, max_relative = 1e-9);
            let k = m.kraus.unwrap();
            // Exact data: the compass search ends within its step of the generating shape.
            assert_relative_eq!(k.critical_amplitude.value, 0.04, max_relative = 1e-4);
            assert_relative_eq!(k.exponent.value, 0.6, max_relative = 1e-4);
            assert_relative_eq!(k.plateau_ratio.value, 0.35, max_relative = 1e-4);
            assert!(k.rms_log_residual < 1e-8, "{}", k.rms_log_residual);
            assert_eq!(m.rows_used, 20);
        }
    }

    /// The representative table of model.md §4 with the 0.005 rows of studies/foams/pu40.toml:
    /// k rises with the tangent less than proportionally (β between 0 and 1), every modulus
    /// softens with amplitude (r < 1), and standard errors exist.
    #[test]
    fn the_representative_table_gives_a_softening_sublinear_law() {
        let data = [
            (
                0.3,
                [32.0, 30.0, 25.0, 22.0],
                [12.5, 12.0, 11.0, 10.0],
                [3750.0, 3600.0, 3300.0, 3100.0],
            ),
            (
                0.4,
                [40.5, 38.0, 32.0, 28.0],
                [14.5, 14.0, 13.0, 12.0],
                [4350.0, 4200.0, 3900.0, 3700.0],
            ),
            (
                0.5,
                [55.0, 52.0, 45.0, 40.0],
                [18.5, 18.0, 17.0, 16.0],
                [5350.0, 5200.0, 4900.0, 4603.0],
            ),
        ];
        let amps = [0.005, 0.02, 0.06, 0.10];
        let mut rows = Vec::new();
        for (e, k, c1, c2) in data {
            for j in 0..4 {
                rows.push(TableRow {
                    pre_strain: e,
                    strain_amplitude: amps[j],
                    constants: FractionalZener::new(k[j] * 1e3, 0.4, 0.02, c1[j] * 1e3, c2[j]).unwrap(),
                });
            }
        }
        let fit = fit_continuation(&OperatingTable::new(rows).unwrap(), &curve());
        let k = &fit.moduli[0];
        let beta = k.pre_strain_exponent.unwrap();
        assert!(beta.value > 0.3 && beta.value < 1.0, "{beta:?}");
        assert!(beta.standard_error.unwrap() < 0.1, "{beta:?}");
        let kraus = k.kraus.unwrap();
        assert!(kraus.plateau_ratio.value < 0.9, "{kraus:?}");
        assert!(kraus.rms_log_residual < 0.03, "{kraus:?}");
        assert!(fit.moduli.iter().all(|m| m.notes.is_empty()));
    }

    #[test]
    fn too_few_rows_fall_back_with_notes() {
        let row = |e, a| TableRow {
            pre_strain: e,
            strain_amplitude: a,
            constants: FractionalZener::new(1000.0, 0.4, 0.02, 0.0, 30.0).unwrap(),
        };
        let fit = fit_continuation(&OperatingTable::new(vec![row(0.4, 0.05)]).unwrap(), &curve());
        assert_eq!(fit.law.k, ModulusLaw::PROPORTIONAL);
        assert_eq!(fit.law.c1, ModulusLaw::PROPORTIONAL);
        assert!(fit.moduli[0].notes.len() == 2, "{:?}", fit.moduli[0].notes);
        // C1 = 0: no row carries a logarithm.
        assert_eq!(fit.moduli[1].rows_used, 0);
    }
}
