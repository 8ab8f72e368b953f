//! End-to-end tests of `ipmc sweep`: a small grid of open-loop runs of the embedded vehicle,
//! the CSV and SVG outputs, the A_ss(v_ref) fit, and the errors for bad ranges.

use crate::util::{assert_contains, ipmc, run, temp_dir};

#[test]
fn small_map_writes_csv_svg_and_fits_a_ss() {
    let dir = temp_dir("sweep-map");
    let csv = dir.join("map.csv");
    let svg = dir.join("map.svg");
    let out = run(
        ipmc()
            .args([
                "sweep",
                "--amplitude",
                "2:4:3",
                "--bias",
                "0:0.5:2",
                "--duration",
                "6",
                "--degree",
                "1",
                "--out",
            ])
            .arg(&csv)
            .arg("--svg")
            .arg(&svg),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "A_ss(v) fitted at B = 0 V");
    assert_contains(&stdout, "steady_amplitude:");
    let text = std::fs::read_to_string(&csv).expect("map.csv");
    assert_contains(
        &text,
        "amplitude_v,bias_v,mean_speed_mps,net_speed_mps,speed_ripple_mps,heading_rate_rad_s",
    );
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("amplitude_v"))
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 6);
    // The speed grows with the amplitude at zero bias (fig 5.2).
    let zero_bias: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 0.0).collect();
    assert!(
        zero_bias[0][2] < zero_bias[1][2] && zero_bias[1][2] < zero_bias[2][2],
        "{zero_bias:?}"
    );
    // A bias turns the vehicle: the yaw rate at B = 0.5 V differs from the one at 0 V.
    let biased: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 0.5).collect();
    assert!(
        (biased[1][5] - zero_bias[1][5]).abs() > 1e-4,
        "{biased:?} vs {zero_bias:?}"
    );
    let svg_text = std::fs::read_to_string(&svg).expect("map.svg");
    assert_contains(&svg_text, "steady speed (fig 5.2)");
    assert_contains(&svg_text, "A_ss(v_ref)");
}

#[test]
fn bad_ranges_are_explained() {
    let out = run(ipmc().args(["sweep", "--amplitude", "2:4"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "start:stop:count");
    let out = run(ipmc().args(["sweep", "--amplitude", "2:9:3"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "outside 0..5 V");
}
