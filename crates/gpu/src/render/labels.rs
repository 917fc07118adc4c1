//! Labels drawn once: the figures' plotters backend ([`LabelBackend`]) keeps the pixels of
//! each label it draws (what plotters' own text drawing gives, relative to the label's
//! anchor) in a [`LabelCache`] that every figure of a renderer shares, and draws a label it
//! has drawn before from them: the same pixels, colours and order, so a figure is the same
//! byte for byte whether its labels were found there or not. Everything else goes to the
//! bitmap backend unchanged.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use plotters::prelude::BitMapBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};

/// Pixels the cache keeps at most, all labels together (8 bytes each: [`LABEL_CACHE_BYTES`],
/// 1 MiB; two slice figures of the default size keep about 33 000); a label drawn once the
/// cache is full is drawn as plotters draws it, and not kept.
const MAX_PIXELS: usize = 1 << 17;

/// Host bytes the cache holds at most.
pub const LABEL_CACHE_BYTES: u64 = (MAX_PIXELS * size_of::<Kept>()) as u64;

/// One pixel of a label as plotters draws it: its offset from the anchor and its colour.
type Pixel = (i32, i32, BackendColor);

/// A pixel as the cache keeps it: the offset and the colour's alpha (its colour is the
/// label's).
type Kept = (i16, i16, f32);

/// A label's pixels as kept: the same pixels, each exactly, in the same order.
struct Label {
    rgb: (u8, u8, u8),
    pixels: Box<[Kept]>,
}

impl Label {
    /// `pixels` of a label in `rgb`, where each can be kept exactly: an offset within i16,
    /// the label's colour, and an alpha that is an f32 (plotters' alpha is the glyph's f32
    /// coverage times the colour's alpha, which is 1 for every colour the figures use).
    fn exactly(rgb: (u8, u8, u8), pixels: &[Pixel]) -> Option<Label> {
        let kept = pixels.iter().map(|&(dx, dy, color)| {
            let alpha = color.alpha as f32;
            let exact = f64::from(alpha) == color.alpha && color.rgb == rgb;
            Some((i16::try_from(dx).ok()?, i16::try_from(dy).ok()?, alpha)).filter(|_| exact)
        });
        Some(Label {
            rgb,
            pixels: kept.collect::<Option<_>>()?,
        })
    }

    fn pixels(&self) -> impl Iterator<Item = Pixel> + '_ {
        let rgb = self.rgb;
        let colour = move |alpha: f32| BackendColor {
            alpha: alpha.into(),
            rgb,
        };
        self.pixels
            .iter()
            .map(move |&(dx, dy, alpha)| (dx.into(), dy.into(), colour(alpha)))
    }
}

/// What a label's pixels depend on: its text and every part of its style that plotters'
/// text drawing reads.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct LabelKey {
    text: String,
    family: String,
    /// The size's and the colour's alpha's bits.
    size: u64,
    alpha: u64,
    rgb: (u8, u8, u8),
    /// Style, anchor and transform, as small codes.
    style: u8,
    anchor: (u8, u8),
    transform: u8,
}

impl LabelKey {
    fn new<S: BackendTextStyle>(text: &str, style: &S) -> Self {
        let colour = style.color();
        let anchor = style.anchor();
        LabelKey {
            text: text.to_string(),
            family: style.family().as_str().to_string(),
            size: style.size().to_bits(),
            alpha: colour.alpha.to_bits(),
            rgb: colour.rgb,
            style: match style.style() {
                FontStyle::Normal => 0,
                FontStyle::Oblique => 1,
                FontStyle::Italic => 2,
                FontStyle::Bold => 3,
            },
            anchor: (
                match anchor.h_pos {
                    HPos::Left => 0,
                    HPos::Right => 1,
                    HPos::Center => 2,
                },
                match anchor.v_pos {
                    VPos::Top => 0,
                    VPos::Center => 1,
                    VPos::Bottom => 2,
                },
            ),
            transform: match style.transform() {
                FontTransform::None => 0,
                FontTransform::Rotate90 => 1,
                FontTransform::Rotate180 => 2,
                FontTransform::Rotate270 => 3,
            },
        }
    }
}

/// The labels drawn so far, shared by the figures (and threads) of one renderer; at most
/// [`LABEL_CACHE_BYTES`].
#[derive(Default)]
pub struct LabelCache {
    drawn: Mutex<Drawn>,
}

#[derive(Default)]
struct Drawn {
    labels: HashMap<LabelKey, Arc<Label>>,
    pixels: usize,
    /// Labels drawn from the cache, and labels rasterised.
    hits: u64,
    misses: u64,
}

