//! Live sensors and outputs: the sockets and serial ports around the headless engine.
//!
//! This is the only place Lookout opens sockets; what arrives is handed on as the same
//! [`SensorEvent`]s a recording holds, stamped with the time it was received, so the engine
//! cannot tell a live feed from a replay. Parsing stays in `core` (NMEA, Navico spoke frames).
//!
//! A config file (TOML) names the sources and outputs:
//!
//! ```toml
//! [[source]]                 # NMEA 0183 over UDP (listen)
//! kind = "udp"
//! bind = "127.0.0.1:10110"   # loopback by default; name the interface's address to listen on it
//! [[source]]                 # NMEA 0183 over TCP (client; reconnects)
//! kind = "tcp"
//! connect = "192.168.1.10:2000"
//! [[source]]                 # NMEA 0183 on a serial port, 8N1
//! kind = "serial"
//! path = "/dev/ttyUSB0"
//! baud = 4800                # IEC 61162-1; 38400 for AIS and IEC 61162-2 (the default is 4800)
//! [[source]]                 # IEC 61162-450 multicast (UdPbC datagrams with TAG blocks)
//! kind = "iec61162-450"
//! group = "239.192.0.1:60001"
//! interface = "127.0.0.1"
//! [[source]]                 # radar spokes (multicast; Lookout does not control the radar)
//! kind = "radar"
//! brand = "garmin"           # navico, garmin or raymarine
//! group = "239.254.2.0:50102"
//! interface = "192.168.1.5"  # the address of the interface the radar is on
//! # `lookout radars` (and the GUI's live window) lists the radars on the network with their groups;
//! # `kind = "navico"` without a brand is read as a Navico radar
//! # discovery_interface = "192.168.1.5"  # (at the top) where `gui --live` looks for radars
//! # preferred_talkers = ["GN", "GP"]      # (at the top) the GNSS talkers to take own ship's
//! #   position from first when their fixes are as good (otherwise the first heard stays)
//! [[output]]                 # TTM/TLL/OSD/ALF (and own ship's GGA/RMC) over UDP
//! to = "127.0.0.1:10111"
//! sentences = ["TTM", "TLL", "OSD", "ALF", "GGA", "RMC"]
//! ```
//!
//! Every source runs on its own thread into one bounded queue ([`QUEUE_LEN`] events); when the
//! engine falls behind (a flood), the newest events are dropped and counted, never queued
//! without bound.

use crate::core::engine::{Changes, Engine, Picture};
use crate::core::radar::receive::{DISCOVERY_GROUPS, FoundRadar, Maker, SpokeStream, announced};
use crate::core::sensors::{SensorEvent, UtcTime};
use crate::core::session::nmea_out::{NmeaSentences, OUTPUT_SENTENCES};
use crate::core::session::{Session, Sink};
use serde::Deserialize;
use std::io::{BufRead, BufReader};
use std::net::{Ipv4Addr, SocketAddr, TcpStream, UdpSocket};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::time::Duration;

/// Events waiting for the engine at most.
pub const QUEUE_LEN: usize = 65_536;
/// The longest NMEA line accepted from a stream (IEC 61162-1: 82 characters; TAG blocks add more).
const MAX_LINE: usize = 1024;

/// One input.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Source {
    Udp {
        #[serde(default = "default_bind")]
        bind: SocketAddr,
    },
    Tcp {
        connect: SocketAddr,
    },
    Serial {
        path: PathBuf,
        #[serde(default = "default_baud")]
        baud: u32,
    },
    #[serde(rename = "iec61162-450")]
    Iec61162_450 {
        group: SocketAddr,
        #[serde(default = "loopback")]
        interface: Ipv4Addr,
    },
    Navico {
        group: SocketAddr,
        #[serde(default = "loopback")]
        interface: Ipv4Addr,
    },
    Radar {
        brand: Maker,
        group: SocketAddr,
        #[serde(default = "loopback")]
        interface: Ipv4Addr,
    },
}

fn default_bind() -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 10110))
}
/// IEC 61162-1's rate; AIS transponders and IEC 61162-2 talkers use 38400.
fn default_baud() -> u32 {
    4800
}
/// The rates serial NMEA and the adapters that carry it use.
const SERIAL_BAUDS: [u32; 7] = [4800, 9600, 19200, 38400, 57600, 115_200, 230_400];
fn loopback() -> Ipv4Addr {
    Ipv4Addr::LOCALHOST
}

