//! PNG line charts (loss curves, success versus budget), drawn with plotters and a font that
//! ships inside a crate, so plotting needs no system fonts.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// One named line of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; failure would be a build fault.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// Draws `series` into a PNG at `path`. NaN or infinite points are left out.
pub fn line_chart(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<(), String> {
    register_font();
    let finite = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied().filter(finite)).collect();
    if all.is_empty() {
        return Err(format!("{}: nothing to plot", path.display()));
    }
    let range = |f: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = all.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if hi > lo { lo..hi } else { lo - 1.0..hi + 1.0 }
    };
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (900, 540)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(range(|p| p.0), range(|p| p.1))?;
        chart.configure_mesh().x_desc(x_label).y_desc(y_label).label_style(("sans-serif", 15)).draw()?;
        for (i, s) in series.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(s.points.iter().copied().filter(finite), colour.stroke_width(2)))?
                .label(s.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 15)).draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}

/// Grouped bars: one group per category, one bar per series (`values[i]` for category `i`).
pub fn bar_chart(path: &Path, title: &str, y_label: &str, categories: &[String], series: &[(String, Vec<f64>)]) -> Result<(), String> {
    register_font();
    if categories.is_empty() || series.is_empty() {
        return Err(format!("{}: nothing to plot", path.display()));
    }
    // headroom above the bars for the legend
    let top = series.iter().flat_map(|(_, v)| v.iter().copied()).filter(|v| v.is_finite()).fold(0.0f64, f64::max).max(1e-9) * 1.4;
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let width = (140 + categories.len() * 26 * series.len()).clamp(700, 1600) as u32;
        let root = BitMapBackend::new(path, (width, 480)).into_drawing_area();
        root.fill(&WHITE)?;
        let groups = categories.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..groups, 0.0..top)?;
        chart.configure_mesh().disable_x_mesh().x_labels(0).y_desc(y_label).label_style(("sans-serif", 13)).draw()?;
        // category names under the middle of each group (the mesh would label round numbers)
        for (i, name) in categories.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
            let style = ("sans-serif", 13).into_font().color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
            root.draw(&Text::new(name.clone(), (x, y + 8), style))?;
        }
        let bar = 0.8 / series.len() as f64;
        for (s, (name, values)) in series.iter().enumerate() {
            let colour = Palette99::pick(s).to_rgba();
            chart
                .draw_series(values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(i, v)| {
                    let x0 = i as f64 + 0.1 + bar * s as f64;
                    Rectangle::new([(x0, 0.0), (x0 + bar * 0.9, *v)], colour.filled())
                }))?
                .label(name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}

/// What to draw over a scene seen from above.
pub struct TopDown<'a> {
    pub scene: &'a srgnav::scene::Scene,
    pub title: String,
    /// The robot's path.
    pub path: &'a [[f64; 3]],
    /// Subgoals in the order set, with the mode that set them.
    pub subgoals: &'a [([f64; 3], srgnav::navigator::Mode)],
    /// Instances of the target.
    pub targets: &'a [[f64; 3]],
    /// The grid as the robot knew it, drawn under everything else.
    pub map: Option<&'a srgnav::exploration::OccupancyGrid>,
}

/// Unknown cells light grey, free cells white, occupied cells dark grey.
fn draw_grid<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
    grid: &srgnav::exploration::OccupancyGrid,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let thresholds = srgnav::exploration::GridThresholds::default();
    let r = grid.resolution();
    let cells = (0..grid.height).flat_map(|row| (0..grid.width).map(move |col| (col, row)));
    chart.draw_series(cells.map(|cell| {
        let [x, y] = grid.center(cell);
        let colour = match grid.state(cell, &thresholds) {
            srgnav::exploration::CellState::Unknown => RGBColor(205, 205, 205),
            srgnav::exploration::CellState::Free => RGBColor(255, 255, 255),
            srgnav::exploration::CellState::Occupied => RGBColor(70, 70, 70),
        };
        Rectangle::new([(x - r / 2.0, y - r / 2.0), (x + r / 2.0, y + r / 2.0)], colour.filled())
    }))?;
    Ok(())
}

