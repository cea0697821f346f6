//! `lookout live`: NMEA in over UDP, TCP and a serial device, IEC 61162-1 sentences out over UDP.

use lookout::core::nmea::{checksum, sentence_address};
use std::io::Write;
use std::net::{TcpListener, UdpSocket};
use std::time::{Duration, Instant};

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}", checksum(body))
}

#[test]
fn live_nmea_in_over_udp_tcp_and_serial_gives_osd_and_alf_out() {
    let dir = tempfile::tempdir().unwrap();
    let free_udp = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let free_450 = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let tcp = TcpListener::bind("127.0.0.1:0").unwrap();
    let out = UdpSocket::bind("127.0.0.1:0").unwrap();
    out.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    // a "serial port": a file of lines (a tty is read the same way)
    let serial = dir.path().join("ttyS9");
    std::fs::write(&serial, format!("{}\r\n", sentence("VWVHW,,T,,M,5.0,N,,K"))).unwrap();
    let cfg = dir.path().join("live.toml");
    std::fs::write(
        &cfg,
        format!(
            "[[source]]\nkind = \"udp\"\nbind = \"{free_udp}\"\n\n[[source]]\nkind = \"tcp\"\nconnect = \"{}\"\n\n[[source]]\nkind = \"serial\"\npath = \"{}\"\n\n[[source]]\nkind = \"iec61162-450\"\ngroup = \"{free_450}\"\n\n[[output]]\nto = \"{}\"\nsentences = [\"OSD\", \"ALF\", \"GGA\"]\n",
            tcp.local_addr().unwrap(),
            serial.display(),
            out.local_addr().unwrap()
        ),
    )
    .unwrap();
    let mut child = crate::util::lookout_command(&["live", cfg.to_str().unwrap(), "--seconds", "8"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let (mut stream, _) = tcp.accept().unwrap();
    let gps = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut got: Vec<String> = Vec::new();
    let start = Instant::now();
    let mut k = 0;
    // stop sending 3 s before the process does, so every line is taken even on a loaded machine
    while start.elapsed() < Duration::from_secs(5) {
        // heading over TCP, fixes over UDP; from the third second the receiver says it has no fix
        let status = if k < 4 { "A" } else { "V" };
        let t = chrono::Utc::now().format("%H%M%S.00").to_string();
        let d = chrono::Utc::now().format("%d%m%y").to_string();
        let rmc = sentence(&format!("GPRMC,{t},{status},5310.740,N,00516.061,E,6.0,308.0,{d},,,A"));
        gps.send_to(format!("{rmc}\r\n").as_bytes(), free_udp).unwrap();
        let _ = stream.write_all(format!("{}\r\n", sentence("HEHDT,296.0,T")).as_bytes());
        // IEC 61162-450: UdPbC, then a TAG block naming the source, then the sentence
        let tag = "s:VD0001";
        let mut d = b"UdPbC\0".to_vec();
        d.extend(format!("\\{tag}*{:02X}\\{}\r\n", checksum(tag), sentence("VDVBW,1.0,0.1,A,,,V")).as_bytes());
        gps.send_to(&d, free_450).unwrap();
        k += 1;
        let mut buf = [0u8; 2048];
        let until = Instant::now() + Duration::from_millis(500);
        while Instant::now() < until {
            if let Ok(n) = out.recv(&mut buf) {
                got.push(String::from_utf8_lossy(&buf[..n]).trim().to_string());
            }
        }
    }
    let status = child.wait().unwrap();
    let mut stdout = String::new();
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut stdout).unwrap();
    assert!(status.success(), "{stdout}");
    check_what_went_out(&got, &stdout, k);
}

/// OSD, ALF and GGA out as IEC 61162-1 sentences, and every line of every source taken in
/// (`k` sends of each, plus one serial line).
fn check_what_went_out(got: &[String], stdout: &str, k: u64) {
    let osd: Vec<&String> = got.iter().filter(|l| l.starts_with("$RAOSD")).collect();
    assert!(osd.len() >= 3, "{got:?}");
    assert!(osd.iter().any(|l| l.starts_with("$RAOSD,296.0,A,308.0,P,6.0,P,,,N*")), "{osd:?}");
    let alf: Vec<&String> = got.iter().filter(|l| l.starts_with("$RAALF")).collect();
    assert!(
        alf.iter().any(|l| l.contains(",V,LKO,") && l.to_lowercase().contains("gnss")),
        "no GNSS alarm sent: {got:?}"
    );
    // own ship's position goes out with its source: GNSS (quality 1), then dead reckoning (6)
    let gga: Vec<&String> = got.iter().filter(|l| l.starts_with("$INGGA")).collect();
    let quality = |l: &str| l.split(',').nth(6).unwrap_or("").to_string();
    assert!(gga.iter().any(|l| quality(l) == "1") && gga.iter().any(|l| quality(l) == "6"), "{gga:?}");
    for l in got {
        assert!(sentence_address(l).is_ok(), "bad sentence out: {l}");
    }
    // every line of every source reached the engine: k fixes, k headings, k 450 datagrams, 1 serial line
    let lines: u64 = stdout
        .split("live: ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert_eq!(lines, 3 * k + 1, "{stdout}");
}

#[test]
fn a_bad_live_config_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "[[source]]\nkind = \"carrier-pigeon\"\n").unwrap();
    let (code, _, err) = crate::util::lookout(&["live", cfg.to_str().unwrap(), "--seconds", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.toml") && err.contains("carrier-pigeon"), "{err}");
}

#[test]
fn ttm_and_tll_go_out_for_each_tracked_target_once_a_second() {
    use lookout::core::drill::Drill;
    use lookout::core::sim::Scenario;
    let mut drill = Drill::new(Scenario::load(&crate::util::demo_scenario()).unwrap());
    drill.fast_forward(26.0 * 60.0);
    drill.run(30.0);
    let mut out = lookout::core::session::nmea_out::NmeaSentences::default();
    let first = out.due(&drill.picture());
    let pic = drill.engine().picture();
    let n = pic.targets.targets.len();
    assert!(n > 0);
    let ttm: Vec<&String> = first.iter().filter(|(k, _)| *k == "TTM").map(|(_, l)| l).collect();
    let tll = first.iter().filter(|(k, _)| *k == "TLL").count();
    assert_eq!((ttm.len(), tll), (n, n));
    for (_, l) in &first {
        assert!(sentence_address(l).is_ok() && l.len() <= 82, "{l}");
    }
    // TTM carries CPA (NM) and TCPA (min) of the track
    let t = &pic.targets.targets[0].track;
    let line = ttm.iter().find(|l| l.starts_with(&format!("$RATTM,{:02},", t.id % 100))).unwrap();
    let f: Vec<&str> = line.split(',').collect();
    assert!((f[8].parse::<f64>().unwrap() - t.cpa_m / 1852.0).abs() < 0.006, "{line}");
    assert!((f[9].parse::<f64>().unwrap() - t.tcpa_s / 60.0).abs() < 0.06, "{line}");
    assert!(
        out.due(&drill.picture()).iter().all(|(k, _)| *k == "ALF"),
        "nothing more within the same second"
    );
}

/// A serial source is a real tty opened at the config's baud rate (here a pseudo-terminal, the
/// kernel's own serial line discipline): the rate is set on the port and the lines written to
/// it reach the engine; a rate no serial NMEA uses is refused when the config is read.
#[test]
fn serial_source_opens_the_tty_at_the_named_baud_rate() {
    use serialport::SerialPort;
    let (mut master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
    let tty = slave.name().expect("the pty's path");
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("live.toml");
    std::fs::write(&cfg_path, format!("[[source]]\nkind = \"serial\"\npath = \"{tty}\"\nbaud = 9600\n")).unwrap();
    let cfg = lookout::live::LiveConfig::load(&cfg_path).unwrap();
    let live = lookout::live::Live::start(&cfg).unwrap();
    assert_eq!(live.names, [format!("NMEA/serial {tty} 9600 baud")]);
    assert_eq!(slave.baud_rate().unwrap(), 9600, "the port was set to the config's rate");
    let hdt = sentence("HEHDT,296.0,T");
    master.write_all(format!("{hdt}\r\n").as_bytes()).unwrap();
    let mut got = Vec::new();
    let until = Instant::now() + Duration::from_secs(5);
    while got.is_empty() && Instant::now() < until {
        got.extend(live.take(Duration::from_millis(200), 10));
    }
    match got.as_slice() {
        [lookout::core::sensors::SensorEvent::Nmea { line, .. }] => assert_eq!(line, &hdt),
        other => panic!("expected the one HDT line, got {other:?}"),
    }

    std::fs::write(&cfg_path, format!("[[source]]\nkind = \"serial\"\npath = \"{tty}\"\nbaud = 4700\n")).unwrap();
    let e = lookout::live::LiveConfig::load(&cfg_path).unwrap_err().to_string();
    assert!(e.contains("baud 4700") && e.contains("4800"), "{e}");
}

/// The boat's preferred GNSS talkers are read from the config, and a talker that is not two
/// capital letters is refused, named.
#[test]
fn preferred_talkers_are_read_from_the_config_and_a_bad_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("live.toml");
    std::fs::write(&cfg_path, "preferred_talkers = [\"GN\", \"GP\"]\n[[source]]\nkind = \"udp\"\n").unwrap();
    assert_eq!(lookout::live::LiveConfig::load(&cfg_path).unwrap().preferred_talkers, ["GN", "GP"]);
    std::fs::write(&cfg_path, "preferred_talkers = [\"GN\", \"$GP\"]\n[[source]]\nkind = \"udp\"\n").unwrap();
    let e = lookout::live::LiveConfig::load(&cfg_path).unwrap_err().to_string();
    assert!(
        e.contains("preferred_talkers") && e.contains("\"$GP\"") && e.contains("two capital letters"),
        "{e}"
    );
}

/// Each brand's real datagrams, sent over UDP in their captured order to a live `radar` source
/// that knows only the radar's maker (a relay's address, not the radar's group), become the
/// same spokes as the capture import gives: Garmin's 1440 a revolution and Raymarine's 250 with
/// the range of the status reports sent between them.
#[test]
fn live_radar_sources_read_navico_garmin_and_raymarine_spokes() {
    use lookout::core::radar::brand::{Classified, classify};
    use lookout::core::sensors::SensorEvent;
    let cases = [
        ("garmin_xhd_tx_on_off.pcap.gz", "garmin", 2_227, 1440),
        ("raymarine_quantum2_power_up_transmit.pcapng.gz", "raymarine", 2_837, 250),
        ("navico_halo20_range_changes.pcap.gz", "navico", 43_872, 2048),
    ];
    for (file, brand, spokes, per_rev) in cases {
        let mut datagrams = Vec::new();
        lookout::core::capture::read_udp(&crate::util::root().join("tests/data/radar").join(file), |d| datagrams.push(d)).unwrap();
        let group = datagrams
            .iter()
            .find(|d| matches!(classify(d.destination, &d.payload), Classified::Spokes(_)))
            .map(|d| d.destination)
            .unwrap();
        let relay = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let cfg_path = dir.path().join("live.toml");
        std::fs::write(&cfg_path, format!("[[source]]\nkind = \"radar\"\nbrand = \"{brand}\"\ngroup = \"{relay}\"\n")).unwrap();
        let live = lookout::live::Live::start(&lookout::live::LiveConfig::load(&cfg_path).unwrap()).unwrap();
        let send = UdpSocket::bind("127.0.0.1:0").unwrap();
        let mut got = Vec::new();
        for (i, d) in datagrams.iter().filter(|d| d.destination == group).enumerate() {
            send.send_to(&d.payload, relay).unwrap();
            // paced (a radar sends a datagram every millisecond or so) and drained as it goes,
            // so that no socket buffer overflows on a loaded machine
            std::thread::sleep(Duration::from_micros(700));
            if i % 16 == 15 {
                got.extend(live.take(Duration::ZERO, 100_000));
            }
        }
        let until = Instant::now() + Duration::from_secs(10);
        while got.len() < spokes && Instant::now() < until {
            got.extend(live.take(Duration::from_millis(100), 100_000));
        }
        let radar: Vec<_> = got
            .iter()
            .filter_map(|e| match e {
                SensorEvent::Radar(s) => Some(s),
                _ => None,
            })
            .collect();
        assert_eq!(radar.len(), spokes, "{file}");
        assert!(radar.iter().all(|s| s.spokes_per_rev == per_rev && s.range_m > 0.0), "{file}");
        assert_eq!(live.dropped.load(std::sync::atomic::Ordering::Relaxed), 0, "{file}");
    }
}
