//! Fractional Zener constants tabulated over the operating point (pre-strain ε0, dynamic strain
//! amplitude εa), and their interpolation between table points.
//!
//! The table must be a full rectangular grid: every combination of its distinct pre-strains and
//! amplitudes appears exactly once (one pre-strain or one amplitude is allowed; that axis is then
//! constant).
//!
//! **Interpolation.** Bilinear in (ε0, εa) over the grid cell holding the point, applied to
//! k, α, b, C1 and the admissibility excess e = C2 − b·C1; then C2 = b·C1 + e. Bilinear weights are
//! non-negative and sum to one, so every interpolated set keeps 0 < α < 1, b > 0, C1 ≥ 0, k ≥ 0 and
//! C2 ≥ b·C1: interpolation cannot produce an inadmissible foam. At a table point one weight is 1,
//! so the interpolation is exact there. Where α and b are the same in every row (as in the paper's
//! foam) C2 is itself bilinear in the table's C2 values.
//!
//! **Outside the table** the policy is explicit ([`OutsideTable`]): `Extrapolate` (the default of
//! every study kind) continues the constants from the table's edge by the foam's continuation law
//! ([`crate::foam::continuation`], applied by [`crate::foam::Foam::operating_point`]) and records
//! it in [`OperatingPoint::extrapolated`]; `Clamp` uses the nearest table edge and records what was
//! clamped in [`OperatingPoint::clamped`]; `Error` refuses. This table alone knows no continuation:
//! asked to extrapolate, it returns the edge's constants with the point flagged as extrapolated,
//! for the foam to carry on from.

use super::{FoamError, FractionalZener};
use std::fmt;

/// What to do with an operating point outside the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutsideTable {
    /// Continue the constants by the foam's continuation law and flag the operating point.
    #[default]
    Extrapolate,
    /// Refuse with [`FoamError::OutsideTable`].
    Error,
    /// Use the constants at the nearest table edge and flag the operating point.
    Clamp,
}

impl fmt::Display for OutsideTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OutsideTable::Extrapolate => "extrapolate",
            OutsideTable::Error => "error",
            OutsideTable::Clamp => "clamp",
        })
    }
}

/// One measured row: the constants at one (pre-strain, amplitude).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableRow {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub constants: FractionalZener,
}

/// The foam's constants at a resolved operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// Pre-strain ε0 of the cushion (as requested, even when clamped).
    pub pre_strain: f64,
    /// Dynamic strain amplitude εa (as requested, even when clamped).
    pub strain_amplitude: f64,
    /// Interpolated (and, in [`crate::foam::Foam`], density-scaled) constants.
    pub constants: FractionalZener,
    /// Set when the point was outside the table and clamped to its edge.
    pub clamped: Option<Clamped>,
    /// Set when the point was outside the table and its constants were continued from the edge.
    pub extrapolated: Option<super::Extrapolated>,
}

/// What was clamped at an operating point outside the table: per axis, the requested value and
/// the table edge used instead. Displayed as, e.g.,
/// `pre_strain 0.55 clamped to table edge 0.5; strain_amplitude 0.2 clamped to table edge 0.1`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Clamped {
    /// (requested, edge) when the pre-strain was outside the table.
    pub pre_strain: Option<(f64, f64)>,
    /// (requested, edge) when the amplitude was outside the table.
    pub strain_amplitude: Option<(f64, f64)>,
}

impl fmt::Display for Clamped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_departures(f, self.pre_strain, self.strain_amplitude, "clamped to")
    }
}

/// "pre_strain 0.55 `how` table edge 0.5; strain_amplitude 0.2 `how` table edge 0.1", naming each
/// axis the point left: (requested, edge) per axis.
pub(crate) fn write_departures(
    f: &mut fmt::Formatter<'_>,
    pre_strain: Option<(f64, f64)>,
    strain_amplitude: Option<(f64, f64)>,
    how: &str,
) -> fmt::Result {
    let mut sep = "";
    for (quantity, axis) in [("pre_strain", pre_strain), ("strain_amplitude", strain_amplitude)] {
        if let Some((x, edge)) = axis {
            write!(
                f,
                "{sep}{quantity} {} {how} table edge {}",
                crate::number::Short(x),
                crate::number::Short(edge)
            )?;
            sep = "; ";
        }
    }
    Ok(())
}

