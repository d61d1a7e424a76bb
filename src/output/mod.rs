//! Writing results: Parquet files through polars, figures and reports, and the text printed to
//! the terminal.
//!
//! The engine never knows file formats: this module consumes the result types of
//! [`crate::study`] and turns them into tables. Every file is written through [`atomic`] (a
//! temporary name in the destination folder renamed into place), so a reader, or a run killed
//! half-way, sees either the previous file or the complete new one, never a truncated file.
//!
//! Rooms: [`evaluate`], [`montecarlo`], [`pareto`], [`sensitivity`], [`identify`] turn each kind's
//! results into tables; [`parquet`] encodes them; [`check`] and [`tables`] are what `seatopt check` and `seatopt weighting` print;
//! [`plot`] draws charts from plain data; [`figures`] and [`report`] read a results folder back
//! and draw and describe it, with the interactive views of [`explore`]; [`export`] copies its tables into CSV files or an Excel workbook; [`compare`] sets the items of
//! several folders of one kind side by side.

pub mod atomic;
pub mod check;
pub mod compare;
pub mod evaluate;
pub mod explore;
pub mod export;
pub mod figures;
pub mod identify;
pub mod montecarlo;
pub mod pareto;
pub mod parquet;
pub mod plot;
pub mod report;
pub mod seat_test;
pub mod sensitivity;
pub mod simulate;
pub mod tables;

pub use parquet::{OutputError, write_parquet_atomic};
