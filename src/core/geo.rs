//! WGS84 geodesy for everything that needs a position on the Earth.
//!
//! - [`geodesic_inverse`] / [`geodesic_direct`]: Karney's geodesics on the WGS84 ellipsoid
//!   (geographiclib-rs), accurate to nanometres; the reference for distances and bearings.
//! - [`haversine_m`]: the spherical great-circle distance that seed 000 uses for its safe-area
//!   quadrant points (Ph1-StepB); kept so that step can be reproduced as written.
//! - [`LocalPlane`]: an east/north/up tangent plane at a chosen origin, exact through ECEF, used
//!   for radar geometry, tracking and the chart view. Heights are ignored: points are taken on
//!   the ellipsoid surface, and the plane's `up` component is dropped when projecting.
//!
//! Angles are degrees true, clockwise from north; distances are metres.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde::{Deserialize, Serialize};
use std::sync::LazyLock;

/// WGS84 semi-major axis, metres.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// IUGG mean Earth radius R1, metres, for the haversine formula.
pub const MEAN_EARTH_RADIUS_M: f64 = 6_371_008.8;
/// One international nautical mile, metres.
pub const NM_M: f64 = 1852.0;
/// One knot, metres per second.
pub const KN_MS: f64 = 1852.0 / 3600.0;

static WGS84: LazyLock<Geodesic> = LazyLock::new(Geodesic::wgs84);

/// A position on the WGS84 ellipsoid, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LatLon {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

impl LatLon {
    pub const fn new(lat_deg: f64, lon_deg: f64) -> Self {
        Self { lat_deg, lon_deg }
    }

    /// True when both coordinates are finite and inside their ranges.
    pub fn is_valid(&self) -> bool {
        self.lat_deg.is_finite() && self.lon_deg.is_finite() && (-90.0..=90.0).contains(&self.lat_deg) && (-180.0..=180.0).contains(&self.lon_deg)
    }
}

/// `38.57000° N 76.41715° W`: decimal degrees with the hemisphere, as a navigator reads them
/// (a minus sign on a longitude is easily missed); the precision is the formatter's, 5 places
/// (about a metre) when none is given.
impl std::fmt::Display for LatLon {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let places = f.precision().unwrap_or(5);
        let ns = if self.lat_deg < 0.0 { 'S' } else { 'N' };
        let ew = if self.lon_deg < 0.0 { 'W' } else { 'E' };
        write!(f, "{:.places$}° {ns} {:.places$}° {ew}", self.lat_deg.abs(), self.lon_deg.abs())
    }
}

/// Result of the inverse geodesic problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodesic12 {
    pub distance_m: f64,
    /// Forward azimuth at the first point, degrees true in [0, 360).
    pub initial_bearing_deg: f64,
    /// Forward azimuth at the second point, degrees true in [0, 360).
    pub final_bearing_deg: f64,
}

/// Normalises an angle to [0, 360).
#[inline]
pub fn wrap_360(deg: f64) -> f64 {
    // angles are nearly always within a turn of the range: a compare and an add, not `fmod`
    // (this sits in the tracker's gating loop and the radar video's inner loops)
    if (0.0..360.0).contains(&deg) {
        return deg;
    }
    if (-360.0..0.0).contains(&deg) {
        let d = deg + 360.0;
        return if d >= 360.0 { 0.0 } else { d };
    }
    if (360.0..720.0).contains(&deg) {
        return deg - 360.0;
    }
    let d = deg % 360.0;
    if d < 0.0 { if d + 360.0 >= 360.0 { 0.0 } else { d + 360.0 } } else { d }
}

/// Normalises an angle difference to (-180, 180].
#[inline]
pub fn wrap_180(deg: f64) -> f64 {
    let d = wrap_360(deg);
    if d > 180.0 { d - 360.0 } else { d }
}

/// Shortest geodesic between two points on WGS84.
pub fn geodesic_inverse(a: LatLon, b: LatLon) -> Geodesic12 {
    let (s12, azi1, azi2, _a12): (f64, f64, f64, f64) = WGS84.inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg);
    Geodesic12 {
        distance_m: s12,
        initial_bearing_deg: wrap_360(azi1),
        final_bearing_deg: wrap_360(azi2),
    }
}

/// Geodesic distance in metres.
pub fn distance_m(a: LatLon, b: LatLon) -> f64 {
    geodesic_inverse(a, b).distance_m
}

