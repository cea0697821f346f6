//! What the monitor and the radar fix ask the server at sea.
//!
//! - **History area** ([`FleetHistory`]): the GNSS fixes of the reference voyages of this route —
//!   those that departed within [`DEPARTURE_RADIUS_M`] of its first waypoint and whose track
//!   passed within [`PASSED_RADIUS_M`] of own ship (both on GiST indexes of geography), the
//!   [`MOST_RECENT_VOYAGES`] latest of them — at the elapsed time ± the window (a B-tree range
//!   per voyage, sent back as one array per voyage). The areas are then formed from them
//!   by the same code as the ship's own library's ([`HistoryLibrary::areas_at`]), so the same
//!   voyages give the same area to the last bit.
//! - **Radar-fix frame** ([`FleetFrames`]): the nearest frame by KNN ordering (`<->` on the
//!   frames' centres), then every frame within that distance plus the tolerance (`ST_DWithin`),
//!   without images; [`select_reference`] picks one of them as it does in memory, and only that
//!   one's image is read.
//!
//! A connection that fails is dropped and made again at the next question, no sooner than
//! [`RECONNECT_S`] after the last try, so a server that is away costs the step nothing; until it
//! answers, the history area is "no earlier voyage" and the radar fix says why it cannot start.
//!
//! [`select_reference`]: crate::core::fix::select_reference

use super::{FleetError, Server, schema};
use crate::core::fix::{FRAME_METRES_PER_PX, FRAME_SIDE_PX, FrameMeta, FrameSource, LibraryFrame, select_reference};
use crate::core::geo::LatLon;
use crate::core::monitor::route_index::RouteIndex;
use crate::core::monitor::{HistoryAreas, HistoryLibrary, HistorySource};
use crate::core::sensors::UtcTime;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A voyage of this route departed within this of its first waypoint.
pub const DEPARTURE_RADIUS_M: f64 = 1852.0;
/// … and its track passed within this of own ship.
pub const PASSED_RADIUS_M: f64 = 2.0 * 1852.0;
/// Of the voyages that qualify, the most recent this many form the area: a fleet's library
/// may hold years of the same ferry route, and the area of the last hundred crossings is the
/// one that tells (the ship's own library is used whole).
pub const MOST_RECENT_VOYAGES: i64 = 100;
/// The least time between two tries to reach a server that did not answer.
pub const RECONNECT_S: f64 = 10.0;
/// A question at sea that takes longer than this is given up (the step must not wait).
const STATEMENT_TIMEOUT_MS: i32 = 2000;

/// A connection made on demand and made again after a failure.
struct Link {
    server: Server,
    client: Option<postgres::Client>,
    last_try: Option<Instant>,
    last_error: Option<String>,
}

impl Link {
    fn new(server: Server, client: postgres::Client) -> Link {
        Link {
            server,
            client: Some(client),
            last_try: None,
            last_error: None,
        }
    }

    /// Runs `ask` on the connection; `None` (and the reason kept) when the server cannot answer.
    fn ask<T>(&mut self, ask: impl FnOnce(&mut postgres::Client, &str) -> Result<T, FleetError>) -> Result<T, String> {
        if self.client.is_none() {
            if self.last_try.is_some_and(|t| t.elapsed() < Duration::from_secs_f64(RECONNECT_S)) {
                return Err(self.last_error.clone().unwrap_or_else(|| "not connected".into()));
            }
            self.last_try = Some(Instant::now());
            match connect_for_sea(&self.server) {
                Ok(c) => self.client = Some(c),
                Err(e) => {
                    self.last_error = Some(e.to_string());
                    return Err(e.to_string());
                }
            }
        }
        let client = self.client.as_mut().expect("connected above");
        match ask(client, &self.server.at) {
            Ok(v) => {
                self.last_error = None;
                Ok(v)
            }
            Err(e) => {
                if client.is_closed() || matches!(&e, FleetError::Sql { cause, .. } if cause.as_db_error().is_none()) {
                    self.client = None;
                    self.last_try = Some(Instant::now());
                }
                self.last_error = Some(e.to_string());
                Err(e.to_string())
            }
        }
    }
}

/// A connection for questions at sea: the schema checked, a statement timeout set.
fn connect_for_sea(server: &Server) -> Result<postgres::Client, FleetError> {
    let mut c = server.connect()?;
    schema::check(&mut c, &server.at)?;
    c.batch_execute(&format!("SET statement_timeout = {STATEMENT_TIMEOUT_MS}"))
        .map_err(FleetError::sql(&server.at, "setting the statement timeout"))?;
    Ok(c)
}

