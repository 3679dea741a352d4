//! A log-log scatter plot as standalone SVG (decade grid, one colour per series, one marker per
//! shape, legends for both), enough for the trade-off figure without a plotting dependency.

use std::fmt::Write as _;

/// One point of the plot.
pub struct Point {
    /// x value (> 0).
    pub x: f64,
    /// y value (> 0).
    pub y: f64,
    /// Series name: points of one series share a colour.
    pub series: String,
    /// Marker: 0 = circle, 1 = square.
    pub shape: usize,
    /// Text written beside the point (may be empty).
    pub label: String,
}

const COLOURS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];
const W: f64 = 720.0;
const H: f64 = 480.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 200.0;
const TOP: f64 = 20.0;
const BOTTOM: f64 = 60.0;

/// The decades [10^lo, 10^hi] that contain every value.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let lo = lo.log10().floor() as i32;
    let hi = (hi.log10().ceil() as i32).max(lo + 1);
    (lo, hi)
}

/// The plot of `points` with axis titles and the names of the marker shapes.
pub fn log_log_svg(points: &[Point], x_title: &str, y_title: &str, shapes: &[String]) -> String {
    let (x0, x1) = decades(points.iter().map(|p| p.x));
    let (y0, y1) = decades(points.iter().map(|p| p.y));
    let pw = W - LEFT - RIGHT;
    let ph = H - TOP - BOTTOM;
    let sx = |x: f64| LEFT + (x.log10() - x0 as f64) / (x1 - x0) as f64 * pw;
    let sy = |y: f64| TOP + ph - (y.log10() - y0 as f64) / (y1 - y0) as f64 * ph;
    let mut series: Vec<&str> = Vec::new();
    for p in points {
        if !series.contains(&p.series.as_str()) {
            series.push(&p.series);
        }
    }
    let colour = |s: &str| COLOURS[series.iter().position(|&n| n == s).unwrap_or(0) % COLOURS.len()];
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    for e in x0..=x1 {
        let x = sx(10f64.powi(e));
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{:.1}" stroke="#ddd"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">1e{e}</text>"##,
            TOP + ph,
            TOP + ph + 18.0
        );
    }
    for e in y0..=y1 {
        let y = sy(10f64.powi(e));
        let _ = writeln!(
            out,
            r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">1e{e}</text>"##,
            LEFT + pw,
            LEFT - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        out,
        r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x_title}</text>"#,
        LEFT + pw / 2.0,
        H - 15.0
    );
    let _ = writeln!(
        out,
        r#"<text transform="translate(20 {:.1}) rotate(-90)" text-anchor="middle">{y_title}</text>"#,
        TOP + ph / 2.0
    );
    let marker = |out: &mut String, x: f64, y: f64, shape: usize, fill: &str| {
        let _ = if shape == 0 {
            writeln!(
                out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="5" fill="{fill}" stroke="black"/>"#
            )
        } else {
            writeln!(
                out,
                r#"<rect x="{:.1}" y="{:.1}" width="9" height="9" fill="{fill}" stroke="black"/>"#,
                x - 4.5,
                y - 4.5
            )
        };
    };
    for p in points {
        let (x, y) = (sx(p.x), sy(p.y));
        marker(&mut out, x, y, p.shape, colour(&p.series));
        if !p.label.is_empty() {
            let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}">{}</text>"#, x + 7.0, y - 5.0, p.label);
        }
    }
    let lx = LEFT + pw + 20.0;
    for (i, s) in series.iter().enumerate() {
        let y = TOP + 10.0 + 20.0 * i as f64;
        marker(&mut out, lx, y, 0, colour(s));
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}">{s}</text>"#, lx + 12.0, y + 4.0);
    }
    for (i, s) in shapes.iter().enumerate() {
        let y = TOP + 30.0 + 20.0 * (series.len() + i) as f64;
        marker(&mut out, lx, y, i, "white");
        let _ = writeln!(out, r#"<text x="{:.1}" y="{:.1}">{s}</text>"#, lx + 12.0, y + 4.0);
    }
    out.push_str("</svg>\n");
    out
}
