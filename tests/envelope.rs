//! `ipmc envelope`: the manoeuvring envelope of the embedded tethered vehicle on a small grid
//! (peak 2 V: five operating points), its CSV and the cache.

use crate::util::*;

/// Reads the header-first CSV into (header, rows).
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("envelope csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn envelope_of_the_tethered_vehicle_turns_harder_with_bias_and_is_cached() {
    let dir = temp_dir("envelope-small");
    let cache = dir.join("cache");
    let csv = dir.join("envelope.csv");
    let first = run(
        ipmc()
            .env("IPMC_CACHE_DIR", &cache)
            .args(["envelope", "--set", "input.limit_v=2", "--out"])
            .arg(&csv),
        true,
    );
    let text = String::from_utf8_lossy(&first.stdout).to_string();
    assert_contains(&text, "computed in");
    let (header, rows) = read_csv(&csv);
    assert_eq!(header[0], "amplitude_v", "{header:?}");
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (a, b, speed, yaw) = (
        col("amplitude_v"),
        col("bias_v"),
        col("speed_mps"),
        col("yaw_rate_rad_s"),
    );
    // A = 1 and 1.5 V below the 2 V peak; B = 0 .. 2 - A in 0.5 V.
    assert_eq!(rows.len(), 5, "{rows:?}");
    for r in &rows {
        assert!(r[a] + r[b] <= 2.0 + 1e-9, "peak exceeded: {r:?}");
        // Forward swimming at every point (0.57 mm/s at 1 V: the model's low-voltage misfit
        // of docs/model.md), slower than the seed's fastest 10.6 mm/s.
        assert!(r[speed] > 1e-4 && r[speed] < 0.0106, "speed {r:?}");
    }
    // At A = 1 V the yaw rate grows with the bias (positive bias, positive heading: eq 6.5),
    // and the unbiased point swims straight.
    let at_1v: Vec<&Vec<f64>> = rows.iter().filter(|r| (r[a] - 1.0).abs() < 1e-9).collect();
    assert_eq!(at_1v.len(), 3);
    assert!(
        at_1v[0][yaw].abs() < 1e-4,
        "straight run turns: {:?}",
        at_1v[0]
    );
    assert!(
        at_1v[1][yaw] > 0.0 && at_1v[2][yaw] > at_1v[1][yaw],
        "yaw rate against bias: {at_1v:?}"
    );
    // The same vehicle again comes from the cache.
    let second = run(
        ipmc()
            .env("IPMC_CACHE_DIR", &cache)
            .args(["envelope", "--set", "input.limit_v=2"]),
        true,
    );
    assert_contains(
        &String::from_utf8_lossy(&second.stdout),
        "read from the cache",
    );
}
