//! Rendered frames of a vehicle in the tank, to prove the tracker without a camera: the
//! tank floor with its grid, the dark body (Table 4.1: 70 mm x 28 mm), two LEDs drawn as a
//! blurred core plus a wide bloom (clipped at 255 like a real sensor), a lamp's glare on
//! the water, a dim reflection of the LEDs, Gaussian sensor noise, and optionally one LED
//! covered. Everything is drawn through the camera model, distortion included; the LEDs
//! are point sources projected exactly, so their true image positions are known.

use super::camera::CameraRig;
use crate::calib::PlaneCamera;
use crate::pose::TrackerConfig;
use crate::Frame;

/// What is in the picture besides the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Tank floor size, m (from the origin).
    pub tank_m: [f64; 2],
    /// Floor grid line spacing, m.
    pub grid_pitch_m: f64,
    /// Body length and width, m.
    pub body_m: [f64; 2],
    /// Front and rear LED colours, RGB gains.
    pub led_rgb: [[f64; 3]; 2],
    /// LED core amplitude, levels (above 255: saturated).
    pub led_amplitude: f64,
    /// Blur of the LED core, px (one sigma).
    pub blur_px: f64,
    /// Bloom amplitude, levels, and width, px.
    pub bloom: (f64, f64),
    /// A lamp's glare on the water: tank position, m, radius, px, and level.
    pub glare: Option<([f64; 2], f64, f64)>,
    /// Reflection of the LEDs: image offset, px, and relative amplitude.
    pub reflection: Option<([f64; 2], f64)>,
    /// Sensor noise, levels (one sigma).
    pub noise: f64,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            tank_m: [1.5, 1.0],
            grid_pitch_m: 0.05,
            body_m: [0.070, 0.028],
            led_rgb: [[1.0, 0.22, 0.18], [0.2, 1.0, 0.3]],
            led_amplitude: 420.0,
            blur_px: 1.1,
            bloom: (70.0, 3.0),
            glare: Some(([0.35, 0.75], 30.0, 235.0)),
            reflection: Some(([7.0, 33.0], 0.14)),
            noise: 2.0,
        }
    }
}

/// Which LED to hide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Led {
    /// The front LED.
    Front,
    /// The rear LED.
    Rear,
}

/// A renderer with the static background drawn once.
#[derive(Debug, Clone)]
pub struct Renderer {
    camera: PlaneCamera,
    width: usize,
    height: usize,
    scene: Scene,
    geometry: TrackerConfig,
    world: Vec<[f32; 2]>,
    background: Vec<f32>,
    mm_per_px: f64,
    rng: u64,
    noise_table: Vec<f32>,
}

impl Renderer {
    /// A renderer for `rig`, `scene` and the LED geometry of `geometry`; `seed` sets the noise.
    pub fn new(rig: &CameraRig, scene: Scene, geometry: TrackerConfig, seed: u64) -> Self {
        let camera = rig.plane_camera();
        let (w, h) = (rig.width, rig.height);
        let mm = camera
            .mm_per_px([rig.centre_m[0], rig.centre_m[1]])
            .unwrap_or(2.0)
            * 1e-3;
        let mut world = Vec::with_capacity(w * h);
        let mut background: Vec<f32> = Vec::with_capacity(3 * w * h);
        for y in 0..h {
            for x in 0..w {
                let p = camera
                    .pixel_to_world([x as f64 + 0.5, y as f64 + 0.5])
                    .unwrap_or([-9.0, -9.0]);
                world.push([p[0] as f32, p[1] as f32]);
                let inside = (0.0..scene.tank_m[0]).contains(&p[0])
                    && (0.0..scene.tank_m[1]).contains(&p[1]);
                let rgb = if inside {
                    let g = scene.grid_pitch_m;
                    let d = |v: f64| {
                        let r = v.rem_euclid(g);
                        r.min(g - r)
                    };
                    let line = (1.0 - d(p[0]).min(d(p[1])) / (0.7 * mm)).max(0.0);
                    let base = [72.0, 88.0, 98.0];
                    base.map(|c| c - 28.0 * line)
                } else {
                    [105.0, 105.0, 100.0]
                };
                background.extend(rgb.map(|v: f64| v as f32));
            }
        }
        if let Some((at, radius, level)) = scene.glare {
            if let Some(c) = camera.world_to_pixel(at) {
                for y in 0..h {
                    for x in 0..w {
                        let r = ((x as f64 + 0.5 - c[0]) / 1.3).hypot(y as f64 + 0.5 - c[1]);
                        let a = 1.0 / (1.0 + ((r - radius) / 2.0).exp());
                        let i = 3 * (y * w + x);
                        for k in 0..3 {
                            background[i + k] += (a * (level - background[i + k] as f64)) as f32;
                        }
                    }
                }
            }
        }
        Renderer {
            camera,
            width: w,
            height: h,
            scene,
            geometry,
            world,
            background,
            mm_per_px: mm,
            rng: seed.wrapping_mul(0x9E3779B97F4A7C15) | 1,
            noise_table: Vec::new(),
        }
        .with_noise_table()
    }

