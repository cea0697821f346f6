//! The fleet library against a real PostgreSQL + PostGIS, started by `scripts/test`
//! (`scripts/pg-cluster`): each test works in a database of its own on that server.

use crate::util::{demo_scenario, lookout, lookout_command};
use lookout::core::geo::LatLon;
use lookout::core::library::{LibrarySpread, simulate_reference_voyages};
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use lookout::fleet::Server;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The throwaway cluster's owner URL; the tests need it (run them with `scripts/test`).
fn base_url(var: &str) -> String {
    std::env::var(var).unwrap_or_else(|_| {
        panic!("{var} is not set: the fleet library's tests need the PostgreSQL cluster scripts/test starts (or `eval \"$(scripts/pg-cluster start)\"`)")
    })
}

fn with_db(url: &str, db: &str) -> String {
    let (head, tail) = url.rsplit_once('/').unwrap();
    let query = tail.split_once('?').map(|(_, q)| format!("?{q}")).unwrap_or_default();
    format!("{head}/{db}{query}")
}

/// A new empty database for one test: its owner's URL and the ship role's.
fn fresh_db(name: &str) -> (String, String) {
    let admin = base_url("LOOKOUT_TEST_PG_URL");
    let mut c = Server::parse(&admin).unwrap().connect().unwrap();
    c.batch_execute(&format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)")).unwrap();
    c.batch_execute(&format!("CREATE DATABASE {name}")).unwrap();
    (with_db(&admin, name), with_db(&base_url("LOOKOUT_TEST_PG_SHIP_URL"), name))
}

fn query_i64(url: &str, sql: &str) -> i64 {
    Server::parse(url).unwrap().connect().unwrap().query_one(sql, &[]).unwrap().get(0)
}

fn lookout_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut cmd = lookout_command(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

/// Three reference voyages of the demo's route, 6 minutes each, two with radar frames each
/// minute: made once, copied by the tests that change it.
fn small_library() -> &'static Path {
    static LIB: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &LIB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.db");
        let sc = Scenario::load(&demo_scenario()).unwrap();
        let spread = LibrarySpread {
            voyages: 3,
            minutes: Some(6.0),
            ..LibrarySpread::default()
        };
        let mut db = VoyageDb::create(&path).unwrap();
        simulate_reference_voyages(&sc, &spread, &mut db, |_, _| {}).unwrap();
        db.checkpoint().unwrap();
        (dir, path)
    })
    .1
}

fn copy_of_library(dir: &Path) -> PathBuf {
    let p = dir.join("h.db");
    std::fs::copy(small_library(), &p).unwrap();
    p
}

fn push(db: &Path, url: &str) -> String {
    let (code, out, err) = lookout(&["library", "push", db.to_str().unwrap(), "--to", url]);
    assert_eq!(code, 0, "{err}");
    out
}

#[test]
fn a_voyage_pushed_again_changes_nothing_and_one_that_grew_replaces_itself() {
    let (url, _) = fresh_db("fleet_idempotent");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    let out = push(&h, &url);
    assert_eq!(out.matches(": pushed (").count(), 3, "{out}");
    let counts = |url: &str| {
        [
            query_i64(url, "SELECT count(*) FROM lookout.voyages"),
            query_i64(url, "SELECT count(*) FROM lookout.nav_samples"),
            query_i64(url, "SELECT count(*) FROM lookout.radar_frames"),
            query_i64(url, "SELECT count(*) FROM lookout.radar_frame_images"),
        ]
    };
    let first = counts(&url);
    let local_samples: i64 = rusqlite::Connection::open(&h)
        .unwrap()
        .query_row("SELECT count(*) FROM nav_samples", [], |r| r.get(0))
        .unwrap();
    let local_frames: i64 = rusqlite::Connection::open(&h)
        .unwrap()
        .query_row("SELECT count(*) FROM radar_frames", [], |r| r.get(0))
        .unwrap();
    assert_eq!(first, [3, local_samples, local_frames, local_frames]);
    assert!(local_frames >= 10, "{local_frames} frames");
    let again = push(&h, &url);
    assert_eq!(again.matches("already there, unchanged").count(), 3, "{again}");
    assert_eq!(counts(&url), first);
    // the recording went on: one more sample
    rusqlite::Connection::open(&h)
        .unwrap()
        .execute(
            "INSERT INTO nav_samples (voyage_id, time_us, lat, lon, source) SELECT voyage_id, max(time_us) + 1000000, lat, lon, source FROM nav_samples WHERE voyage_id = 2",
            [],
        )
        .unwrap();
    let grown = push(&h, &url);
    assert_eq!(grown.matches("replaced its older state").count(), 1, "{grown}");
    let [v, s, f, i] = counts(&url);
    assert_eq!([v, s, f, i], [3, local_samples + 1, local_frames, local_frames]);
}

