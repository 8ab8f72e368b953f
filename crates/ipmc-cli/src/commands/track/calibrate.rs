//! `ipmc track calibrate`: the camera model of the tank plane, from an image of the dot-grid
//! sheet or from pixel/world point pairs in YAML, written as the YAML `ipmc track --calib`
//! reads, with every point's residual in mm printed.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use ipmc_track::calib::{calibrate, grid_points, DistortionModel, GridSheet, PointFile};
use ipmc_track::Frame;

const AFTER_HELP: &str = "\
Examples:
  ipmc track calibrate --image grid.png --grid 9x7 --pitch-mm 100 --out calib.yaml
  ipmc track calibrate --image grid.jpg --grid 13x9 --pitch-mm 100 --origin-mm 150,100 --out calib.yaml
  ipmc track calibrate --points points.yaml --distortion none --out calib.yaml

The grid sheet: COLSxROWS black dots at a known pitch on white paper, laid flat in the tank at
the height of the LEDs, its rows roughly along the image rows. The bottom-left dot in the image
is the tank point --origin-mm; x runs along the rows to the right, y up the image.

A points file:
  image_width_px: 640
  image_height_px: 480
  points:
    - { pixel: [102.5, 400.0], world_m: [0.0, 0.0] }
    - { pixel: [590.1, 395.2], world_m: [1.2, 0.0] }
    ...   (at least 4, not all on one line; 6+ for --distortion k1)";

/// `ipmc track calibrate` arguments.
#[derive(Debug, clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// An image (PNG/JPEG) of the dot-grid sheet.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "points",
        required_unless_present = "points"
    )]
    image: Option<PathBuf>,
    /// Dots of the sheet, COLSxROWS.
    #[arg(long, value_name = "COLSxROWS", required_unless_present = "points")]
    grid: Option<String>,
    /// Dot pitch, mm.
    #[arg(long, value_name = "MM", default_value_t = 100.0)]
    pitch_mm: f64,
    /// Tank position of the bottom-left dot, mm.
    #[arg(long, value_name = "X,Y", default_value = "0,0")]
    origin_mm: String,
    /// Pixel/world pairs in YAML instead of an image.
    #[arg(long, value_name = "FILE")]
    points: Option<PathBuf>,
    /// Lens distortion to fit: none, k1 or k1k2. Default: k1 with 6 or more points.
    #[arg(long, value_name = "MODEL")]
    distortion: Option<String>,
    /// Where the calibration goes.
    #[arg(long, value_name = "FILE", default_value = "calib.yaml")]
    out: PathBuf,
}

fn parse_pair(s: &str, what: &str) -> anyhow::Result<[f64; 2]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{what} `{s}`: expected two numbers X,Y"))?;
    anyhow::ensure!(v.len() == 2, "{what} `{s}`: expected two numbers X,Y");
    Ok([v[0], v[1]])
}

/// Runs the calibration.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (pairs, w, h, source) = if let Some(path) = &args.points {
        let f: PointFile = crate::yaml::load_yaml(path)?;
        (
            f.points,
            f.image_width_px,
            f.image_height_px,
            path.display().to_string(),
        )
    } else {
        let path = args
            .image
            .as_ref()
            .expect("clap requires --image or --points");
        let grid = args
            .grid
            .as_deref()
            .expect("clap requires --grid with --image");
        let (c, r) = grid
            .split_once(['x', 'X'])
            .and_then(|(c, r)| Some((c.parse::<usize>().ok()?, r.parse::<usize>().ok()?)))
            .with_context(|| format!("--grid `{grid}`: expected COLSxROWS, e.g. 9x7"))?;
        anyhow::ensure!(
            args.pitch_mm > 0.0 && args.pitch_mm.is_finite(),
            "--pitch-mm {}: must be a positive distance",
            args.pitch_mm
        );
        let origin = parse_pair(&args.origin_mm, "--origin-mm")?;
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let name = path.display().to_string();
        let frame = Frame::decode(&bytes, &name)?;
        let sheet = GridSheet {
            cols: c,
            rows: r,
            pitch_m: args.pitch_mm * 1e-3,
            origin_m: [origin[0] * 1e-3, origin[1] * 1e-3],
        };
        let pairs = grid_points(&frame, &sheet).with_context(|| name.clone())?;
        (pairs, frame.width, frame.height, name)
    };
    let model = match args.distortion.as_deref() {
        None if pairs.len() >= 6 => DistortionModel::K1,
        None | Some("none") => DistortionModel::None,
        Some("k1") => DistortionModel::K1,
        Some("k1k2") => DistortionModel::K1K2,
        Some(o) => anyhow::bail!("--distortion `{o}`: use none, k1 or k1k2"),
    };
    let calib = calibrate(&pairs, w, h, model).with_context(|| source.clone())?;
    let yaml = serde_yaml::to_string(&calib).context("serializing the calibration")?;
    let text = format!(
        "# ipmc track calibration of {source}: {} points, RMS residual {:.3} mm, max {:.3} mm\n{yaml}",
        calib.points.len(),
        calib.rms_error_mm,
        calib.max_error_mm
    );
    std::fs::write(&args.out, text).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "ipmc track calibrate: {} points from {source}, distortion {:?} (k1 {:.4}, k2 {:.4}) -> {}",
        calib.points.len(),
        model,
        calib.distortion.k1,
        calib.distortion.k2,
        args.out.display()
    );
    let cam = calib.camera()?;
    let centre = cam
        .pixel_to_world([w as f64 / 2.0, h as f64 / 2.0])
        .unwrap_or([0.0, 0.0]);
    println!(
        "  scale     {:.3} mm/px at the image centre",
        cam.mm_per_px(centre).unwrap_or(f64::NAN)
    );
    println!(
        "  residual  RMS {:.3} mm, max {:.3} mm",
        calib.rms_error_mm, calib.max_error_mm
    );
    let mut worst: Vec<_> = calib.points.iter().enumerate().collect();
    worst.sort_by(|a, b| b.1.error_mm.total_cmp(&a.1.error_mm));
    let shown = if worst.len() <= 12 { worst.len() } else { 5 };
    println!(
        "  {} point(s){}:",
        shown,
        if shown < worst.len() {
            " with the largest residuals"
        } else {
            ""
        }
    );
    println!("    #    pixel (px)           world (mm)          residual (mm)");
    for (k, p) in worst.iter().take(shown) {
        println!(
            "    {k:<4} {:>8.2} {:>8.2}    {:>8.1} {:>8.1}    {:.3}",
            p.pixel[0],
            p.pixel[1],
            p.world_m[0] * 1e3,
            p.world_m[1] * 1e3,
            p.error_mm
        );
    }
    Ok(ExitCode::SUCCESS)
}
