//! Closest point of approach.
//!
//! With the target's position p and velocity v relative to own ship:
//! TCPA = −(p·v)/|v|², CPA = |p + v·TCPA|; for |v| ≈ 0 the CPA is the current range and TCPA 0.
//! A negative TCPA means the closest point is past (the ships are opening).

use crate::core::geo::EastNorth;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Cpa {
    pub cpa_m: f64,
    pub tcpa_s: f64,
}

pub fn cpa(rel_position: EastNorth, rel_velocity_ms: EastNorth) -> Cpa {
    let v2 = rel_velocity_ms.east_m.powi(2) + rel_velocity_ms.north_m.powi(2);
    if v2 < 1e-8 {
        return Cpa {
            cpa_m: rel_position.norm_m(),
            tcpa_s: 0.0,
        };
    }
    let t = -(rel_position.east_m * rel_velocity_ms.east_m + rel_position.north_m * rel_velocity_ms.north_m) / v2;
    Cpa {
        cpa_m: (rel_position + rel_velocity_ms * t).norm_m(),
        tcpa_s: t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_crossing_and_opening() {
        // 8 NM ahead closing at 20 kn: CPA 0 in 24 min
        let kn = crate::core::geo::KN_MS;
        let c = cpa(EastNorth::new(0.0, 8.0 * 1852.0), EastNorth::new(0.0, -20.0 * kn));
        assert!(c.cpa_m.abs() < 1e-6 && (c.tcpa_s - 24.0 * 60.0).abs() < 1e-6);
        // 1 NM ahead moving east: at CPA now
        let c = cpa(EastNorth::new(0.0, 1852.0), EastNorth::new(10.0 * kn, 0.0));
        assert!((c.cpa_m - 1852.0).abs() < 1e-6 && c.tcpa_s.abs() < 1e-9);
        // opening: negative TCPA
        assert!(cpa(EastNorth::new(0.0, 1000.0), EastNorth::new(0.0, 5.0)).tcpa_s < 0.0);
        // no relative motion
        assert_eq!(cpa(EastNorth::new(300.0, 400.0), EastNorth::default()), Cpa { cpa_m: 500.0, tcpa_s: 0.0 });
    }
}
