//! `bench --plot`: one panel per scene, time to image (build + primary + shadow rays, log scale) on
//! x; on y the SAH ratio to the CPU reference (top chart) and the image RMSE against the f64 brute
//! force (bottom chart). One marker per builder configuration; the driver's acceleration-structure
//! anchors have no SAH cost and no image, so they are vertical lines at their time to image,
//! labelled where they are drawn. One legend for the whole figure, in a strip below the panels, so
//! it never covers data. Drawn with plotters into a buffer, labels in the embedded DejaVu Sans
//! Mono, written with `image`.
use super::BenchRow;
use crate::{Error, Result};
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");
const PANEL: (u32, u32) = (640, 520);

fn colour(config: &str, k: usize) -> RGBColor {
    match config {
        "cpu_reference" => RGBColor(0, 0, 0),
        "vk_as_fast_build" => RGBColor(200, 60, 40),
        "vk_as_fast_trace" => RGBColor(150, 20, 120),
        _ => {
            let (r, g, b) = Palette99::pick(k).to_rgba().rgb();
            RGBColor(r, g, b)
        }
    }
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<LogCoord<f64>, plotters::coord::types::RangedCoordf64>>;
type DrawResult<'b, T> = std::result::Result<T, DrawingAreaErrorKind<<BitMapBackend<'b> as DrawingBackend>::ErrorType>>;

/// One plot of a panel: time to image (log) on x, `y_desc` on y, the axes drawn.
fn chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    y_desc: &str,
) -> DrawResult<'b, Chart<'a, 'b>> {
    let mut c = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x.log_scale(), y)?;
    c.configure_mesh()
        .y_desc(y_desc)
        .x_desc("time to image ms (log)")
        .x_labels(5)
        .x_label_formatter(&|v| format!("{v:.3}"))
        .label_style(("sans-serif", 12))
        .draw()?;
    Ok(c)
}

/// Where the figure puts things, in pixels: each panel's two plot areas and the legend strip.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Width and height of the figure.
    pub size: (u32, u32),
    /// Per scene: the panel's rectangle (x0, y0, x1, y1), the plots and their axes inside it.
    pub panels: Vec<(u32, u32, u32, u32)>,
    /// The legend strip (x0, y0, x1, y1).
    pub legend: (u32, u32, u32, u32),
    /// Legend entries a row.
    pub per_row: u32,
}

const LEGEND_ENTRY: (u32, u32) = (320, 22);

fn scenes_and_configs(rows: &[BenchRow]) -> (Vec<&str>, Vec<&str>) {
    let (mut scenes, mut configs): (Vec<&str>, Vec<&str>) = (Vec::new(), Vec::new());
    for r in rows {
        if !scenes.contains(&r.scene.as_str()) {
            scenes.push(&r.scene);
        }
        if !configs.contains(&r.config.as_str()) {
            configs.push(&r.config);
        }
    }
    (scenes, configs)
}

/// The layout of the plot of `rows`: panels in rows of up to three, the legend below them.
pub fn layout(rows: &[BenchRow]) -> Layout {
    let (scenes, configs) = scenes_and_configs(rows);
    let cols = (scenes.len() as u32).clamp(1, 3);
    let nrows = (scenes.len() as u32).div_ceil(cols).max(1);
    let w = PANEL.0 * cols;
    let per_row = (w / LEGEND_ENTRY.0).max(1);
    let legend_h = (configs.len() as u32).div_ceil(per_row).max(1) * LEGEND_ENTRY.1 + 16;
    let grid_h = PANEL.1 * nrows;
    let panels = (0..scenes.len() as u32)
        .map(|i| {
            let (x, y) = ((i % cols) * PANEL.0, (i / cols) * PANEL.1);
            (x, y, x + PANEL.0, y + PANEL.1)
        })
        .collect();
    Layout { size: (w, grid_h + legend_h), panels, legend: (0, grid_h, w, grid_h + legend_h), per_row }
}

