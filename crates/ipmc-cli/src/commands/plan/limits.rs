//! What the vehicle's manoeuvring envelope (`ipmc envelope`) lets the planner do: the
//! frontier of speed against curvature as turn limits, the head's lead over its course in
//! turns for the swept-body clearance (docs/planning.md), and why an envelope has no turn
//! when the vehicle swims tail first.

use ipmc_control::envelope::{Envelope, TurnMeasure};
use ipmc_plan::{HeadLeadConfig, HoldConfig, MapConfig, TurnLimitPoint, TurnLimitsConfig};

/// The envelope's frontier as the planner's numbers.
pub(super) fn turn_limits(vehicle: &str, e: &Envelope) -> TurnLimitsConfig {
    TurnLimitsConfig {
        source: Some(format!("ipmc envelope of {vehicle}")),
        points: e
            .frontier
            .points
            .iter()
            .map(|p| TurnLimitPoint {
                speed_mps: p.speed_mps,
                curvature_per_m: p.curvature_per_m,
                lead_rad: p.lead_rad,
                creep_rad_s: p.creep_rad_s,
            })
            .collect(),
        straight_speed_range_mps: [
            e.frontier.straight_speed_min_mps,
            e.frontier.straight_speed_max_mps,
        ],
        use_fraction: 0.7,
        lead_use_fraction: 1.0,
        head_lead: None,
        hold: None,
    }
}

/// The hold rule from the envelope (docs/planning-evidence.md): the steady hold is the largest
/// established course lead at the amplitude the controller leaves at its bias limit (its
/// amplitude reserve, raised to the grid's smallest amplitude: the envelope measures no
/// lower one); the allowance above it decays with the course lag at cruise (the head
/// lead's `course_lag_s`: the time the course takes to follow a bias step, 63 %). `None`
/// without a course lag.
pub(super) fn hold(
    e: &Envelope,
    reserve_v: f64,
    head_lead: Option<&HeadLeadConfig>,
) -> Option<HoldConfig> {
    let settle_s = head_lead?.course_lag_s;
    let amps: Vec<f64> = e.points.iter().map(|p| p.turn.amplitude_v).collect();
    let amplitude_v = amps
        .iter()
        .copied()
        .filter(|a| *a >= reserve_v - 1e-9)
        .reduce(f64::min)
        .or_else(|| amps.iter().copied().reduce(f64::max))?;
    let steady_rad = e
        .points
        .iter()
        .map(|p| p.turn)
        .filter(|t| {
            t.amplitude_v == amplitude_v
                && t.bias_v != 0.0
                && t.lead_time_s.is_some()
                && t.sideslip_rad.abs() < 0.3
        })
        .map(|t| t.course_lead_rad().abs())
        .fold(0.0, f64::max);
    (settle_s > 0.0).then_some(HoldConfig {
        steady_rad,
        amplitude_v,
        settle_s,
    })
}

/// The head's lead over its course from the envelope, at the map's straight-line cruise
/// (start-goal distance over 90 % of the span: the default 10 % of ramps): the largest
/// course lag, slip per yaw rate, steady slip and stroke wobble of the established turns
/// at the two amplitudes whose straight speeds bracket that cruise (docs/planning.md).
/// `None` when the envelope has no established turn there.
pub(super) fn head_lead(map: &MapConfig, e: &Envelope) -> Option<HeadLeadConfig> {
    let (s, g) = (&map.start, &map.goal);
    let dist = (g.x_m - s.x_m).hypot(g.y_m - s.y_m);
    let v = dist / (0.9 * map.timing.time_span_s);
    let straight: Vec<(f64, f64)> = e
        .points
        .iter()
        .filter(|p| p.turn.bias_v == 0.0)
        .map(|p| (p.turn.amplitude_v, p.turn.speed_mps))
        .collect();
    let below = straight
        .iter()
        .filter(|(_, sp)| *sp <= v)
        .map(|(a, _)| *a)
        .reduce(f64::max);
    let above = straight
        .iter()
        .filter(|(_, sp)| *sp >= v)
        .map(|(a, _)| *a)
        .reduce(f64::min);
    let amps: Vec<f64> = [below, above].into_iter().flatten().collect();
    let turns: Vec<_> = e
        .points
        .iter()
        .map(|p| p.turn)
        .filter(|t| amps.contains(&t.amplitude_v))
        .collect();
    let est: Vec<_> = turns
        .iter()
        // Turns swum head first: a course far from the heading (the autonomous vehicle's
        // tail-first strokes) is not a lead, and those maps are refused anyway.
        .filter(|t| {
            t.bias_v != 0.0
                && t.lead_time_s.is_some()
                && t.yaw_rate_rad_s != 0.0
                && t.sideslip_rad.abs() < 0.3
        })
        .collect();
    if est.is_empty() {
        return None;
    }
    let max = |f: &dyn Fn(&TurnMeasure) -> f64| est.iter().map(|t| f(t)).fold(0.0, f64::max);
    Some(HeadLeadConfig {
        speed_mps: v,
        course_lag_s: max(&|t| t.lead_time_s.unwrap_or(0.0)),
        slip_time_s: max(&|t| (t.sideslip_rad / t.yaw_rate_rad_s).abs()),
        steady_slip_rad: max(&|t| t.sideslip_rad.abs()),
        wobble_rad: turns.iter().map(|t| t.yaw_wobble_rad).fold(0.0, f64::max),
        limit_lead_rad: 0.0,
        limit_offset_rad: 0.0,
    })
}

