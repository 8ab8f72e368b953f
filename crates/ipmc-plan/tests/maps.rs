//! The shipped maps in scenarios/maps/ plan as documented.

use std::path::PathBuf;

use ipmc_plan::{plan_map, MapConfig, PlannerKind};

fn load(name: &str) -> MapConfig {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps").join(name);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_yaml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn table_7_1_debug() {
    let map = load("table-7-1.yaml");
    let (_w, r) = plan_map(&map).unwrap();
    println!("{:?} steps {} fallback {:?} t {:?} len {} clr {} pos {} head {}", r.path.planner, r.greedy_steps, r.fallback_reason, r.planning_time, r.path.length_m(), r.clearance_m, r.final_position_error_m, r.final_heading_error_rad.to_degrees());
    for s in r.path.samples.iter().step_by(10) { println!("{:.3} {:.3} {:.1}", s.pose.x_m, s.pose.y_m, s.pose.heading_rad.to_degrees()); }
    assert_eq!(r.path.planner, PlannerKind::Greedy);
}

#[test]
fn greedy_debug() {
    let map = load("table-7-1.yaml");
    let world = ipmc_plan::World::new(map.to_problem().unwrap(), map.planner.edge_error_m).unwrap();
    let g = ipmc_plan::greedy_search(&world, &map.planner);
    println!("{:?}", g.outcome);
    for s in g.path.samples.iter() { let d=((s.pose.x_m-1.4).powi(2)+(s.pose.y_m-0.26).powi(2)).sqrt(); if d < 0.12 { println!("{:.3} {:.3} {:.1} D={:.4}", s.pose.x_m, s.pose.y_m, s.pose.heading_rad.to_degrees(), d); } }
}

#[test]
fn blocked_debug() {
    let map = load("table-7-1.yaml");
    let world = ipmc_plan::World::new(map.to_problem().unwrap(), map.planner.edge_error_m).unwrap();
    let g = ipmc_plan::greedy_search(&world, &map.planner);
    let p = g.path.end();
    println!("end {:?}", p);
    let r = 0.11; let dr = 0.005; let ts = 0.1;
    for j in 0..21 {
        let dth = -ts + 2.0*ts*j as f64/20.0;
        let h = p.heading_rad + dth;
        let c = ipmc_plan::Pose::new(p.x_m + dr*h.cos(), p.y_m + dr*h.sin(), h);
        let pen = world.penalty(c.tail(r), c.com());
        let st = world.step_hit(&p, &c, dr);
        println!("{:.3} pen {pen} step {:?} pose {:?}", dth, st, world.pose_hit(&c));
    }
}