/// Writes the plot of `rows` (any number of scenes) as a PNG at `path`.
pub fn plot(rows: &[BenchRow], path: &std::path::Path) -> Result<()> {
    let draw_err =
        |e: &dyn std::fmt::Display| Error::Io(std::io::Error::other(format!("drawing {}: {e}", path.display())));
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| draw_err(&"the embedded font does not parse"))?;
    let (scenes, configs) = scenes_and_configs(rows);
    if scenes.is_empty() {
        return Err(Error::Invalid("no benchmark rows to plot".into()));
    }
    let lay = layout(rows);
    let (w, h) = lay.size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let (grid, legend) = root.split_vertically(lay.legend.1);
        let cols = (scenes.len() as u32).clamp(1, 3);
        let nrows = (scenes.len() as u32).div_ceil(cols).max(1);
        let panels = grid.split_evenly((nrows as usize, cols as usize));
        for (scene, panel) in scenes.iter().zip(panels.iter()) {
            let mine: Vec<&BenchRow> = rows.iter().filter(|r| r.scene == *scene && r.time_to_image_ms > 0.0).collect();
            let (tmin, tmax) = mine
                .iter()
                .fold((f64::MAX, 0.0f64), |(a, b), r| (a.min(r.time_to_image_ms), b.max(r.time_to_image_ms)));
            if mine.is_empty() {
                continue;
            }
            let x_range = (tmin / 1.5)..(tmax * 1.5);
            let title = format!("{scene} ({} tris)", mine[0].triangles);
            let panel = panel.titled(&title, ("sans-serif", 17)).map_err(|e| draw_err(&e))?;
            let (top, bottom) = panel.split_vertically(PANEL.1 * 55 / 100);
            let sah: Vec<(f64, f64, &str)> = mine
                .iter()
                .filter(|r| !r.is_driver() && r.sah_ratio.is_finite())
                .map(|r| (r.time_to_image_ms, r.sah_ratio, r.config.as_str()))
                .collect();
            let (smin, smax) = sah.iter().fold((1.0f64, 1.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let pad = ((smax - smin) * 0.15).max(0.01);
            let mut c = chart(&top, x_range.clone(), (smin - pad)..(smax + pad), "SAH ratio to CPU")
                .map_err(|e| draw_err(&e))?;
            for r in mine.iter().filter(|r| r.is_driver()) {
                let k = configs.iter().position(|c| *c == r.config).unwrap_or(0);
                let col = colour(&r.config, k);
                c.draw_series(LineSeries::new(
                    [(r.time_to_image_ms, smin - pad), (r.time_to_image_ms, smax + pad)],
                    col.stroke_width(2),
                ))
                .map_err(|e| draw_err(&e))?;
                // labelled where it is drawn, just right of the line at the top
                let name = r.config.trim_start_matches("vk_as_").replace('_', " ");
                c.draw_series([Text::new(
                    format!(" {name} {:.2} ms", r.time_to_image_ms),
                    (r.time_to_image_ms, smax + pad * 0.6),
                    ("sans-serif", 11).into_font().color(&col),
                )])
                .map_err(|e| draw_err(&e))?;
            }
            for (x, y, cfg) in &sah {
                let k = configs.iter().position(|c| c == cfg).unwrap_or(0);
                let col = colour(cfg, k);
                c.draw_series([Circle::new((*x, *y), 5, col.filled())]).map_err(|e| draw_err(&e))?;
            }
            // bottom: image error
            let err: Vec<(f64, f64, &str)> =
                mine.iter().filter_map(|r| r.image_rmse.map(|e| (r.time_to_image_ms, e, r.config.as_str()))).collect();
            let emax = err.iter().fold(0.001f64, |a, p| a.max(p.1)) * 1.3;
            let mut c = chart(&bottom, x_range, 0.0..emax, "image RMSE vs f64").map_err(|e| draw_err(&e))?;
            for (x, y, cfg) in &err {
                let k = configs.iter().position(|c| c == cfg).unwrap_or(0);
                c.draw_series([Circle::new((*x, *y), 5, colour(cfg, k).filled())]).map_err(|e| draw_err(&e))?;
            }
        }
        // one legend for the figure, below the panels: a marker (a line for the driver's anchors)
        // and the configuration's name
        for (i, cfg) in configs.iter().enumerate() {
            let (col, row) = (i as u32 % lay.per_row, i as u32 / lay.per_row);
            let (x, y) = ((10 + col * LEGEND_ENTRY.0) as i32, (10 + row * LEGEND_ENTRY.1) as i32);
            let c = colour(cfg, i);
            if cfg.starts_with("vk_as_") {
                legend
                    .draw(&PathElement::new([(x, y + 8), (x + 14, y + 8)], c.stroke_width(2)))
                    .map_err(|e| draw_err(&e))?;
            } else {
                legend.draw(&Circle::new((x + 7, y + 8), 5, c.filled())).map_err(|e| draw_err(&e))?;
            }
            legend.draw(&Text::new(cfg.to_string(), (x + 20, y + 2), ("sans-serif", 12))).map_err(|e| draw_err(&e))?;
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    image::save_buffer_with_format(path, &buf, w, h, image::ColorType::Rgb8, image::ImageFormat::Png)
        .map_err(|e| Error::Io(std::io::Error::other(format!("writing {}: {e}", path.display()))))
}
