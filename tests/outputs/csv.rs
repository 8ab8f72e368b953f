//! CSVs that pandas reads (header on the first line, metadata in a `*.meta.json` sidecar),
//! numbers in their shortest round-trip form, and a rendered record read by another verb.

use super::{sidecar, strict_csv};
use crate::util::{assert_contains, ipmc, repo_root, run, temp_dir};

#[test]
fn csv_outputs_start_with_their_header_and_keep_metadata_in_a_sidecar() {
    let dir = temp_dir("out-header");
    let root = repo_root();
    let sim = dir.join("run.csv");
    run(
        ipmc()
            .args(["simulate", "--duration", "2", "--quiet", "--out"])
            .arg(&sim)
            .args(["--measure", "camera:fps=5,noise_mm=0.5,seed=3"])
            .args(["--mcap"])
            .arg(dir.join("run.mcap")),
        true,
    );
    let plan = dir.join("refs.csv");
    run(
        ipmc()
            .arg("plan")
            .arg(root.join("scenarios/maps/table-7-1.yaml"))
            .arg("--no-envelope")
            .arg("--out")
            .arg(&plan),
        true,
    );
    let map = dir.join("map.csv");
    run(
        ipmc()
            .arg("sweep")
            .arg(root.join("scenarios/vehicle-4v.yaml"))
            .args([
                "--amplitude",
                "3:4:2",
                "--bias",
                "0:0:1",
                "--duration",
                "4",
                "--out",
            ])
            .arg(&map),
        true,
    );
    for csv in [&sim, &dir.join("run.measured.csv"), &plan, &map] {
        let (header, rows) = strict_csv(csv);
        assert_eq!(
            header[0],
            if csv == &map { "amplitude_v" } else { "t_s" },
            "{header:?}"
        );
        assert!(!rows.is_empty(), "{}", csv.display());
        let meta = sidecar(csv);
        assert_eq!(meta["complete"], true, "{meta}");
        assert_eq!(meta["rows"], rows.len(), "{meta}");
        assert_eq!(meta["columns"].as_array().unwrap().len(), header.len());
        assert!(
            meta["command"].as_str().unwrap().starts_with("ipmc "),
            "{meta}"
        );
        assert!(meta["ipmc_version"].is_string());
    }
    let meta = sidecar(&sim);
    assert_eq!(meta["columns"][4]["name"], "speed_mps");
    assert_eq!(meta["columns"][4]["unit"], "m/s");
    assert_eq!(meta["solver"]["method"], "rosenbrock", "{meta}");
    assert!(
        meta["summary"]["mean_speed_mps"].as_f64().unwrap() > 0.0,
        "{meta}"
    );
    assert!(meta["effects"].is_array());
    // The same provenance is in the MCAP file's metadata.
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut names = Vec::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, index).expect("a metadata record");
        if m.name == "run" {
            assert!(
                m.metadata["solver"].contains("rosenbrock"),
                "{:?}",
                m.metadata
            );
            assert!(m.metadata.contains_key("ipmc_version"));
        }
        names.push(m.name);
    }
    assert!(names.contains(&"run".to_string()), "{names:?}");
}

#[test]
fn numbers_are_written_in_their_shortest_round_trip_form() {
    let dir = temp_dir("out-numbers");
    let csv = dir.join("run.csv");
    run(
        ipmc()
            .args(["simulate", "--duration", "1", "--quiet", "--out"])
            .arg(&csv),
        true,
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    for cell in text.lines().skip(1).flat_map(|l| l.split(',')) {
        let v: f64 = cell.parse().unwrap();
        let plain = format!("{v}");
        let exp = format!("{v:e}");
        assert_eq!(
            cell.len(),
            plain.len().min(exp.len()),
            "`{cell}` is not the shortest"
        );
        assert!(!cell.starts_with("0.0000"), "{cell}");
    }
}

#[test]
fn a_rendered_force_and_current_record_is_read_by_identify_moment() {
    let dir = temp_dir("out-chain");
    let scen = repo_root().join("scenarios/cantilever-4v.yaml");
    run(
        ipmc()
            .arg("simulate")
            .arg(&scen)
            .args([
                "--quiet",
                "--measure",
                "force",
                "--measure",
                "current",
                "--out",
            ])
            .arg(dir.join("bench.csv")),
        true,
    );
    let record = dir.join("bench.measured.csv");
    let (header, rows) = strict_csv(&record);
    assert!(header.contains(&"force_n".to_string()) && header.contains(&"current_a".to_string()));
    // The instruments sample at their own rates, so some cells are empty...
    assert!(rows.iter().any(|r| r.iter().any(Option::is_none)));
    // ...and identify moment still reads the record, current included.
    let out = run(
        ipmc()
            .args(["identify", "moment"])
            .arg(&record)
            .args(["--length-m", "0.045"]),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "RC constants from the current_a column");
    assert_contains(&stdout, "k_u_nm_per_c");
    assert_contains(
        &String::from_utf8_lossy(&out.stderr),
        "rows where t_s, voltage_v, force_n all have a value",
    );
}
