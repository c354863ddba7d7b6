//! The experiment's figure, drawn with plotters after the paper's Figure 7: one panel per
//! order of adding families (S -> S+L -> S+L+E on the left, E -> E+L -> E+L+S on the right),
//! and for every set a blue bar for the successes and a green bar for the mean rooms searched
//! when successful, each with an error bar of one standard deviation over seeds and a hollow
//! diamond at the paper's figure.
//!
//! The SVG has titles, a legend and labels as SVG text, set by whatever shows it, so it needs
//! no font files. The workspace's plotters has no font rasteriser (no font files are
//! installed, and a picture's labels should not depend on fonts found on one machine), so the
//! PNG writes its few labels, the set names and the axis numbers, in a small stroke font drawn
//! here as lines; it has no titles and no legend. docs/EXPERIMENTS.md says so too.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use thiserror::Error;

use crate::experiment::Experiment;
use crate::results::Summary;

/// The width of one panel, in pixels.
const PANEL_WIDTH: i32 = 440;
/// The height of the figure, in pixels.
const HEIGHT: i32 = 440;
/// The top of the plotting area: below the title, the legend and the panel's title.
const PLOT_TOP: i32 = 92;
/// The bottom of the plotting area: above the set names.
const PLOT_BOTTOM: i32 = HEIGHT - 48;
/// The plotting area's left edge within its panel (room for the axis numbers).
const PLOT_LEFT: i32 = 52;
/// The plotting area's right edge within its panel.
const PLOT_RIGHT: i32 = PANEL_WIDTH - 16;

const SUCCESS_BLUE: RGBColor = RGBColor(31, 119, 180);
const ROOMS_GREEN: RGBColor = RGBColor(44, 160, 44);
const GRID_GREY: RGBColor = RGBColor(225, 225, 225);
const ERROR_GREY: RGBColor = RGBColor(40, 40, 40);

/// The figure could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum FigureError {
    #[error("drawing the figure failed: {0}")]
    Drawing(String),
    #[error("encoding the png failed: {0}")]
    Encoding(String),
}

/// A panel of the figure: a title and the summary's sets it shows, by index, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigurePanel {
    pub title: String,
    pub sets: Vec<usize>,
}

/// The panels for the sets of a summary: the experiment's panels, each with the sets that
/// are written as its own or, failing that, have the same families (`L+E` takes the place of
/// `E+L`), and a last panel, "Other sets", for the sets no panel has. A set is drawn once;
/// panels left empty are not drawn.
pub fn panels(experiment: &Experiment, summary: &Summary) -> Vec<FigurePanel> {
    let mut placed = vec![false; summary.sets.len()];
    // Each panel's slots, filled first by the sets written the same way, then by families.
    let mut slots: Vec<Vec<Option<usize>>> =
        experiment.panels.iter().map(|panel| vec![None; panel.sets.len()]).collect();
    for matching in [Match::Label, Match::Families] {
        for (panel, panel_slots) in experiment.panels.iter().zip(&mut slots) {
            for (wanted, slot) in panel.sets.iter().zip(panel_slots.iter_mut()) {
                if slot.is_some() {
                    continue;
                }
                let fits = |index: &usize| {
                    let set = &summary.sets[*index].set;
                    !placed[*index]
                        && match matching {
                            Match::Label => set == wanted,
                            Match::Families => set.same_families(wanted),
                        }
                };
                if let Some(index) = (0..summary.sets.len()).find(fits) {
                    placed[index] = true;
                    *slot = Some(index);
                }
            }
        }
    }
    let mut panels: Vec<FigurePanel> = experiment
        .panels
        .iter()
        .zip(slots)
        .map(|(panel, slots)| FigurePanel {
            title: panel.title.to_string(),
            sets: slots.into_iter().flatten().collect(),
        })
        .filter(|panel| !panel.sets.is_empty())
        .collect();
    let others: Vec<usize> = (0..summary.sets.len()).filter(|&index| !placed[index]).collect();
    if !others.is_empty() {
        panels.push(FigurePanel { title: "Other sets".to_string(), sets: others });
    }
    panels
}

#[derive(Debug, Clone, Copy)]
enum Match {
    Label,
    Families,
}

