//! Figures: charts drawn with plotters (and, later, GPU-rendered views).

pub mod font;
