//! The canvas a figure is composed on (the GPU's data layer blitted in, plotters drawing
//! over it), the title, font sizes and tick arithmetic. Text uses the shipped DejaVu Sans
//! ([`deltaspace_map::font`]). The colorbar and legends are in [`super::legend`].

use plotters::coord::Shift;
use plotters::prelude::*;

use deltaspace_map::font::{ensure_registered, FAMILY};
use deltaspace_map::Error;

use super::labels::{LabelBackend, LabelCache};

pub type Area<'a> = DrawingArea<LabelBackend<'a>, Shift>;
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A pixel rectangle of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    pub x: i32,
    pub y: i32,
    pub w: u32,
    pub h: u32,
}

impl Rect {
    pub fn right(&self) -> i32 {
        self.x + self.w as i32
    }
    pub fn bottom(&self) -> i32 {
        self.y + self.h as i32
    }
}

/// An RGB8 image being composed, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: u32, height: u32) -> Self {
        Canvas {
            width,
            height,
            rgb: vec![255; width as usize * height as usize * 3],
        }
    }

    /// Copies RGBA8 `pixels` (`rect.w`×`rect.h`) into `rect`, dropping alpha.
    pub fn blit_rgba(&mut self, rect: Rect, pixels: &[u8]) {
        for row in 0..rect.h as i32 {
            let y = rect.y + row;
            if y < 0 || y >= self.height as i32 {
                continue;
            }
            for col in 0..rect.w as i32 {
                let x = rect.x + col;
                if x < 0 || x >= self.width as i32 {
                    continue;
                }
                let from = ((row * rect.w as i32 + col) * 4) as usize;
                let to = ((y * self.width as i32 + x) * 3) as usize;
                self.rgb[to..to + 3].copy_from_slice(&pixels[from..from + 3]);
            }
        }
    }

    #[cfg(test)]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let at = ((y * self.width + x) * 3) as usize;
        [self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]]
    }

    /// Runs `draw` with a plotters drawing area over the canvas, its labels drawn through
    /// `labels`.
    pub fn draw(
        &mut self,
        labels: &LabelCache,
        draw: impl FnOnce(&Area) -> DrawResult,
    ) -> Result<(), Error> {
        ensure_registered();
        let (width, height) = (self.width, self.height);
        let bitmap = BitMapBackend::with_buffer(&mut self.rgb, (width, height));
        let root = LabelBackend::new(bitmap, labels).into_drawing_area();
        draw(&root).map_err(|err| Error::input("figure", err))?;
        root.present().map_err(|err| Error::input("figure", err))?;
        Ok(())
    }

    /// The PNG file's bytes: no timestamps or other metadata, so equal pixels give equal files.
    /// zlib's default level, not its best: about 5 % larger files of these figures, encoded
    /// 3 to 4 times faster (each was a tenth of a second at 1200×900).
    pub fn encode_png(&self) -> Result<Vec<u8>, Error> {
        use image::ImageEncoder;
        let mut bytes = Vec::new();
        image::codecs::png::PngEncoder::new_with_quality(
            &mut bytes,
            image::codecs::png::CompressionType::Default,
            image::codecs::png::FilterType::Adaptive,
        )
        .write_image(
            &self.rgb,
            self.width,
            self.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|err| Error::input("png", err))?;
        Ok(bytes)
    }
}

/// Font sizes, scaled with the figure.
#[derive(Debug, Clone, Copy)]
pub struct Fonts {
    pub scale: f64,
}

impl Fonts {
    pub fn for_size(width: u32, height: u32) -> Self {
        Fonts {
            scale: (width as f64 / 1200.0).min(height as f64 / 900.0).max(0.4),
        }
    }

    /// `base` px at the default 1200×900, scaled.
    pub fn px(&self, base: f64) -> f64 {
        base * self.scale
    }

    pub fn style(&self, base: f64, colour: RGBColor) -> TextStyle<'static> {
        (FAMILY, self.px(base)).into_font().color(&colour)
    }
}

pub const INK: RGBColor = RGBColor(25, 25, 30);
pub const MUTED: RGBColor = RGBColor(90, 90, 100);