/// One output: sentences sent by UDP to `to`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    pub to: SocketAddr,
    #[serde(default = "all_sentences")]
    pub sentences: Vec<String>,
}

fn all_sentences() -> Vec<String> {
    ["TTM", "TLL", "OSD", "ALF"].map(String::from).to_vec()
}

/// The live config file.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct LiveConfig {
    #[serde(default, rename = "source")]
    pub sources: Vec<Source>,
    #[serde(default, rename = "output")]
    pub outputs: Vec<Output>,
    /// The interface to look for radars on (`gui --live`; before the first `[[source]]`);
    /// every interface when not given.
    #[serde(default)]
    pub discovery_interface: Option<Ipv4Addr>,
    /// GNSS talkers (`GP`, `GN`, `II` …) to take own ship's position from first, in order,
    /// between fixes of equal quality.
    #[serde(default)]
    pub preferred_talkers: Vec<String>,
}

impl LiveConfig {
    pub fn load(path: &Path) -> anyhow::Result<LiveConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
        let cfg: LiveConfig = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if cfg.sources.is_empty() {
            anyhow::bail!("{}: no [[source]]: name at least one input", path.display());
        }
        for s in &cfg.sources {
            if let Source::Serial { path: port, baud } = s {
                if !SERIAL_BAUDS.contains(baud) {
                    anyhow::bail!(
                        "{}: serial source {}: baud {baud}: expected one of {SERIAL_BAUDS:?}",
                        path.display(),
                        port.display()
                    );
                }
            }
        }
        if let Some(bad) = cfg
            .preferred_talkers
            .iter()
            .find(|t| t.len() != 2 || !t.bytes().all(|b| b.is_ascii_uppercase()))
        {
            anyhow::bail!(
                "{}: preferred_talkers: {bad:?}: expected a talker of two capital letters, such as \"GP\" or \"GN\"",
                path.display()
            );
        }
        for o in &cfg.outputs {
            for s in &o.sentences {
                if !OUTPUT_SENTENCES.contains(&s.as_str()) {
                    anyhow::bail!("{}: output sentence '{s}': expected one of {}", path.display(), OUTPUT_SENTENCES.join(", "));
                }
            }
        }
        Ok(cfg)
    }
}

fn now() -> UtcTime {
    UtcTime::from_chrono(chrono::Utc::now())
}

/// The running inputs.
pub struct Live {
    rx: Receiver<SensorEvent>,
    /// Kept to start sources later ([`Live::add_source`]).
    tx: SyncSender<SensorEvent>,
    pub dropped: Arc<AtomicU64>,
    pub received: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    /// What each source is (for the status line).
    pub names: Vec<String>,
    /// How long an advance waits for the first event, and how many it takes at most (a GUI
    /// takes what is there and draws; a headless run waits a little).
    pub wait: Duration,
    pub max_per_advance: usize,
    /// The radars that announced themselves since [`Live::start_discovery`].
    found: Arc<std::sync::Mutex<Vec<FoundRadar>>>,
    /// Discovery groups that could not be listened on.
    pub discovery_notes: Vec<String>,
    /// The interface discovery listens on, and a radar found is read on.
    pub discovery_interface: Ipv4Addr,
}