    /// 2^20 standard normal values drawn once; each frame reads them from a random start
    /// with a random odd stride, which keeps the noise independent enough between frames
    /// and costs a table read per channel instead of a logarithm and a cosine.
    fn with_noise_table(mut self) -> Self {
        self.noise_table = (0..1 << 20).map(|_| self.gauss() as f32).collect();
        self
    }

    fn noise_iter(&mut self) -> impl Iterator<Item = f32> + '_ {
        let mask = self.noise_table.len() - 1;
        let mut at = (self.uniform() * mask as f64) as usize;
        let stride = 2 * (self.uniform() * 1000.0) as usize + 1;
        let table = &self.noise_table;
        std::iter::repeat_with(move || {
            at = (at + stride) & mask;
            table[at]
        })
    }

    /// The true camera.
    pub fn camera(&self) -> &PlaneCamera {
        &self.camera
    }

    /// True tank positions of the front and rear LEDs for a head pose.
    pub fn led_positions(&self, x_m: f64, y_m: f64, heading_rad: f64) -> [[f64; 2]; 2] {
        let g = &self.geometry;
        let axis = heading_rad - g.axis_offset_rad;
        let (c, s) = (axis.cos(), axis.sin());
        let mid = [
            x_m - g.com_forward_m * c + g.com_left_m * s,
            y_m - g.com_forward_m * s - g.com_left_m * c,
        ];
        let h = g.led_spacing_m / 2.0;
        [
            [mid[0] + h * c, mid[1] + h * s],
            [mid[0] - h * c, mid[1] - h * s],
        ]
    }

    /// One frame of the vehicle at a head pose, with `hidden` LED covered.
    pub fn render(&mut self, x_m: f64, y_m: f64, heading_rad: f64, hidden: Option<Led>) -> Frame {
        let (w, h) = (self.width, self.height);
        let mut img = self.background.clone();
        // Body: a dark rectangle about the head's centre of mass.
        let (c, s) = (heading_rad.cos(), heading_rad.sin());
        let [bl, bw] = self.scene.body_m;
        let reach = 0.5 * bl.hypot(bw);
        let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[a, b]| {
            self.camera
                .world_to_pixel([x_m + a * reach, y_m + b * reach])
                .unwrap_or([0.0, 0.0])
        });
        let (x0, x1, y0, y1) = bbox(&corners, w, h);
        for y in y0..y1 {
            for x in x0..x1 {
                let p = self.world[y * w + x];
                let (dx, dy) = (p[0] as f64 - x_m, p[1] as f64 - y_m);
                let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
                if u.abs() < bl / 2.0 && v.abs() < bw / 2.0 {
                    let i = 3 * (y * w + x);
                    img[i..i + 3].copy_from_slice(&[38.0, 36.0, 40.0]);
                }
            }
        }
        let leds = self.led_positions(x_m, y_m, heading_rad);
        for (k, led) in leds.iter().enumerate() {
            let which = if k == 0 { Led::Front } else { Led::Rear };
            if hidden == Some(which) {
                continue;
            }
            let Some(p) = self.camera.world_to_pixel(*led) else {
                continue;
            };
            let rgb = self.scene.led_rgb[k];
            self.spot(&mut img, p, rgb, 1.0);
            if let Some((off, gain)) = self.scene.reflection {
                self.spot(&mut img, [p[0] + off[0], p[1] + off[1]], rgb, gain);
            }
        }
        let noise = self.scene.noise as f32;
        let rgb = img
            .into_iter()
            .zip(self.noise_iter())
            .map(|(v, n)| (v + noise * n).round().clamp(0.0, 255.0) as u8)
            .collect();
        Frame {
            width: w,
            height: h,
            rgb,
        }
    }

    fn spot(&self, img: &mut [f32], p: [f64; 2], rgb: [f64; 3], gain: f64) {
        let (core, sc) = (self.scene.led_amplitude * gain, self.scene.blur_px);
        let (bloom, sb) = (self.scene.bloom.0 * gain, self.scene.bloom.1);
        let r = (4.0 * sb.max(sc)).ceil();
        let (x0, x1) = (
            (p[0] - r).max(0.0) as usize,
            ((p[0] + r) as usize).min(self.width),
        );
        let (y0, y1) = (
            (p[1] - r).max(0.0) as usize,
            ((p[1] + r) as usize).min(self.height),
        );
        for y in y0..y1 {
            for x in x0..x1 {
                let d2 = (x as f64 + 0.5 - p[0]).powi(2) + (y as f64 + 0.5 - p[1]).powi(2);
                let a =
                    core * (-d2 / (2.0 * sc * sc)).exp() + bloom * (-d2 / (2.0 * sb * sb)).exp();
                let i = 3 * (y * self.width + x);
                for k in 0..3 {
                    img[i + k] += (a * rgb[k]) as f32;
                }
            }
        }
    }

    /// A frame of the dot-grid calibration sheet (`cols x rows` dots of `dot_radius_m` at
    /// `pitch_m`, bottom-left dot at `origin_m`) on white paper, supersampled 4x4.
    pub fn render_sheet(
        &mut self,
        cols: usize,
        rows: usize,
        pitch_m: f64,
        origin_m: [f64; 2],
        dot_radius_m: f64,
    ) -> Frame {
        let (w, h) = (self.width, self.height);
        let margin = pitch_m * 0.6;
        let (sx0, sy0) = (origin_m[0] - margin, origin_m[1] - margin);
        let (sx1, sy1) = (
            origin_m[0] + (cols - 1) as f64 * pitch_m + margin,
            origin_m[1] + (rows - 1) as f64 * pitch_m + margin,
        );
        let dot_cover = |q: [f64; 2]| -> bool {
            let i = ((q[0] - origin_m[0]) / pitch_m)
                .round()
                .clamp(0.0, (cols - 1) as f64);
            let j = ((q[1] - origin_m[1]) / pitch_m)
                .round()
                .clamp(0.0, (rows - 1) as f64);
            let c = [origin_m[0] + i * pitch_m, origin_m[1] + j * pitch_m];
            (q[0] - c[0]).hypot(q[1] - c[1]) < dot_radius_m
        };
        let mm = self.mm_per_px;
        let mut img = self.background.clone();
        for y in 0..h {
            for x in 0..w {
                let p = self.world[y * w + x];
                let p = [p[0] as f64, p[1] as f64];
                if !(sx0..sx1).contains(&p[0]) || !(sy0..sy1).contains(&p[1]) {
                    continue;
                }
                // Only pixels on a dot's edge need the 4x4 supersampling.
                let i = ((p[0] - origin_m[0]) / pitch_m)
                    .round()
                    .clamp(0.0, (cols - 1) as f64);
                let j = ((p[1] - origin_m[1]) / pitch_m)
                    .round()
                    .clamp(0.0, (rows - 1) as f64);
                let d = (p[0] - origin_m[0] - i * pitch_m).hypot(p[1] - origin_m[1] - j * pitch_m);
                let mut dark = 0;
                if (d - dot_radius_m).abs() > 2.0 * mm {
                    dark = if d < dot_radius_m { 16 } else { 0 };
                } else {
                    for sy in 0..4 {
                        for sx in 0..4 {
                            let q = self
                                .camera
                                .pixel_to_world([
                                    x as f64 + (sx as f64 + 0.5) / 4.0,
                                    y as f64 + (sy as f64 + 0.5) / 4.0,
                                ])
                                .unwrap_or(p);
                            dark += dot_cover(q) as u32;
                        }
                    }
                }
                let f = dark as f32 / 16.0;
                let i = 3 * (y * w + x);
                for k in 0..3 {
                    img[i + k] = 215.0 * (1.0 - f) + 25.0 * f;
                }
            }
        }
        let noise = self.scene.noise as f32;
        let rgb = img
            .into_iter()
            .zip(self.noise_iter())
            .map(|(v, n)| (v + noise * n).round().clamp(0.0, 255.0) as u8)
            .collect();
        Frame {
            width: w,
            height: h,
            rgb,
        }
    }

    fn uniform(&mut self) -> f64 {
        // xorshift64*
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        let v = self.rng.wrapping_mul(0x2545F4914F6CDD1D);
        ((v >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

fn bbox(p: &[[f64; 2]], w: usize, h: usize) -> (usize, usize, usize, usize) {
    let fx = |f: fn(f64, f64) -> f64, k: usize| p.iter().map(|q| q[k]).fold(p[0][k], f);
    let x0 = fx(f64::min, 0).max(0.0) as usize;
    let x1 = (fx(f64::max, 0).ceil().max(0.0) as usize + 1).min(w);
    let y0 = fx(f64::min, 1).max(0.0) as usize;
    let y1 = (fx(f64::max, 1).ceil().max(0.0) as usize + 1).min(h);
    (x0, x1.max(x0), y0, y1.max(y0))
}
