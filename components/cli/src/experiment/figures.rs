//! The experiment's box plots (the paper's Figures 7–9, and one more for the
//! coordinated strategy): executed total time per algorithm, one figure per
//! strategy. Written as SVG by hand, then rasterised to PNG by `resvg` with
//! the DejaVu Sans font (Debian `fonts-dejavu-core`).

use crate::experiment::stats::quantile;
use anyhow::Context;
use std::fmt::Write;
use std::path::Path;

/// Where the PNGs' font is read from.
pub const FONT_FILE: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

const W: f64 = 900.0;
const H: f64 = 420.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

/// A step of 1, 2 or 5 × 10^k giving about `n` ticks over `span`.
fn nice_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-9);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// A box plot of `series` (label, values): box = quartiles, line = median,
/// whiskers to the furthest points within 1.5 IQR, points beyond as dots.
pub fn box_plot_svg(title: &str, y_label: &str, series: &[(String, Vec<f64>)]) -> String {
    let all: Vec<f64> = series
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .filter(|x| x.is_finite())
        .collect();
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo, hi.max(lo + 1.0))
    } else {
        (0.0, 1.0)
    };
    let step = nice_step(hi - lo, 6.0);
    let (y0, y1) = ((lo / step).floor() * step, (hi / step).ceil() * step);
    let y = |v: f64| TOP + (H - TOP - BOTTOM) * (1.0 - (v - y0) / (y1 - y0));
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"DejaVu Sans\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{title}</text>\n",
        W / 2.0
    );
    let mut t = y0;
    while t <= y1 + step * 0.01 {
        let yy = y(t);
        let _ = writeln!(s, "<line x1=\"{LEFT}\" y1=\"{yy:.1}\" x2=\"{}\" y2=\"{yy:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{t:.0}</text>", W - RIGHT, LEFT - 6.0, yy + 4.0);
        t += step;
    }
    let _ = writeln!(s, "<text transform=\"translate(18 {:.1}) rotate(-90)\" text-anchor=\"middle\">{y_label}</text>", (TOP + H - BOTTOM) / 2.0);
    let _ = writeln!(
        s,
        "<line x1=\"{LEFT}\" y1=\"{TOP}\" x2=\"{LEFT}\" y2=\"{}\" stroke=\"black\"/>",
        H - BOTTOM
    );
    let slot = (W - LEFT - RIGHT) / series.len().max(1) as f64;
    for (i, (label, xs)) in series.iter().enumerate() {
        let cx = LEFT + slot * (i as f64 + 0.5);
        let _ = writeln!(s, "<text x=\"{cx:.1}\" y=\"{}\" text-anchor=\"middle\">{label}</text><text x=\"{cx:.1}\" y=\"{}\" text-anchor=\"middle\" fill=\"#666\">n = {}</text>", H - BOTTOM + 18.0, H - BOTTOM + 34.0, xs.len());
        let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let (q1, q2, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
        let iqr = q3 - q1;
        let inside = |x: &&f64| **x >= q1 - 1.5 * iqr && **x <= q3 + 1.5 * iqr;
        let wlo = v.iter().find(inside).copied().unwrap_or(q1);
        let whi = v.iter().rev().find(inside).copied().unwrap_or(q3);
        let half = (slot * 0.3).min(40.0);
        let _ = writeln!(
            s,
            "<line x1=\"{cx:.1}\" y1=\"{:.1}\" x2=\"{cx:.1}\" y2=\"{:.1}\" stroke=\"black\"/>",
            y(wlo),
            y(whi)
        );
        for w in [wlo, whi] {
            let _ = writeln!(
                s,
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\"/>",
                cx - half / 2.0,
                y(w),
                cx + half / 2.0,
                y(w)
            );
        }
        let _ = writeln!(s, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#9ecae1\" stroke=\"black\"/>", cx - half, y(q3), 2.0 * half, (y(q1) - y(q3)).max(0.5));
        let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#c00\" stroke-width=\"2\"/>", cx - half, y(q2), cx + half, y(q2));
        for x in v.iter().filter(|x| !inside(x)) {
            let _ = writeln!(
                s,
                "<circle cx=\"{cx:.1}\" cy=\"{:.1}\" r=\"2\" fill=\"none\" stroke=\"#555\"/>",
                y(*x)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// Rasterises `svg` to a PNG file with [`FONT_FILE`].
pub fn write_png(svg: &str, path: &Path) -> anyhow::Result<()> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options {
        font_family: "DejaVu Sans".into(),
        ..usvg::Options::default()
    };
    let font = std::fs::read(FONT_FILE).with_context(|| {
        format!("font {FONT_FILE} (Debian package fonts-dejavu-core) for the PNG figures")
    })?;
    opt.fontdb_mut().load_font_data(font);
    let tree = usvg::Tree::from_str(svg, &opt).context("the figure's SVG")?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .context("a pixmap of the figure's size")?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
        .save_png(path)
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_plot_has_one_box_per_series_and_rasterises() {
        let series = vec![
            ("a".to_string(), vec![1.0, 2.0, 3.0, 4.0, 100.0]),
            ("b".to_string(), vec![5.0, 6.0, 7.0]),
        ];
        let svg = box_plot_svg("t", "s", &series);
        assert_eq!(svg.matches("<rect x=").count(), 2, "{svg}");
        // 100 is beyond 1.5 IQR of a's quartiles (2, 4): one outlier dot.
        assert_eq!(svg.matches("<circle").count(), 1, "{svg}");
        let path = std::env::temp_dir().join(format!("tma-box-{}.png", std::process::id()));
        if let Err(e) = write_png(&svg, &path) {
            panic!("{e:#}");
        }
        let bytes = std::fs::read(&path).unwrap_or_default();
        assert!(bytes.starts_with(b"\x89PNG"), "not a PNG");
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn ticks_are_round_numbers() {
        assert_eq!(nice_step(37.0, 6.0), 10.0);
        assert!((nice_step(0.9, 6.0) - 0.2).abs() < 1e-12);
        assert_eq!(nice_step(240.0, 6.0), 50.0);
    }
}