/// The point reached from `from` after `distance_m` along the geodesic starting at `bearing_deg`.
pub fn geodesic_direct(from: LatLon, bearing_deg: f64, distance_m: f64) -> LatLon {
    let (lat2, lon2): (f64, f64) = WGS84.direct(from.lat_deg, from.lon_deg, bearing_deg, distance_m);
    LatLon::new(lat2, wrap_180(lon2))
}

/// Great-circle distance on a sphere of radius [`MEAN_EARTH_RADIUS_M`] (haversine formula).
pub fn haversine_m(a: LatLon, b: LatLon) -> f64 {
    let (p1, p2) = (a.lat_deg.to_radians(), b.lat_deg.to_radians());
    let dp = p2 - p1;
    let dl = (b.lon_deg - a.lon_deg).to_radians();
    let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * MEAN_EARTH_RADIUS_M * h.sqrt().min(1.0).asin()
}

/// The point reached from `from` sailing a constant course (a rhumb line) for `distance_m`:
/// mid-latitude formulas with the WGS84 radii of curvature, within a metre over 30 km; cheap
/// enough for a look-ahead every fix.
pub fn rhumb_direct(from: LatLon, course_deg: f64, distance_m: f64) -> LatLon {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (sc, cc) = course_deg.to_radians().sin_cos();
    let lat0 = from.lat_deg.to_radians();
    let meridian = |lat: f64| {
        let w = (1.0 - e2 * lat.sin().powi(2)).sqrt();
        (WGS84_A_M * (1.0 - e2) / (w * w * w), WGS84_A_M / w)
    };
    let (m0, _) = meridian(lat0);
    let dlat_guess = distance_m * cc / m0;
    let mid = lat0 + dlat_guess / 2.0;
    let (m, n) = meridian(mid);
    let dlat = distance_m * cc / m;
    let dlon = distance_m * sc / (n * mid.cos());
    LatLon::new(from.lat_deg + dlat.to_degrees(), from.lon_deg + dlon.to_degrees())
}

/// Earth-centred, earth-fixed coordinates of a point on the WGS84 ellipsoid, metres.
pub fn to_ecef(p: LatLon) -> [f64; 3] {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (lat, lon) = (p.lat_deg.to_radians(), p.lon_deg.to_radians());
    let n = WGS84_A_M / (1.0 - e2 * lat.sin().powi(2)).sqrt();
    [n * lat.cos() * lon.cos(), n * lat.cos() * lon.sin(), n * (1.0 - e2) * lat.sin()]
}

/// A point in a local east/north plane, metres from the plane's origin.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EastNorth {
    pub east_m: f64,
    pub north_m: f64,
}

impl EastNorth {
    pub const fn new(east_m: f64, north_m: f64) -> Self {
        Self { east_m, north_m }
    }
    pub fn norm_m(&self) -> f64 {
        self.east_m.hypot(self.north_m)
    }
    /// Bearing of this vector, degrees true.
    pub fn bearing_deg(&self) -> f64 {
        wrap_360(self.east_m.atan2(self.north_m).to_degrees())
    }
    /// The vector of `range_m` at `bearing_deg`.
    pub fn from_polar(range_m: f64, bearing_deg: f64) -> Self {
        let b = bearing_deg.to_radians();
        Self::new(range_m * b.sin(), range_m * b.cos())
    }
    /// This vector turned by `deg` clockwise: its bearing `b` becomes `b + deg` (a vector in a
    /// frame turned by `deg` from this one's, seen in this one's).
    pub fn turned_deg(self, deg: f64) -> Self {
        let (s, c) = deg.to_radians().sin_cos();
        Self::new(self.east_m * c + self.north_m * s, -self.east_m * s + self.north_m * c)
    }
}

impl std::ops::Sub for EastNorth {
    type Output = EastNorth;
    fn sub(self, o: Self) -> Self {
        EastNorth::new(self.east_m - o.east_m, self.north_m - o.north_m)
    }
}
impl std::ops::Add for EastNorth {
    type Output = EastNorth;
    fn add(self, o: Self) -> Self {
        EastNorth::new(self.east_m + o.east_m, self.north_m + o.north_m)
    }
}
impl std::ops::Mul<f64> for EastNorth {
    type Output = EastNorth;
    fn mul(self, k: f64) -> Self {
        EastNorth::new(self.east_m * k, self.north_m * k)
    }
}

/// East/north/up tangent plane at `origin`, exact through earth-centred coordinates.
///
/// Projection drops the `up` component, so a point 30 km away (about 70 m below the plane)
/// maps to its exact horizontal offset; a distance from the origin in the plane is shorter than
/// the geodesic by about d³/6R²: 0.1 m at 30 km, 0.6 m at 52 km — far below radar accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPlane {
    origin: LatLon,
    origin_ecef: [f64; 3],
    // rows of the ECEF -> ENU rotation
    east: [f64; 3],
    north: [f64; 3],
    up: [f64; 3],
}