/// The figure's size in pixels.
pub fn size(experiment: &Experiment, summary: &Summary) -> (u32, u32) {
    let count = panels(experiment, summary).len().max(1) as i32;
    ((count * PANEL_WIDTH) as u32, HEIGHT as u32)
}

/// The figure as an SVG document, with its text.
pub fn svg(experiment: &Experiment, summary: &Summary) -> Result<String, FigureError> {
    let mut text = String::new();
    {
        let area =
            SVGBackend::with_string(&mut text, size(experiment, summary)).into_drawing_area();
        draw(&area, experiment, summary, Lettering::Text)
            .map_err(|error| FigureError::Drawing(error.to_string()))?;
        area.present().map_err(|error| FigureError::Drawing(error.to_string()))?;
    }
    Ok(text)
}

/// The figure as a PNG image: set names and axis numbers in a stroke font, no other text.
pub fn png(experiment: &Experiment, summary: &Summary) -> Result<Vec<u8>, FigureError> {
    let (width, height) = size(experiment, summary);
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        draw(&area, experiment, summary, Lettering::Strokes)
            .map_err(|error| FigureError::Drawing(error.to_string()))?;
        area.present().map_err(|error| FigureError::Drawing(error.to_string()))?;
    }
    let mut bytes = Vec::new();
    let mut encoder = ::png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(::png::ColorType::Rgb);
    encoder.set_depth(::png::BitDepth::Eight);
    let encoding = |error: ::png::EncodingError| FigureError::Encoding(error.to_string());
    let mut writer = encoder.write_header().map_err(encoding)?;
    writer.write_image_data(&pixels).map_err(encoding)?;
    writer.finish().map_err(encoding)?;
    Ok(bytes)
}

/// How the figure's words are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lettering {
    /// As SVG text: everything is labelled.
    Text,
    /// In the stroke font: only set names and numbers, no titles or legend.
    Strokes,
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    experiment: &Experiment,
    summary: &Summary,
    lettering: Lettering,
) -> DrawResult<DB> {
    area.fill(&WHITE)?;
    let panels = panels(experiment, summary);
    let (top, step) = axis(summary);
    if lettering == Lettering::Text {
        let title = ("sans-serif", 20).into_font().color(&BLACK);
        area.draw(&Text::new(summary.title.clone(), (14, 10), title))?;
        legend(area, summary)?;
    }
    for (panel_index, panel) in panels.iter().enumerate() {
        let left = panel_index as i32 * PANEL_WIDTH;
        let y_of = |value: f64| -> i32 {
            PLOT_BOTTOM - ((value / top) * f64::from(PLOT_BOTTOM - PLOT_TOP)).round() as i32
        };
        if lettering == Lettering::Text {
            let style = ("sans-serif", 16)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            let centre = left + (PLOT_LEFT + PLOT_RIGHT) / 2;
            area.draw(&Text::new(panel.title.clone(), (centre, PLOT_TOP - 8), style))?;
        }
        // The grid and the axis numbers.
        let mut tick = 0.0;
        while tick <= top + 1e-9 {
            let y = y_of(tick);
            area.draw(&PathElement::new(
                vec![(left + PLOT_LEFT, y), (left + PLOT_RIGHT, y)],
                GRID_GREY,
            ))?;
            area.draw(&PathElement::new(
                vec![(left + PLOT_LEFT - 5, y), (left + PLOT_LEFT, y)],
                BLACK,
            ))?;
            label(area, &format!("{tick}"), (left + PLOT_LEFT - 9, y), HPos::Right, lettering)?;
            tick += step;
        }
        area.draw(&PathElement::new(
            vec![
                (left + PLOT_LEFT, PLOT_TOP),
                (left + PLOT_LEFT, PLOT_BOTTOM),
                (left + PLOT_RIGHT, PLOT_BOTTOM),
            ],
            BLACK,
        ))?;
        let group = f64::from(PLOT_RIGHT - PLOT_LEFT) / panel.sets.len() as f64;
        let bar = (group * 0.28).min(44.0).round() as i32;
        for (position, &index) in panel.sets.iter().enumerate() {
            let set = &summary.sets[index];
            let centre = left + PLOT_LEFT + (group * (position as f64 + 0.5)).round() as i32;
            let successes = (centre - 2 - bar, SUCCESS_BLUE, set.successes.mean, set.successes.sd);
            let rooms = (
                centre + 2,
                ROOMS_GREEN,
                set.rooms_when_successful.mean,
                set.rooms_when_successful.sd,
            );
            for (x, colour, mean, sd) in [successes, rooms] {
                let Some(mean) = mean else { continue };
                area.draw(&Rectangle::new(
                    [(x, y_of(mean)), (x + bar, PLOT_BOTTOM)],
                    colour.filled(),
                ))?;
                if let Some(sd) = sd {
                    error_bar(
                        area,
                        x + bar / 2,
                        y_of((mean - sd).max(0.0)),
                        y_of(mean + sd),
                        bar / 3,
                    )?;
                }
            }
            if let Some(paper) = &set.paper {
                diamond(area, centre - 2 - bar + bar / 2, y_of(f64::from(paper.successes)))?;
                diamond(area, centre + 2 + bar / 2, y_of(paper.rooms))?;
            }
            let name = set.set.label();
            label(area, &name, (centre, PLOT_BOTTOM + 16), HPos::Center, lettering)?;
        }
    }
    Ok(())
}

