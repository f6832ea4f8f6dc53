//! Drawing primitives on any plotters area (data coordinates inside a chart, pixels in a
//! legend): a path with a [`Stroke`], a marker, a text, and the right-hand legend column.

use super::style::{
    marker_size, Dash, Marker, Stroke, AXIS_FONT_PX, BOLD_GRID_GREY, FONT_FAMILY, GREY, GRID_GREY,
    INK, LEGEND_FONT_PX, NOTE_FONT_PX, TICK_FONT_PX, TITLE_FONT_PX,
};
use crate::error::{Error, Result};
use plotters::coord::{CoordTranslate, Shift};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The error of a plotters drawing call.
pub fn drawing_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    Error::other(format!("drawing failed: {e:?}"))
}

/// The style of a stroke's line (or of its filled markers when `filled`).
pub fn shape_style(colour: RGBColor, opacity: f64, width: u32, filled: bool) -> ShapeStyle {
    let style = colour.mix(opacity).stroke_width(width);
    if filled {
        style.filled()
    } else {
        style
    }
}

/// Draw one marker of `size` (px, half-width) centred at `at`.
pub fn draw_marker<DB, CS>(
    area: &DrawingArea<DB, CS>,
    at: CS::From,
    marker: Marker,
    size: u32,
    colour: RGBColor,
    opacity: f64,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    CS: CoordTranslate,
{
    let fill = shape_style(colour, opacity, 1, true);
    let s = size as i32;
    let e = EmptyElement::at(at);
    match marker {
        Marker::None => Ok(()),
        Marker::Circle => area.draw(&(e + Circle::new((0, 0), size, fill))),
        Marker::Ring => {
            area.draw(&(e + Circle::new((0, 0), size, shape_style(colour, opacity, 2, false))))
        }
        Marker::Square => area.draw(&(e + Rectangle::new([(-s, -s), (s, s)], fill))),
        Marker::Triangle => area.draw(&(e + TriangleMarker::new((0, 0), size + 1, fill))),
        Marker::Cross => {
            area.draw(&(e + Cross::new((0, 0), size, shape_style(colour, opacity, 3, false))))
        }
        Marker::Diamond => area.draw(
            &(e + Polygon::new(vec![(0, -s - 1), (s + 1, 0), (0, s + 1), (-s - 1, 0)], fill)),
        ),
    }
    .map_err(drawing_error)
}

/// Draw `points` with `stroke`: joined by a line in its width, dash and colour (none for a
/// width of 0), then a marker at every `marker_every`-th point (none for 0).
pub fn draw_stroke<DB, CS>(
    area: &DrawingArea<DB, CS>,
    points: &[CS::From],
    stroke: &Stroke,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    CS: CoordTranslate,
    CS::From: Clone,
{
    if stroke.width > 0 && points.len() >= 2 {
        let style = shape_style(stroke.colour, stroke.opacity, stroke.width, false);
        let pts = points.iter().cloned();
        match stroke.dash {
            Dash::Solid => area.draw(&PathElement::new(pts.collect::<Vec<_>>(), style)),
            Dash::Dashed => area.draw(&DashedPathElement::new(pts, 10, 6, style)),
            Dash::Dotted => area.draw(&DashedPathElement::new(pts, 3, 4, style)),
        }
        .map_err(drawing_error)?;
    }
    if stroke.marker != Marker::None && stroke.marker_every > 0 {
        for p in points.iter().step_by(stroke.marker_every) {
            draw_marker(
                area,
                p.clone(),
                stroke.marker,
                marker_size(stroke.width),
                stroke.colour,
                stroke.opacity,
            )?;
        }
    }
    Ok(())
}

/// A vertical error bar from `low` to `high` at `x` with caps (no centre mark).
pub fn draw_error_bar<DB, X, Y>(
    area: &DrawingArea<DB, Cartesian2d<X, Y>>,
    x: X::ValueType,
    (low, high): (Y::ValueType, Y::ValueType),
    colour: RGBColor,
) -> Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
    X::ValueType: Clone,
    Y::ValueType: Clone,
{
    const CAP_PX: i32 = 5;
    let style = shape_style(colour, 1.0, 2, false);
    area.draw(&PathElement::new(
        vec![(x.clone(), low.clone()), (x.clone(), high.clone())],
        style,
    ))
    .map_err(drawing_error)?;
    for y in [low, high] {
        let cap = PathElement::new(vec![(-CAP_PX, 0), (CAP_PX, 0)], style);
        area.draw(&(EmptyElement::at((x.clone(), y)) + cap))
            .map_err(drawing_error)?;
    }
    Ok(())
}

/// Text at `at` (pixels of `area`) with its anchor.
pub fn draw_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    size_px: u32,
    anchor: (HPos, VPos),
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let style = TextStyle::from((FONT_FAMILY, size_px).into_font())
        .color(&colour)
        .pos(Pos::new(anchor.0, anchor.1));
    area.draw(&Text::new(text.to_string(), at, style))
        .map_err(drawing_error)
}

/// Fill `root` white and draw `title` centred in a band of `band_px` at its top; returns the
/// area below the band.
pub fn draw_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    band_px: u32,
) -> Result<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(drawing_error)?;
    let (w, _) = root.dim_in_pixel();
    let at = (w as i32 / 2, band_px as i32 / 2 + 2);
    let anchor = (HPos::Center, VPos::Center);
    draw_text(root, title, at, TITLE_FONT_PX, anchor, INK)?;
    Ok(root.split_vertically(band_px).1)
}