impl LabelCache {
    /// What it holds (a thread that panicked holding it left it whole: each change is one
    /// insert or one count).
    fn state(&self) -> std::sync::MutexGuard<'_, Drawn> {
        self.drawn
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    fn get(&self, key: &LabelKey) -> Option<Arc<Label>> {
        let mut drawn = self.state();
        let found = drawn.labels.get(key).cloned();
        match found {
            Some(_) => drawn.hits += 1,
            None => drawn.misses += 1,
        }
        found
    }

    /// Keeps `pixels` for `key` where they can be kept exactly and the cache has room.
    fn keep(&self, key: LabelKey, pixels: &[Pixel]) {
        let mut drawn = self.state();
        if drawn.pixels + pixels.len() > MAX_PIXELS {
            return;
        }
        if let Some(label) = Label::exactly(key.rgb, pixels) {
            drawn.pixels += pixels.len();
            drawn.labels.insert(key, Arc::new(label));
        }
    }

    /// Labels drawn from the cache, and labels rasterised, so far.
    pub fn counts(&self) -> (u64, u64) {
        let drawn = self.state();
        (drawn.hits, drawn.misses)
    }

    /// Labels kept, and their pixels.
    pub fn kept(&self) -> (usize, usize) {
        let drawn = self.state();
        (drawn.labels.len(), drawn.pixels)
    }

    /// A cache already full, for the tests.
    #[cfg(test)]
    pub(crate) fn full() -> Self {
        let cache = LabelCache::default();
        cache.state().pixels = MAX_PIXELS;
        cache
    }
}

/// The figure's bitmap, with its labels drawn through a [`LabelCache`].
pub struct LabelBackend<'a> {
    bitmap: BitMapBackend<'a>,
    labels: &'a LabelCache,
}

impl<'a> LabelBackend<'a> {
    pub fn new(bitmap: BitMapBackend<'a>, labels: &'a LabelCache) -> Self {
        LabelBackend { bitmap, labels }
    }
}

type Result<T> =
    std::result::Result<T, DrawingErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

impl DrawingBackend for LabelBackend<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.bitmap.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<()> {
        self.bitmap.ensure_prepared()
    }

    fn present(&mut self) -> Result<()> {
        self.bitmap.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<()> {
        self.bitmap.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<()> {
        self.bitmap.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<()> {
        self.bitmap.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<()> {
        self.bitmap.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<()> {
        self.bitmap.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<()> {
        self.bitmap.fill_polygon(vert, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Result<()> {
        self.bitmap.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(&self, text: &str, style: &S) -> Result<(u32, u32)> {
        self.bitmap.estimate_text_size(text, style)
    }

    /// plotters' own text drawing (`DrawingBackend::draw_text`'s default), its pixels
    /// first taken relative to `pos` and kept, then drawn where they fall on the bitmap.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<()> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let key = LabelKey::new(text, style);
        match self.labels.get(&key) {
            Some(label) => self.put(pos, label.pixels()),
            None => {
                let pixels = rasterise(text, style)?;
                self.labels.keep(key, &pixels);
                self.put(pos, pixels.into_iter())
            }
        }
    }
}

impl LabelBackend<'_> {
    /// Draws a label's `pixels` at `pos`, those on the bitmap.
    fn put(&mut self, pos: BackendCoord, pixels: impl Iterator<Item = Pixel>) -> Result<()> {
        let (w, h) = self.get_size();
        for (dx, dy, color) in pixels {
            let (x, y) = (pos.0 + dx, pos.1 + dy);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                self.bitmap.draw_pixel((x, y), color)?;
            }
        }
        Ok(())
    }
}

/// The pixels plotters' default `draw_text` draws for `text` in `style` at the origin, in
/// its order (clipping aside).
fn rasterise<S: BackendTextStyle>(text: &str, style: &S) -> Result<Vec<Pixel>> {
    let font_error = |err| DrawingErrorKind::FontError(Box::new(err));
    let ((min_x, min_y), (max_x, max_y)) = style.layout_box(text).map_err(font_error)?;
    let (width, height) = (max_x - min_x, max_y - min_y);
    let dx = match style.anchor().h_pos {
        HPos::Left => 0,
        HPos::Right => -width,
        HPos::Center => -width / 2,
    };
    let dy = match style.anchor().v_pos {
        VPos::Top => 0,
        VPos::Center => -height / 2,
        VPos::Bottom => -height,
    };
    let transform = style.transform();
    let mut pixels = Vec::new();
    style
        .draw(text, (0, 0), |x, y, color| {
            let (x, y) = transform.transform(x + dx - min_x, y + dy - min_y);
            pixels.push((x, y, color));
            Ok::<(), std::convert::Infallible>(())
        })
        .map_err(font_error)?
        .unwrap_or_else(|never| match never {});
    Ok(pixels)
}