#[test]
fn eight_ships_pushing_at_once_lose_nothing() {
    let (url, _) = fresh_db("fleet_eight");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    // eight processes: each its own voyage of the three, and some the whole file, all at once
    let children: Vec<_> = (0..8)
        .map(|k| {
            let mut cmd = lookout_command(&["library", "push", h.to_str().unwrap(), "--to", &url]);
            if k % 3 != 0 {
                cmd.args(["--voyage", &(1 + k % 3).to_string()]);
            }
            cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let conn = rusqlite::Connection::open(&h).unwrap();
    let local: i64 = conn.query_row("SELECT count(*) FROM nav_samples", [], |r| r.get(0)).unwrap();
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.voyages"), 3);
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.nav_samples"), local);
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.schema_version"), 1, "migrated once");
}

/// Forwards one connection to the server and cuts it after `limit` bytes from the client.
fn cutting_proxy(server_port: u16, limit: usize) -> u16 {
    use std::io::{Read, Write};
    use std::net::{Shutdown, TcpListener, TcpStream};
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        let (mut client, _) = listener.accept().unwrap();
        let mut server = TcpStream::connect(("127.0.0.1", server_port)).unwrap();
        let (mut c2, mut s2) = (client.try_clone().unwrap(), server.try_clone().unwrap());
        std::thread::spawn(move || {
            let mut buf = [0u8; 8192];
            while let Ok(n) = s2.read(&mut buf) {
                if n == 0 || c2.write_all(&buf[..n]).is_err() {
                    break;
                }
            }
        });
        let (mut sent, mut buf) = (0usize, [0u8; 8192]);
        while let Ok(n) = client.read(&mut buf) {
            let n = n.min(limit.saturating_sub(sent));
            if n == 0 || server.write_all(&buf[..n]).is_err() {
                break;
            }
            sent += n;
            if sent >= limit {
                break;
            }
        }
        let _ = server.shutdown(Shutdown::Both);
        let _ = client.shutdown(Shutdown::Both);
    });
    port
}

