//! The labels drawn from the cache ([`super::labels`]) against plotters' own text drawing,
//! pixel for pixel (no GPU needed).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::Pos;

use plotters::style::{
    text_anchor::{HPos, VPos},
    FontTransform,
};

use super::figure::{Canvas, DrawResult, Fonts, INK, MUTED};
use super::labels::LabelCache;

/// Labels in every anchor and transform the figures use, one twice, two cut by the edge.
fn draw_labels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, shift: i32) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let fonts = Fonts::for_size(1200, 900);
    let labels = [
        (
            "x (mm)",
            (20 + shift, 30),
            HPos::Left,
            VPos::Top,
            FontTransform::None,
            INK,
        ),
        (
            "-200",
            (319, 100),
            HPos::Right,
            VPos::Center,
            FontTransform::None,
            MUTED,
        ),
        (
            "σmin / σmax",
            (8, 120),
            HPos::Center,
            VPos::Center,
            FontTransform::Rotate270,
            INK,
        ),
        (
            "x (mm)",
            (150, 170),
            HPos::Left,
            VPos::Top,
            FontTransform::None,
            INK,
        ),
        (
            "250 mm",
            (300, 199),
            HPos::Center,
            VPos::Bottom,
            FontTransform::None,
            INK,
        ),
    ];
    for (text, pos, h, v, transform, colour) in labels {
        let style = fonts
            .style(15.0, colour)
            .transform(transform)
            .pos(Pos::new(h, v));
        root.draw(&Text::new(text, pos, style))?;
    }
    Ok(())
}

/// The canvas with the labels drawn by plotters' own bitmap backend.
fn by_plotters(shift: i32) -> Vec<u8> {
    let mut canvas = Canvas::new(320, 200);
    {
        deltaspace_map::font::ensure_registered();
        let bitmap = BitMapBackend::with_buffer(&mut canvas.rgb, (320, 200));
        let root = bitmap.into_drawing_area();
        draw_labels(&root, shift).unwrap();
        root.present().unwrap();
    }
    canvas.rgb
}

fn through(labels: &LabelCache, shift: i32) -> Vec<u8> {
    let mut canvas = Canvas::new(320, 200);
    canvas
        .draw(labels, |root| draw_labels(root, shift))
        .unwrap();
    canvas.rgb
}

#[test]
fn labels_drawn_from_the_cache_are_plotters_pixels() {
    let plotters = by_plotters(0);
    assert!(plotters.iter().any(|&v| v != 255), "no label drawn");
    let labels = LabelCache::default();
    // Cold: every label rasterised but the repeated one; warm: every label kept.
    assert_eq!(through(&labels, 0), plotters);
    assert_eq!(labels.counts(), (1, 4));
    assert_eq!(through(&labels, 0), plotters);
    assert_eq!(labels.counts(), (6, 4));
}

#[test]
fn a_label_moved_by_a_pixel_is_seen() {
    // The comparison above can fail: one label a pixel to the right, found in the cache.
    let labels = LabelCache::default();
    through(&labels, 0);
    let moved = through(&labels, 1);
    assert_eq!(moved, by_plotters(1));
    assert_ne!(moved, by_plotters(0));
}

#[test]
fn a_full_cache_keeps_nothing_more_and_draws_the_same() {
    let labels = LabelCache::full();
    assert_eq!(through(&labels, 0), by_plotters(0));
    assert_eq!(labels.kept().0, 0);
    assert_eq!(labels.counts(), (0, 5));
}
