//! # seatopt
//!
//! An engine for designing vehicle seat cushions against whole-body vibration, after Z. Hou,
//! "Study on the vertical vibration of an occupant – seat cushion system", Inter-noise 2014.
//!
//! - [`body`]: seated-body apparent mass H(ω) (paper Eq. 1);
//! - [`foam`]: the foam's static curve and fractional Zener modulus G(ω) (Eqs. 2–7);
//! - [`seat`]: the coupled occupant–cushion–plate apparent mass M(ω) and transmissibility T(ω)
//!   (Eq. 13), with peak metrics;
//! - [`signal`]: floor acceleration time histories (measured records, multisines, shock trains);
//! - [`algo`]: generic algorithms that know nothing of seats (NSGA-II, hypervolume, Sobol'/Saltelli,
//!   streaming statistics, distributions);
//! - [`csv_text`]: the CSV text of measured curves, spectra, records and occupant tables;
//! - [`study`]: study files and their evaluation;
//! - [`exec`]: running a study — the one loop of every kind, with checkpoints, Ctrl-C, resume
//!   and sharding (what `seatopt run` and `seatopt merge` call);
//! - [`output`]: Parquet files, figures, reports and terminal summaries;
//! - [`app`]: the binary's commands, mapping each to the library and its outcome to an exit status.
//!
//! Units are SI throughout (kg, N/m, N·s/m, Pa, m, s, rad/s); names carry the unit where a bare
//! number would be ambiguous.

pub mod algo;
pub mod app;
pub mod body;
pub mod csv_text;
pub mod exec;
pub mod foam;
pub mod identify;
pub mod iso2631;
pub mod number;
pub mod output;
pub mod seat;
pub mod signal;
pub mod study;
