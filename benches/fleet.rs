//! The fleet library on a real PostgreSQL + PostGIS (issue 18): the radar fix's frame selection
//! among 10⁶ frames, the history area's window among 10 000 voyages, and the push of one hour of
//! the drill; beside them the ship's own library in memory (loaded from SQLite) on the same data.
//! Targets: ≤ 5 ms, ≤ 5 ms, ≤ 2 s. See BENCHMARKS.md.
//!
//! Uses the cluster in `LOOKOUT_TEST_PG_URL` (and `PGPASSFILE`), else starts one with
//! `scripts/pg-cluster` and stops it at the end. Filling it takes a few minutes.

use criterion::Criterion;
use lookout::core::fix::session::{SELECT_MAX_DISTANCE_M, SELECT_TOLERANCE_M};
use lookout::core::fix::{FRAME_METRES_PER_PX, FRAME_SIDE_PX, FrameMeta, FrameSource, select_reference};
use lookout::core::geo::LatLon;
use lookout::core::monitor::route_index::RouteIndex;
use lookout::core::monitor::{HistoryLibrary, HistorySource};
use lookout::core::route::{Route, Waypoint};
use lookout::core::sensors::UtcTime;
use lookout::fleet::{FleetFrames, FleetHistory, Server};
use std::hint::black_box;
use std::path::PathBuf;

const ROUTES: i64 = 20;
const VOYAGES: i64 = 10_000;
/// Each voyage: ten minutes of fixes at 1 Hz (the rate the ship's recorder keeps) …
const FIXES: i64 = 600;
/// … and a hundred frames, one a minute as the ship's recorder takes them: 10⁶ in all.
const FRAMES_PER_VOYAGE: i64 = 100;
/// Seconds between two frames.
const FRAME_EVERY_S: i64 = 60;
/// Degrees per second along each route (about 5 m/s to the north-east).
const STEP_DEG: f64 = 3.2e-5;
const T0_US: i64 = 1_750_000_000_000_000;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cluster's URL, and the directory of one started here (to stop at the end).
fn cluster() -> (String, Option<String>) {
    if let Ok(u) = std::env::var("LOOKOUT_TEST_PG_URL") {
        return (u, None);
    }
    let out = std::process::Command::new(root().join("scripts/pg-cluster")).arg("start").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let (k, v) = line.trim_start_matches("export ").split_once('=').unwrap();
        // SAFETY: set before any other thread of this program starts
        unsafe { std::env::set_var(k, v.trim_matches('\'')) };
    }
    (std::env::var("LOOKOUT_TEST_PG_URL").unwrap(), std::env::var("LOOKOUT_PG_DIR").ok())
}

fn route_start(r: i64) -> LatLon {
    LatLon::new(36.0 + (r / 5) as f64 * 0.25, 125.0 + (r % 5) as f64 * 0.25)
}

