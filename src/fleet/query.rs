//! What the monitor and the radar fix ask the server at sea.
//!
//! - **History area** ([`FleetHistory`]): the GNSS fixes of the reference voyages of this route —
//!   those that departed within [`DEPARTURE_RADIUS_M`] of its first waypoint and whose track
//!   passed within [`PASSED_RADIUS_M`] of own ship (both on GiST indexes of geography), the
//!   [`MOST_RECENT_VOYAGES`] latest of them — at the elapsed time ± the window: the minutes of
//!   fixes the window touches (`lookout.fix_minutes`, three rows a voyage, the fixes packed).
//!   Only the fixes inside the window are kept, and their route coordinates are kept from one
//!   step to the next, which share all but a second. The areas are then formed from them by the
//!   same code as the ship's own library's ([`HistoryLibrary::areas_at`]), so the same voyages
//!   give the same area to the last bit.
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

/// The history area's question: the route's latest reference voyages near own ship, and the
/// minutes of their fixes that the window touches (`lookout.fix_minutes`).
///
/// The exact distances (`ST_DWithin` on the sphere, about a microsecond each) are worked out
/// only for as many voyages as it takes to find the most recent hundred: the GiST boxes give
/// the route's candidates (all its voyages, hundreds of them, in a fleet's library of years),
/// the materialised CTE holds them newest first, and its scan hands them over in that order to
/// the filter, which the `LIMIT` stops (1.4 ms on the server against 1.9 ms for filtering all of
/// them, in the benchmark's fleet of 500 voyages a route).
const HISTORY_SQL: &str = "WITH boxed AS MATERIALIZED ( \
       SELECT v.id, v.name, v.first_fix_us, v.departure, v.track FROM lookout.voyages v \
       WHERE v.is_reference \
         AND v.departure && _ST_Expand(ST_MakePoint($3, $4)::geography, $5) \
         AND v.track && _ST_Expand(ST_MakePoint($6, $7)::geography, $8) \
       ORDER BY v.started_us DESC, v.id DESC), \
     near AS ( \
       SELECT b.id, b.name, b.first_fix_us FROM boxed b \
       WHERE ST_DWithin(b.departure, ST_MakePoint($3, $4)::geography, $5, false) \
         AND ST_DWithin(b.track, ST_MakePoint($6, $7)::geography, $8, false) \
       LIMIT $9) \
     SELECT n.id, n.name, n.first_fix_us, c.fixes, c.minute FROM near n \
     JOIN lookout.fix_minutes c ON c.voyage_id = n.id AND c.minute BETWEEN $1 AND $2";

/// The radar fix's question: of the reference frames within the nearest one's distance (found
/// by KNN ordering on the centres' index) plus the tolerance, the few best by course and then
/// by distance, and the nearest itself; [`select_reference`] then decides among them exactly as
/// it does in memory.
const FRAMES_SQL: &str = "WITH nearest AS ( \
       SELECT f.id, ST_Distance(f.centre, ST_MakePoint($1, $2)::geography, false) AS d FROM lookout.radar_frames f \
       WHERE f.is_reference ORDER BY f.centre <-> ST_MakePoint($1, $2)::geography LIMIT 1), \
     near AS ( \
       SELECT f.id, f.voyage_id, f.time_us, f.lat, f.lon, f.cog_deg, f.metres_per_px, \
         least(x.a, 360.0 - x.a) AS off_course, \
         ST_Distance(f.centre, ST_MakePoint($1, $2)::geography, false) AS d \
       FROM nearest n, lookout.radar_frames f, \
         LATERAL (SELECT (f.cog_deg - $3::float8) - 360.0 * floor((f.cog_deg - $3::float8) / 360.0) AS a) x \
       WHERE f.is_reference AND n.d <= $5::float8 * 1.01 + 1.0 AND ST_DWithin(f.centre, ST_MakePoint($1, $2)::geography, n.d + $4::float8 + 0.001, false)) \
     (SELECT id, voyage_id, time_us, lat, lon, cog_deg, metres_per_px FROM near ORDER BY off_course, d LIMIT 8) \
     UNION SELECT f.id, f.voyage_id, f.time_us, f.lat, f.lon, f.cog_deg, f.metres_per_px \
       FROM nearest n JOIN lookout.radar_frames f ON f.id = n.id WHERE n.d <= $5::float8 * 1.01 + 1.0";

