//! The flat crease pattern as an SVG picture: mountain creases red, valley creases blue, free
//! edges black, tuck panels shaded by ring, tuck ids at their centres, and the six symmetry
//! half-axes OA … OF that crease-group selections name ([`crate::pattern::selection`]).

use crate::model::Model;
use crate::pattern::Assignment;
use std::fmt::Write;

/// Renders `model`'s flat crease pattern as a standalone SVG document.
pub fn crease_pattern_svg(model: &Model) -> String {
    let x = &model.particle_flat;
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in x {
        lo = [lo[0].min(p.x), lo[1].min(p.y)];
        hi = [hi[0].max(p.x), hi[1].max(p.y)];
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let scale = 800.0 / size;
    let margin = 20.0;
    let (w, h) = (
        (hi[0] - lo[0]) * scale + 2.0 * margin,
        (hi[1] - lo[1]) * scale + 2.0 * margin + 30.0,
    );
    let px = |i: u32| {
        let p = x[i as usize];
        ((p.x - lo[0]) * scale + margin, (hi[1] - p.y) * scale + margin)
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    // Tuck panels contain a tuck centre; shade them by ring.
    let mut ring_of = vec![None; x.len()];
    for (t, &c) in model.tuck_centre.iter().enumerate() {
        ring_of[c as usize] = Some(model.tuck_ring[t]);
    }
    for tri in &model.panel_nodes {
        let fill = match tri.iter().find_map(|&v| ring_of[v as usize]) {
            Some(r) if r % 2 == 0 => "#d9d9d9",
            Some(_) => "#ececec",
            None => "#ffffff",
        };
        let pts: Vec<String> = tri
            .iter()
            .map(|&v| px(v))
            .map(|(a, b)| format!("{a:.2},{b:.2}"))
            .collect();
        let _ = writeln!(
            s,
            r#"<polygon points="{}" fill="{fill}" stroke="none"/>"#,
            pts.join(" ")
        );
    }
    let mut is_crease = std::collections::HashSet::new();
    for (c, n) in model.crease_nodes.iter().enumerate() {
        is_crease.insert(crate::pattern::edge_key(n[1], n[2]));
        let colour = match model.crease_assignment[c] {
            Assignment::Mountain => "#d62728",
            Assignment::Valley => "#1f77b4",
        };
        let ((x1, y1), (x2, y2)) = (px(n[1]), px(n[2]));
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{colour}" stroke-width="1.2"/>"#
        );
    }
    for n in &model.bar_nodes {
        if !is_crease.contains(&(n[0], n[1])) {
            let ((x1, y1), (x2, y2)) = (px(n[0]), px(n[1]));
            let _ = writeln!(
                s,
                r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="black" stroke-width="1.5"/>"#
            );
        }
    }
    let font = (0.25 * model.bar_rest_length.iter().cloned().fold(f64::MAX, f64::min) * scale).clamp(4.0, 14.0);
    for (t, &c) in model.tuck_centre.iter().enumerate() {
        let (a, b) = px(c);
        let _ = writeln!(
            s,
            r##"<text x="{a:.2}" y="{:.2}" font-size="{font:.1}" font-family="sans-serif" text-anchor="middle" fill="#333">{t}</text>"##,
            b - 2.0
        );
    }
    if let Some(&o) = model.tuck_centre.first() {
        let (ox, oy) = px(o);
        let reach = x.iter().map(|p| (p - x[o as usize]).norm()).fold(0.0, f64::max) * scale;
        for (k, letter) in "ABCDEF".chars().enumerate() {
            let a = (90.0 + 60.0 * k as f64).to_radians();
            let (ex, ey) = (ox + reach * a.cos(), oy - reach * a.sin());
            let (lx, ly) = (ox + (reach - 12.0) * a.cos(), oy - (reach - 12.0) * a.sin());
            let _ = writeln!(
                s,
                r##"<line x1="{ox:.2}" y1="{oy:.2}" x2="{ex:.2}" y2="{ey:.2}" stroke="#2ca02c" stroke-width="1" stroke-dasharray="6 4"/><text x="{lx:.2}" y="{ly:.2}" font-size="16" font-weight="bold" font-family="sans-serif" text-anchor="middle" fill="#2ca02c">{letter}</text>"##
            );
        }
        let _ = writeln!(
            s,
            r##"<text x="{:.2}" y="{:.2}" font-size="16" font-weight="bold" font-family="sans-serif" fill="#2ca02c">O</text>"##,
            ox + 4.0,
            oy + 16.0
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{margin}" y="{:.1}" font-size="13" font-family="sans-serif"><tspan fill="#d62728">mountain</tspan>  <tspan fill="#1f77b4">valley</tspan>  <tspan fill="black">free edge</tspan>  (shaded: tucks, numbered)  <tspan fill="#2ca02c">half-axes OA … OF</tspan></text>"##,
        h - 10.0
    );
    s.push_str("</svg>\n");
    s
}