/// A fresh database filled with the synthetic fleet (SQL on the server: generate_series).
fn fill(admin: &str) -> String {
    const SPAN_S: i64 = FRAMES_PER_VOYAGE * FRAME_EVERY_S;
    let url = format!("{}/bench_fleet", admin.rsplit_once('/').unwrap().0);
    // filled by an earlier run on this cluster: kept (filling takes minutes)
    let filled = Server::parse(&url).ok().and_then(|s| s.connect().ok()).and_then(|mut c| {
        let n: i64 = c.query_one("SELECT count(*) FROM lookout.radar_frame_images", &[]).ok()?.get(0);
        (n == VOYAGES * FRAMES_PER_VOYAGE).then_some(())
    });
    if filled.is_some() && std::env::var_os("LOOKOUT_BENCH_REFILL").is_none() {
        return url;
    }
    let mut c = Server::parse(admin).unwrap().connect().unwrap();
    let _ = c.batch_execute("DROP DATABASE IF EXISTS bench_fleet WITH (FORCE)");
    c.batch_execute("CREATE DATABASE bench_fleet").unwrap();
    let server = Server::parse(&url).unwrap();
    let mut c = server.connect().unwrap();
    lookout::fleet::schema::migrate(&mut c, &server.at).unwrap();
    let t = std::time::Instant::now();
    // voyages of route r = v % ROUTES start at its first waypoint, 30 m apart at random, one an hour
    c.batch_execute(&format!(
        "CREATE TEMP TABLE o AS SELECT v, v % {ROUTES} AS r, 36.0 + ((v % {ROUTES}) / 5) * 0.25 + (random() - 0.5) * 5e-4 AS lat0, \
           125.0 + ((v % {ROUTES}) % 5) * 0.25 + (random() - 0.5) * 5e-4 AS lon0 FROM generate_series(1, {VOYAGES}) v;
         INSERT INTO lookout.voyages (uid, digest, name, kind, started_us, is_reference, first_fix_us, departure, track)
           SELECT 'bench-' || v, '-', 'bench ' || v, 'sim', {T0_US} + v * 3600000000, true, {T0_US} + v * 3600000000,
             ST_MakePoint(lon0, lat0)::geography,
             ST_MakeLine(ST_MakePoint(lon0, lat0), ST_MakePoint(lon0 + {SPAN_S} * {STEP_DEG}, lat0 + {SPAN_S} * {STEP_DEG}))::geography
           FROM o ORDER BY v;
         INSERT INTO lookout.nav_samples (voyage_id, time_us, lat, lon, cog_deg, sog_kn, source)
           SELECT v.id, v.first_fix_us + s * 1000000, o.lat0 + s * {STEP_DEG}, o.lon0 + s * {STEP_DEG}, 38.7, 9.7, 'GNSS'
           FROM lookout.voyages v JOIN o ON 'bench-' || o.v = v.uid, generate_series(0, {FIXES} - 1) s;
         INSERT INTO lookout.fix_minutes (voyage_id, minute, fixes)
           SELECT s.voyage_id, ((s.time_us - v.first_fix_us) / 60000000)::int,
             string_agg(int8send(s.time_us) || float8send(s.lat) || float8send(s.lon), ''::bytea ORDER BY s.time_us)
           FROM lookout.nav_samples s JOIN lookout.voyages v ON v.id = s.voyage_id GROUP BY 1, 2;
         INSERT INTO lookout.radar_frames (voyage_id, time_us, lat, lon, cog_deg, metres_per_px, width, height, is_reference, centre, footprint)
           SELECT v.id, v.first_fix_us + s::bigint * {FRAME_EVERY_S} * 1000000, p.lat, p.lon, 38.7, {FRAME_METRES_PER_PX}, {FRAME_SIDE_PX}, {FRAME_SIDE_PX}, true,
             ST_MakePoint(p.lon, p.lat)::geography, ST_Expand(ST_MakePoint(p.lon, p.lat), 0.05)::geography
           FROM lookout.voyages v JOIN o ON 'bench-' || o.v = v.uid, generate_series(0, {FRAMES_PER_VOYAGE} - 1) s,
             LATERAL (SELECT o.lat0 + s * {FRAME_EVERY_S} * {STEP_DEG} AS lat, o.lon0 + s * {FRAME_EVERY_S} * {STEP_DEG} AS lon) p;"
    ))
    .unwrap();
    // one real frame image, deflated, for every frame: choosing reads only the chosen one's
    let image = lookout::core::fix::image::BinaryImage::new(FRAME_SIDE_PX, FRAME_SIDE_PX);
    let bits = {
        use std::io::Write;
        let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&image.to_bytes()).unwrap();
        z.finish().unwrap()
    };
    c.execute(
        "INSERT INTO lookout.radar_frame_images (frame_id, bits_deflate) SELECT id, $1 FROM lookout.radar_frames",
        &[&bits],
    )
    .unwrap();
    c.batch_execute("ANALYZE").unwrap();
    eprintln!("filled the fleet library in {:.0} s", t.elapsed().as_secs_f64());
    url
}

fn two_waypoint_route(r: i64) -> Route {
    let a = route_start(r);
    let b = LatLon::new(a.lat_deg + FIXES as f64 * STEP_DEG, a.lon_deg + FIXES as f64 * STEP_DEG);
    let wp = |id: i64, position| Waypoint {
        id,
        name: format!("WP{id}"),
        position,
        radius_nm: None,
        leg: Default::default(),
        eta: None,
        etd: None,
        eta_window_before_s: None,
        eta_window_after_s: None,
    };
    Route {
        name: format!("bench route {r}"),
        rtz_version: "1.1".into(),
        waypoints: vec![wp(1, a), wp(2, b)],
    }
}

/// The same data in memory: frames' positions (no images) and the fixes of one route's voyages.
fn in_memory(url: &str, r: i64) -> (Vec<FrameMeta>, HistoryLibrary) {
    let mut c = Server::parse(url).unwrap().connect().unwrap();
    let frames = c
        .query(&format!("SELECT {} FROM lookout.radar_frames", lookout::fleet::query::FRAME_COLUMNS), &[])
        .unwrap()
        .iter()
        .map(lookout::fleet::query::frame_meta)
        .collect();
    let mut lib = HistoryLibrary::default();
    for v in c
        .query(
            &format!("SELECT id FROM lookout.voyages WHERE substr(uid, 7)::bigint % {ROUTES} = $1 ORDER BY started_us DESC LIMIT 100"),
            &[&r],
        )
        .unwrap()
    {
        let id: i64 = v.get(0);
        let rows = c
            .query(
                "SELECT time_us, lat, lon FROM lookout.nav_samples WHERE voyage_id = $1 ORDER BY time_us",
                &[&id],
            )
            .unwrap();
        let t0 = UtcTime(rows[0].get(0));
        lib.push("v", rows.iter().map(|x| (UtcTime(x.get(0)).seconds_since(t0), LatLon::new(x.get(1), x.get(2)))));
    }
    (frames, lib)
}