/// Separates the facts of a subtitle; a subtitle wider than the figure wraps there.
pub const FACT_SEPARATOR: &str = "  ·  ";

/// The title (robot, metric, plane) and the facts under it, on one or two lines.
pub fn draw_title(root: &Area, fonts: &Fonts, title: &str, subtitle: &str) -> DrawResult {
    let x = fonts.px(18.0) as i32;
    root.draw(&Text::new(
        title.to_string(),
        (x, fonts.px(10.0) as i32),
        fonts.style(25.0, INK),
    ))?;
    let style = fonts.style(15.0, MUTED);
    let room = root.dim_in_pixel().0 as i32 - 2 * x;
    let width = |text: &str| {
        root.estimate_text_size(text, &style)
            .map_or(i32::MAX, |(w, _)| w as i32)
    };
    let facts: Vec<&str> = subtitle.split(FACT_SEPARATOR).collect();
    let mut lines: Vec<String> = vec![String::new()];
    for fact in facts {
        let last = lines.last_mut().expect("one line at least");
        let joined = if last.is_empty() {
            fact.to_string()
        } else {
            format!("{last}{FACT_SEPARATOR}{fact}")
        };
        if width(&joined) <= room || last.is_empty() {
            *last = joined;
        } else {
            lines.push(fact.to_string());
        }
    }
    for (index, line) in lines.iter().take(2).enumerate() {
        root.draw(&Text::new(
            line.clone(),
            (x, fonts.px(43.0 + 19.0 * index as f64) as i32),
            style.clone(),
        ))?;
    }
    Ok(())
}

/// "Nice" tick values covering [low, high]: steps of 1, 2, 2.5 or 5 × 10ᵏ, about `count`.
pub fn nice_ticks(low: f64, high: f64, count: usize) -> (Vec<f64>, f64) {
    if high.partial_cmp(&low) != Some(std::cmp::Ordering::Greater)
        || !low.is_finite()
        || !high.is_finite()
    {
        return (vec![low], 1.0);
    }
    let raw = (high - low) / count.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (low / step).ceil() as i64;
    let last = (high / step).floor() as i64;
    ((first..=last).map(|i| i as f64 * step).collect(), step)
}

/// `value` with as many decimals as a tick step of `step` needs.
pub fn format_tick(value: f64, step: f64) -> String {
    let decimals = (-(step.log10().floor())
        + if (step / 10f64.powf(step.log10().floor()) - 2.5).abs() < 1e-9 {
            1.0
        } else {
            0.0
        })
    .clamp(0.0, 6.0) as usize;
    let text = format!("{value:.decimals$}");
    if text.starts_with('-') && text.trim_start_matches(['-', '0', '.']).is_empty() {
        text[1..].to_string()
    } else {
        text
    }
}

/// A value with 4 significant digits (colorbar ends).
pub fn format_significant(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (3 - value.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{value:.decimals$}")
}

/// The largest 1, 2 or 5 × 10ᵏ not above `max` (a scale bar's length).
pub fn nice_length(max: f64) -> f64 {
    let magnitude = 10f64.powf(max.log10().floor());
    [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|&length| length <= max)
        .unwrap_or(magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        let (ticks, step) = nice_ticks(0.013, 0.52, 6);
        assert!((step - 0.1).abs() < 1e-12, "{step}");
        assert_eq!(ticks.len(), 5);
        assert!((ticks[0] - 0.1).abs() < 1e-12 && (ticks[4] - 0.5).abs() < 1e-12);
        assert_eq!(format_tick(0.30000000000000004, step), "0.3");
        assert_eq!(format_tick(-0.0, 1.0), "0");
        let (ticks, step) = nice_ticks(300.0, 520.0, 5);
        assert_eq!((step, ticks.first().copied()), (50.0, Some(300.0)));
    }

    #[test]
    fn scale_bars_are_1_2_or_5() {
        assert_eq!(nice_length(180.0), 100.0);
        assert_eq!(nice_length(260.0), 200.0);
        assert_eq!(nice_length(49.0), 20.0);
        assert_eq!(format_significant(0.0123456), "0.01235");
        assert_eq!(format_significant(123.456), "123.5");
    }
}