/// The value at the top of the axis and the step between numbers: everything drawn fits, and
/// there are at most six steps of 1, 2 or 5 times a power of ten.
fn axis(summary: &Summary) -> (f64, f64) {
    let mut highest = f64::from(summary.requests);
    let reach = |mean: Option<f64>, sd: Option<f64>| mean.unwrap_or(0.0) + sd.unwrap_or(0.0);
    for set in &summary.sets {
        highest = highest.max(reach(set.successes.mean, set.successes.sd));
        highest = highest.max(reach(set.rooms_when_successful.mean, set.rooms_when_successful.sd));
        if let Some(paper) = &set.paper {
            highest = highest.max(f64::from(paper.successes)).max(paper.rooms);
        }
    }
    let highest = highest.max(1.0);
    let mut power = 1.0;
    loop {
        for factor in [1.0, 2.0, 5.0] {
            let step = factor * power;
            if highest / step <= 6.0 {
                return ((highest / step).ceil() * step, step);
            }
        }
        power *= 10.0;
    }
}

fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, summary: &Summary) -> DrawResult<DB> {
    let y = 48;
    let style =
        ("sans-serif", 13).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let seeds = summary.seeds.count;
    let seed_word = if seeds == 1 { "seed" } else { "seeds" };
    let entries = [
        (
            SUCCESS_BLUE,
            format!("successes of {}, mean and sd over {seeds} {seed_word}", summary.requests),
        ),
        (ROOMS_GREEN, "rooms searched when successful, mean and sd".to_string()),
    ];
    let mut x = 14;
    for (colour, words) in entries {
        area.draw(&Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled()))?;
        let width = words.len() as i32 * 6;
        area.draw(&Text::new(words, (x + 18, y), style.clone()))?;
        x += 18 + width + 18;
    }
    diamond(area, x + 6, y)?;
    area.draw(&Text::new("the paper", (x + 18, y), style))?;
    Ok(())
}

fn error_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: i32,
    low: i32,
    high: i32,
    cap: i32,
) -> DrawResult<DB> {
    let style = ERROR_GREY.stroke_width(1);
    area.draw(&PathElement::new(vec![(x, low), (x, high)], style))?;
    area.draw(&PathElement::new(vec![(x - cap, low), (x + cap, low)], style))?;
    area.draw(&PathElement::new(vec![(x - cap, high), (x + cap, high)], style))?;
    Ok(())
}

/// The paper's figure: a hollow diamond, white inside so it shows on a bar.
fn diamond<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, x: i32, y: i32) -> DrawResult<DB> {
    let corners = vec![(x, y - 6), (x + 6, y), (x, y + 6), (x - 6, y)];
    area.draw(&Polygon::new(corners.clone(), WHITE.filled()))?;
    let mut outline = corners;
    outline.push((x, y - 6));
    area.draw(&PathElement::new(outline, BLACK.stroke_width(2)))?;
    Ok(())
}