/// A connection made on demand and made again after a failure.
struct Link {
    server: Server,
    client: Option<postgres::Client>,
    /// Statements prepared, by their text (planned once, not per step), with the connection
    /// (`generation`) they belong to.
    prepared: std::collections::HashMap<&'static str, (u64, postgres::Statement)>,
    generation: u64,
    last_try: Option<Instant>,
    last_error: Option<String>,
}

impl Link {
    fn new(server: Server, client: postgres::Client) -> Link {
        Link {
            server,
            client: Some(client),
            prepared: Default::default(),
            generation: 0,
            last_try: None,
            last_error: None,
        }
    }

    /// Runs `ask` on the connection; `None` (and the reason kept) when the server cannot answer.
    /// Runs the statement `sql` (prepared once per connection) with `params`.
    fn query(&mut self, sql: &'static str, params: &[&(dyn postgres::types::ToSql + Sync)], what: &str) -> Result<Vec<postgres::Row>, String> {
        let mut prepared = std::mem::take(&mut self.prepared);
        let what = what.to_owned();
        let rows = self.ask(|c, at, generation| {
            let st = match prepared.get(sql) {
                Some((g, st)) if *g == generation => st.clone(),
                _ => {
                    let st = c.prepare(sql).map_err(FleetError::sql(at, what.clone()))?;
                    prepared.insert(sql, (generation, st.clone()));
                    st
                }
            };
            c.query(&st, params).map_err(FleetError::sql(at, what))
        });
        self.prepared = prepared;
        rows
    }

    fn ask<T>(&mut self, ask: impl FnOnce(&mut postgres::Client, &str, u64) -> Result<T, FleetError>) -> Result<T, String> {
        if self.client.is_none() {
            if self.last_try.is_some_and(|t| t.elapsed() < Duration::from_secs_f64(RECONNECT_S)) {
                return Err(self.last_error.clone().unwrap_or_else(|| "not connected".into()));
            }
            self.last_try = Some(Instant::now());
            match connect_for_sea(&self.server) {
                Ok(c) => {
                    self.client = Some(c);
                    self.generation += 1;
                }
                Err(e) => {
                    self.last_error = Some(short_reason(&e));
                    return Err(e.to_string());
                }
            }
        }
        let client = self.client.as_mut().expect("connected above");
        match ask(client, &self.server.at, self.generation) {
            Ok(v) => {
                self.last_error = None;
                Ok(v)
            }
            Err(e) => {
                if client.is_closed() || matches!(&e, FleetError::Sql { cause, .. } if cause.as_db_error().is_none()) {
                    self.client = None;
                    self.last_try = Some(Instant::now());
                }
                self.last_error = Some(short_reason(&e));
                Err(e.to_string())
            }
        }
    }
}

/// What the status line says of a failure: the server's or the link's words, without the
/// library's address (said beside it) or the links to documentation some errors carry.
fn short_reason(e: &FleetError) -> String {
    let text = match e {
        FleetError::Sql { what, cause, .. } => format!("{what}: {}", super::describe(cause)),
        FleetError::Library { why, .. } => why.clone(),
        other => other.to_string(),
    };
    text.split(": https://").next().unwrap_or_default().to_owned()
}

/// A connection for questions at sea: the schema checked, a statement timeout set.
fn connect_for_sea(server: &Server) -> Result<postgres::Client, FleetError> {
    let mut c = server.connect()?;
    schema::check(&mut c, &server.at)?;
    // a question at sea reads a few hundred rows: starting parallel workers costs more than it saves
    c.batch_execute(&format!(
        "SET statement_timeout = {STATEMENT_TIMEOUT_MS}; SET max_parallel_workers_per_gather = 0"
    ))
    .map_err(FleetError::sql(&server.at, "setting the statement timeout"))?;
    Ok(c)
}