/// The history area from a fleet's library.
pub struct FleetHistory {
    link: Mutex<Link>,
    at: String,
}

impl std::fmt::Debug for FleetHistory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FleetHistory({})", self.at)
    }
}

impl FleetHistory {
    /// Connects (and checks the schema) now, so a wrong URL or password is said at once.
    pub fn open(server: &Server) -> Result<FleetHistory, FleetError> {
        let client = connect_for_sea(server)?;
        Ok(FleetHistory {
            link: Mutex::new(Link::new(server.clone(), client)),
            at: server.at.clone(),
        })
    }

    /// The fixes of the route's reference voyages near `here`, elapsed seconds `lo_s ..= hi_s`,
    /// as a library (elapsed time from each voyage's first fix).
    pub fn fixes_at(&self, route: &RouteIndex, here: LatLon, lo_s: f64, hi_s: f64) -> Result<HistoryLibrary, String> {
        let start = *route.waypoints().first().ok_or("the route has no waypoint")?;
        // a millisecond wider in SQL: the bounds are applied exactly below, in the same
        // arithmetic as the ship's own library
        let (lo_us, hi_us) = ((lo_s * 1e6) as i64 - 1000, (hi_s * 1e6) as i64 + 1000);
        let rows = self.link.lock().expect("the link is not poisoned").ask(|c, at| {
            c.query(
                "WITH near AS ( \
                   SELECT v.id, v.name, v.first_fix_us, v.started_us FROM lookout.voyages v \
                   WHERE v.is_reference \
                     AND ST_DWithin(v.departure, ST_MakePoint($3, $4)::geography, $5, false) \
                     AND ST_DWithin(v.track, ST_MakePoint($6, $7)::geography, $8, false) \
                   ORDER BY v.started_us DESC, v.id DESC LIMIT $9) \
                 SELECT n.id, n.name, n.first_fix_us, s.t, s.lat, s.lon FROM near n CROSS JOIN LATERAL ( \
                   SELECT array_agg(time_us ORDER BY time_us) AS t, array_agg(lat ORDER BY time_us) AS lat, array_agg(lon ORDER BY time_us) AS lon \
                   FROM lookout.nav_samples \
                   WHERE voyage_id = n.id AND time_us BETWEEN n.first_fix_us + $1 AND n.first_fix_us + $2 \
                     AND source = 'GNSS' AND lat IS NOT NULL AND lon IS NOT NULL) s \
                 WHERE s.t IS NOT NULL ORDER BY n.id",
                &[
                    &lo_us,
                    &hi_us,
                    &start.lon_deg,
                    &start.lat_deg,
                    &DEPARTURE_RADIUS_M,
                    &here.lon_deg,
                    &here.lat_deg,
                    &PASSED_RADIUS_M,
                    &MOST_RECENT_VOYAGES,
                ],
            )
            .map_err(FleetError::sql(at, "the history area"))
        })?;
        let mut lib = HistoryLibrary::default();
        for r in &rows {
            let t0 = UtcTime(r.get(2));
            let (t, lat, lon): (Vec<i64>, Vec<f64>, Vec<f64>) = (r.get(3), r.get(4), r.get(5));
            let fixes = t
                .into_iter()
                .zip(lat.into_iter().zip(lon))
                .map(|(t, (la, lo))| (UtcTime(t).seconds_since(t0), LatLon::new(la, lo)))
                .filter(|(t, _)| *t >= lo_s && *t <= hi_s);
            lib.push(&r.get::<_, String>(1), fixes);
        }
        lib.attach_route(route);
        Ok(lib)
    }
}

impl HistorySource for FleetHistory {
    fn areas_at(&self, route: &RouteIndex, here: LatLon, elapsed_s: f64, window_s: f64, band_margin_m: f64) -> Option<HistoryAreas> {
        let lib = self.fixes_at(route, here, elapsed_s - window_s, elapsed_s + window_s).ok()?;
        lib.areas_at(elapsed_s, window_s, band_margin_m)
    }

    fn describe(&self) -> String {
        match &self.link.lock().expect("the link is not poisoned").last_error {
            None => format!("fleet library {}", self.at),
            Some(e) => format!("fleet library {} (not answering: {e})", self.at),
        }
    }
}

/// The radar fix's frames from a fleet's library.
pub struct FleetFrames {
    link: Mutex<Link>,
    at: String,
    metres_per_px: f64,
    side_px: usize,
}

impl std::fmt::Debug for FleetFrames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FleetFrames({})", self.at)
    }
}