/// A rectangular grid of fractional Zener constants over (pre-strain, amplitude).
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingTable {
    pre_strains: Vec<f64>,
    amplitudes: Vec<f64>,
    /// Row-major: `cells[i * amplitudes.len() + j]` is at (pre_strains[i], amplitudes[j]).
    cells: Vec<FractionalZener>,
}

impl OperatingTable {
    /// Build the grid from rows in any order; errors name the missing or duplicated combination.
    pub fn new(rows: Vec<TableRow>) -> Result<Self, FoamError> {
        if rows.is_empty() {
            return Err(FoamError::Table("needs at least one [[foam.dynamic]] row".into()));
        }
        for r in &rows {
            if !(r.pre_strain.is_finite() && r.pre_strain >= 0.0 && r.pre_strain < 1.0) {
                return Err(FoamError::Table(format!(
                    "pre_strain must be in [0, 1), got {}",
                    r.pre_strain
                )));
            }
            if !(r.strain_amplitude.is_finite() && r.strain_amplitude > 0.0) {
                return Err(FoamError::Table(format!(
                    "strain_amplitude must be > 0, got {}",
                    r.strain_amplitude
                )));
            }
        }
        let distinct = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let pre_strains = distinct(rows.iter().map(|r| r.pre_strain).collect());
        let amplitudes = distinct(rows.iter().map(|r| r.strain_amplitude).collect());
        let mut cells: Vec<Option<FractionalZener>> = vec![None; pre_strains.len() * amplitudes.len()];
        for r in &rows {
            let i = pre_strains
                .iter()
                .position(|&e| e == r.pre_strain)
                .expect("value came from rows");
            let j = amplitudes
                .iter()
                .position(|&a| a == r.strain_amplitude)
                .expect("value came from rows");
            let cell = &mut cells[i * amplitudes.len() + j];
            if cell.is_some() {
                return Err(FoamError::Table(format!(
                    "two rows at pre_strain {} and strain_amplitude {}",
                    r.pre_strain, r.strain_amplitude
                )));
            }
            *cell = Some(r.constants);
        }
        let mut full = Vec::with_capacity(cells.len());
        for (n, c) in cells.into_iter().enumerate() {
            match c {
                Some(c) => full.push(c),
                None => {
                    return Err(FoamError::Table(format!(
                        "the table must be a full grid: no row at pre_strain {} and strain_amplitude {}",
                        pre_strains[n / amplitudes.len()],
                        amplitudes[n % amplitudes.len()]
                    )));
                }
            }
        }
        Ok(Self {
            pre_strains,
            amplitudes,
            cells: full,
        })
    }

    /// Distinct pre-strains of the grid, ascending.
    pub fn pre_strains(&self) -> &[f64] {
        &self.pre_strains
    }
    /// Distinct amplitudes of the grid, ascending.
    pub fn amplitudes(&self) -> &[f64] {
        &self.amplitudes
    }
    /// Constants at grid node (i, j).
    pub fn cell(&self, i: usize, j: usize) -> &FractionalZener {
        &self.cells[i * self.amplitudes.len() + j]
    }

    /// Whether (ε0, εa) lies inside the table's range (edges included).
    pub fn contains(&self, pre_strain: f64, strain_amplitude: f64) -> bool {
        let inside = |v: f64, axis: &[f64]| v >= axis[0] && v <= axis[axis.len() - 1];
        inside(pre_strain, &self.pre_strains) && inside(strain_amplitude, &self.amplitudes)
    }