/// The house style of a chart's axes: fonts, a light grid without sub-lines.
pub fn house_mesh<X, Y, DB>(mesh: &mut plotters::chart::MeshStyle<'_, '_, X, Y, DB>)
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
    DB: DrawingBackend,
{
    mesh.label_style((FONT_FAMILY, TICK_FONT_PX))
        .axis_desc_style((FONT_FAMILY, AXIS_FONT_PX))
        .light_line_style(GRID_GREY)
        .max_light_lines(1)
        .bold_line_style(BOLD_GRID_GREY);
}

/// What a legend entry shows before its label.
#[derive(Debug, Clone, PartialEq)]
pub enum Swatch {
    /// A short line in the stroke's style, with one marker in its middle.
    Line(Stroke),
    /// A filled box (a confidence band, a bar).
    Fill(RGBColor, f64),
    /// A marker alone.
    Marker {
        marker: Marker,
        size: u32,
        colour: RGBColor,
        opacity: f64,
    },
}

/// One entry of a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

/// Width (px) of a legend column that fits `entries`' labels, within `bounds`.
pub fn legend_width(entries: &[LegendEntry], bounds: (u32, u32)) -> u32 {
    let chars = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0);
    let text = (0.6 * LEGEND_FONT_PX as f64 * chars as f64).ceil() as u32;
    (SWATCH_PX as u32 + 24 + text).clamp(bounds.0, bounds.1)
}

/// Height of one legend row (px).
pub const LEGEND_ROW_PX: i32 = 22;
/// Width of a swatch (px).
const SWATCH_PX: i32 = 38;

/// Draw a legend into `area` (the column right of a plot): entries from the top, then the
/// notes in grey, wrapped to the column's width.
pub fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    notes: &[String],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let mut y = LEGEND_ROW_PX / 2 + 4;
    let x0 = 8;
    for entry in entries {
        draw_swatch(area, &entry.swatch, (x0, y))?;
        draw_text(
            area,
            &entry.label,
            (x0 + SWATCH_PX + 8, y),
            LEGEND_FONT_PX,
            (HPos::Left, VPos::Center),
            INK,
        )?;
        y += LEGEND_ROW_PX;
    }
    // About 0.55 em per character of DejaVu Sans.
    let chars = ((w as f64 - x0 as f64 - 4.0) / (0.56 * NOTE_FONT_PX as f64)) as usize;
    y += 6;
    for note in notes {
        for line in wrap(note, chars.max(10)) {
            draw_text(
                area,
                &line,
                (x0, y),
                NOTE_FONT_PX,
                (HPos::Left, VPos::Center),
                GREY,
            )?;
            y += NOTE_FONT_PX as i32 + 4;
        }
        y += 4;
    }
    Ok(())
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    swatch: &Swatch,
    (x, y): (i32, i32),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mid = (x + SWATCH_PX / 2, y);
    match swatch {
        Swatch::Line(stroke) => {
            let line_only = Stroke {
                marker_every: 0,
                ..*stroke
            };
            draw_stroke(area, &[(x, y), (x + SWATCH_PX, y)], &line_only)?;
            if stroke.marker != Marker::None {
                let size = marker_size(stroke.width);
                draw_marker(
                    area,
                    mid,
                    stroke.marker,
                    size,
                    stroke.colour,
                    stroke.opacity,
                )?;
            }
            Ok(())
        }
        Swatch::Fill(colour, opacity) => area
            .draw(&Rectangle::new(
                [(x, y - 6), (x + SWATCH_PX, y + 6)],
                shape_style(*colour, *opacity, 1, true),
            ))
            .map_err(drawing_error),
        Swatch::Marker {
            marker,
            size,
            colour,
            opacity,
        } => draw_marker(area, mid, *marker, *size, *colour, *opacity),
    }
}

/// Greedy word wrap to lines of at most `width` characters.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn wrap_keeps_words_and_width() {
        let lines = wrap("the quick brown fox jumps over the lazy dog", 10);
        assert_eq!(
            lines,
            ["the quick", "brown fox", "jumps over", "the lazy", "dog"]
        );
        assert!(wrap("", 5).is_empty());
    }
}