impl FleetFrames {
    pub fn open(server: &Server) -> Result<FleetFrames, FleetError> {
        let mut client = connect_for_sea(server)?;
        let row = client
            .query_opt("SELECT metres_per_px, width FROM lookout.radar_frames LIMIT 1", &[])
            .map_err(FleetError::sql(&server.at, "the radar frames' scale"))?;
        let (metres_per_px, side_px) = row.map_or((FRAME_METRES_PER_PX, FRAME_SIDE_PX), |r| (r.get(0), r.get::<_, i32>(1).max(1) as usize));
        Ok(FleetFrames {
            link: Mutex::new(Link::new(server.clone(), client)),
            at: server.at.clone(),
            metres_per_px,
            side_px,
        })
    }

    /// The frames (without images) that [`select_reference`] needs to see: every frame within
    /// the nearest one's distance plus `tolerance_m` (and a margin for the sphere's distance
    /// against the haversine's); none when the nearest is beyond `max_distance_m`.
    pub fn candidates(&self, estimate: LatLon, tolerance_m: f64, max_distance_m: f64) -> Result<Vec<FrameMeta>, String> {
        self.link.lock().expect("the link is not poisoned").ask(|c, at| {
            let nearest = c
                .query_opt(
                    "SELECT ST_Distance(centre, ST_MakePoint($1, $2)::geography, false) FROM lookout.radar_frames f \
                     JOIN lookout.voyages v ON v.id = f.voyage_id AND v.is_reference \
                     ORDER BY centre <-> ST_MakePoint($1, $2)::geography LIMIT 1",
                    &[&estimate.lon_deg, &estimate.lat_deg],
                )
                .map_err(FleetError::sql(at, "the nearest radar frame"))?;
            let Some(d) = nearest.map(|r| r.get::<_, f64>(0)) else {
                return Ok(Vec::new());
            };
            if d > max_distance_m * 1.01 + 1.0 {
                return Ok(Vec::new());
            }
            let within = d * 1.01 + tolerance_m + 1.0;
            let rows = c
                .query(
                    "SELECT f.id, f.voyage_id, f.time_us, f.lat, f.lon, f.cog_deg, f.metres_per_px FROM lookout.radar_frames f \
                     JOIN lookout.voyages v ON v.id = f.voyage_id AND v.is_reference \
                     WHERE ST_DWithin(f.centre, ST_MakePoint($1, $2)::geography, $3, false) ORDER BY f.id",
                    &[&estimate.lon_deg, &estimate.lat_deg, &within],
                )
                .map_err(FleetError::sql(at, "the radar frames near the estimate"))?;
            Ok(rows
                .iter()
                .map(|r| FrameMeta {
                    id: r.get(0),
                    voyage_id: r.get(1),
                    time: UtcTime(r.get(2)),
                    centre: LatLon::new(r.get(3), r.get(4)),
                    cog_deg: r.get(5),
                    metres_per_px: r.get(6),
                })
                .collect())
        })
    }

    fn image(&self, id: i64) -> Result<crate::core::fix::image::BinaryImage, String> {
        let (w, h, bits) = self.link.lock().expect("the link is not poisoned").ask(|c, at| {
            let r = c
                .query_one(
                    "SELECT f.width, f.height, i.bits_deflate FROM lookout.radar_frames f JOIN lookout.radar_frame_images i ON i.frame_id = f.id WHERE f.id = $1",
                    &[&id],
                )
                .map_err(FleetError::sql(at, format!("radar frame {id}'s image")))?;
            Ok((r.get::<_, i32>(0), r.get::<_, i32>(1), r.get::<_, Vec<u8>>(2)))
        })?;
        crate::core::voyage::inflate_frame_image(w as i64, h as i64, &bits, &format!("{}: radar frame {id}", self.at))
    }
}

impl FrameSource for FleetFrames {
    fn metres_per_px(&self) -> f64 {
        self.metres_per_px
    }

    fn side_px(&self) -> usize {
        self.side_px
    }

    fn select_frame(&self, estimate: LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Result<Option<LibraryFrame>, String> {
        let metas = self.candidates(estimate, tolerance_m, max_distance_m)?;
        let Some(meta) = select_reference(&metas, estimate, cog_deg, tolerance_m, max_distance_m).cloned() else {
            return Ok(None);
        };
        let image = Arc::new(self.image(meta.id)?);
        Ok(Some(LibraryFrame { meta, image }))
    }
}

/// Both sources of a server, for a drill or a session.
pub fn open_sources(server: &Server) -> Result<crate::core::drill::LibrarySources, FleetError> {
    Ok(crate::core::drill::LibrarySources {
        history: Arc::new(FleetHistory::open(server)?),
        frames: Arc::new(FleetFrames::open(server)?),
    })
}