    /// Constants at (ε0, εa) by the bilinear scheme of the module docs.
    pub fn interpolate(
        &self,
        pre_strain: f64,
        strain_amplitude: f64,
        policy: OutsideTable,
    ) -> Result<OperatingPoint, FoamError> {
        let mut clamped = Clamped::default();
        let edge_policy = match policy {
            OutsideTable::Extrapolate => OutsideTable::Clamp,
            other => other,
        };
        let (i, u) = locate(
            &self.pre_strains,
            pre_strain,
            "pre_strain",
            edge_policy,
            &mut clamped.pre_strain,
        )?;
        let (j, v) = locate(
            &self.amplitudes,
            strain_amplitude,
            "strain_amplitude",
            edge_policy,
            &mut clamped.strain_amplitude,
        )?;
        let (i1, j1) = (
            (i + 1).min(self.pre_strains.len() - 1),
            (j + 1).min(self.amplitudes.len() - 1),
        );
        let corners = [
            ((1.0 - u) * (1.0 - v), self.cell(i, j)),
            ((1.0 - u) * v, self.cell(i, j1)),
            (u * (1.0 - v), self.cell(i1, j)),
            (u * v, self.cell(i1, j1)),
        ];
        // A constant over the cell (α and b often are) comes back bit for bit: the weighted sum
        // of equal values can be off by an ulp, which would defeat the kernel's cache of (iω)^α.
        let mix = |f: &dyn Fn(&FractionalZener) -> f64| -> f64 {
            let first = f(corners[0].1);
            if corners.iter().all(|(_, c)| f(c) == first) {
                return first;
            }
            corners.iter().filter(|(w, _)| *w != 0.0).map(|(w, c)| w * f(c)).sum()
        };
        let k = mix(&|c| c.k_pa());
        let alpha = mix(&|c| c.alpha());
        let b = mix(&|c| c.b_s_alpha());
        let c1 = mix(&|c| c.c1_pa());
        let excess = mix(&|c| c.c2_pa_s_alpha() - c.b_s_alpha() * c.c1_pa()).max(0.0);
        let constants = FractionalZener::new(k, alpha, b, c1, b * c1 + excess)?;
        let outside = clamped != Clamped::default();
        let (clamped, extrapolated) = match (outside, policy) {
            (false, _) => (None, None),
            (true, OutsideTable::Extrapolate) => (
                None,
                Some(super::Extrapolated {
                    pre_strain: clamped.pre_strain,
                    strain_amplitude: clamped.strain_amplitude,
                    distance: super::continuation::table_distance(
                        pre_strain,
                        strain_amplitude,
                        &self.pre_strains,
                        &self.amplitudes,
                    ),
                }),
            ),
            (true, _) => (Some(clamped), None),
        };
        Ok(OperatingPoint {
            pre_strain,
            strain_amplitude,
            constants,
            clamped,
            extrapolated,
        })
    }
}