impl Drop for Live {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

struct Feed {
    tx: SyncSender<SensorEvent>,
    dropped: Arc<AtomicU64>,
    received: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
}

impl Feed {
    fn send(&self, ev: SensorEvent) {
        self.received.fetch_add(1, Ordering::Relaxed);
        if let Err(TrySendError::Full(_)) = self.tx.try_send(ev) {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
    fn lines(&self, text: &str) {
        let t = now();
        for l in text.split(['\r', '\n']).map(str::trim).filter(|l| !l.is_empty() && l.len() <= MAX_LINE) {
            self.send(SensorEvent::Nmea { time: t, line: l.to_string() });
        }
    }
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

fn read_stream(feed: &Feed, reader: impl std::io::Read) {
    let mut r = BufReader::new(reader);
    let mut buf = Vec::new();
    while !feed.stopped() {
        buf.clear();
        match std::io::Read::take(&mut r, MAX_LINE as u64).read_until(b'\n', &mut buf) {
            Ok(0) => return,
            Ok(_) => feed.lines(&String::from_utf8_lossy(&buf)),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted
                ) => {}
            Err(_) => return,
        }
    }
}

fn multicast(group: SocketAddr, interface: Ipv4Addr) -> anyhow::Result<UdpSocket> {
    let SocketAddr::V4(g) = group else {
        anyhow::bail!("multicast group {group}: expected an IPv4 address");
    };
    if !g.ip().is_multicast() {
        // a unicast address (a relay, a test): listen on it directly
        return UdpSocket::bind(group).map_err(|e| anyhow::anyhow!("{group}: cannot listen: {e}"));
    }
    // shared: a chart plotter app, OpenCPN or a second Lookout may listen to the same group
    let shared = || -> std::io::Result<UdpSocket> {
        let s = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::DGRAM, Some(socket2::Protocol::UDP))?;
        s.set_reuse_address(true)?;
        s.bind(&SocketAddr::from(([0, 0, 0, 0], g.port())).into())?;
        Ok(s.into())
    };
    let sock = shared().map_err(|e| anyhow::anyhow!("{group}: cannot listen: {e}"))?;
    sock.join_multicast_v4(g.ip(), &interface)
        .map_err(|e| anyhow::anyhow!("{group}: cannot join on interface {interface}: {e}"))?;
    Ok(sock)
}

/// A source opened and bound, and the reader that will run on its thread.
type Reader = Box<dyn FnOnce() + Send>;

/// Reads datagrams until the feed stops, handing each to `take`.
fn datagrams(sock: UdpSocket, feed: Feed, mut take: impl FnMut(&Feed, &[u8]) + Send + 'static) -> Reader {
    Box::new(move || {
        let mut buf = vec![0u8; 65_536];
        while !feed.stopped() {
            if let Ok(n) = sock.recv(&mut buf) {
                take(&feed, &buf[..n]);
            }
        }
    })
}

/// A serial port (a tty) at `baud`, 8N1, no flow control; a plain file or a FIFO (a recorded
/// log fed as if it were the port) is read as it is.
fn open_serial(path: &Path, baud: u32, feed: Feed) -> anyhow::Result<(String, Reader)> {
    use std::os::unix::fs::FileTypeExt;
    let what = |e: &dyn std::fmt::Display| anyhow::anyhow!("serial source {}: cannot open: {e}", path.display());
    let kind = std::fs::metadata(path).map_err(|e| what(&e))?.file_type();
    if !kind.is_char_device() {
        let file = std::fs::File::open(path).map_err(|e| what(&e))?;
        return Ok((format!("NMEA/file {}", path.display()), Box::new(move || read_stream(&feed, file))));
    }
    let port = serialport::new(path.to_string_lossy(), baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(Duration::from_millis(500))
        .open()
        .map_err(|e| what(&e))?;
    Ok((
        format!("NMEA/serial {} {baud} baud", path.display()),
        Box::new(move || read_stream(&feed, port)),
    ))
}

/// Opens one source (binds its socket, opens its file); returns its name and its reader.
fn open_source(s: &Source, feed: Feed) -> anyhow::Result<(String, Reader)> {
    Ok(match s.clone() {
        Source::Udp { bind } => {
            let sock = UdpSocket::bind(bind).map_err(|e| anyhow::anyhow!("udp source {bind}: cannot listen: {e}"))?;
            sock.set_read_timeout(Some(Duration::from_millis(200)))?;
            (format!("NMEA/UDP {bind}"), datagrams(sock, feed, |f, d| f.lines(&String::from_utf8_lossy(d))))
        }
        Source::Tcp { connect } => {
            let reader: Reader = Box::new(move || {
                while !feed.stopped() {
                    match TcpStream::connect_timeout(&connect, Duration::from_secs(2)) {
                        Ok(stream) => {
                            let _ = stream.set_read_timeout(Some(Duration::from_millis(500)));
                            read_stream(&feed, stream);
                        }
                        Err(_) => std::thread::sleep(Duration::from_secs(1)),
                    }
                }
            });
            (format!("NMEA/TCP {connect}"), reader)
        }
        Source::Serial { path, baud } => open_serial(&path, baud, feed)?,
        Source::Iec61162_450 { group, interface } => {
            let sock = multicast(group, interface)?;
            sock.set_read_timeout(Some(Duration::from_millis(200)))?;
            // UdPbC\0 then TAG-blocked sentences
            let take = |f: &Feed, d: &[u8]| f.lines(&String::from_utf8_lossy(d.strip_prefix(b"UdPbC\0").unwrap_or(d)));
            (format!("IEC 61162-450 {group}"), datagrams(sock, feed, take))
        }
        Source::Navico { group, interface } => radar_source(Maker::Navico, group, interface, feed)?,
        Source::Radar { brand, group, interface } => radar_source(brand, group, interface, feed)?,
    })
}

/// A radar's spoke group: each datagram decoded by its maker's parser as it comes.
fn radar_source(maker: Maker, group: SocketAddr, interface: Ipv4Addr, feed: Feed) -> anyhow::Result<(String, Reader)> {
    let sock = multicast(group, interface)?;
    sock.set_read_timeout(Some(Duration::from_millis(200)))?;
    let mut stream = SpokeStream::new(maker);
    let take = move |f: &Feed, d: &[u8]| {
        for s in stream.datagram(d, now()) {
            f.send(SensorEvent::Radar(s));
        }
    };
    Ok((format!("{} spokes {group}", maker.name()), datagrams(sock, feed, take)))
}

/// Listens on every brand's discovery group on `interface` and collects the radars that announce
/// themselves into `found`, until `stop`. A group that cannot be joined (another program holds
/// its port) is named in `notes` and the others go on.
fn discovery(interface: Ipv4Addr, found: Arc<std::sync::Mutex<Vec<FoundRadar>>>, notes: &mut Vec<String>, stop: Arc<AtomicBool>) {
    for (group, maker) in DISCOVERY_GROUPS {
        let sock = match multicast(SocketAddr::V4(group), interface) {
            Ok(s) => s,
            Err(e) => {
                notes.push(format!("{} discovery: {e}", maker.name()));
                continue;
            }
        };
        let _ = sock.set_read_timeout(Some(Duration::from_millis(200)));
        let (found, stop) = (found.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut buf = vec![0u8; 65_536];
            while !stop.load(Ordering::Relaxed) {
                let Ok(n) = sock.recv(&mut buf) else { continue };
                if let Some(radar) = announced(SocketAddr::V4(group), &buf[..n]) {
                    if let Ok(mut f) = found.lock() {
                        if !f.contains(&radar) {
                            f.push(radar);
                        }
                    }
                }
            }
        });
    }
}

/// The radars announcing themselves on `interface` within `listen` (`lookout radars`), and the
/// groups that could not be listened on.
pub fn discover(interface: Ipv4Addr, listen: Duration) -> (Vec<FoundRadar>, Vec<String>) {
    let found = Arc::new(std::sync::Mutex::new(Vec::new()));
    let stop = Arc::new(AtomicBool::new(false));
    let mut notes = Vec::new();
    discovery(interface, found.clone(), &mut notes, stop.clone());
    std::thread::sleep(listen);
    stop.store(true, Ordering::Relaxed);
    let radars = found.lock().map(|f| f.clone()).unwrap_or_default();
    (radars, notes)
}

impl Live {
    /// Opens every source (an error names the one that could not be opened) and starts reading.
    pub fn start(cfg: &LiveConfig) -> anyhow::Result<Live> {
        let (tx, rx) = sync_channel(QUEUE_LEN);
        let dropped = Arc::new(AtomicU64::new(0));
        let received = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let mut names = Vec::new();
        // every socket is bound and every file opened before any reader starts, so a TCP peer that
        // sees us connect can rely on the UDP sources already listening
        let mut readers = Vec::new();
        for s in &cfg.sources {
            let feed = Feed {
                tx: tx.clone(),
                dropped: dropped.clone(),
                received: received.clone(),
                stop: stop.clone(),
            };
            let (name, reader) = open_source(s, feed)?;
            names.push(name);
            readers.push(reader);
        }
        for reader in readers {
            std::thread::spawn(reader);
        }
        Ok(Live {
            rx,
            tx,
            dropped,
            received,
            stop,
            names,
            wait: Duration::from_millis(100),
            max_per_advance: 8192,
            found: Arc::default(),
            discovery_notes: Vec::new(),
            discovery_interface: Ipv4Addr::UNSPECIFIED,
        })
    }