/// One voyage's fixes as fetched: server id, name, first fix (µs), then times (µs), latitudes
/// and longitudes.
/// A voyage's fixes as the server sent them.
struct Fetched {
    id: i64,
    name: String,
    first_fix_us: i64,
    /// `(time_us, position)`, in time order.
    fixes: Vec<(i64, LatLon)>,
}

/// The history area from a fleet's library.
pub struct FleetHistory {
    link: Mutex<Link>,
    at: String,
    route_cache: Mutex<RouteCache>,
}

/// The route coordinates of the fixes of the last window, per voyage in time order: the next
/// window shares all but a second of them, and working them out is what the step would
/// otherwise spend most on.
#[derive(Default)]
struct RouteCache {
    waypoints: Vec<LatLon>,
    voyages: std::collections::HashMap<i64, Vec<(i64, f32, f32)>>,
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
            route_cache: Mutex::default(),
        })
    }

    /// The fixes of the route's reference voyages near `here`, elapsed seconds `lo_s ..= hi_s`,
    /// as a library with `route` attached (elapsed time from each voyage's first fix).
    pub fn fixes_at(&self, route: &RouteIndex, here: LatLon, lo_s: f64, hi_s: f64) -> Result<HistoryLibrary, String> {
        let start = *route.waypoints().first().ok_or("the route has no waypoint")?;
        // the minutes the window touches; the bounds are applied exactly below, in the same
        // arithmetic as the ship's own library
        let minute = |us: f64| (us as i64).div_euclid(super::push::FIX_MINUTE_US) as i32;
        // a microsecond wider: the rounding of seconds to microseconds cannot lose a minute
        let (lo_min, hi_min) = (minute((lo_s * 1e6).floor() - 1.0), minute((hi_s * 1e6).ceil() + 1.0));
        let mut rows = self.link.lock().expect("the link is not poisoned").query(
            HISTORY_SQL,
            &[
                &lo_min,
                &hi_min,
                &start.lon_deg,
                &start.lat_deg,
                &DEPARTURE_RADIUS_M,
                &here.lon_deg,
                &here.lat_deg,
                &PASSED_RADIUS_M,
                &MOST_RECENT_VOYAGES,
            ],
            "the history area",
        )?;
        // in the order they were pushed, as a ship's own library has them, each voyage's minutes
        // in turn
        rows.sort_by_key(|r| (r.get::<_, i64>(0), r.get::<_, i32>(4)));
        let mut voyages: Vec<Fetched> = Vec::new();
        for r in &rows {
            let id: i64 = r.get(0);
            if voyages.last().is_none_or(|v| v.id != id) {
                voyages.push(Fetched {
                    id,
                    name: r.get(1),
                    first_fix_us: r.get(2),
                    fixes: Vec::new(),
                });
            }
            let v = voyages.last_mut().expect("pushed above");
            let fixes = super::push::unpack_fixes(r.get::<_, &[u8]>(3)).ok_or_else(|| format!("{}: voyage {id}: a minute of fixes is not whole", self.at))?;
            v.fixes.extend(fixes);
        }
        for v in &mut voyages {
            // stable: a repeated time keeps its order, as the ship's own library reads it
            if !v.fixes.is_sorted_by_key(|f| f.0) {
                v.fixes.sort_by_key(|f| f.0);
            }
            // the minutes reach up to a minute beyond the window at each end: their route
            // coordinates would be worked out for nothing
            let t0 = UtcTime(v.first_fix_us);
            v.fixes.retain(|&(t, _)| (lo_s..=hi_s).contains(&UtcTime(t).seconds_since(t0)));
        }
        let mut cache = self.route_cache.lock().expect("the cache is not poisoned");
        if cache.waypoints != route.waypoints() {
            *cache = RouteCache {
                waypoints: route.waypoints().to_vec(),
                ..RouteCache::default()
            };
        }
        let coords: Vec<Vec<(i64, f32, f32)>> = voyages
            .iter()
            .map(|v| route_coordinates_of(route, v, &cache.voyages.remove(&v.id).unwrap_or_default()))
            .collect();
        let mut lib = HistoryLibrary::default();
        for (v, c) in voyages.iter().zip(&coords) {
            let t0 = UtcTime(v.first_fix_us);
            let fixes = v
                .fixes
                .iter()
                .zip(c)
                .map(|(&(t, p), &(_, along, xtd))| (UtcTime(t).seconds_since(t0), p, along, xtd));
            lib.push_with_route(&v.name, fixes);
        }
        cache.voyages = voyages.iter().map(|v| v.id).zip(coords).collect();
        Ok(lib)
    }
}