/// Cell index and fractional position of `x` on an ascending axis; applies the outside policy.
fn locate(
    axis: &[f64],
    x: f64,
    quantity: &'static str,
    policy: OutsideTable,
    clamped: &mut Option<(f64, f64)>,
) -> Result<(usize, f64), FoamError> {
    let (lo, hi) = (axis[0], axis[axis.len() - 1]);
    if !x.is_finite() {
        return Err(FoamError::OutsideTable {
            quantity,
            value: x,
            min: lo,
            max: hi,
        });
    }
    let x_in = if x < lo || x > hi {
        match policy {
            OutsideTable::Error => {
                return Err(FoamError::OutsideTable {
                    quantity,
                    value: x,
                    min: lo,
                    max: hi,
                });
            }
            OutsideTable::Clamp | OutsideTable::Extrapolate => {
                let edge = x.clamp(lo, hi);
                *clamped = Some((x, edge));
                edge
            }
        }
    } else {
        x
    };
    if axis.len() == 1 {
        return Ok((0, 0.0));
    }
    let i = axis.partition_point(|&a| a <= x_in).clamp(1, axis.len() - 1) - 1;
    Ok((i, (x_in - axis[i]) / (axis[i + 1] - axis[i])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The representative table of model.md §4 (k kPa, C1 kPa, C2 Pa·s^α; α 0.40, b 0.020).
    pub(crate) fn paper_table() -> OperatingTable {
        let data = [
            (0.3, 0.02, 30.0, 12.0, 3600.0),
            (0.3, 0.06, 25.0, 11.0, 3300.0),
            (0.3, 0.10, 22.0, 10.0, 3100.0),
            (0.4, 0.02, 38.0, 14.0, 4200.0),
            (0.4, 0.06, 32.0, 13.0, 3900.0),
            (0.4, 0.10, 28.0, 12.0, 3700.0),
            (0.5, 0.02, 52.0, 18.0, 5200.0),
            (0.5, 0.06, 45.0, 17.0, 4900.0),
            (0.5, 0.10, 40.0, 16.0, 4603.0),
        ];
        OperatingTable::new(
            data.iter()
                .rev()
                .map(|&(e, a, k, c1, c2)| TableRow {
                    pre_strain: e,
                    strain_amplitude: a,
                    constants: FractionalZener::new(k * 1e3, 0.4, 0.02, c1 * 1e3, c2).unwrap(),
                })
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn exact_at_every_table_point() {
        let t = paper_table();
        for (i, &e) in t.pre_strains().iter().enumerate() {
            for (j, &a) in t.amplitudes().iter().enumerate() {
                let op = t.interpolate(e, a, OutsideTable::Error).unwrap();
                let c = t.cell(i, j);
                assert_eq!(op.constants.k_pa(), c.k_pa());
                assert_eq!(op.constants.c1_pa(), c.c1_pa());
                assert_relative_eq!(op.constants.c2_pa_s_alpha(), c.c2_pa_s_alpha(), max_relative = 1e-14);
                assert_eq!(op.constants.alpha(), c.alpha());
                assert!(op.clamped.is_none());
            }
        }
        assert_eq!(t.cell(2, 2).c2_pa_s_alpha(), 4603.0);
    }

    /// Hand computation: at (0.45, 0.08), the cell (0.4..0.5, 0.06..0.10) with u = v = 0.5:
    /// k = (32 + 28 + 45 + 40)/4 kPa = 36.25 kPa, C2 = (3900 + 3700 + 4900 + 4603)/4 = 4275.75.
    #[test]
    fn bilinear_midpoint_by_hand() {
        let op = paper_table().interpolate(0.45, 0.08, OutsideTable::Error).unwrap();
        assert_relative_eq!(op.constants.k_pa(), 36_250.0, max_relative = 1e-12);
        assert_relative_eq!(op.constants.c1_pa(), 14_500.0, max_relative = 1e-12);
        assert_relative_eq!(op.constants.c2_pa_s_alpha(), 4275.75, max_relative = 1e-12);
    }

    #[test]
    fn outside_policy_is_never_silent() {
        let t = paper_table();
        let e = t.interpolate(0.55, 0.05, OutsideTable::Error).unwrap_err();
        assert!(
            matches!(
                e,
                FoamError::OutsideTable {
                    quantity: "pre_strain",
                    ..
                }
            ),
            "{e}"
        );
        let op = t.interpolate(0.55, 0.2, OutsideTable::Clamp).unwrap();
        let flag = op.clamped.unwrap().to_string();
        assert!(
            flag.contains("pre_strain 0.55") && flag.contains("strain_amplitude 0.2"),
            "{flag}"
        );
        assert_eq!(
            op.constants,
            t.interpolate(0.5, 0.1, OutsideTable::Error).unwrap().constants
        );
        assert_eq!(op.pre_strain, 0.55);
    }

    #[test]
    fn admissibility_survives_interpolation_with_varying_b() {
        // Both corners sit on the boundary C2 = b·C1 with different b and C1; a naive bilinear C2
        // would fall below b·C1 in between.
        let row = |e, b: f64, c1: f64| TableRow {
            pre_strain: e,
            strain_amplitude: 0.05,
            constants: FractionalZener::new(1000.0, 0.3, b, c1, b * c1).unwrap(),
        };
        let t = OperatingTable::new(vec![row(0.3, 0.01, 20_000.0), row(0.5, 0.05, 1000.0)]).unwrap();
        let op = t.interpolate(0.4, 0.05, OutsideTable::Error).unwrap();
        let c = op.constants;
        assert!(c.c2_pa_s_alpha() >= c.b_s_alpha() * c.c1_pa() * (1.0 - 1e-12));
    }

    #[test]
    fn incomplete_or_duplicate_grid_is_refused() {
        let z = FractionalZener::new(1.0, 0.4, 0.02, 1.0, 1.0).unwrap();
        let row = |e, a| TableRow {
            pre_strain: e,
            strain_amplitude: a,
            constants: z,
        };
        let e = OperatingTable::new(vec![row(0.3, 0.02), row(0.4, 0.02), row(0.3, 0.06)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("no row at pre_strain 0.4 and strain_amplitude 0.06"),
            "{e}"
        );
        let e = OperatingTable::new(vec![row(0.3, 0.02), row(0.3, 0.02)]).unwrap_err();
        assert!(e.to_string().contains("two rows"), "{e}");
        assert!(OperatingTable::new(vec![]).is_err());
        // A single row is a constant table.
        let t = OperatingTable::new(vec![row(0.4, 0.05)]).unwrap();
        assert_eq!(t.interpolate(0.4, 0.05, OutsideTable::Error).unwrap().constants, z);
    }
}
