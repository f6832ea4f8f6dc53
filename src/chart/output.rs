//! Writing a figure: `<stem>.svg`, `<stem>.png` and `<stem>.csv`, each atomically.
//!
//! The CSV is the figure's [`Figure::table`]: built from the same values the figure draws, so
//! it holds exactly the plotted data. Numbers are written in Rust's shortest round-trip form
//! (`f64` `Display`), so a value read back is the value drawn, bit for bit.

use super::style::register_fonts;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The plotted data of a figure: a header (units in the column names) and rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// CSV bytes (RFC 4180 quoting by the `csv` crate).
    pub(crate) fn to_csv(&self) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header)?;
        for r in &self.rows {
            w.write_record(r)?;
        }
        w.into_inner().map_err(crate::error::Error::from)
    }
}

/// A number as a CSV cell: shortest round-trip form, empty for NaN.
pub(crate) fn cell(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        v.to_string()
    }
}

/// Anything drawn on a plotters area and written as SVG, PNG and CSV.
pub(crate) trait Figure {
    /// Size in pixels (SVG user units and PNG pixels).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
    /// The plotted data.
    fn table(&self) -> Table;
}

/// Draw `figure` as `<stem>.svg`, `<stem>.png` and `<stem>.csv`, each written atomically;
/// returns the three paths.
pub(crate) fn write_figure<F: Figure>(figure: &F, stem: &Path) -> Result<[PathBuf; 3]> {
    register_fonts();
    let with_ext = |ext: &str| {
        let mut name = stem.as_os_str().to_os_string();
        name.push(".");
        name.push(ext);
        PathBuf::from(name)
    };
    let (svg_path, png_path, csv_path) = (with_ext("svg"), with_ext("png"), with_ext("csv"));
    let size = figure.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(super::draw::drawing_error)?;
    }
    write(&svg_path, svg.as_bytes())?;
    write(&png_path, &png_bytes(figure, size)?)?;
    write(&csv_path, &figure.table().to_csv()?)?;
    Ok([svg_path, png_path, csv_path])
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output::write(path, bytes)
}

/// Draw into an RGB buffer and encode it with the best zlib compression and adaptive filtering
/// (about half the size of the bitmap backend's own encoder).
fn png_bytes<F: Figure>(figure: &F, (w, h): (u32, u32)) -> Result<Vec<u8>> {
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(super::draw::drawing_error)?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::Paeth);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    Ok(bytes)
}
