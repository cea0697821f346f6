//! A flooded NMEA feed (10× the normal rate, AIS from ever new ships) keeps the engine's memory
//! bounded: the heap this thread holds after 20 minutes of flood is no larger than after 5.

// the shared fixtures; this binary uses only some of them
#[allow(dead_code)]
mod util;

use lookout::core::engine::Engine;
use lookout::core::nmea::checksum;
use lookout::core::sensors::{SensorEvent, UtcTime};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the bytes each thread holds (only the test's own thread is read).
struct Counting;
thread_local! {
    static HELD: Cell<isize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = HELD.try_with(|h| h.set(h.get() + l.size() as isize));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        let _ = HELD.try_with(|h| h.set(h.get() - l.size() as isize));
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let _ = HELD.try_with(|h| h.set(h.get() + new as isize - l.size() as isize));
        unsafe { System.realloc(p, l, new) }
    }
}
#[global_allocator]
static ALLOC: Counting = Counting;

fn held() -> isize {
    HELD.with(|h| h.get())
}

fn type1(mmsi: u32, k: u32) -> String {
    util::ais_type1(mmsi, 53.2, 5.3 + (k % 100) as f64 * 1e-3, 5.0 + (k % 50) as f64 * 0.1, 90.0, 90)
}

fn sentence(body: String) -> String {
    format!("${body}*{:02X}", checksum(&body))
}

#[test]
fn a_flood_of_nmea_keeps_memory_bounded() {
    let mut e = Engine::default();
    let t0 = UtcTime::parse_iso("2024-06-01T08:00:00Z").unwrap();
    let mut mmsi = 200_000_000u32;
    let mut feed = |e: &mut Engine, from_s: u32, to_s: u32| {
        for s in from_s..to_s {
            // ten times a normal second: 10 fixes, 10 headings, 10 water speeds, 70 AIS reports,
            // every AIS report from a ship never heard before
            for k in 0..10u32 {
                let t = t0.plus_seconds(s as f64 + k as f64 * 0.1);
                let hms = format!("{}.{:02}", t.to_chrono().format("%H%M%S"), k * 10);
                for line in [
                    sentence(format!("GPRMC,{hms},A,5312.000,N,00518.000,E,5.0,90.0,010624,,,A")),
                    sentence("HEHDT,90.0,T".into()),
                    sentence("VWVHW,,T,,M,5.0,N,,K".into()),
                ] {
                    e.handle(&SensorEvent::Nmea { time: t, line });
                }
                for _ in 0..7 {
                    mmsi += 1;
                    e.handle(&SensorEvent::Nmea { time: t, line: type1(mmsi, s) });
                }
            }
        }
    };
    feed(&mut e, 0, 300);
    let after_5_min = held();
    let ais_5 = e.picture().ais.len();
    feed(&mut e, 300, 1200);
    let after_20_min = held();
    let pic = e.picture();
    assert!(pic.ais_stats.messages >= 1200 * 70, "{:?}", pic.ais_stats);
    assert!(pic.ais.len() <= lookout::core::ais::MAX_TARGETS, "{}", pic.ais.len());
    eprintln!(
        "held after 5 min {after_5_min} B ({ais_5} AIS targets), after 20 min {after_20_min} B ({} AIS targets)",
        pic.ais.len()
    );
    assert!(after_20_min <= after_5_min + 256 * 1024, "{after_5_min} B -> {after_20_min} B");
}
