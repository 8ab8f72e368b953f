//! The tracker on rendered frames of the lab camera (640x480 over the 1.5 m x 1.0 m tank):
//! calibrated from a rendered image of the dot-grid sheet (never from the true camera), it
//! recovers a turning run, marks covered-LED frames missing, refuses a frame with two
//! equally good pairs, and with identical LEDs takes the front from the direction of travel.
//! Noise seeds 1-3 were used while writing the detector; the seeds asserted here (11-13)
//! were not.

use ipmc_track::calib::{calibrate, grid_points, DistortionModel, GridSheet};
use ipmc_track::synth::{CameraRig, Led, Renderer, Scene};
use ipmc_track::{Missing, PlaneCamera, Tracker, TrackerConfig};

fn geometry() -> TrackerConfig {
    TrackerConfig {
        com_forward_m: -0.012,
        ..TrackerConfig::default()
    }
}

/// A renderer and the camera calibrated from its sheet image.
fn setup(scene: Scene, seed: u64) -> (Renderer, PlaneCamera) {
    let rig = CameraRig::lab_640x480();
    let mut r = Renderer::new(&rig, scene, geometry(), seed);
    let sheet = GridSheet {
        cols: 13,
        rows: 9,
        pitch_m: 0.1,
        origin_m: [0.15, 0.09],
    };
    let img = r.render_sheet(13, 9, 0.1, sheet.origin_m, 0.012);
    let pairs = grid_points(&img, &sheet).expect("the sheet's dots");
    let cal = calibrate(&pairs, 640, 480, DistortionModel::K1K2).expect("calibration");
    assert!(
        cal.rms_error_mm < 0.5,
        "calibration RMS {} mm",
        cal.rms_error_mm
    );
    (r, cal.camera().unwrap())
}

/// A quarter turn at about 10 mm/s, 3 frames/s.
fn arc(k: usize) -> (f64, f64, f64, f64) {
    let t = k as f64 / 3.0;
    let th = -1.2 + 0.02 * t;
    let (cx, cy, rad) = (0.75, 0.15, 0.5);
    (
        t,
        cx + rad * th.cos(),
        cy + rad * th.sin() + 0.5,
        th + std::f64::consts::FRAC_PI_2,
    )
}

#[test]
fn a_turning_run_is_recovered_within_a_millimetre_and_a_degree() {
    for seed in [11, 12, 13] {
        let (mut r, cam) = setup(Scene::default(), seed);
        let mut tr = Tracker::new(geometry(), cam).unwrap();
        let (mut se, mut hmax, mut n) = (0.0, 0.0f64, 0);
        for k in 0..45 {
            let (t, x, y, h) = arc(k);
            let hidden = (20..24).contains(&k).then_some(Led::Rear);
            let f = r.render(x, y, h, hidden);
            let res = tr.process(&f, t);
            match (hidden, res.pose) {
                (Some(_), Ok(p)) => panic!("seed {seed} frame {k}: covered LED but a pose {p:?}"),
                (Some(_), Err(m)) => assert!(matches!(m, Missing::NoPair { .. }), "{m}"),
                (None, Err(m)) => panic!("seed {seed} frame {k}: missing: {m}"),
                (None, Ok(p)) => {
                    se += (p.x_m - x).powi(2) + (p.y_m - y).powi(2);
                    n += 1;
                    let dh = ipmc_track::pose::angle_diff(p.heading_rad, h);
                    assert!(dh.abs() < 0.5 * std::f64::consts::PI, "front/back swapped");
                    hmax = hmax.max(dh.abs());
                }
            }
        }
        let rms_mm = 1e3 * (se / n as f64).sqrt();
        eprintln!(
            "seed {seed}: position RMS {rms_mm:.3} mm, heading max {:.3} deg",
            hmax.to_degrees()
        );
        assert!(rms_mm < 1.0, "seed {seed}: RMS {rms_mm} mm");
        assert!(
            hmax.to_degrees() < 1.0,
            "seed {seed}: heading {} deg",
            hmax.to_degrees()
        );
    }
}

#[test]
fn a_reflection_as_bright_as_the_leds_is_two_candidate_pairs() {
    let scene = Scene {
        reflection: Some(([40.0, 60.0], 1.0)),
        ..Scene::default()
    };
    let (mut r, cam) = setup(scene, 21);
    let mut tr = Tracker::new(geometry(), cam).unwrap();
    let (t, x, y, h) = arc(3);
    let res = tr.process(&r.render(x, y, h, None), t);
    let m = res.pose.unwrap_err();
    assert!(matches!(m, Missing::Ambiguous { .. }), "{m}");
    assert!(m.to_string().contains("two candidate pairs"), "{m}");
}

#[test]
fn glare_alone_is_no_led_and_a_dark_frame_too() {
    let (mut r, cam) = setup(Scene::default(), 22);
    let mut tr = Tracker::new(geometry(), cam).unwrap();
    // The vehicle out of view: only the lamp's glare is bright.
    let res = tr.process(&r.render(-1.0, -1.0, 0.0, None), 0.0);
    assert_eq!(res.pose.unwrap_err(), Missing::NoLeds);
    assert!(res.blobs.iter().any(|b| b.glare));
}

#[test]
fn identical_leds_take_the_front_from_the_direction_of_travel() {
    let cfg = TrackerConfig {
        front_led: ipmc_track::pose::LedColour::White,
        rear_led: ipmc_track::pose::LedColour::White,
        ..geometry()
    };
    let scene = Scene {
        led_rgb: [[1.0, 1.0, 0.9]; 2],
        ..Scene::default()
    };
    let (mut r, cam) = setup(scene, 23);
    let mut tr = Tracker::new(cfg, cam).unwrap();
    let mut unknown = 0;
    for k in 0..30 {
        let (t, x, y, h) = arc(k);
        match tr.process(&r.render(x, y, h, None), t).pose {
            Err(Missing::FrontUnknown { .. }) => {
                assert!(k < 5, "frame {k}: still unknown");
                unknown += 1;
            }
            Err(m) => panic!("frame {k}: {m}"),
            Ok(p) => {
                let dh = ipmc_track::pose::angle_diff(p.heading_rad, h);
                assert!(dh.abs() < 0.03, "frame {k}: heading off by {dh} rad");
            }
        }
    }
    assert!(unknown >= 1, "the first frame cannot know the front");
}