    /// Listens for radars announcing themselves on `interface` while the session runs.
    pub fn start_discovery(&mut self, interface: Ipv4Addr) {
        self.discovery_interface = interface;
        let mut notes = Vec::new();
        discovery(interface, self.found.clone(), &mut notes, self.stop.clone());
        self.discovery_notes = notes;
    }

    /// The radars found so far.
    pub fn found_radars(&self) -> Vec<FoundRadar> {
        self.found.lock().map(|f| f.clone()).unwrap_or_default()
    }

    /// Opens one more source and starts reading it (a radar chosen from those found).
    pub fn add_source(&mut self, s: &Source) -> anyhow::Result<()> {
        let feed = Feed {
            tx: self.tx.clone(),
            dropped: self.dropped.clone(),
            received: self.received.clone(),
            stop: self.stop.clone(),
        };
        let (name, reader) = open_source(s, feed)?;
        self.names.push(name);
        std::thread::spawn(reader);
        Ok(())
    }

    /// Takes what has arrived, in a GUI frame: no waiting, many at most.
    pub fn for_display(mut self) -> Self {
        self.wait = Duration::ZERO;
        self.max_per_advance = 50_000;
        self
    }

    /// Waits up to `wait` for the first event, then takes what is queued (at most `max`).
    pub fn take(&self, wait: Duration, max: usize) -> Vec<SensorEvent> {
        let mut out = Vec::new();
        if let Ok(ev) = self.rx.recv_timeout(wait) {
            out.push(ev);
            while out.len() < max {
                match self.rx.try_recv() {
                    Ok(ev) => out.push(ev),
                    Err(_) => break,
                }
            }
        }
        out
    }
}

impl crate::core::session::Source for Live {
    fn now(&self) -> UtcTime {
        now()
    }

