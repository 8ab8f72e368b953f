//! Planning-time benchmark (ignored by default; run in release):
//!
//! `cargo test -p ipmc-plan --release --test bench -- --ignored --nocapture`
//!
//! Targets from the issue: the Table 7.1 map in under 100 ms, a 100-obstacle map in under
//! 1 s (median of repeated runs, verification included). With the default 5 mm margin the
//! greedy search plans only the lower-corner variant of the Table 7.1 map; table-7-1.yaml
//! goes to the fallback (coarse lattice first), held to the same 100 ms.

use std::path::PathBuf;
use std::time::Duration;

use ipmc_plan::{plan, MapConfig, World};

fn median_time(name: &str, runs: usize) -> (Duration, Duration, String) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/maps")
        .join(name);
    let map: MapConfig = serde_yaml::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let world = World::new(map.to_problem().unwrap(), map.planner.edge_error_m).unwrap();
    let mut times = Vec::with_capacity(runs);
    let mut planner = String::new();
    for _ in 0..runs {
        let r = plan(&world, &map.planner).unwrap();
        times.push(r.planning_time);
        planner = format!(
            "{}; {:.4} m, final error {:.4} m / {:+.2} deg, clearance {:.4} m",
            r.path.planner.name(),
            r.path.length_m(),
            r.final_position_error_m,
            r.final_heading_error_rad.to_degrees(),
            r.clearance_m
        );
    }
    times.sort();
    (times[runs / 2], times[runs - 1], planner)
}

#[test]
#[ignore = "benchmark: run with --release -- --ignored --nocapture"]
fn planning_time_targets() {
    for (name, target) in [
        ("table-7-1-lower-corner.yaml", Duration::from_millis(100)),
        ("table-7-1.yaml", Duration::from_millis(100)),
        ("narrow-gap.yaml", Duration::from_secs(1)),
        ("dead-end.yaml", Duration::from_secs(1)),
        ("obstacles-50.yaml", Duration::from_secs(1)),
        ("obstacles-100.yaml", Duration::from_secs(1)),
    ] {
        let (median, max, planner) = median_time(name, 21);
        println!(
            "{name:20} median {:8.2} ms, max {:8.2} ms  ({planner})",
            median.as_secs_f64() * 1e3,
            max.as_secs_f64() * 1e3
        );
        assert!(
            median < target,
            "{name}: median {median:?} above the target {target:?}"
        );
    }
}
