//! Generic algorithms: nothing here knows about seats, foams or study files.
//!
//! Each module takes plain numbers (slices, closures, `f64`) and returns plain numbers, so it can be
//! tested against published test problems on its own:
//! - [`nsga2`]: NSGA-II with constraint domination (Deb et al. 2002), tested on ZDT problems;
//! - [`hypervolume`]: exact hypervolume, non-dominated sorting and crowding distance;
//! - [`sobol`]: scrambled Sobol' sequences (Joe–Kuo directions) and Saltelli/Jansen estimators of
//!   first-order and total indices, tested on the Ishigami function;
//! - [`stats`]: streaming mean, standard deviation, extremes and a mergeable quantile sketch;
//! - [`distribution`]: univariate laws sampled by inverse CDF (for Gaussian copulas);
//! - [`brent`]: Brent's maximiser of a function of one variable on a bracket (parabolic steps
//!   safeguarded by golden section);
//! - [`exact`]: `f64` values that serialise exactly, NaN and infinities included (checkpoints).

pub mod brent;
pub mod distribution;
pub mod exact;
pub mod hypervolume;
pub mod nsga2;
pub mod sobol;
pub mod stats;