impl LocalPlane {
    pub fn new(origin: LatLon) -> Self {
        let (lat, lon) = (origin.lat_deg.to_radians(), origin.lon_deg.to_radians());
        let (sl, cl, so, co) = (lat.sin(), lat.cos(), lon.sin(), lon.cos());
        Self {
            origin,
            origin_ecef: to_ecef(origin),
            east: [-so, co, 0.0],
            north: [-sl * co, -sl * so, cl],
            up: [cl * co, cl * so, sl],
        }
    }

    pub fn origin(&self) -> LatLon {
        self.origin
    }

    pub fn to_local(&self, p: LatLon) -> EastNorth {
        self.ecef_to_local(to_ecef(p))
    }

    /// [`to_local`](Self::to_local) of a point already in ECEF (one conversion for many planes).
    #[inline]
    pub fn ecef_to_local(&self, e: [f64; 3]) -> EastNorth {
        let d = [e[0] - self.origin_ecef[0], e[1] - self.origin_ecef[1], e[2] - self.origin_ecef[2]];
        let dot = |r: &[f64; 3]| r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
        EastNorth::new(dot(&self.east), dot(&self.north))
    }

    /// Inverse of [`to_local`](Self::to_local) for points on the ellipsoid surface
    /// (a few Newton steps on the height; converges to < 1 mm within 100 km).
    pub fn to_latlon(&self, en: EastNorth) -> LatLon {
        // Start from the plane point, then drop it onto the ellipsoid along the local vertical.
        let mut up = 0.0;
        let mut p = self.origin;
        for _ in 0..4 {
            let x = [
                self.origin_ecef[0] + en.east_m * self.east[0] + en.north_m * self.north[0] + up * self.up[0],
                self.origin_ecef[1] + en.east_m * self.east[1] + en.north_m * self.north[1] + up * self.up[1],
                self.origin_ecef[2] + en.east_m * self.east[2] + en.north_m * self.north[2] + up * self.up[2],
            ];
            p = ecef_to_latlon(x);
            let surface = to_ecef(p);
            let d = [
                surface[0] - self.origin_ecef[0],
                surface[1] - self.origin_ecef[1],
                surface[2] - self.origin_ecef[2],
            ];
            up = self.up[0] * d[0] + self.up[1] * d[1] + self.up[2] * d[2];
        }
        p
    }
}