/// The route coordinates of a voyage's fixes, `(time_us, along_m, xtd_m)` in its fixes' order,
/// taken from `known` (the last window's, in time order) where the time is there.
fn route_coordinates_of(route: &RouteIndex, v: &Fetched, known: &[(i64, f32, f32)]) -> Vec<(i64, f32, f32)> {
    let mut k = 0;
    v.fixes
        .iter()
        .map(|&(t, p)| {
            while k < known.len() && known[k].0 < t {
                k += 1;
            }
            let (along, xtd) = match known.get(k) {
                Some(&(tk, a, x)) if tk == t => (a, x),
                _ => HistoryLibrary::route_coordinates(route, p),
            };
            (t, along, xtd)
        })
        .collect()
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

    /// The frames (without images) that [`select_reference`] needs to see ([`FRAMES_SQL`]); none
    /// when the nearest is beyond `max_distance_m`. (The server's spherical distance and the
    /// haversine differ by parts in 10⁸, tens of micrometres here: the millimetre of margin
    /// covers them.)
    pub fn candidates(&self, estimate: LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Result<Vec<FrameMeta>, String> {
        let rows = self.link.lock().expect("the link is not poisoned").query(
            FRAMES_SQL,
            &[&estimate.lon_deg, &estimate.lat_deg, &cog_deg, &tolerance_m, &max_distance_m],
            "the radar frames near the estimate",
        )?;
        let mut metas: Vec<FrameMeta> = rows.iter().map(frame_meta).collect();
        metas.sort_by_key(|m| m.id);
        Ok(metas)
    }

    fn image(&self, id: i64) -> Result<crate::core::fix::image::BinaryImage, String> {
        let (w, h, bits) = self.link.lock().expect("the link is not poisoned").ask(|c, at, _| {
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
        let metas = self.candidates(estimate, cog_deg, tolerance_m, max_distance_m)?;
        let Some(meta) = select_reference(&metas, estimate, cog_deg, tolerance_m, max_distance_m).cloned() else {
            return Ok(None);
        };
        let image = Arc::new(self.image(meta.id)?);
        Ok(Some(LibraryFrame { meta, image }))
    }
}

/// A frame's metadata from a row of [`FRAME_COLUMNS`].
pub fn frame_meta(r: &postgres::Row) -> FrameMeta {
    FrameMeta {
        id: r.get(0),
        voyage_id: r.get(1),
        time: UtcTime(r.get(2)),
        centre: LatLon::new(r.get(3), r.get(4)),
        cog_deg: r.get(5),
        metres_per_px: r.get(6),
    }
}

/// The columns of `lookout.radar_frames` that [`frame_meta`] reads, in its order.
pub const FRAME_COLUMNS: &str = "id, voyage_id, time_us, lat, lon, cog_deg, metres_per_px";

/// Both sources of a server, for a drill or a session.
pub fn open_sources(server: &Server) -> Result<crate::core::drill::LibrarySources, FleetError> {
    Ok(crate::core::drill::LibrarySources {
        history: Arc::new(FleetHistory::open(server)?),
        frames: Arc::new(FleetFrames::open(server)?),
    })
}