/// A short label (a set name or a number) centred vertically on `at`, as SVG text or in the
/// stroke font.
fn label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    anchor: HPos,
    lettering: Lettering,
) -> DrawResult<DB> {
    match lettering {
        Lettering::Text => {
            let style =
                ("sans-serif", 14).into_font().color(&BLACK).pos(Pos::new(anchor, VPos::Center));
            area.draw(&Text::new(text.to_string(), at, style))
        }
        Lettering::Strokes => strokes(area, text, at, anchor),
    }
}

/// Grid units of the stroke font, in pixels.
const STROKE_UNIT: i32 = 2;
/// A glyph is 4 units wide and 6 high; the next one starts 6 units along.
const STROKE_ADVANCE: i32 = 6;

/// The lines of a glyph on its 4 by 6 grid (y downwards), for the characters the PNG
/// writes: digits, `.`, `-`, `+` and the family letters S, L, I and E. `5` has square
/// corners and `S` cut ones, so the two read apart.
fn glyph(character: char) -> &'static [&'static [(i32, i32)]] {
    match character {
        '0' => &[&[(0, 0), (4, 0), (4, 6), (0, 6), (0, 0)], &[(0, 6), (4, 0)]],
        '1' => &[&[(1, 1), (2, 0), (2, 6)], &[(1, 6), (3, 6)]],
        '2' => &[&[(0, 0), (4, 0), (4, 3), (0, 3), (0, 6), (4, 6)]],
        '3' => &[&[(0, 0), (4, 0), (4, 6), (0, 6)], &[(1, 3), (4, 3)]],
        '4' => &[&[(0, 0), (0, 3), (4, 3)], &[(4, 0), (4, 6)]],
        '5' => &[&[(4, 0), (0, 0), (0, 3), (4, 3), (4, 6), (0, 6)]],
        '6' => &[&[(4, 0), (0, 0), (0, 6), (4, 6), (4, 3), (0, 3)]],
        '7' => &[&[(0, 0), (4, 0), (4, 6)]],
        '8' => &[&[(0, 0), (4, 0), (4, 6), (0, 6), (0, 0)], &[(0, 3), (4, 3)]],
        '9' => &[&[(4, 3), (0, 3), (0, 0), (4, 0), (4, 6), (0, 6)]],
        '.' => &[&[(2, 5), (2, 6)]],
        '-' => &[&[(1, 3), (3, 3)]],
        '+' => &[&[(0, 3), (4, 3)], &[(2, 1), (2, 5)]],
        'S' => &[&[(4, 0), (1, 0), (0, 1), (0, 2), (1, 3), (3, 3), (4, 4), (4, 5), (3, 6), (0, 6)]],
        'L' => &[&[(0, 0), (0, 6), (4, 6)]],
        'I' => &[&[(2, 0), (2, 6)], &[(1, 0), (3, 0)], &[(1, 6), (3, 6)]],
        'E' => &[&[(4, 0), (0, 0), (0, 6), (4, 6)], &[(0, 3), (3, 3)]],
        _ => &[],
    }
}

fn strokes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    (x, y): (i32, i32),
    anchor: HPos,
) -> DrawResult<DB> {
    let count = text.chars().count() as i32;
    let width = (count * STROKE_ADVANCE - (STROKE_ADVANCE - 4)) * STROKE_UNIT;
    let start = match anchor {
        HPos::Left => x,
        HPos::Center => x - width / 2,
        HPos::Right => x - width,
    };
    let top = y - 3 * STROKE_UNIT;
    for (index, character) in text.chars().enumerate() {
        let origin = start + index as i32 * STROKE_ADVANCE * STROKE_UNIT;
        for line in glyph(character) {
            let points: Vec<(i32, i32)> = line
                .iter()
                .map(|&(gx, gy)| (origin + gx * STROKE_UNIT, top + gy * STROKE_UNIT))
                .collect();
            area.draw(&PathElement::new(points, BLACK.stroke_width(2)))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_character_the_png_writes_has_a_glyph() {
        for character in "0123456789.-+SLIE".chars() {
            assert!(!glyph(character).is_empty(), "{character}");
        }
        assert_ne!(glyph('5'), glyph('S'));
        assert_ne!(glyph('1'), glyph('I'));
    }
}