fn ecef_to_latlon(x: [f64; 3]) -> LatLon {
    // Bowring's iteration; three rounds are exact to well below a millimetre near the surface.
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let b = WGS84_A_M * (1.0 - WGS84_F);
    let ep2 = (WGS84_A_M * WGS84_A_M - b * b) / (b * b);
    let p = x[0].hypot(x[1]);
    let lon = x[1].atan2(x[0]);
    let mut lat = (x[2] / (p * (1.0 - e2))).atan();
    for _ in 0..3 {
        let beta = ((1.0 - WGS84_F) * lat.tan()).atan();
        lat = (x[2] + ep2 * b * beta.sin().powi(3)).atan2(p - e2 * WGS84_A_M * beta.cos().powi(3));
    }
    LatLon::new(lat.to_degrees(), lon.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dms(d: f64, m: f64, s: f64) -> f64 {
        d.signum() * (d.abs() + m / 60.0 + s / 3600.0)
    }

    /// Geoscience Australia's published Vincenty test: Flinders Peak to Buninyong.
    #[test]
    fn flinders_peak_to_buninyong() {
        let flinders = LatLon::new(-dms(37.0, 57.0, 3.72030), dms(144.0, 25.0, 29.52440));
        let buninyong = LatLon::new(-dms(37.0, 39.0, 10.15610), dms(143.0, 55.0, 35.38390));
        let g = geodesic_inverse(flinders, buninyong);
        assert!((g.distance_m - 54_972.271).abs() < 0.002, "{}", g.distance_m);
        assert!((g.initial_bearing_deg - dms(306.0, 52.0, 5.37)).abs() < 0.5 / 3600.0);
        // published reverse azimuth 127°10'25.07" = forward azimuth at point 2 minus 180
        assert!((g.final_bearing_deg - 180.0 - dms(127.0, 10.0, 25.07)).abs() < 0.5 / 3600.0);
        let back = geodesic_direct(flinders, g.initial_bearing_deg, g.distance_m);
        assert!(distance_m(back, buninyong) < 1e-6);
    }

    /// GeographicLib's documented GeodSolve example: JFK to LHR.
    #[test]
    fn jfk_to_lhr() {
        let g = geodesic_inverse(LatLon::new(40.6, -73.8), LatLon::new(51.6, -0.5));
        assert!((g.distance_m - 5_551_759.4).abs() < 0.5, "{}", g.distance_m);
        assert!((g.initial_bearing_deg - 51.198883).abs() < 1e-5);
        assert!((g.final_bearing_deg - 107.821777).abs() < 1e-5);
    }

    #[test]
    fn haversine_agrees_with_geodesic_to_half_a_percent() {
        let a = LatLon::new(37.44, 126.59);
        let b = LatLon::new(37.24, 126.18);
        let (h, g) = (haversine_m(a, b), distance_m(a, b));
        assert!((h - g).abs() / g < 0.005, "{h} {g}");
        // one minute of latitude is close to one nautical mile
        let m = haversine_m(LatLon::new(37.0, 126.0), LatLon::new(37.0 + 1.0 / 60.0, 126.0));
        assert!((m - NM_M).abs() < 10.0, "{m}");
    }

    #[test]
    fn local_plane_round_trips_and_matches_geodesic() {
        let plane = LocalPlane::new(LatLon::new(37.3, 126.4));
        for (lat, lon) in [(37.3, 126.4), (37.44, 126.59), (37.0, 125.95), (37.6, 126.7)] {
            let p = LatLon::new(lat, lon);
            let en = plane.to_local(p);
            let back = plane.to_latlon(en);
            assert!(distance_m(p, back) < 1e-3, "{p:?} -> {en:?} -> {back:?}");
            let g = geodesic_inverse(plane.origin(), p);
            if g.distance_m > 1.0 {
                let expected_shortening = g.distance_m.powi(3) / (6.0 * MEAN_EARTH_RADIUS_M.powi(2));
                assert!(
                    (g.distance_m - en.norm_m() - expected_shortening).abs() < 0.05,
                    "{} {}",
                    en.norm_m(),
                    g.distance_m
                );
                assert!(wrap_180(en.bearing_deg() - g.initial_bearing_deg).abs() < 0.01);
            }
        }
    }

    #[test]
    fn wraps() {
        assert_eq!(wrap_360(-10.0), 350.0);
        assert_eq!(wrap_180(350.0), -10.0);
        assert_eq!(wrap_180(180.0), 180.0);
        assert_eq!(wrap_360(-1e-20), 0.0, "never 360");
        for k in -4000..4000 {
            let d = k as f64 * 0.731;
            let (w, h) = (wrap_360(d), wrap_180(d));
            assert!((0.0..360.0).contains(&w) && h > -180.0 && h <= 180.0, "{d}");
            assert!(((w - d) / 360.0 - ((w - d) / 360.0).round()).abs() < 1e-9, "{d} -> {w}");
        }
    }

    #[test]
    fn rhumb_direct_follows_a_constant_course() {
        // a constant course is a chain of short geodesics each starting on that course (1000 of
        // 15 m); the mid-latitude formula must land within a metre of it after 15 km
        for course in [0.0, 37.0, 90.0, 145.0, 200.0, 271.0, 333.0] {
            for from in [LatLon::new(37.3, 126.4), LatLon::new(-52.0, 10.0), LatLon::new(64.0, -21.0)] {
                let a = rhumb_direct(from, course, 15_000.0);
                let mut b = from;
                for _ in 0..1000 {
                    b = geodesic_direct(b, course, 15.0);
                }
                assert!(distance_m(a, b) < 1.0, "course {course} from {from:?}: {} m", distance_m(a, b));
            }
        }
    }

    #[test]
    fn a_vector_turned_clockwise_keeps_its_length_and_adds_to_its_bearing() {
        let v = EastNorth::new(0.0, 100.0);
        let t = v.turned_deg(90.0);
        assert!((t.east_m - 100.0).abs() < 1e-9 && t.north_m.abs() < 1e-9, "{t:?}");
        let w = EastNorth::new(30.0, -40.0).turned_deg(-17.0);
        assert!((w.norm_m() - 50.0).abs() < 1e-9);
        let b = |v: EastNorth| v.east_m.atan2(v.north_m).to_degrees();
        assert!((wrap_180(b(w) - b(EastNorth::new(30.0, -40.0))) + 17.0).abs() < 1e-9);
    }
}
