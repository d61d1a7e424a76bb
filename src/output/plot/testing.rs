//! Helpers shared by the tests of the chart files: checking a written SVG/PNG pair, reading
//! polylines and attributes back out of the SVG, and a line chart with one sharp peak at a known x.

use std::fs;
use std::path::PathBuf;

use super::line::{LineChart, Series};

/// Checks `paths` are `[svg, png]`, the SVG is a complete SVG document and the PNG has a valid
/// signature and header of the expected size; returns the SVG text.
pub(super) fn check_files(paths: &[PathBuf], size: (u32, u32)) -> String {
    assert_eq!(paths.len(), 2, "{paths:?}");
    assert_eq!(paths[0].extension().unwrap(), "svg");
    assert_eq!(paths[1].extension().unwrap(), "png");
    let svg = fs::read_to_string(&paths[0]).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..svg.len().min(80)]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.len() > 2_000, "svg suspiciously small: {} bytes", svg.len());
    let png = fs::read(&paths[1]).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&png[12..16], b"IHDR");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((width, height), size);
    assert!(png.len() > 8_000, "png suspiciously small: {} bytes", png.len());
    svg
}

/// Every polyline of the given stroke colour, as lists of vertices.
pub(super) fn polylines(svg: &str, stroke: &str) -> Vec<Vec<(i32, i32)>> {
    svg.split("<polyline")
        .skip(1)
        .filter(|el| el.contains(&format!("stroke=\"{stroke}\"")))
        .map(|el| {
            let start = el.find("points=\"").unwrap() + 8;
            let end = start + el[start..].find('"').unwrap();
            el[start..end]
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

pub(super) fn attr(el: &str, name: &str) -> i32 {
    let key = format!(" {name}=\"");
    let start = el.find(&key).unwrap() + key.len();
    let end = start + el[start..].find('"').unwrap();
    el[start..end].parse().unwrap()
}

pub(super) fn peak_chart() -> LineChart {
    // A sharp resonance-like peak at x = 4.0, sampled on 0.5..20 in steps of 0.05.
    let x: Vec<f64> = (0..=390).map(|i| 0.5 + 0.05 * f64::from(i)).collect();
    let y: Vec<f64> = x.iter().map(|&x| 1.0 / (1.0 + ((x - 4.0) / 0.2).powi(2))).collect();
    LineChart {
        title: "Single peak".into(),
        x_label: "frequency f (Hz)".into(),
        y_label: "transmissibility |T| (-)".into(),
        series: vec![Series {
            name: "design A".into(),
            x,
            y,
        }],
        ..LineChart::default()
    }
}
