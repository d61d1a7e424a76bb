//! Prints a foam's dynamic table over a wider grid: the measured rows where the grid meets them,
//! the continuation law (fitted to the measured rows) elsewhere.
//!
//! This is how the constructed rows of `studies/foams/pu40.toml` outside model.md §4's table were
//! made. Usage (any study whose `[foam]` is the foam to extend):
//!
//! ```text
//! cargo run --release --example extend_foam_table -- STUDY.toml 0.05,0.1,0.2 0.001,0.002,0.2
//! ```
//!
//! The second and third arguments are the pre-strains and amplitudes of the grid, in addition to
//! the table's own. Output: one `[[foam.dynamic]]` block per grid point, each headed
//! `# measured` (a row of the table) or `# continued` (from the continuation law).

use seatopt::foam::OutsideTable;
use seatopt::study::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [study, pre, amp] = args.as_slice() else {
        return Err("usage: extend_foam_table STUDY.toml PRE_STRAINS AMPLITUDES (comma-separated)".into());
    };
    let study = Study::load(study)?;
    let foam = study.foam.as_ref().ok_or("the study has no [foam]")?;
    let list = |s: &str| -> Result<Vec<f64>, std::num::ParseFloatError> { s.split(',').map(str::parse).collect() };
    let merge = |extra: Vec<f64>, own: &[f64]| {
        let mut v: Vec<f64> = extra.into_iter().chain(own.iter().copied()).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let table = foam.table();
    let pre = merge(list(pre)?, table.pre_strains());
    let amp = merge(list(amp)?, table.amplitudes());
    let density = foam.reference_density_kg_per_m3();
    for &e in &pre {
        for &a in &amp {
            let op = foam.operating_point(e, a, density, OutsideTable::Extrapolate)?;
            let c = op.constants;
            let kind = if op.extrapolated.is_some() {
                "continued"
            } else {
                "measured"
            };
            println!(
                "[[foam.dynamic]]  # {kind}\npre_strain = {e}\nstrain_amplitude = {a}\nk_pa = {:.1}\nalpha = {:.2}\nb_s_alpha = {:.3}\nc1_pa = {:.1}\nc2_pa_s_alpha = {:.1}\n",
                c.k_pa(),
                c.alpha(),
                c.b_s_alpha(),
                c.c1_pa(),
                c.c2_pa_s_alpha(),
            );
        }
    }
    Ok(())
}