/// A top-down picture: the robot's grid (when given), regions with their labels, walls, the
/// furniture in the way (brown outlines), navigation edges, the path, the subgoals (numbered;
/// orange for regions and targets, purple for frontiers) and the target instances.
pub fn top_down(path: &Path, picture: &TopDown) -> Result<(), String> {
    register_font();
    let scene = picture.scene;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for r in &scene.regions {
        for (axis, (min, max)) in [(r.bbox.min.x, r.bbox.max.x), (r.bbox.min.y, r.bbox.max.y)].into_iter().enumerate() {
            lo[axis] = lo[axis].min(min);
            hi[axis] = hi[axis].max(max);
        }
    }
    if !(lo[0].is_finite() && hi[0] > lo[0] && hi[1] > lo[1]) {
        return Err(format!("{}: the scene has no regions to draw", path.display()));
    }
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let scale = (1100.0 / (hi[0] - lo[0])).min(800.0 / (hi[1] - lo[1]));
        let plan = (((hi[0] - lo[0]) * scale) as u32 + 60, ((hi[1] - lo[1]) * scale) as u32 + 90);
        // wide enough for the title too (about 10 px a character at 20 px), the plan centred
        let width = plan.0.max(picture.title.chars().count() as u32 * 10 + 40);
        let root = BitMapBackend::new(path, (width, plan.1)).into_drawing_area();
        root.fill(&WHITE)?;
        let pad = (width - plan.0) / 2;
        let body = root.titled(&picture.title, ("sans-serif", 20))?.margin(0, 0, pad, pad);
        let mut chart = ChartBuilder::on(&body).margin(20).build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])?;
        let xy = |p: &[f64; 3]| (p[0], p[1]);
        if let Some(grid) = picture.map {
            draw_grid(&mut chart, grid)?;
        }
        for (i, r) in scene.regions.iter().enumerate() {
            let fill = Palette99::pick(i).mix(0.12);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(r.bbox.min.x, r.bbox.min.y), (r.bbox.max.x, r.bbox.max.y)],
                fill.filled(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                r.label.clone(),
                (r.bbox.min.x + 0.15, r.bbox.max.y - 0.15),
                ("sans-serif", 13).into_font().color(&BLACK),
            )))?;
        }
        for w in &scene.walls {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(w.from[0], w.from[1]), (w.to[0], w.to[1])], BLACK.stroke_width(2))))?;
        }
        let brown = RGBColor(150, 90, 40);
        for o in scene.obstacles() {
            let corners = o.footprint().corners();
            let outline: Vec<(f64, f64)> = corners.iter().chain(&corners[..1]).map(|&[x, y]| (x, y)).collect();
            chart.draw_series(std::iter::once(PathElement::new(outline, brown.stroke_width(2))))?;
        }
        let grey = RGBColor(190, 190, 190);
        for &[a, b] in &scene.nav.edges {
            let (p, q) = (scene.nav.waypoints[a].position, scene.nav.waypoints[b].position);
            chart.draw_series(std::iter::once(PathElement::new(vec![(p.x, p.y), (q.x, q.y)], grey.stroke_width(1))))?;
        }
        chart.draw_series(std::iter::once(PathElement::new(picture.path.iter().map(xy).collect::<Vec<_>>(), BLUE.stroke_width(3))))?;
        if let Some(start) = picture.path.first() {
            chart.draw_series(std::iter::once(Circle::new(xy(start), 7, BLUE.filled())))?;
        }
        for (i, (g, mode)) in picture.subgoals.iter().enumerate() {
            let colour = if *mode == srgnav::navigator::Mode::Frontier { RGBColor(140, 40, 200) } else { RGBColor(230, 120, 0) };
            chart.draw_series(std::iter::once(Circle::new(xy(g), 6, colour.stroke_width(2))))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{}", i + 1),
                (g[0] + 0.15, g[1] + 0.15),
                ("sans-serif", 14).into_font().color(&colour),
            )))?;
        }
        for t in picture.targets {
            chart.draw_series(std::iter::once(Cross::new(xy(t), 8, RED.stroke_width(3))))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}
