//! Axes that read at a glance, for every plot of the app: ticks at 1-2-5 steps (2.5 when
//! a short axis needs it), every tick label clear of its neighbours and at least three of
//! them on any axis the app draws, and real log axes (ticks 1, 10, 100, 10³ with minor
//! ticks at 2…9) for quantities that span decades.
//!
//! egui_plot's default spacer steps only by powers of ten: when the 10ⁿ step is too dense
//! for labels and 10ⁿ⁺¹ leaves one mark in the range, a single label remains ("0", "10").
//! Here the ticks are chosen by [`linear_ticks`] and [`ticks::log_ticks`] (pure, tested), and
//! [`Axes::apply`] hands them to egui_plot as its grid spacer and tick formatter.

use std::cell::RefCell;
use std::ops::RangeInclusive;
use std::rc::Rc;

use egui::Ui;
use egui_plot::{AxisHints, GridInput, GridMark, HoverPosition, Plot, PlotPoint};

#[cfg(test)]
mod tests;
mod ticks;

#[cfg(test)]
use ticks::log_ticks;
pub use ticks::{Direction, Scale, TextMetrics, Tick, linear_ticks, ticks};

/// Smallest spacing of grid lines egui_plot is told (points); the spacer reads the axis's
/// length back from it.
const GRID_MIN: f32 = 8.0;
/// Grid lines this far apart (points) or more are drawn at full strength.
const GRID_MAX: f32 = 120.0;

/// One axis of a plot: its title and scale.
#[derive(Debug, Clone)]
pub struct AxisSpec {
    /// The title, with its unit.
    pub title: String,
    /// A shorter title for when the title is longer than the axis (a phone's plots).
    pub short: Option<String>,
    /// Linear or log.
    pub scale: Scale,
}

impl AxisSpec {
    /// A linear axis titled `title`.
    pub fn linear(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            short: None,
            scale: Scale::Linear,
        }
    }

    /// A log axis titled `title`.
    pub fn log(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            short: None,
            scale: Scale::Log10,
        }
    }

    /// The same axis with a shorter title for short axes.
    #[must_use]
    pub fn or_short(mut self, short: impl Into<String>) -> Self {
        self.short = Some(short.into());
        self
    }

    /// The title that fits along `length` points: the title, or else the short one.
    pub fn title_for(&self, ui: &Ui, length: f32) -> String {
        let font = egui::TextStyle::Body.resolve(ui.style());
        let width = |t: &str| {
            ui.painter()
                .layout_no_wrap(t.to_owned(), font.clone(), egui::Color32::WHITE)
                .size()
                .x
        };
        match &self.short {
            // A little room to spare: a title that fills its axis touches the next plot's.
            Some(short) if width(&self.title) > 0.9 * length => short.clone(),
            _ => self.title.clone(),
        }
    }

    /// A value as the coordinate this axis plots (`None` for a value ≤ 0 on a log axis).
    pub fn plotted(&self, value: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => Some(value),
            Scale::Log10 => (value > 0.0).then(|| value.log10()),
        }
    }
}

/// The x and y axes of a plot, handed to egui_plot as its grid spacers, tick formatters
/// and axis hints.
pub struct Axes {
    /// The x axis.
    pub x: AxisSpec,
    /// The y axis.
    pub y: AxisSpec,
    /// The least width of the y axis (points), so that stacked plots line up.
    pub y_width: f32,
}

/// A grid spacer for egui_plot.
type Spacer = Box<dyn Fn(GridInput) -> Vec<GridMark>>;
/// A tick formatter for egui_plot.
type Formatter = Box<dyn Fn(GridMark, &RangeInclusive<f64>) -> String>;

/// The ticks an axis's spacer chose this frame, for its formatter.
type Shared = Rc<RefCell<Vec<Tick>>>;

impl Axes {
    /// Linear x and y axes with these titles.
    pub fn linear(x: impl Into<String>, y: impl Into<String>) -> Self {
        Self::new(AxisSpec::linear(x), AxisSpec::linear(y))
    }

    /// These axes.
    pub fn new(x: AxisSpec, y: AxisSpec) -> Self {
        Self { x, y, y_width: 0.0 }
    }

    /// `plot` with these axes: titles, ticks of [`ticks()`] and their labels. `size` is the
    /// plot's size (points), which picks the titles that fit.
    pub fn apply<'a>(&self, ui: &Ui, plot: Plot<'a>, size: egui::Vec2) -> Plot<'a> {
        let metrics = TextMetrics::of(ui);
        // The frame is the plot less its axes: about two lines under it, the y axis beside.
        let x_title = self
            .x
            .title_for(ui, size.x - self.y_width.max(4.0 * metrics.line_height));
        let y_title = self.y.title_for(ui, size.y - 2.5 * metrics.line_height);
        let (x_spacer, x_format) = spacer(self.x.scale, Direction::Horizontal, metrics);
        let (y_spacer, y_format) = spacer(self.y.scale, Direction::Vertical, metrics);
        plot.grid_spacing(GRID_MIN..=GRID_MAX)
            .x_grid_spacer(x_spacer)
            .y_grid_spacer(y_spacer)
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label(x_title)
                    .formatter(x_format)
                    // The spacer decided which labels show: egui_plot draws them all.
                    .label_spacing(0.0..=1.0),
            ])
            .custom_y_axes(vec![
                AxisHints::new_y()
                    .label(y_title)
                    .formatter(y_format)
                    // egui_plot's own least thickness (14) unless a larger one is asked.
                    .min_thickness(self.y_width.max(14.0))
                    .label_spacing(0.0..=1.0),
            ])
    }
}

/// A grid spacer that chooses the ticks and a formatter that labels them, sharing the
/// ticks of the frame.
fn spacer(scale: Scale, dir: Direction, metrics: TextMetrics) -> (Spacer, Formatter) {
    let shared: Shared = Rc::default();
    let chosen = Rc::clone(&shared);
    let spacer = move |input: GridInput| -> Vec<GridMark> {
        let (lo, hi) = input.bounds;
        // base_step_size is GRID_MIN points in plotted units.
        let pixels = if input.base_step_size > 0.0 {
            ((hi - lo) * f64::from(GRID_MIN) / input.base_step_size) as f32
        } else {
            0.0
        };
        let t = ticks((lo, hi), pixels, dir, scale, metrics);
        let marks = t
            .iter()
            .map(|t| GridMark {
                value: t.value,
                step_size: t.step,
            })
            .collect();
        *chosen.borrow_mut() = t;
        marks
    };
    let format = move |mark: GridMark, _range: &RangeInclusive<f64>| -> String {
        shared
            .borrow()
            .iter()
            .find(|t| t.value.to_bits() == mark.value.to_bits())
            .map(|t| t.label.clone())
            .unwrap_or_default()
    };
    (Box::new(spacer), Box::new(format))
}

/// The head of a plot's hover readout and where the pointer is (plot units): the series'
/// name and a line break near a named data point, nothing elsewhere.
pub fn hover_head(hover: &HoverPosition<'_>) -> (String, PlotPoint) {
    match hover {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } if !plot_name.is_empty() => (format!("{plot_name}\n"), *position),
        HoverPosition::NearDataPoint { position, .. } | HoverPosition::Elsewhere { position } => {
            (String::new(), *position)
        }
    }
}
