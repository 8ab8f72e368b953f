//! An SVG of one frame with what the tracker saw drawn over it: the frame itself (embedded
//! PNG), every blob (circle, glare dashed), the chosen pair (front red ring, rear ring, the
//! heading arrow), the calibrated tank grid projected back (a check of the calibration by
//! eye), and the frame's verdict as text.

use crate::calib::PlaneCamera;
use crate::pose::FrameResult;
use crate::Frame;

/// The SVG text for `frame` and its `result`; `grid_m` = (tank size, line pitch) to draw.
pub fn overlay_svg(
    frame: &Frame,
    result: &FrameResult,
    camera: &PlaneCamera,
    grid_m: Option<([f64; 2], f64)>,
    title: &str,
) -> String {
    let (w, h) = (frame.width, frame.height);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{}\" viewBox=\"0 0 {w} {}\">\n",
        h + 24,
        h + 24
    );
    s += &format!(
        "<image x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" href=\"data:image/png;base64,{}\"/>\n",
        base64(&frame.to_png())
    );
    if let Some((size, pitch)) = grid_m {
        let mut path = String::new();
        let n = |a: f64| (a / pitch).round() as usize;
        for i in 0..=n(size[0]) {
            line_path(&mut path, camera, |t| [i as f64 * pitch, t * size[1]]);
        }
        for j in 0..=n(size[1]) {
            line_path(&mut path, camera, |t| [t * size[0], j as f64 * pitch]);
        }
        s += &format!(
            "<path d=\"{path}\" fill=\"none\" stroke=\"#00e0ff\" stroke-opacity=\"0.35\" stroke-width=\"0.6\"/>\n"
        );
    }
    for b in &result.blobs {
        let r = ((b.area_px as f64) / std::f64::consts::PI).sqrt() + 3.0;
        let dash = if b.glare {
            " stroke-dasharray=\"3 2\""
        } else {
            ""
        };
        s += &format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r:.1}\" fill=\"none\" stroke=\"yellow\" stroke-width=\"1\"{dash}/>\n",
            b.centroid_px[0], b.centroid_px[1]
        );
    }
    let verdict = match &result.pose {
        Ok(p) => {
            let (f, r) = (p.front_px, p.rear_px);
            s += &format!("<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"6\" fill=\"none\" stroke=\"red\" stroke-width=\"2\"/>\n", f[0], f[1]);
            s += &format!("<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"6\" fill=\"none\" stroke=\"lime\" stroke-width=\"2\"/>\n", r[0], r[1]);
            let (dx, dy) = (f[0] - r[0], f[1] - r[1]);
            s += &format!(
                "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"white\" stroke-width=\"1.5\"/>\n",
                r[0], r[1], f[0] + dx, f[1] + dy
            );
            format!(
                "x {:.1} mm, y {:.1} mm, heading {:.1} deg, confidence {:.2}",
                p.x_m * 1e3,
                p.y_m * 1e3,
                p.heading_rad.to_degrees(),
                p.confidence
            )
        }
        Err(m) => format!("missing: {m}"),
    };
    s += &format!(
        "<text x=\"4\" y=\"{}\" font-family=\"sans-serif\" font-size=\"12\">{} t = {:.3} s: {}</text>\n</svg>\n",
        h + 16,
        escape(title),
        result.t_s,
        escape(&verdict)
    );
    s
}

fn line_path(path: &mut String, cam: &PlaneCamera, at: impl Fn(f64) -> [f64; 2]) {
    let mut first = true;
    for k in 0..=40 {
        if let Some(p) = cam.world_to_pixel(at(k as f64 / 40.0)) {
            path.push_str(&format!(
                "{}{:.1},{:.1} ",
                if first { "M" } else { "L" },
                p[0],
                p[1]
            ));
            first = false;
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Standard base64 with padding (RFC 4648).
fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc_4648() {
        assert_eq!(super::base64(b"foob"), "Zm9vYg==");
        assert_eq!(super::base64(b"fooba"), "Zm9vYmE=");
        assert_eq!(super::base64(b"foobar"), "Zm9vYmFy");
    }
}