#[test]
fn a_server_gone_mid_push_keeps_nothing_half_written_and_a_retry_completes() {
    let (url, _) = fresh_db("fleet_cut");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    // the schema first, so that the cut falls in the voyages
    push_one_then_delete(&h, &url);
    let port: u16 = url.split(':').nth(2).unwrap().split('/').next().unwrap().parse().unwrap();
    let pgpass = std::fs::read_to_string(std::env::var("PGPASSFILE").unwrap()).unwrap();
    let password = lookout::fleet::connect::pgpass_lookup(&pgpass, "127.0.0.1", port, "fleet_cut", "lookout_admin").unwrap();
    let via = url.replace(&format!(":{port}/"), &format!(":{}/", cutting_proxy(port, 150_000)));
    let (code, out, err) = lookout_env(&["library", "push", h.to_str().unwrap(), "--to", &via], &[("PGPASSWORD", &password)]);
    assert_ne!(code, 0, "the cut push succeeded: {out}");
    assert!(err.contains("pushing voyage") && err.contains("push again"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // every voyage on the server is whole: those before the cut, none of the one cut
    let conn = rusqlite::Connection::open(&h).unwrap();
    let server = Server::parse(&url).unwrap();
    let mut c = server.connect().unwrap();
    for row in c
        .query(
            "SELECT name, (SELECT count(*) FROM lookout.nav_samples s WHERE s.voyage_id = v.id) FROM lookout.voyages v",
            &[],
        )
        .unwrap()
    {
        let name: String = row.get(0);
        let local: i64 = conn
            .query_row(
                "SELECT count(*) FROM nav_samples s JOIN voyages v ON v.id = s.voyage_id WHERE v.name = ?1",
                [&name],
                |r| r.get(0),
            )
            .unwrap();
        assert_eq!(row.get::<_, i64>(1), local, "{name} half-written");
    }
    let before = query_i64(&url, "SELECT count(*) FROM lookout.voyages");
    assert!(before < 3, "the cut came after the last voyage ({before} on the server)");
    let out = push(&h, &url);
    assert!(out.contains("3 voyages"), "{out}");
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.voyages"), 3);
    let local: i64 = conn.query_row("SELECT count(*) FROM nav_samples", [], |r| r.get(0)).unwrap();
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.nav_samples"), local);
}

fn push_one_then_delete(h: &Path, url: &str) {
    let (code, _, err) = lookout(&["library", "push", h.to_str().unwrap(), "--voyage", "1", "--to", url]);
    assert_eq!(code, 0, "{err}");
    Server::parse(url)
        .unwrap()
        .connect()
        .unwrap()
        .batch_execute("DELETE FROM lookout.voyages")
        .unwrap();
}

#[test]
fn a_newer_schema_on_the_server_is_refused_and_left_alone() {
    let (url, _) = fresh_db("fleet_newer");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    push_one_then_delete(&h, &url);
    Server::parse(&url)
        .unwrap()
        .connect()
        .unwrap()
        .batch_execute("INSERT INTO lookout.schema_version (version) VALUES (99)")
        .unwrap();
    let (code, _, err) = lookout(&["library", "push", h.to_str().unwrap(), "--to", &url]);
    assert_ne!(code, 0);
    assert!(err.contains("schema version 99") && err.contains("update Lookout"), "{err}");
    let route = lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz");
    let (code, _, err) = lookout(&[
        "library",
        "pull",
        "--from",
        &url,
        "--route",
        route.to_str().unwrap(),
        "--out",
        dir.path().join("p.db").to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("schema version 99"), "{err}");
    assert_eq!(query_i64(&url, "SELECT count(*) FROM lookout.voyages"), 0);
    assert_eq!(query_i64(&url, "SELECT max(version)::bigint FROM lookout.schema_version"), 99);
}

#[test]
fn tls_is_used_when_the_server_offers_it_and_a_password_is_never_taken_from_the_url() {
    let tls = base_url("LOOKOUT_TEST_PG_TLS_URL");
    let mut c = Server::parse(&tls).unwrap().connect().unwrap();
    let ssl: bool = c.query_one("SELECT ssl FROM pg_stat_ssl WHERE pid = pg_backend_pid()", &[]).unwrap().get(0);
    assert!(ssl, "the connection is not encrypted");
    // this database refuses connections without TLS
    let Err(e) = Server::parse(&format!("{tls}?sslmode=disable")).unwrap().connect() else {
        panic!("connected without TLS")
    };
    let e = e.to_string();
    assert!(e.contains("no encryption") && e.contains("tlsonly"), "{e}");
    let (code, _, err) = lookout(&[
        "library",
        "push",
        small_library().to_str().unwrap(),
        "--to",
        "postgresql://ship:secret@127.0.0.1/x",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("PGPASSWORD") && !err.contains("secret"), "{err}");
    let (code, _, err) = lookout_env(&["library", "push", small_library().to_str().unwrap()], &[("LOOKOUT_LIBRARY_URL", "")]);
    assert_ne!(code, 0);
    assert!(err.contains("LOOKOUT_LIBRARY_URL"), "{err}");
}

#[test]
fn a_ships_role_with_the_least_rights_reads_and_pushes_and_no_more() {
    let (url, ship) = fresh_db("fleet_roles");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    // before the owner has made the library, the ship cannot
    let (code, _, err) = lookout(&["library", "push", h.to_str().unwrap(), "--to", &ship]);
    assert_ne!(code, 0);
    assert!(err.contains("owner's role"), "{err}");
    push_one_then_delete(&h, &url);
    let grants = std::fs::read_to_string(lookout::assets_dir().join("fleet/ship_role.sql")).unwrap();
    Server::parse(&url).unwrap().connect().unwrap().batch_execute(&grants).unwrap();
    let out = push(&h, &ship);
    assert_eq!(out.matches(": pushed (").count(), 3, "{out}");
    let route = lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz");
    let p = dir.path().join("p.db");
    let (code, out, err) = lookout(&[
        "library",
        "pull",
        "--from",
        &ship,
        "--route",
        route.to_str().unwrap(),
        "--out",
        p.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("3 voyages"), "{out}");
    let mut c = Server::parse(&ship).unwrap().connect().unwrap();
    for forbidden in [
        "DROP TABLE lookout.radar_frames",
        "CREATE TABLE lookout.x (a int)",
        "TRUNCATE lookout.nav_samples",
        "ALTER TABLE lookout.voyages ADD COLUMN x int",
    ] {
        let e = c.batch_execute(forbidden).unwrap_err();
        assert_eq!(e.code(), Some(&postgres::error::SqlState::INSUFFICIENT_PRIVILEGE), "{forbidden}: {e}");
    }
}

/// `sim` with a radar frame every 30 s: `dir/name.db`, its voyage marked as a reference one.
fn recorded_frames(dir: &Path, minutes: u32) -> PathBuf {
    let db = dir.join("frames.db");
    let (code, _, err) = lookout(&[
        "sim",
        "--scenario",
        demo_scenario().to_str().unwrap(),
        "--minutes",
        &minutes.to_string(),
        "--out",
        db.to_str().unwrap(),
        "--frames-every-s",
        "30",
    ]);
    assert_eq!(code, 0, "{err}");
    VoyageDb::create(&db).unwrap().set_reference(1, true).unwrap();
    db
}

#[test]
fn the_same_radar_fix_is_proposed_from_the_local_library_and_from_the_server() {
    use lookout::core::engine::{RadarFixPicture, RadarFixProposal};
    use lookout::core::fix::FrameSource;
    use lookout::core::sensors::Command;
    let (url, _) = fresh_db("fleet_fix");
    let dir = tempfile::tempdir().unwrap();
    let db = recorded_frames(dir.path(), 6);
    push(&db, &url);
    let local: std::sync::Arc<dyn FrameSource> = std::sync::Arc::new(VoyageDb::open_read_only(&db).unwrap().radar_library().unwrap());
    let server: std::sync::Arc<dyn FrameSource> = std::sync::Arc::new(lookout::fleet::FleetFrames::open(&Server::parse(&url).unwrap()).unwrap());
    let proposal = |library: std::sync::Arc<dyn FrameSource>| {
        let mut d = crate::fix::jammed_drill(library);
        d.command(&Command::StartRadarFix);
        d.run(3.0);
        match d.engine().picture().radar_fix {
            Some(RadarFixPicture::Proposed(p)) => p,
            other => panic!("no proposal: {other:?} refused {:?}", d.engine().picture().refused),
        }
    };
    let (a, b): (RadarFixProposal, RadarFixProposal) = (proposal(local), proposal(server));
    assert_eq!(
        (a.position, a.jaccard, a.heading_error_deg, a.reference_centre, a.candidates),
        (b.position, b.jaccard, b.heading_error_deg, b.reference_centre, b.candidates)
    );
    assert!(a.jaccard > 0.2, "{a:?}");
}

/// The rows a recorded drill's monitor and alerts left, as text, without the voyage id.
fn monitor_and_alerts(db: &Path) -> (Vec<String>, Vec<String>) {
    let c = rusqlite::Connection::open(db).unwrap();
    let rows = |sql: &str| -> Vec<String> {
        let mut st = c.prepare(sql).unwrap();
        let n = st.column_count();
        st.query_map([], |r| {
            Ok((0..n)
                .map(|k| format!("{:?}", r.get::<_, rusqlite::types::Value>(k).unwrap()))
                .collect::<Vec<_>>()
                .join("|"))
        })
        .unwrap()
        .map(Result::unwrap)
        .collect()
    };
    (
        rows("SELECT time_us, lat, lon, xtd_m, in_safe_width, eta_ok, in_history_area, lookahead_ok, status, message FROM monitor_steps ORDER BY time_us"),
        rows("SELECT time_us, key, priority, state, what, text FROM alert_events ORDER BY seq"),
    )
}

#[test]
fn the_same_drill_monitored_with_the_library_in_sqlite_and_on_the_server_gives_the_same_alerts() {
    let (url, _) = fresh_db("fleet_alerts");
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let h = copy_of_library(dir.path());
    push(&h, &url);
    // the drill, with either library
    let scenario = demo_scenario().to_str().unwrap().to_string();
    for (out, history) in [("local.db", h.to_str().unwrap()), ("server.db", url.as_str())] {
        let (code, _, err) = lookout(&[
            "sim",
            "--scenario",
            &scenario,
            "--minutes",
            "4",
            "--out",
            &p(out),
            "--history",
            history,
            "--frames-every-s",
            "0",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let (steps, alerts) = monitor_and_alerts(Path::new(&p("local.db")));
    assert_eq!(steps.len(), 241);
    assert!(
        steps.iter().all(|s| s.contains("|Integer(1)|Integer(1)|Text(\"safe\")")),
        "the history area was not used: {}",
        steps[0]
    );
    assert_eq!((steps, alerts), monitor_and_alerts(Path::new(&p("server.db"))));
    let route = lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz");
    monitor_agrees_from_every_library(&p, &h, &url, route.to_str().unwrap());
    pull_near_a_place(&p, &h, &url, route.to_str().unwrap());
}

/// `monitor` on the drill's fixes and three off the track: from the file, the server, the
/// server's voyages pulled into a file, and that file with the server behind it.
fn monitor_agrees_from_every_library(p: &dyn Fn(&str) -> String, h: &Path, url: &str, route: &str) {
    let url = url.to_string();
    // `monitor` on those fixes and three off the track: from the file, the server, the server's
    // voyages pulled into a file, and that file with the server behind it
    let (x, fixes) = crate::cli::recorded_fixes_and_three_off_track(&p("local.db"));
    std::fs::write(p("x.csv"), &x).unwrap();
    let (code, out, err) = lookout(&["library", "pull", "--from", &url, "--route", route, "--out", &p("pulled.db")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("3 voyages"), "{out}");
    let (x_csv, mut outputs) = (p("x.csv"), Vec::new());
    for (k, history) in [
        vec![h.to_str().unwrap().to_string()],
        vec![url.clone()],
        vec![p("pulled.db")],
        vec![p("pulled.db"), url.clone()],
    ]
    .iter()
    .enumerate()
    {
        let a = p(&format!("a{k}.csv"));
        let mut args = vec!["monitor", "--route", route, "--fixes", &x_csv, "--out", &a];
        for v in history {
            args.extend(["--history", v.as_str()]);
        }
        let (code, _, err) = lookout(&args);
        assert_eq!(code, 0, "{history:?}: {err}");
        outputs.push(std::fs::read_to_string(&a).unwrap());
    }
    let lines: Vec<&str> = outputs[0].lines().collect();
    assert_eq!(lines.len(), 1 + fixes + 3);
    assert!(lines[fixes + 1..].iter().all(|l| l.split(',').nth(4) == Some("false")), "{}", outputs[0]);
    for (k, o) in outputs.iter().enumerate().skip(1) {
        assert_eq!(o, &outputs[0], "monitor output {k} differs");
    }
}

/// Pulled near a place: the voyages that passed it, and only the frames there.
fn pull_near_a_place(p: &dyn Fn(&str) -> String, h: &Path, url: &str, route: &str) {
    let url = url.to_string();
    let start = lookout::core::route::read_rtz(Path::new(route)).unwrap().waypoints[0].position;
    let near = format!("{},{}", start.lat_deg, start.lon_deg);
    let (code, out, err) = lookout(&[
        "library",
        "pull",
        "--from",
        &url,
        "--route",
        route,
        "--near",
        &near,
        "--radius-nm",
        "0.5",
        "--out",
        &p("near.db"),
    ]);
    assert_eq!(code, 0, "{err}");
    let all: i64 = rusqlite::Connection::open(&h)
        .unwrap()
        .query_row("SELECT count(*) FROM radar_frames", [], |r| r.get(0))
        .unwrap();
    let db = VoyageDb::open_read_only(Path::new(&p("near.db"))).unwrap();
    let frames = db.radar_frame_index().unwrap();
    assert!(!frames.is_empty() && (frames.len() as i64) < all, "{} of {all} frames: {out}", frames.len());
    assert!(frames.iter().all(|f| lookout::core::geo::haversine_m(f.centre, start) <= 0.5 * 1852.0 + 1.0));
}

/// Forwards connections to the server until `cut` is set, then drops them.
fn switchable_proxy(server_port: u16) -> (u16, std::sync::Arc<std::sync::atomic::AtomicBool>) {
    use std::io::{Read, Write};
    use std::net::{TcpListener, TcpStream};
    use std::sync::atomic::Ordering;
    let cut = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let flag = cut.clone();
    std::thread::spawn(move || {
        for client in listener.incoming() {
            let Ok(client) = client else { return };
            if flag.load(Ordering::SeqCst) {
                continue;
            }
            let server = TcpStream::connect(("127.0.0.1", server_port)).unwrap();
            for (mut from, mut to) in [(client.try_clone().unwrap(), server.try_clone().unwrap()), (server, client)] {
                let flag = flag.clone();
                from.set_read_timeout(Some(std::time::Duration::from_millis(20))).unwrap();
                std::thread::spawn(move || {
                    let mut buf = [0u8; 8192];
                    while !flag.load(Ordering::SeqCst) {
                        match from.read(&mut buf) {
                            Ok(0) => break,
                            Ok(n) => {
                                if to.write_all(&buf[..n]).is_err() {
                                    break;
                                }
                            }
                            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                            Err(_) => break,
                        }
                    }
                    let _ = from.shutdown(std::net::Shutdown::Both);
                    let _ = to.shutdown(std::net::Shutdown::Both);
                });
            }
        }
    });
    (port, cut)
}

#[test]
fn a_server_that_stops_answering_at_sea_is_said_and_costs_the_monitor_nothing() {
    use lookout::core::monitor::HistorySource;
    use lookout::core::monitor::route_index::RouteIndex;
    let (url, _) = fresh_db("fleet_gone");
    let dir = tempfile::tempdir().unwrap();
    let h = copy_of_library(dir.path());
    push(&h, &url);
    let port: u16 = url.split(':').nth(2).unwrap().split('/').next().unwrap().parse().unwrap();
    let (via, cut) = switchable_proxy(port);
    let server = Server::parse(&url.replace(&format!(":{port}/"), &format!(":{via}/"))).unwrap();
    let history = lookout::fleet::FleetHistory::open(&server).unwrap();
    let route = RouteIndex::new(&lookout::core::route::read_rtz(&lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz")).unwrap());
    let lib = lookout::core::library::load_history(&VoyageDb::open_read_only(&h).unwrap()).unwrap();
    let here = LatLon::new(lib.voyages[0].lat_deg[120], lib.voyages[0].lon_deg[120]);
    let areas = history.areas_at(&route, here, 120.0, 60.0, 50.0).expect("the server answers");
    assert_eq!(areas.voyages, 3);
    assert!(!history.describe().contains("not answering"), "{}", history.describe());
    cut.store(true, std::sync::atomic::Ordering::SeqCst);
    std::thread::sleep(std::time::Duration::from_millis(100));
    let t = std::time::Instant::now();
    assert!(history.areas_at(&route, here, 121.0, 60.0, 50.0).is_none());
    assert!(history.describe().contains("not answering"), "{}", history.describe());
    // the next steps do not wait for it: it is tried again only after a while
    assert!(history.areas_at(&route, here, 122.0, 60.0, 50.0).is_none());
    assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
}

/// Every navigation sample and monitor step of a voyage, as text, from either database.
fn rows_text(rows: impl Iterator<Item = Vec<String>>) -> Vec<String> {
    rows.map(|r| r.join("|")).collect()
}

#[test]
fn real_recordings_pushed_and_read_back_keep_every_sample_to_the_bit() {
    let (url, _) = fresh_db("fleet_real");
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("real.db");
    // a motor boat's log with GPS, heading and speed through the water, and a GoFree MFD's log:
    // imported as a user would, then replayed with a ship's
    // recorder behind it (an import keeps the sentences; the recorder keeps the samples)
    for (k, log) in ["bundg_zeus_9.log", "gofree-merrimac.log"].iter().enumerate() {
        let path = crate::util::root().join("tests/data/nmea").join(log);
        let imported = dir.path().join(format!("import{k}.db"));
        let (code, _, err) = lookout(&["import", "--nmea", path.to_str().unwrap(), "--out", imported.to_str().unwrap()]);
        assert_eq!(code, 0, "{log}: {err}");
        let mut replay = lookout::core::replay::Replay::open(&imported, None).unwrap();
        let start = replay.time();
        let rec = VoyageDb::create(&db).unwrap().into_recorder(log, "live", None, start).unwrap();
        replay.add_sink(Box::new(
            lookout::core::session::RecorderSink::new(rec, lookout::core::session::NavSampling::AtEachGnssFix).without_input(),
        ));
        while !replay.at_end() {
            replay.advance(10.0).unwrap();
        }
        replay.finish().unwrap();
    }
    let out = push(&db, &url);
    assert_eq!(out.matches(": pushed (").count(), 2, "{out}");
    let cols = lookout::fleet::push::NAV_COLUMNS;
    let lite = rusqlite::Connection::open(&db).unwrap();
    let mut c = Server::parse(&url).unwrap().connect().unwrap();
    for (local_id, name) in [(1i64, "bundg"), (2, "gofree")] {
        let mut st = lite
            .prepare(&format!("SELECT {cols} FROM nav_samples WHERE voyage_id = ?1 ORDER BY time_us, rowid"))
            .unwrap();
        let n = st.column_count();
        let local = rows_text(
            st.query_map([local_id], |r| {
                Ok((0..n).map(|k| value_text(&r.get::<_, rusqlite::types::Value>(k).unwrap())).collect())
            })
            .unwrap()
            .map(Result::unwrap),
        );
        let vname: String = lite.query_row("SELECT name FROM voyages WHERE id = ?1", [local_id], |r| r.get(0)).unwrap();
        let server = rows_text(
            c.query(
                &format!("SELECT {cols} FROM lookout.nav_samples s JOIN lookout.voyages v ON v.id = s.voyage_id WHERE v.name = $1 ORDER BY time_us, s.ctid"),
                &[&vname],
            )
            .unwrap()
            .iter()
            .map(|r| {
                (0..r.len())
                    .map(|k| match *r.columns()[k].type_() {
                        postgres::types::Type::FLOAT8 => r.get::<_, Option<f64>>(k).map_or("NULL".into(), |v| format!("{:016x}", v.to_bits())),
                        postgres::types::Type::INT8 => r.get::<_, Option<i64>>(k).map_or("NULL".into(), |v| v.to_string()),
                        _ => r.get::<_, Option<String>>(k).unwrap_or_else(|| "NULL".into()),
                    })
                    .collect()
            }),
        );
        assert!(local.len() > 100, "{name}: {} samples", local.len());
        assert_eq!(local, server, "{name}");
    }
}

fn value_text(v: &rusqlite::types::Value) -> String {
    use rusqlite::types::Value;
    match v {
        Value::Null => "NULL".into(),
        Value::Integer(i) => i.to_string(),
        Value::Real(r) => format!("{:016x}", r.to_bits()),
        Value::Text(t) => t.clone(),
        Value::Blob(_) => "BLOB".into(),
    }
}

/// Of more voyages than the area takes, the most recent hundred that qualify are the ones: the
/// newest ten depart 1.2 NM from the route's first waypoint (inside the spatial index's box,
/// outside the radius), so a question that cut at a hundred before the exact distance would give
/// ninety, and one that filtered after the wrong order would give the oldest. The route
/// coordinates kept from one step to the next are those worked out afresh.
#[test]
fn the_history_area_takes_the_most_recent_hundred_voyages_that_qualify() {
    use lookout::core::monitor::route_index::RouteIndex;
    use lookout::fleet::FleetHistory;
    let (url, _) = fresh_db("fleet_recent");
    let server = Server::parse(&url).unwrap();
    let mut c = server.connect().unwrap();
    lookout::fleet::schema::migrate(&mut c, &server.at).unwrap();
    let route = lookout::core::route::read_rtz(&lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz")).unwrap();
    let (a, b) = (route.waypoints[0].position, route.waypoints[1].position);
    // three minutes of fixes at 1 Hz along the first leg, a thousandth of it a second
    let (dlat, dlon) = ((b.lat_deg - a.lat_deg) / 1000.0, (b.lon_deg - a.lon_deg) / 1000.0);
    // 2222 m to the north-east
    let (off_lat, off_lon) = (1571.0 / 111_320.0, 1571.0 / (111_320.0 * a.lat_deg.to_radians().cos()));
    c.batch_execute(&format!(
        "CREATE TEMP TABLE o AS SELECT v, {} + CASE WHEN v > 120 THEN {off_lat} ELSE 0 END AS lat0, \
           {} + CASE WHEN v > 120 THEN {off_lon} ELSE 0 END AS lon0 FROM generate_series(1, 130) v;
         INSERT INTO lookout.voyages (uid, digest, name, kind, started_us, is_reference, first_fix_us, departure, track)
           SELECT 'recent-' || v, '-', 'voyage ' || v, 'sim', 1750000000000000 + v * 3600000000, true, 1750000000000000 + v * 3600000000,
             ST_MakePoint(lon0, lat0)::geography, ST_MakeLine(ST_MakePoint(lon0, lat0), ST_MakePoint(lon0 + 179 * {dlon}, lat0 + 179 * {dlat}))::geography
           FROM o ORDER BY v;
         INSERT INTO lookout.fix_minutes (voyage_id, minute, fixes)
           SELECT v.id, s / 60, string_agg(int8send(v.first_fix_us + s * 1000000::bigint) || float8send(o.lat0 + s * {dlat}) || float8send(o.lon0 + s * {dlon}), ''::bytea ORDER BY s)
           FROM lookout.voyages v JOIN o ON 'recent-' || o.v = v.uid, generate_series(0, 179) s GROUP BY v.id, s / 60;",
        a.lat_deg, a.lon_deg
    ))
    .unwrap();
    let index = RouteIndex::new(&route);
    let here = LatLon::new(a.lat_deg + 60.0 * dlat, a.lon_deg + 60.0 * dlon);
    let history = FleetHistory::open(&server).unwrap();
    let lib = history.fixes_at(&index, here, 30.0, 90.0).unwrap();
    let names: Vec<&str> = lib.voyages.iter().map(|v| v.name.as_str()).collect();
    let expected: Vec<String> = (21..=120).map(|v| format!("voyage {v}")).collect();
    assert_eq!(names, expected.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        lib.voyages.iter().all(|v| v.elapsed_s.len() == 61 && v.elapsed_s[0] == 30.0),
        "the window's fixes only"
    );
    // the next step, a second on, reuses most route coordinates: they are the fresh ones
    let next = history.fixes_at(&index, here, 31.0, 91.0).unwrap();
    let mut fresh = next.clone();
    fresh.attach_route(&index);
    assert_eq!(format!("{next:?}"), format!("{fresh:?}"));
}
