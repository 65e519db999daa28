//! `bench --plot`: one panel per scene, time to image (build + primary + shadow rays, log scale) on
//! x; on y the SAH ratio to the CPU reference (top chart) and the image RMSE against the f64 brute
//! force (bottom chart). One marker per builder configuration; the driver's acceleration-structure
//! anchors have no SAH cost and no image, so they are vertical lines at their time to image. Drawn
//! with plotters into a buffer, labels in the embedded DejaVu Sans Mono, written with `image`.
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

fn is_anchor(r: &BenchRow) -> bool {
    r.config.starts_with("vk_as_")
}

/// Writes the plot of `rows` (any number of scenes) as a PNG at `path`.
pub fn plot(rows: &[BenchRow], path: &std::path::Path) -> Result<()> {
    let draw_err =
        |e: &dyn std::fmt::Display| Error::Io(std::io::Error::other(format!("drawing {}: {e}", path.display())));
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| draw_err(&"the embedded font does not parse"))?;
    let mut scenes: Vec<&str> = Vec::new();
    for r in rows {
        if !scenes.contains(&r.scene.as_str()) {
            scenes.push(&r.scene);
        }
    }
    if scenes.is_empty() {
        return Err(Error::Invalid("no benchmark rows to plot".into()));
    }
    let configs: Vec<&str> = {
        let mut v: Vec<&str> = Vec::new();
        for r in rows {
            if !v.contains(&r.config.as_str()) {
                v.push(&r.config);
            }
        }
        v
    };
    let cols = scenes.len().min(3) as u32;
    let nrows = (scenes.len() as u32).div_ceil(cols);
    let (w, h) = (PANEL.0 * cols, PANEL.1 * nrows);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let panels = root.split_evenly((nrows as usize, cols as usize));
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
                .filter(|r| !is_anchor(r) && r.sah_ratio.is_finite())
                .map(|r| (r.time_to_image_ms, r.sah_ratio, r.config.as_str()))
                .collect();
            let (smin, smax) = sah.iter().fold((1.0f64, 1.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let pad = ((smax - smin) * 0.15).max(0.01);
            let mut c = ChartBuilder::on(&top)
                .margin(8)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(x_range.clone().log_scale(), (smin - pad)..(smax + pad))
                .map_err(|e| draw_err(&e))?;
            c.configure_mesh()
                .y_desc("SAH ratio to CPU")
                .x_desc("time to image ms (log)")
                .x_labels(5)
                .x_label_formatter(&|v| format!("{v:.3}"))
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| draw_err(&e))?;
            for r in mine.iter().filter(|r| is_anchor(r)) {
                let k = configs.iter().position(|c| *c == r.config).unwrap_or(0);
                let col = colour(&r.config, k);
                c.draw_series(LineSeries::new(
                    [(r.time_to_image_ms, smin - pad), (r.time_to_image_ms, smax + pad)],
                    col.stroke_width(2),
                ))
                .map_err(|e| draw_err(&e))?
                .label(format!("{} {:.1} ms", r.config, r.time_to_image_ms))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], col.stroke_width(2)));
            }
            for (x, y, cfg) in &sah {
                let k = configs.iter().position(|c| c == cfg).unwrap_or(0);
                let col = colour(cfg, k);
                c.draw_series([Circle::new((*x, *y), 5, col.filled())])
                    .map_err(|e| draw_err(&e))?
                    .label(format!("{cfg} {x:.1} ms"))
                    .legend(move |(x, y)| Circle::new((x + 7, y), 4, col.filled()));
            }
            c.configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.85))
                .label_font(("sans-serif", 11))
                .draw()
                .map_err(|e| draw_err(&e))?;
            // bottom: image error
            let err: Vec<(f64, f64, &str)> =
                mine.iter().filter_map(|r| r.image_rmse.map(|e| (r.time_to_image_ms, e, r.config.as_str()))).collect();
            let emax = err.iter().fold(0.001f64, |a, p| a.max(p.1)) * 1.3;
            let mut c = ChartBuilder::on(&bottom)
                .margin(8)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(x_range.log_scale(), 0.0..emax)
                .map_err(|e| draw_err(&e))?;
            c.configure_mesh()
                .y_desc("image RMSE vs f64")
                .x_desc("time to image ms (log)")
                .x_labels(5)
                .x_label_formatter(&|v| format!("{v:.3}"))
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| draw_err(&e))?;
            for (x, y, cfg) in &err {
                let k = configs.iter().position(|c| c == cfg).unwrap_or(0);
                c.draw_series([Circle::new((*x, *y), 5, colour(cfg, k).filled())]).map_err(|e| draw_err(&e))?;
            }
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    image::save_buffer_with_format(path, &buf, w, h, image::ColorType::Rgb8, image::ImageFormat::Png)
        .map_err(|e| Error::Io(std::io::Error::other(format!("writing {}: {e}", path.display()))))
}
