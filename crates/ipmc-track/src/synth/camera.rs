//! A physical overhead camera for rendering test frames: a pinhole at `(x, y, height)`
//! above the tank plane looking down, tilted and turned slightly, with focal length `f`
//! (px) and radial distortion. Its plane homography is `H = K [r1 r2 t]` (Hartley and
//! Zisserman eq 8.1 restricted to z = 0), so the rendered camera is exactly a
//! [`PlaneCamera`]; the tracker never sees these parameters, only its own calibration.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::calib::{PlaneCamera, Radial};

/// Where the camera is and how it is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRig {
    /// Image width, px.
    pub width: usize,
    /// Image height, px.
    pub height: usize,
    /// Camera centre above the tank plane, m (x, y, height).
    pub centre_m: [f64; 3],
    /// Focal length, px.
    pub focal_px: f64,
    /// Rotation about the image's vertical axis (the camera turned on its mount), rad.
    pub yaw_rad: f64,
    /// Tilt about the image x axis, rad.
    pub tilt_x_rad: f64,
    /// Tilt about the image y axis, rad.
    pub tilt_y_rad: f64,
    /// Radial distortion `k1` (barrel < 0).
    pub k1: f64,
    /// Radial distortion `k2`.
    pub k2: f64,
}

impl CameraRig {
    /// A 640x480 camera 1.3 m over the middle of a 1.5 m x 1.0 m tank, slightly tilted and
    /// turned, with mild barrel distortion: about 2.4 mm per pixel, the whole tank in view.
    pub fn lab_640x480() -> Self {
        CameraRig {
            width: 640,
            height: 480,
            centre_m: [0.76, 0.49, 1.3],
            focal_px: 560.0,
            yaw_rad: 0.03,
            tilt_x_rad: 0.04,
            tilt_y_rad: -0.03,
            k1: -0.06,
            k2: 0.01,
        }
    }

    /// The camera as a plane model (the truth the tracker's calibration estimates).
    pub fn plane_camera(&self) -> PlaneCamera {
        let k = Matrix3::new(
            self.focal_px,
            0.0,
            self.width as f64 / 2.0,
            0.0,
            self.focal_px,
            self.height as f64 / 2.0,
            0.0,
            0.0,
            1.0,
        );
        // Looking straight down: image x along world x, image y along world -y.
        let down = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let tilt = Rotation3::from_euler_angles(self.tilt_x_rad, self.tilt_y_rad, self.yaw_rad);
        let r = tilt.matrix() * down;
        let c = Vector3::from(self.centre_m);
        let t = -r * c;
        let m = Matrix3::from_columns(&[r.column(0).into_owned(), r.column(1).into_owned(), t]);
        let h = k * m;
        let radial = Radial {
            k1: self.k1,
            k2: self.k2,
            ..Radial::none(self.width, self.height)
        };
        PlaneCamera::new(h / h[(2, 2)], radial).expect("a camera above the plane")
    }
}