    /// What has arrived; a live feed cannot be asked for the future.
    fn fill(&mut self, until: UtcTime, out: &mut Vec<crate::core::session::Input>) -> anyhow::Result<UtcTime> {
        out.extend(self.take(self.wait, self.max_per_advance).into_iter().map(crate::core::session::Input::Event));
        Ok(until)
    }
}

/// A session on live sensors: no chart (a ship anywhere), a plane at own ship's first position.
pub type LiveSession = Session<Live>;

/// The engine a live session starts with.
pub fn live_session(live: Live) -> LiveSession {
    Session::start(Engine::default(), live)
}

/// Gives the session the config's settings for the engine, as commands (recorded with the
/// session, so a replay makes the same choices): call once its sinks are added.
pub fn apply_config(session: &mut LiveSession, cfg: &LiveConfig) {
    if !cfg.preferred_talkers.is_empty() {
        session.command(&crate::core::sensors::Command::PreferTalkers {
            talkers: cfg.preferred_talkers.clone(),
        });
    }
}

/// Sends what the engine knows as IEC 61162-1 sentences over UDP: a session's sink (the
/// sentences themselves are [`NmeaSentences`]').
pub struct NmeaOutput {
    outputs: Vec<(UdpSocket, Output)>,
    sentences: NmeaSentences,
    pub sent: Arc<AtomicU64>,
}

impl NmeaOutput {
    pub fn open(outputs: &[Output]) -> anyhow::Result<NmeaOutput> {
        let mut v = Vec::new();
        for o in outputs {
            let local: SocketAddr = if o.to.is_ipv4() { ([0, 0, 0, 0], 0).into() } else { "[::]:0".parse()? };
            let sock = UdpSocket::bind(local).map_err(|e| anyhow::anyhow!("output to {}: {e}", o.to))?;
            if o.to.ip().is_multicast() {
                let _ = sock.set_multicast_ttl_v4(1);
            }
            v.push((sock, o.clone()));
        }
        Ok(NmeaOutput {
            outputs: v,
            sentences: NmeaSentences::default(),
            sent: Arc::new(AtomicU64::new(0)),
        })
    }
}

impl Sink for NmeaOutput {
    fn name(&self) -> &'static str {
        "NMEA output"
    }

    fn event(&mut self, _ev: &SensorEvent, changes: &Changes<'_>) -> anyhow::Result<()> {
        self.sentences.changes(changes.time, changes.alerts);
        Ok(())
    }

    fn wants_picture(&self) -> bool {
        !self.outputs.is_empty() && self.sentences.anything_due()
    }

    /// Sends what is due; a datagram that cannot be sent is not an error (the peer may be gone).
    fn picture(&mut self, pic: &Picture) -> anyhow::Result<()> {
        let due = self.sentences.due(pic);
        let mut n = 0;
        for (sock, o) in &self.outputs {
            // one datagram per sentence, as IEC 61162-1 receivers on UDP expect
            for (_, l) in due.iter().filter(|(k, _)| o.sentences.iter().any(|s| s == k)) {
                if sock.send_to(format!("{l}\r\n").as_bytes(), o.to).is_ok() {
                    n += 1;
                }
            }
        }
        self.sent.fetch_add(n, Ordering::Relaxed);
        Ok(())
    }
}