/// One hour of the drill recorded by `lookout sim` (kept under target/ between runs).
fn one_hour_of_the_drill() -> PathBuf {
    let path = root().join("target/bench-data/drill_60min.db");
    if !path.exists() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let tmp = path.with_extension("building");
        let _ = std::fs::remove_file(&tmp);
        let scenario = root().join("assets/scenarios/incheon_deokjeokdo.toml");
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_lookout"))
            .args([
                "sim",
                "--scenario",
                scenario.to_str().unwrap(),
                "--minutes",
                "60",
                "--frames-every-s",
                "60",
                "--out",
                tmp.to_str().unwrap(),
            ])
            .status()
            .unwrap();
        assert!(st.success());
        std::fs::rename(&tmp, &path).unwrap();
    }
    path
}

fn benches(c: &mut Criterion, url: &str) {
    let server = Server::parse(url).unwrap();
    let r = 7;
    let here = LatLon::new(route_start(r).lat_deg + 300.0 * STEP_DEG, route_start(r).lon_deg + 300.0 * STEP_DEG);
    let frames = FleetFrames::open(&server).unwrap();
    let history = FleetHistory::open(&server).unwrap();
    let route = RouteIndex::new(&two_waypoint_route(r));
    let mut g = c.benchmark_group("fleet");
    g.sample_size(50);
    g.bench_function("frame_selection_1e6_frames_server", |b| {
        b.iter(|| black_box(frames.select_frame(here, 40.0, SELECT_TOLERANCE_M, SELECT_MAX_DISTANCE_M).unwrap().unwrap()))
    });
    g.bench_function("history_window_10000_voyages_server", |b| {
        b.iter(|| black_box(history.areas_at(&route, here, 300.0, 60.0, 50.0).unwrap()))
    });
    // the window somewhere else each time: none of its route coordinates are cached
    let at = |e: f64| LatLon::new(route_start(r).lat_deg + e * STEP_DEG, route_start(r).lon_deg + e * STEP_DEG);
    let mut flip = false;
    g.bench_function("history_window_10000_voyages_server_cold", |b| {
        b.iter(|| {
            flip = !flip;
            let e = if flip { 150.0 } else { 450.0 };
            black_box(history.areas_at(&route, at(e), e, 60.0, 50.0).unwrap())
        })
    });
    let (metas, mut lib) = in_memory(url, r);
    lib.attach_route(&route);
    g.bench_function("frame_selection_1e6_frames_in_memory", |b| {
        b.iter(|| black_box(select_reference(&metas, here, 40.0, SELECT_TOLERANCE_M, SELECT_MAX_DISTANCE_M).unwrap()))
    });
    g.bench_function("history_window_100_of_the_route_in_memory", |b| {
        b.iter(|| black_box(lib.areas_at(300.0, 60.0, 50.0).unwrap()))
    });
    assert_eq!(
        history.areas_at(&route, here, 300.0, 60.0, 50.0).map(|a| (a.positions, a.voyages)),
        lib.areas_at(300.0, 60.0, 50.0).map(|a| (a.positions, a.voyages)),
        "the server and memory see different voyages"
    );
    let drill = one_hour_of_the_drill();
    g.sample_size(10);
    g.bench_function("push_one_hour_of_the_drill", |b| {
        b.iter_batched(
            || {
                let mut c = server.connect().unwrap();
                c.batch_execute("DELETE FROM lookout.voyages WHERE kind = 'sim' AND uid NOT LIKE 'bench-%'")
                    .unwrap();
                lookout::core::voyage::VoyageDb::open_read_only(&drill).unwrap()
            },
            |mut db| black_box(lookout::fleet::push::push(&server, &mut db, None, |_, _| {}).unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

fn main() {
    let (admin, started) = cluster();
    let url = fill(&admin);
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c, &url);
    c.final_summary();
    if let Some(dir) = started {
        let _ = std::process::Command::new(root().join("scripts/pg-cluster")).args(["stop", &dir]).status();
    }
}