/// The head's lead over its course while the bias sits at its limit, from the envelope
/// and the hold rule (docs/planning-evidence.md, "the lead held at the bias limit"): at the
/// limit the head turns as far as a bias step takes it, the largest established course
/// lead of the envelope (a step's lead, 32 deg on the tethered vehicle), while the course
/// holds only the steady level (20.6 deg), so the body yaws the difference beyond its
/// course, on the side of the held offset, reached at the steady level. Sets
/// `limit_lead_rad` and `limit_offset_rad` of `lead`.
pub(super) fn held_lead(e: &Envelope, hold: &HoldConfig, lead: &mut HeadLeadConfig) {
    let largest = e
        .points
        .iter()
        .map(|p| p.turn)
        .filter(|t| t.bias_v != 0.0 && t.lead_time_s.is_some() && t.sideslip_rad.abs() < 0.3)
        .map(|t| t.course_lead_rad().abs())
        .fold(0.0, f64::max);
    lead.limit_lead_rad = (largest - hold.steady_rad).max(0.0);
    lead.limit_offset_rad = hold.steady_rad;
}

/// Why an envelope may have no turn at speed: the straight strokes' course points away
/// from the heading (the seed's resistive fin model drives the autonomous vehicle tail
/// first at large amplitudes, docs/model.md "Thrust of a resistive fin"), so a bias that
/// turns the head turns the course the other way. `None` when every straight run swims
/// head first.
pub(super) fn tail_first_note(e: &Envelope) -> Option<String> {
    let straight: Vec<_> = e
        .points
        .iter()
        .map(|p| p.turn)
        .filter(|t| t.bias_v == 0.0)
        .collect();
    let back: Vec<_> = straight
        .iter()
        .filter(|t| t.sideslip_rad.abs() > std::f64::consts::FRAC_PI_2)
        .collect();
    let first = back
        .iter()
        .min_by(|a, b| a.amplitude_v.total_cmp(&b.amplitude_v))?;
    let fastest = back
        .iter()
        .max_by(|a, b| a.speed_mps.total_cmp(&b.speed_mps))?;
    let slip = |t: &TurnMeasure| t.sideslip_rad.abs().to_degrees();
    let (lo, hi) = back.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
        (lo.min(slip(t)), hi.max(slip(t)))
    });
    let which = if back.len() == straight.len() {
        "at every amplitude of its grid".to_string()
    } else {
        format!("at A >= {:.1} V", first.amplitude_v)
    };
    Some(format!(
        "why: this vehicle swims tail first {which} (swimming straight, its stroke-averaged course is {lo:.0}-{hi:.0} deg from the heading, up to {:.2} mm/s), so a bias that turns its head does not turn its course the way a head-first swimmer's would; this is the seed's resistive fin model, not the planner (docs/model.md \"Thrust of a resistive fin\")",
        fastest.speed_mps * 1e3
    ))
}

/// The amplitude the tracking controller keeps from the bias at its limit, V: the `pi`
/// and `proportional` laws' `amplitude_reserve_v` (the default controller is the ch 7 `pi`
/// law, 1 V); 0 for the laws without one (the bias may then take the whole peak).
pub(super) fn amplitude_reserve_v(sc: &crate::scenario::Scenario) -> f64 {
    use ipmc_control::ControllerConfig as C;
    match &sc.file.controller {
        None => ipmc_control::speed_yaw::PiConfig::default().amplitude_reserve_v,
        Some(C::Pi(c)) => c.amplitude_reserve_v,
        Some(C::Proportional(c)) => c.amplitude_reserve_v,
        Some(_) => 0.0,
    }
}
